<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="CPFF" guid="{5d0b3f4e-6c1a-4e8b-9a57-3f2d1c0b7a91}"
  description="Proportional stroke controller with feedforward, u = kff r + kp (r - y) at 1024 Hz (marths controller template in C)"
  generationTool="hand-written" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="CPFF" canHandleVariableCommunicationStepSize="true"
    canNotUseMemoryManagementFunctions="true">
    <SourceFiles><File name="model.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="errors: non-finite inputs, parameters out of range"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="41" stepSize="0.0009765625"/>
  <ModelVariables>
    <!-- index 1.. (ModelStructure counts from 1); valueReference = index - 1 (model.c enum) -->
    <ScalarVariable name="kff" valueReference="0" causality="parameter" variability="fixed" initial="exact"
      description="feedforward gain on the actuator target"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="kp" valueReference="1" causality="parameter" variability="fixed" initial="exact"
      description="proportional gain on the stroke error"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="u_max" valueReference="2" causality="parameter" variability="fixed" initial="exact"
      description="command limit"><Real start="50" unit="mm"/></ScalarVariable>
    <ScalarVariable name="x_target" valueReference="3" causality="input" variability="continuous"
      description="target node displacement (structure x27)"><Real start="0" unit="m"/></ScalarVariable>
    <ScalarVariable name="theta_target" valueReference="4" causality="input" variability="continuous"
      description="target node rotation, counterclockwise (structure theta21)"><Real start="0" unit="rad"/></ScalarVariable>
    <ScalarVariable name="stroke1_meas" valueReference="5" causality="input" variability="continuous"
      description="measured stroke of actuator 1"><Real start="0" unit="mm"/></ScalarVariable>
    <ScalarVariable name="stroke2_meas" valueReference="6" causality="input" variability="continuous"
      description="measured stroke of actuator 2"><Real start="0" unit="mm"/></ScalarVariable>
    <ScalarVariable name="u1" valueReference="7" causality="output" variability="discrete" initial="calculated"
      description="command of actuator 1"><Real unit="mm"/></ScalarVariable>
    <ScalarVariable name="u2" valueReference="8" causality="output" variability="discrete" initial="calculated"
      description="command of actuator 2"><Real unit="mm"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <!-- the commands change only in fmi2DoStep: no output depends on an input directly -->
    <Outputs>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
