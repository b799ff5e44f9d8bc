<?xml version="1.0" encoding="UTF-8"?>
<!--
  The single source of truth for RoadProfile's variable table. build.rs (fmi_codegen::fmi2) reads
  this file, generates the Rust table of value references from it, derives the guid attribute
  from the variables and appends the <ModelStructure>; the packed FMU carries the result.
  Value references are dense and equal to each variable's position.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="RoadProfile"
  guid="@GUID@"
  description="ISO 8608 random road with speed bumps, potholes, steps and blocks, as the elevations under the four wheels of a vehicle (VehicleCargo's inputs q1-q4), under a point of each wheel or as its tyre envelops them (tandem elliptical cam); the road is a function of distance"
  version="@VERSION@"
  generationTool="VehicleCargo workspace build.rs"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="RoadProfile"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="1"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/><DisplayUnit name="km/h" factor="3.6"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Enveloping" description="What q1-q4 are: the road under a point of each wheel, or what its tyre feels">
      <Enumeration>
        <Item name="none" value="1" description="The road's elevation under a point of each wheel (a point follower passes every edge as a step)"/>
        <Item name="tandemCam" value="2" description="The effective road height of the tandem elliptical cam (Schmeitz 2004): the tyre rolls onto an edge and bridges what is shorter than its contact"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Life-cycle events: instantiation, initialization, reset"/>
    <Category name="logStatusWarning" description="Calls that returned fmi2Warning"/>
    <Category name="logStatusError" description="Calls that returned fmi2Error, with the reason"/>
    <Category name="logStatusFatal" description="Calls that returned fmi2Fatal"/>
    <Category name="logAll" description="Everything above"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.0025"/>

  <ModelVariables>
  <ScalarVariable name="speed" valueReference="0" causality="input" variability="continuous"
      description="Vehicle speed along the road (a driver or powertrain FMU may set it); held over a step, or linear with an input derivative">
    <Real unit="m/s" displayUnit="km/h" min="0" max="100" start="20"/>
  </ScalarVariable>
  <ScalarVariable name="q1" valueReference="1" causality="output" variability="continuous" initial="calculated"
      description="Road elevation under the front-left wheel (VehicleCargo&#x27;s input q1), z up">
    <Real unit="m"/>
  </ScalarVariable>
  <ScalarVariable name="q2" valueReference="2" causality="output" variability="continuous" initial="calculated"
      description="Road elevation under the front-right wheel (VehicleCargo&#x27;s input q2), z up">
    <Real unit="m"/>
  </ScalarVariable>
  <ScalarVariable name="q3" valueReference="3" causality="output" variability="continuous" initial="calculated"
      description="Road elevation under the rear-left wheel (VehicleCargo&#x27;s input q3), z up">
    <Real unit="m"/>
  </ScalarVariable>
  <ScalarVariable name="q4" valueReference="4" causality="output" variability="continuous" initial="calculated"
      description="Road elevation under the rear-right wheel (VehicleCargo&#x27;s input q4), z up">
    <Real unit="m"/>
  </ScalarVariable>
  <ScalarVariable name="distance" valueReference="5" causality="output" variability="continuous" initial="calculated"
      description="Distance travelled by the front axle since the start">
    <Real unit="m"/>
  </ScalarVariable>
  <ScalarVariable name="road_class" valueReference="6" causality="parameter" variability="fixed"
      description="ISO 8608 road class: 1 = A, 2 = B, ... 8 = H (each class has four times the displacement PSD of the one before)">
    <Integer min="1" max="8" start="2"/>
  </ScalarVariable>
  <ScalarVariable name="seed" valueReference="7" causality="parameter" variability="fixed"
      description="Seed of the random profile: the same seed gives the same road on every platform and for any communication step">
    <Integer min="0" max="2147483647" start="1"/>
  </ScalarVariable>
  <ScalarVariable name="wheelbase" valueReference="8" causality="parameter" variability="fixed"
      description="Distance from the front to the rear axle (VehicleCargo&#x27;s L1 + L2): the rear wheels run over the front wheels&#x27; tracks this far behind">
    <Real unit="m" min="0.1" max="100" start="6.5"/>
  </ScalarVariable>
  <ScalarVariable name="lr_correlation" valueReference="9" causality="parameter" variability="fixed"
      description="Coherence model: correlation coefficient of the left and right tracks (coherence lr_correlation^2 at every wavelength); 0 = independent tracks">
    <Real unit="1" min="0" max="1" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="event1_kind" valueReference="10" causality="parameter" variability="fixed"
      description="Transient event 1: 0 = none, 1 = speed bump (raised cosine), 2 = pothole (sunk cosine), 3 = step (lasting change of level), 4 = block (rectangular cleat with vertical edges; negative height: a trench)">
    <Integer min="0" max="4" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="event1_position" valueReference="11" causality="parameter" variability="fixed"
      description="Where event 1 starts, along the road">
    <Real unit="m" min="-100" max="1e7" start="100"/>
  </ScalarVariable>
  <ScalarVariable name="event1_length" valueReference="12" causality="parameter" variability="fixed"
      description="Length of event 1 along the road (not used by a step); a block's from edge to edge">
    <Real unit="m" min="0.01" max="100" start="0.5"/>
  </ScalarVariable>
  <ScalarVariable name="event1_height" valueReference="13" causality="parameter" variability="fixed"
      description="Height of a bump, step or block (negative: a step down, a trench), depth of a pothole, for event 1">
    <Real unit="m" min="-1" max="1" start="0.05"/>
  </ScalarVariable>
  <ScalarVariable name="event1_tracks" valueReference="14" causality="parameter" variability="fixed"
      description="Which wheel tracks event 1 lies on: 0 = both, 1 = left only, 2 = right only">
    <Integer min="0" max="2" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="event2_kind" valueReference="15" causality="parameter" variability="fixed"
      description="Transient event 2: 0 = none, 1 = speed bump (raised cosine), 2 = pothole (sunk cosine), 3 = step (lasting change of level), 4 = block (rectangular cleat with vertical edges; negative height: a trench)">
    <Integer min="0" max="4" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="event2_position" valueReference="16" causality="parameter" variability="fixed"
      description="Where event 2 starts, along the road">
    <Real unit="m" min="-100" max="1e7" start="100"/>
  </ScalarVariable>
  <ScalarVariable name="event2_length" valueReference="17" causality="parameter" variability="fixed"
      description="Length of event 2 along the road (not used by a step); a block's from edge to edge">
    <Real unit="m" min="0.01" max="100" start="0.5"/>
  </ScalarVariable>
  <ScalarVariable name="event2_height" valueReference="18" causality="parameter" variability="fixed"
      description="Height of a bump, step or block (negative: a step down, a trench), depth of a pothole, for event 2">
    <Real unit="m" min="-1" max="1" start="0.05"/>
  </ScalarVariable>
  <ScalarVariable name="event2_tracks" valueReference="19" causality="parameter" variability="fixed"
      description="Which wheel tracks event 2 lies on: 0 = both, 1 = left only, 2 = right only">
    <Integer min="0" max="2" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="event3_kind" valueReference="20" causality="parameter" variability="fixed"
      description="Transient event 3: 0 = none, 1 = speed bump (raised cosine), 2 = pothole (sunk cosine), 3 = step (lasting change of level), 4 = block (rectangular cleat with vertical edges; negative height: a trench)">
    <Integer min="0" max="4" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="event3_position" valueReference="21" causality="parameter" variability="fixed"
      description="Where event 3 starts, along the road">
    <Real unit="m" min="-100" max="1e7" start="100"/>
  </ScalarVariable>
  <ScalarVariable name="event3_length" valueReference="22" causality="parameter" variability="fixed"
      description="Length of event 3 along the road (not used by a step); a block's from edge to edge">
    <Real unit="m" min="0.01" max="100" start="0.5"/>
  </ScalarVariable>
  <ScalarVariable name="event3_height" valueReference="23" causality="parameter" variability="fixed"
      description="Height of a bump, step or block (negative: a step down, a trench), depth of a pothole, for event 3">
    <Real unit="m" min="-1" max="1" start="0.05"/>
  </ScalarVariable>
  <ScalarVariable name="event3_tracks" valueReference="24" causality="parameter" variability="fixed"
      description="Which wheel tracks event 3 lies on: 0 = both, 1 = left only, 2 = right only">
    <Integer min="0" max="2" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="enveloping" valueReference="25" causality="parameter" variability="fixed"
      description="q1-q4: the road under a point of each wheel (none), or the effective road height of the tandem elliptical cam of cam_a, cam_b, cam_c and cam_spacing (tandemCam)">
    <Enumeration declaredType="Enveloping" start="1"/>
  </ScalarVariable>
  <ScalarVariable name="cam_a" valueReference="26" causality="parameter" variability="fixed"
      description="Half length a_e of each of the tandem cam's two cams (x/a_e)^c_e + (z/b_e)^c_e = 1 (default: a 315/80R22.5 truck tyre); with enveloping = tandemCam">
    <Real unit="m" min="0.05" max="2" start="0.6"/>
  </ScalarVariable>
  <ScalarVariable name="cam_b" valueReference="27" causality="parameter" variability="fixed"
      description="Half height b_e of each cam; with enveloping = tandemCam">
    <Real unit="m" min="0.05" max="2" start="0.54"/>
  </ScalarVariable>
  <ScalarVariable name="cam_c" valueReference="28" causality="parameter" variability="fixed"
      description="Exponent c_e of the cams' shape (2: ellipses; larger: squarer); with enveloping = tandemCam">
    <Real unit="1" min="1" max="10" start="1.8"/>
  </ScalarVariable>
  <ScalarVariable name="cam_spacing" valueReference="29" causality="parameter" variability="fixed"
      description="Spacing l_s of the two cams along the road, less than 2 cam_a (the effective height is the mean of theirs); with enveloping = tandemCam">
    <Real unit="m" min="0.01" max="1" start="0.18"/>
  </ScalarVariable>
  </ModelVariables>

</fmiModelDescription>
