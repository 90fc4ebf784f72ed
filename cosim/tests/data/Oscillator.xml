<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Oscillator" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}" generationTool="hand-written C (harness tests)" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Oscillator" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Position"><Real unit="m"/></SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="m" valueReference="0" causality="parameter" variability="fixed"><Real start="1" unit="kg"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="1" causality="parameter" variability="fixed"><Real start="100" unit="N/m"/></ScalarVariable>
    <ScalarVariable name="c" valueReference="2" causality="parameter" variability="fixed"><Real start="2" unit="N.s/m"/></ScalarVariable>
    <ScalarVariable name="base.z" valueReference="3" causality="input"><Real declaredType="Position" start="0"/></ScalarVariable>
    <ScalarVariable name="base.v" valueReference="4" causality="input"><Real start="0" unit="m/s"/></ScalarVariable>
    <ScalarVariable name="mass.z" valueReference="5" causality="output" initial="exact"><Real declaredType="Position" start="0"/></ScalarVariable>
    <ScalarVariable name="mass.v" valueReference="6" causality="output" initial="exact"><Real start="0" unit="m/s"/></ScalarVariable>
    <ScalarVariable name="base.force" valueReference="7" causality="output" initial="calculated"><Real unit="N"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
