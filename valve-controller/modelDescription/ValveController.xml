<?xml version="1.0" encoding="UTF-8"?>
<!--
  The single source of truth for ValveController's variable table. build.rs (fmi_codegen::fmi2) reads
  this file, generates the Rust table of value references and the Rust enum of ValveStrategy from
  it, derives the guid attribute from the variables and appends the <ModelStructure> (the outputs'
  dependencies from their directDependencies annotations); the packed FMU carries the result.
  Value references are dense and equal to each variable's position. Input names are the names of
  the VehicleCargo outputs they read, so that an SSP connects them name to name.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="ValveController"
  guid="@GUID@"
  description="Discrete-time controller of VehicleCargo's two switchable orifice valves of the rear air springs (0 = closed: main chamber alone, stiff; 1 = open: main and auxiliary chamber joined, soft), each side from its own sensors: passive open or closed, on-off skyhook (Karnopp, Crosby and Harwood 1974), state-switched stiffness on the sign of h*dh/dt (Clark 2000), or frequency-selective switching on the dominant frequency of h"
  version="@VERSION@"
  generationTool="VehicleCargo workspace build.rs"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="ValveController"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="ValveStrategy" description="How the two rear orifice valves are switched (each side from its own sensors)">
      <Enumeration>
        <Item name="passiveOpen" value="1" description="Both valves always open (1): the passive air spring with its auxiliary chamber"/>
        <Item name="passiveClosed" value="2" description="Both valves always closed (0): the main chamber alone, stiff"/>
        <Item name="skyhook" value="3" description="On-off skyhook (Karnopp, Crosby and Harwood 1974): closed while body_z_vel*h_vel &lt; 0, i.e. body velocity and suspension extension rate have the same sign and the stiffer spring's force increment opposes the body's motion; open otherwise"/>
        <Item name="stateSwitched" value="4" description="State-switched stiffness (Clark 2000): closed while h*h_vel &gt; 0 (the spring moves away from equilibrium), open while it returns; the pressure difference built up while closed is dissipated through the orifice at each opening"/>
        <Item name="frequencySelective" value="5" description="Closed while the dominant frequency of h, estimated from its zero crossings over frequency_window, is at or below crossover_frequency; open above it (where the soft spring isolates better)"/>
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
  <ScalarVariable name="h_rl" valueReference="0" causality="input" variability="continuous"
      description="Rear-left suspension compression (VehicleCargo&#x27;s output h_rl), positive when compressed, from static equilibrium; sampled at each communication point">
    <Real unit="m" min="-10" max="10" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="h_rr" valueReference="1" causality="input" variability="continuous"
      description="Rear-right suspension compression (VehicleCargo&#x27;s output h_rr), positive when compressed, from static equilibrium">
    <Real unit="m" min="-10" max="10" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="h_rl_vel" valueReference="2" causality="input" variability="continuous"
      description="Rate of the rear-left compression (VehicleCargo&#x27;s output h_rl_vel), positive while compressing">
    <Real unit="m/s" min="-1000" max="1000" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="h_rr_vel" valueReference="3" causality="input" variability="continuous"
      description="Rate of the rear-right compression (VehicleCargo&#x27;s output h_rr_vel), positive while compressing">
    <Real unit="m/s" min="-1000" max="1000" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="body_rl_z_vel" valueReference="4" causality="input" variability="continuous"
      description="Absolute vertical velocity of the body at the rear-left suspension point (VehicleCargo&#x27;s output body_rl_z_vel), z up">
    <Real unit="m/s" min="-1000" max="1000" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="body_rr_z_vel" valueReference="5" causality="input" variability="continuous"
      description="Absolute vertical velocity of the body at the rear-right suspension point (VehicleCargo&#x27;s output body_rr_z_vel), z up">
    <Real unit="m/s" min="-1000" max="1000" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="valve_rl" valueReference="6" causality="output" variability="discrete" initial="calculated"
      description="Command of the rear-left orifice valve (VehicleCargo&#x27;s input valve_rl): exactly 0 (closed, stiff) or 1 (open, soft); follows from the current rear-left inputs and the controller&#x27;s state">
    <Real unit="1" min="0" max="1"/>
    <Annotations><Tool name="directDependencies"><Inputs names="h_rl h_rl_vel body_rl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="valve_rr" valueReference="7" causality="output" variability="discrete" initial="calculated"
      description="Command of the rear-right orifice valve (VehicleCargo&#x27;s input valve_rr): exactly 0 (closed, stiff) or 1 (open, soft); follows from the current rear-right inputs and the controller&#x27;s state">
    <Real unit="1" min="0" max="1"/>
    <Annotations><Tool name="directDependencies"><Inputs names="h_rr h_rr_vel body_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="freq_rl" valueReference="8" causality="local" variability="discrete" initial="calculated"
      description="Dominant frequency of h_rl estimated from its zero crossings within the last frequency_window ((n - 1)/(2*span) for n crossings spanning span seconds; 0 with fewer than two), including the current sample">
    <Real unit="Hz"/>
  </ScalarVariable>
  <ScalarVariable name="freq_rr" valueReference="9" causality="local" variability="discrete" initial="calculated"
      description="Dominant frequency of h_rr estimated from its zero crossings within the last frequency_window, as freq_rl">
    <Real unit="Hz"/>
  </ScalarVariable>
  <ScalarVariable name="strategy" valueReference="10" causality="parameter" variability="fixed"
      description="Switching strategy of both valves: passiveOpen, passiveClosed, skyhook (Karnopp et al. 1974), stateSwitched (Clark 2000) or frequencySelective">
    <Enumeration declaredType="ValveStrategy" start="3"/>
  </ScalarVariable>
  <ScalarVariable name="velocity_dead_band" valueReference="11" causality="parameter" variability="fixed"
      description="skyhook and stateSwitched: while |body_z_vel| (skyhook) or |h_vel| (both) is at or below this, the side keeps its valve as it is, so that sensor noise around a sign change does not chatter the valve">
    <Real unit="m/s" min="0" max="10" start="0.005"/>
  </ScalarVariable>
  <ScalarVariable name="compression_dead_band" valueReference="12" causality="parameter" variability="fixed"
      description="stateSwitched: while |h| is at or below this the side keeps its valve as it is; frequency estimator: hysteresis of the zero-crossing detector (a crossing counts once h has gone beyond +-compression_dead_band on the other side)">
    <Real unit="m" min="0" max="1" start="0.0005"/>
  </ScalarVariable>
  <ScalarVariable name="min_dwell_time" valueReference="13" causality="parameter" variability="fixed"
      description="Feedback strategies: after a switch a valve keeps its new state for at least this long (to the next communication point at or after it), against chatter and for the valve&#x27;s own switching time; 0 = switch at any communication point">
    <Real unit="s" min="0" max="10" start="0.02"/>
  </ScalarVariable>
  <ScalarVariable name="crossover_frequency" valueReference="14" causality="parameter" variability="fixed"
      description="frequencySelective: the frequency of h above which the valve opens; the default is where the undamped transmissibilities of VehicleCargo&#x27;s default rear corner with the valve open (about 1.5 Hz) and closed (about 2.0 Hz) cross. With this strategy a communication step may be at most 1/(4*crossover_frequency)">
    <Real unit="Hz" min="0.01" max="100" start="1.7"/>
  </ScalarVariable>
  <ScalarVariable name="frequency_window" valueReference="15" causality="parameter" variability="fixed"
      description="Length of the window over which the zero crossings of h are counted; with frequencySelective it must hold at least one period of crossover_frequency (frequency_window*crossover_frequency &gt;= 1)">
    <Real unit="s" min="0.01" max="60" start="2"/>
  </ScalarVariable>
  </ModelVariables>

</fmiModelDescription>
