<?xml version="1.0" encoding="UTF-8"?>
<!-- faulty: a controller that fails on purpose (model.c); for the host's failure tests -->
<fmiModelDescription fmiVersion="2.0" modelName="faulty" guid="{5f0c1d2e-8a47-4b4e-9c1e-3d9a7b6f0a11}"
    generationTool="hand-written C (tests/faulty_controller)" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="faulty" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.0009765625"/>
  <ModelVariables>
    <ScalarVariable name="x_target" valueReference="0" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="theta_target" valueReference="1" causality="input" variability="continuous"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="u1" valueReference="2" causality="output" variability="discrete" initial="exact"><Real unit="mm" start="0"/></ScalarVariable>
    <ScalarVariable name="u2" valueReference="3" causality="output" variability="discrete" initial="exact"><Real unit="mm" start="0"/></ScalarVariable>
    <ScalarVariable name="fault_time" valueReference="4" causality="parameter" variability="fixed"><Real unit="s" start="0.5"/></ScalarVariable>
    <ScalarVariable name="fault" valueReference="5" causality="parameter" variability="fixed" description="0 none, 1 crash, 2 hang, 3 NaN, 4 fmi2Error"><Integer start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
