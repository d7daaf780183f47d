<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="opencv_tracker"
  description="Camera tracker with OpenCV's pyramidal Lucas-Kanade optical flow (an outside FMU for marths' camera loop)"
  instantiationToken="{opencv-tracker-3b1f0a52-5d7e-4f0b-9a57-0c2f4e6d8a11}"
  generationTool="hand-written C++ against the FMI 3.0 headers" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="opencv_tracker" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="false" canSerializeFMUState="false" hasEventMode="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="px"/>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.0009765625"/>
  <ModelVariables>
    <Float64 name="time" valueReference="19" causality="independent" variability="continuous" unit="s"/>
    <Binary name="image" valueReference="0" causality="input" variability="discrete"
      description="camera frame: the marths header, then 8-bit grey pixels (docs/MODEL.md, Tracker)"><Start value=""/></Binary>
    <Float64 name="x_camera" valueReference="1" causality="output" variability="discrete" unit="m" initial="exact" start="0"
      description="node displacement since the reference frame"/>
    <Float64 name="theta_camera" valueReference="2" causality="output" variability="discrete" unit="rad" initial="exact" start="0"
      description="node rotation since the reference frame, counterclockwise"/>
    <Int32 name="frame" valueReference="3" causality="output" variability="discrete" initial="exact" start="0"
      description="index of the last frame tracked"/>
    <Float64 name="fx" valueReference="4" causality="parameter" variability="fixed" unit="px" start="923.365"/>
    <Float64 name="fy" valueReference="5" causality="parameter" variability="fixed" unit="px" start="923.802"/>
    <Float64 name="cx" valueReference="6" causality="parameter" variability="fixed" unit="px" start="159.5"/>
    <Float64 name="cy" valueReference="7" causality="parameter" variability="fixed" unit="px" start="119.5"/>
    <Float64 name="k1" valueReference="8" causality="parameter" variability="fixed" start="-0.008"/>
    <Float64 name="k2" valueReference="9" causality="parameter" variability="fixed" start="0.074"/>
    <Float64 name="k3" valueReference="10" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="p1" valueReference="11" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="p2" valueReference="12" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="distance" valueReference="13" causality="parameter" variability="fixed" unit="m" start="0.375"
      description="camera to the tracked face along the optical axis"/>
    <Float64 name="lever_x" valueReference="14" causality="parameter" variability="fixed" unit="m" start="0"
      description="tracked face point minus the node at rest, x"/>
    <Float64 name="lever_y" valueReference="15" causality="parameter" variability="fixed" unit="m" start="0"
      description="tracked face point minus the node at rest, y"/>
    <Int32 name="roi_width" valueReference="16" causality="parameter" variability="fixed" start="250"/>
    <Int32 name="roi_height" valueReference="17" causality="parameter" variability="fixed" start="190"/>
    <String name="calibration" valueReference="18" causality="parameter" variability="fixed"
      description="where fx..p2 come from"><Start value="renderer lens (exact)"/></String>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="3" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
