<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="CSeat" guid="{5e47c0de-0000-4000-8000-000000000017}" generationTool="hand-written C (harness tests)" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="CSeat" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="m" valueReference="0" causality="parameter" variability="fixed"><Real start="80" unit="kg"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="1" causality="parameter" variability="fixed"><Real start="30000" unit="N/m"/></ScalarVariable>
    <ScalarVariable name="c" valueReference="2" causality="parameter" variability="fixed"><Real start="800" unit="N.s/m"/></ScalarVariable>
    <ScalarVariable name="rigid" valueReference="3" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="broken" valueReference="4" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="floor_disp" valueReference="5" causality="input"><Real start="0" unit="m"/></ScalarVariable>
    <ScalarVariable name="floor_vel" valueReference="6" causality="input"><Real start="0" unit="m/s"/></ScalarVariable>
    <ScalarVariable name="floor_acc" valueReference="7" causality="input"><Real start="0" unit="m/s2"/></ScalarVariable>
    <ScalarVariable name="pan_acc" valueReference="8" causality="output" initial="calculated"><Real unit="m/s2"/></ScalarVariable>
    <ScalarVariable name="force_up" valueReference="9" causality="output" initial="calculated"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="deflection" valueReference="10" causality="output" initial="calculated"><Real unit="m"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
