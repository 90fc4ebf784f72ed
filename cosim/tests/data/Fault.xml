<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Fault" guid="{5d3c2a1e-7f00-4b1a-9c3e-fa017fa017fa}" generationTool="hand-written C (harness fault-injection tests)" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Fault" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="mode" valueReference="0" causality="parameter" variability="fixed" description="0 none, 1 Discard, 2 Error, 3 Fatal, 4 NaN output, 5 hang, 6 SIGSEGV, 7 Discard + terminated, 8 status value 7, 9 GetReal fails"><Integer start="0" min="0" max="9"/></ScalarVariable>
    <ScalarVariable name="at" valueReference="0" causality="parameter" variability="fixed" description="time of the fault"><Real start="1e300"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" initial="calculated" description="time + u"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="3"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4" dependencies="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
