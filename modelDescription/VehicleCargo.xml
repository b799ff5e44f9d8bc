<?xml version="1.0" encoding="UTF-8"?>
<!--
  The single source of truth for VehicleCargo's variable table. build.rs reads this file,
  generates the Rust table of value references from it, derives the GUID from the variables
  (the guid attribute) and appends the <ModelStructure>; the packed FMU carries the result.
  Value references are dense and equal to each variable's position (build.rs checks this).
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="VehicleCargo"
  guid="@GUID@"
  description="14-DOF vehicle-cargo coupling model of a truck with two stacked cargo layers on a frequency-dependent air (or leaf-spring) rear suspension (Zheng and Wang, Appl. Sci. 2025, 15, 8945)"
  version="@VERSION@"
  generationTool="VehicleCargo workspace build.rs"
  variableNamingConvention="structured"
  numberOfEventIndicators="20">

  <ModelExchange
    modelIdentifier="VehicleCargo"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>

  <CoSimulation
    modelIdentifier="VehicleCargo"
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
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/><DisplayUnit name="g" factor="0.10197162129779283"/></Unit>
    <Unit name="m/s3"><BaseUnit m="1" s="-3"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="m3"><BaseUnit m="3"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/><DisplayUnit name="deg/s" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="K"><BaseUnit K="1"/><DisplayUnit name="degC" offset="-273.15"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m3"><BaseUnit kg="1" m="-2" s="-2"/></Unit>
    <Unit name="N.s/m3"><BaseUnit kg="1" m="-2" s="-1"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/><DisplayUnit name="bar" factor="1e-5"/></Unit>
    <Unit name="Pa/s"><BaseUnit kg="1" m="-1" s="-3"/><DisplayUnit name="bar/s" factor="1e-5"/></Unit>
    <Unit name="Pa.s/kg"><BaseUnit m="-1" s="-1"/></Unit>
    <Unit name="J/(kg.K)"><BaseUnit m="2" s="-2" K="-1"/></Unit>
    <Unit name="W/K"><BaseUnit kg="1" m="2" s="-3" K="-1"/></Unit>
    <Unit name="K/s"><BaseUnit s="-1" K="1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="SuspensionType" description="Rear suspension type">
      <Enumeration>
        <Item name="air" value="1" description="Two frequency-dependent air springs per rear side (main and auxiliary chamber joined by an orifice)"/>
        <Item name="leaf" value="2" description="Linear leaf springs Krl, Krr (the paper's baseline)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Integrator" description="Time integration scheme of a communication step">
      <Enumeration>
        <Item name="exact" value="1" description="Exact discretization by the matrix exponential (input held or linear over the step)"/>
        <Item name="rk4" value="2" description="Classical fourth-order Runge-Kutta with internal steps no longer than rk4_step"/>
        <Item name="adaptive" value="3" description="Dormand-Prince 5(4) with error control to rtol, stepping onto contact changes (for the nonlinear mode)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ModelType" description="Which equations the truck follows">
      <Enumeration>
        <Item name="linear" value="1" description="The paper's model, linearized about the static equilibrium"/>
        <Item name="nonlinear" value="2" description="Large motion: the air springs' gas laws, tyres and cushions that push only (lift-off), gravity explicit"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Levelling" description="Whether a levelling valve sets the air springs' main-chamber pressure">
      <Enumeration>
        <Item name="off" value="1" description="The air springs run at P10 as set (the paper's load cases); a warning at initialization when P10 is more than 5 % from P10_static"/>
        <Item name="on" value="2" description="A levelling valve: the air springs run at P10_static, the pressure that carries the static rear load"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Life-cycle events: instantiation, initialization, reset"/>
    <Category name="logStatusWarning" description="Calls that returned a warning (fmi2Warning, fmi3Warning)"/>
    <Category name="logStatusError" description="Calls that returned an error (fmi2Error, fmi3Error), with the reason"/>
    <Category name="logStatusFatal" description="Calls that returned a fatal error (fmi2Fatal, fmi3Fatal)"/>
    <Category name="logAll" description="Everything above"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.0025"/>

  <VendorAnnotations>
    <!-- The names of the numberOfEventIndicators, in the order fmi2GetEventIndicators returns
         them: FMI 2.0 needs only their number, FMI 3.0 makes each a local Float64 after time
         (fmi_codegen::fmi3, which drops this annotation). FMI 2.0's schema allows a tool one element:
         they sit in <EventIndicators>. -->
    <Tool name="eventIndicators"><EventIndicators>
      <EventIndicator name="contact_tyre_fl" unit="1" description="The front-left tyre's total load over its static load: 1 at rest, zero where the tyre leaves the road"/>
      <EventIndicator name="contact_tyre_fr" unit="1" description="The front-right tyre's total load over its static load: 1 at rest, zero where the tyre leaves the road"/>
      <EventIndicator name="contact_tyre_rl" unit="1" description="The rear-left tyre's total load over its static load: 1 at rest, zero where the tyre leaves the road"/>
      <EventIndicator name="contact_tyre_rr" unit="1" description="The rear-right tyre's total load over its static load: 1 at rest, zero where the tyre leaves the road"/>
      <EventIndicator name="contact_cushion1_fl" unit="1" description="The lower cushion's total compression at its front-left footprint corner over the static one: 1 at rest, zero where that corner lifts off"/>
      <EventIndicator name="contact_cushion1_fr" unit="1" description="The lower cushion's total compression at its front-right footprint corner over the static one: 1 at rest, zero where that corner lifts off"/>
      <EventIndicator name="contact_cushion1_rl" unit="1" description="The lower cushion's total compression at its rear-left footprint corner over the static one: 1 at rest, zero where that corner lifts off"/>
      <EventIndicator name="contact_cushion1_rr" unit="1" description="The lower cushion's total compression at its rear-right footprint corner over the static one: 1 at rest, zero where that corner lifts off"/>
      <EventIndicator name="contact_cushion2_fl" unit="1" description="The upper cushion's total compression at its front-left footprint corner over the static one: 1 at rest, zero where that corner lifts off"/>
      <EventIndicator name="contact_cushion2_fr" unit="1" description="The upper cushion's total compression at its front-right footprint corner over the static one: 1 at rest, zero where that corner lifts off"/>
      <EventIndicator name="contact_cushion2_rl" unit="1" description="The upper cushion's total compression at its rear-left footprint corner over the static one: 1 at rest, zero where that corner lifts off"/>
      <EventIndicator name="contact_cushion2_rr" unit="1" description="The upper cushion's total compression at its rear-right footprint corner over the static one: 1 at rest, zero where that corner lifts off"/>
      <EventIndicator name="contact_bump_fl" unit="1" description="The front-left suspension's free compression travel left to its bump stop over bump_clearance: 1 at rest, zero where the stop is reached (nonlinear mode; 1 in the linear mode)"/>
      <EventIndicator name="contact_bump_fr" unit="1" description="The front-right suspension's free compression travel left to its bump stop over bump_clearance: 1 at rest, zero where the stop is reached (nonlinear mode; 1 in the linear mode)"/>
      <EventIndicator name="contact_bump_rl" unit="1" description="The rear-left suspension's free compression travel left to its bump stop over bump_clearance: 1 at rest, zero where the stop is reached (nonlinear mode; 1 in the linear mode)"/>
      <EventIndicator name="contact_bump_rr" unit="1" description="The rear-right suspension's free compression travel left to its bump stop over bump_clearance: 1 at rest, zero where the stop is reached (nonlinear mode; 1 in the linear mode)"/>
      <EventIndicator name="contact_rebound_fl" unit="1" description="The front-left suspension's free extension travel left to its rebound limit over rebound_clearance: 1 at rest, zero where the limit is reached (nonlinear mode; 1 in the linear mode)"/>
      <EventIndicator name="contact_rebound_fr" unit="1" description="The front-right suspension's free extension travel left to its rebound limit over rebound_clearance: 1 at rest, zero where the limit is reached (nonlinear mode; 1 in the linear mode)"/>
      <EventIndicator name="contact_rebound_rl" unit="1" description="The rear-left suspension's free extension travel left to its rebound limit over rebound_clearance: 1 at rest, zero where the limit is reached (nonlinear mode; 1 in the linear mode)"/>
      <EventIndicator name="contact_rebound_rr" unit="1" description="The rear-right suspension's free extension travel left to its rebound limit over rebound_clearance: 1 at rest, zero where the limit is reached (nonlinear mode; 1 in the linear mode)"/>
    </EventIndicators></Tool>
  </VendorAnnotations>

  <ModelVariables>
  <ScalarVariable name="q1" valueReference="0" causality="input" variability="continuous"
      description="Road elevation under the front-left wheel (z up, deviation from the static road level)">
    <Real unit="m" min="-10" max="10" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="q2" valueReference="1" causality="input" variability="continuous"
      description="Road elevation under the front-right wheel (z up, deviation from the static road level)">
    <Real unit="m" min="-10" max="10" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="q3" valueReference="2" causality="input" variability="continuous"
      description="Road elevation under the rear-left wheel (z up, deviation from the static road level)">
    <Real unit="m" min="-10" max="10" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="q4" valueReference="3" causality="input" variability="continuous"
      description="Road elevation under the rear-right wheel (z up, deviation from the static road level)">
    <Real unit="m" min="-10" max="10" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="valve_rl" valueReference="4" causality="input" variability="discrete"
      description="Opening of the switchable orifice of the rear-left air springs: 0 closed (main chamber alone), 1 open (resistance RF); held over each step (a discrete input: in Model Exchange set in event mode only); no effect with leaf springs">
    <Real unit="1" min="0" max="1" start="1"/>
  </ScalarVariable>
  <ScalarVariable name="valve_rr" valueReference="5" causality="input" variability="discrete"
      description="Opening of the switchable orifice of the rear-right air springs: 0 closed (main chamber alone), 1 open (resistance RF); held over each step (a discrete input: in Model Exchange set in event mode only); no effect with leaf springs">
    <Real unit="1" min="0" max="1" start="1"/>
  </ScalarVariable>
  <ScalarVariable name="floor_acc_z" valueReference="6" causality="output" variability="continuous" initial="calculated"
      description="Vertical acceleration of the vehicle floor (body) at its centre of mass, z up">
    <Real unit="m/s2" displayUnit="g" derivative="body_z_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel cargo1_pitch cargo1_pitch_vel cargo1_roll cargo1_roll_vel cargo1_z cargo1_z_vel p1_rl p1_rr seat_z seat_z_vel wheel_fl_z wheel_fl_z_vel wheel_fr_z wheel_fr_z_vel wheel_rl_z wheel_rl_z_vel wheel_rr_z wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="floor_acc_pitch" valueReference="7" causality="output" variability="continuous" initial="calculated"
      description="Pitch angular acceleration of the floor, positive nose-down">
    <Real unit="rad/s2" derivative="body_pitch_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel cargo1_pitch cargo1_pitch_vel cargo1_roll cargo1_roll_vel cargo1_z cargo1_z_vel p1_rl p1_rr seat_z seat_z_vel wheel_fl_z wheel_fl_z_vel wheel_fr_z wheel_fr_z_vel wheel_rl_z wheel_rl_z_vel wheel_rr_z wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="floor_acc_roll" valueReference="8" causality="output" variability="continuous" initial="calculated"
      description="Roll angular acceleration of the floor, positive left side up">
    <Real unit="rad/s2" derivative="body_roll_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel cargo1_pitch cargo1_pitch_vel cargo1_roll cargo1_roll_vel cargo1_z cargo1_z_vel p1_rl p1_rr seat_z seat_z_vel wheel_fl_z wheel_fl_z_vel wheel_fr_z wheel_fr_z_vel wheel_rl_z wheel_rl_z_vel wheel_rr_z wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo1_acc_z" valueReference="9" causality="output" variability="continuous" initial="calculated"
      description="Vertical acceleration of the lower cargo layer at its centre of mass, z up">
    <Real unit="m/s2" displayUnit="g" derivative="cargo1_z_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel cargo1_pitch cargo1_pitch_vel cargo1_roll cargo1_roll_vel cargo1_z cargo1_z_vel cargo2_z cargo2_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo1_acc_pitch" valueReference="10" causality="output" variability="continuous" initial="calculated"
      description="Pitch angular acceleration of the lower cargo layer, positive nose-down">
    <Real unit="rad/s2" derivative="cargo1_pitch_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel cargo1_pitch cargo1_pitch_vel cargo1_roll cargo1_roll_vel cargo1_z cargo1_z_vel cargo2_pitch cargo2_pitch_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo1_acc_roll" valueReference="11" causality="output" variability="continuous" initial="calculated"
      description="Roll angular acceleration of the lower cargo layer, positive left side up">
    <Real unit="rad/s2" derivative="cargo1_roll_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel cargo1_pitch cargo1_pitch_vel cargo1_roll cargo1_roll_vel cargo1_z cargo1_z_vel cargo2_roll cargo2_roll_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo2_acc_z" valueReference="12" causality="output" variability="continuous" initial="calculated"
      description="Vertical acceleration of the upper cargo layer at its centre of mass, z up">
    <Real unit="m/s2" displayUnit="g" derivative="cargo2_z_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="cargo1_z cargo1_z_vel cargo2_z cargo2_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo2_acc_pitch" valueReference="13" causality="output" variability="continuous" initial="calculated"
      description="Pitch angular acceleration of the upper cargo layer, positive nose-down">
    <Real unit="rad/s2" derivative="cargo2_pitch_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="cargo1_pitch cargo1_pitch_vel cargo2_pitch cargo2_pitch_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo2_acc_roll" valueReference="14" causality="output" variability="continuous" initial="calculated"
      description="Roll angular acceleration of the upper cargo layer, positive left side up">
    <Real unit="rad/s2" derivative="cargo2_roll_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="cargo1_roll cargo1_roll_vel cargo2_roll cargo2_roll_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="floor_cargo_acc_z" valueReference="15" causality="output" variability="continuous" initial="calculated"
      description="Vertical acceleration of the floor point under the cargo centre (where a packaging engineer mounts the accelerometer), z up">
    <Real unit="m/s2" displayUnit="g"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel cargo1_pitch cargo1_pitch_vel cargo1_roll cargo1_roll_vel cargo1_z cargo1_z_vel p1_rl p1_rr seat_z seat_z_vel wheel_fl_z wheel_fl_z_vel wheel_fr_z wheel_fr_z_vel wheel_rl_z wheel_rl_z_vel wheel_rr_z wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="seat_acc_z" valueReference="16" causality="output" variability="continuous" initial="calculated"
      description="Vertical acceleration of the seat (driver), z up">
    <Real unit="m/s2" displayUnit="g" derivative="seat_z_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel seat_z seat_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="seat_acc_z_Wk" valueReference="17" causality="output" variability="continuous" initial="calculated"
      description="Seat vertical acceleration frequency-weighted by ISO 2631-1 Wk (8 filter states, at rest at the start)">
    <Real unit="m/s2" displayUnit="g"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wk_state5 wk_state6 wk_state7 wk_state8"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="h_fl" valueReference="18" causality="output" variability="continuous" initial="calculated"
      description="Compression of the front-left suspension (body corner minus wheel moves down: positive), from static equilibrium">
    <Real unit="m"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z wheel_fl_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="h_fr" valueReference="19" causality="output" variability="continuous" initial="calculated"
      description="Compression of the front-right suspension (body corner minus wheel moves down: positive), from static equilibrium">
    <Real unit="m"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z wheel_fr_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="h_rl" valueReference="20" causality="output" variability="continuous" initial="calculated"
      description="Compression of the rear-left suspension (body corner minus wheel moves down: positive), from static equilibrium">
    <Real unit="m"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z wheel_rl_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="h_rr" valueReference="21" causality="output" variability="continuous" initial="calculated"
      description="Compression of the rear-right suspension (body corner minus wheel moves down: positive), from static equilibrium">
    <Real unit="m"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z wheel_rr_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="h_fl_vel" valueReference="22" causality="output" variability="continuous" initial="calculated"
      description="Rate of compression of the front-left suspension (positive while compressing)">
    <Real unit="m/s"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch_vel body_roll_vel body_z_vel wheel_fl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="h_fr_vel" valueReference="23" causality="output" variability="continuous" initial="calculated"
      description="Rate of compression of the front-right suspension (positive while compressing)">
    <Real unit="m/s"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch_vel body_roll_vel body_z_vel wheel_fr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="h_rl_vel" valueReference="24" causality="output" variability="continuous" initial="calculated"
      description="Rate of compression of the rear-left suspension (positive while compressing)">
    <Real unit="m/s"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch_vel body_roll_vel body_z_vel wheel_rl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="h_rr_vel" valueReference="25" causality="output" variability="continuous" initial="calculated"
      description="Rate of compression of the rear-right suspension (positive while compressing)">
    <Real unit="m/s"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch_vel body_roll_vel body_z_vel wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="body_fl_z_vel" valueReference="26" causality="output" variability="continuous" initial="calculated"
      description="Absolute vertical velocity of the body at the front-left suspension point, z up">
    <Real unit="m/s"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch_vel body_roll_vel body_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="body_fr_z_vel" valueReference="27" causality="output" variability="continuous" initial="calculated"
      description="Absolute vertical velocity of the body at the front-right suspension point, z up">
    <Real unit="m/s"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch_vel body_roll_vel body_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="body_rl_z_vel" valueReference="28" causality="output" variability="continuous" initial="calculated"
      description="Absolute vertical velocity of the body at the rear-left suspension point, z up">
    <Real unit="m/s"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch_vel body_roll_vel body_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="body_rr_z_vel" valueReference="29" causality="output" variability="continuous" initial="calculated"
      description="Absolute vertical velocity of the body at the rear-right suspension point, z up">
    <Real unit="m/s"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch_vel body_roll_vel body_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="spring_force_fl" valueReference="30" causality="output" variability="continuous" initial="calculated"
      description="Dynamic force of the front-left suspension spring(s), positive in compression (K*h of the leaf spring), deviation from the static force">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z wheel_fl_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="spring_force_fr" valueReference="31" causality="output" variability="continuous" initial="calculated"
      description="Dynamic force of the front-right suspension spring(s), positive in compression (K*h of the leaf spring), deviation from the static force">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z wheel_fr_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="spring_force_rl" valueReference="32" causality="output" variability="continuous" initial="calculated"
      description="Dynamic force of the rear-left suspension spring(s), positive in compression (leaf: K*h; air: both springs of the side, 2*(A0*p1 + KA*h)), deviation from the static force">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z p1_rl wheel_rl_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="spring_force_rr" valueReference="33" causality="output" variability="continuous" initial="calculated"
      description="Dynamic force of the rear-right suspension spring(s), positive in compression (leaf: K*h; air: both springs of the side, 2*(A0*p1 + KA*h)), deviation from the static force">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z p1_rr wheel_rr_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wheel_load_fl" valueReference="34" causality="output" variability="continuous" initial="calculated"
      description="Dynamic tyre force of the front-left wheel, Kt*(q1 - Z) + Ct*(q1_vel + q1's input derivative - Zdot), positive = more load; deviation from static_wheel_load_fl">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="q1 q1_vel wheel_fl_z wheel_fl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wheel_load_fr" valueReference="35" causality="output" variability="continuous" initial="calculated"
      description="Dynamic tyre force of the front-right wheel, Kt*(q2 - Z) + Ct*(q2_vel + q2's input derivative - Zdot), positive = more load; deviation from static_wheel_load_fr">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="q2 q2_vel wheel_fr_z wheel_fr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wheel_load_rl" valueReference="36" causality="output" variability="continuous" initial="calculated"
      description="Dynamic tyre force of the rear-left wheel, Kt*(q3 - Z) + Ct*(q3_vel + q3's input derivative - Zdot), positive = more load; deviation from static_wheel_load_rl">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="q3 q3_vel wheel_rl_z wheel_rl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wheel_load_rr" valueReference="37" causality="output" variability="continuous" initial="calculated"
      description="Dynamic tyre force of the rear-right wheel, Kt*(q4 - Z) + Ct*(q4_vel + q4's input derivative - Zdot), positive = more load; deviation from static_wheel_load_rr">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="q4 q4_vel wheel_rr_z wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="p1_rl" valueReference="38" causality="output" variability="continuous" initial="calculated"
      description="Absolute main-chamber pressure of the rear-left air springs (P10 in leaf mode, where no air spring is fitted)">
    <Real unit="Pa" displayUnit="bar" nominal="1e5"/>
    <Annotations><Tool name="directDependencies"><Knowns names="p1_rl"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="p2_rl" valueReference="39" causality="output" variability="continuous" initial="calculated"
      description="Absolute auxiliary-chamber pressure of the rear-left air springs (P10 in leaf mode)">
    <Real unit="Pa" displayUnit="bar" nominal="1e5"/>
    <Annotations><Tool name="directDependencies"><Knowns names="p2_rl"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="p1_rr" valueReference="40" causality="output" variability="continuous" initial="calculated"
      description="Absolute main-chamber pressure of the rear-right air springs (P10 in leaf mode, where no air spring is fitted)">
    <Real unit="Pa" displayUnit="bar" nominal="1e5"/>
    <Annotations><Tool name="directDependencies"><Knowns names="p1_rr"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="p2_rr" valueReference="41" causality="output" variability="continuous" initial="calculated"
      description="Absolute auxiliary-chamber pressure of the rear-right air springs (P10 in leaf mode)">
    <Real unit="Pa" displayUnit="bar" nominal="1e5"/>
    <Annotations><Tool name="directDependencies"><Knowns names="p2_rr"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cushion1_margin" valueReference="42" causality="output" variability="continuous" initial="calculated"
      description="Smallest compression of the cushion under the lower cargo layer over its four footprint corners, static compression included; below 0 a corner has lifted off and the linear model no longer holds there">
    <Real unit="m"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z cargo1_pitch cargo1_roll cargo1_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cushion2_margin" valueReference="43" causality="output" variability="continuous" initial="calculated"
      description="Smallest compression of the cushion between the cargo layers over its four footprint corners, static compression included; below 0 a corner has lifted off and the linear model no longer holds there">
    <Real unit="m"/>
    <Annotations><Tool name="directDependencies"><Knowns names="cargo1_pitch cargo1_roll cargo1_z cargo2_pitch cargo2_roll cargo2_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="RF" valueReference="44" causality="parameter" variability="tunable"
      description="Orifice resistance between main and auxiliary air-spring chamber (tunable: a switchable orifice valve may change it between steps)">
    <Real unit="Pa.s/kg" min="1e4" max="1e9" start="0.5e6"/>
  </ScalarVariable>
  <ScalarVariable name="P10" valueReference="45" causality="parameter" variability="fixed"
      description="Main-chamber absolute pressure at static equilibrium (must exceed PA); see P10_static for the value that carries the static rear load, levelling to run at it, P10_used for the pressure the springs run at">
    <Real unit="Pa" displayUnit="bar" min="1.0e5" max="2.0e6" start="0.57e6"/>
  </ScalarVariable>
  <ScalarVariable name="Kc" valueReference="46" causality="parameter" variability="fixed"
      description="Distributed cargo cushion stiffness per unit footprint area (floor to lower layer and lower to upper layer)">
    <Real unit="N/m3" min="1" max="1e9" start="3.9e5"/>
  </ScalarVariable>
  <ScalarVariable name="Cc" valueReference="47" causality="parameter" variability="fixed"
      description="Distributed cargo cushion damping per unit footprint area (both cushions)">
    <Real unit="N.s/m3" min="0" max="1e8" start="3460"/>
  </ScalarVariable>
  <ScalarVariable name="Mc" valueReference="48" causality="parameter" variability="fixed"
      description="Total cargo mass of both layers, split between them by cargo_split">
    <Real unit="kg" min="1" max="20000" start="3000"/>
  </ScalarVariable>
  <ScalarVariable name="cargo_length" valueReference="49" causality="parameter" variability="fixed"
      description="Length (along x) of one cargo layer, a uniform box">
    <Real unit="m" min="0.01" max="20" start="4.0"/>
  </ScalarVariable>
  <ScalarVariable name="cargo_width" valueReference="50" causality="parameter" variability="fixed"
      description="Width (along y) of one cargo layer">
    <Real unit="m" min="0.01" max="5" start="1.6"/>
  </ScalarVariable>
  <ScalarVariable name="cargo_height" valueReference="51" causality="parameter" variability="fixed"
      description="Height of one cargo layer">
    <Real unit="m" min="0.01" max="5" start="1.0"/>
  </ScalarVariable>
  <ScalarVariable name="L9" valueReference="52" causality="parameter" variability="fixed"
      description="Longitudinal distance from the body centre of mass back to the cargo centre of mass">
    <Real unit="m" min="-10" max="10" start="2.1"/>
  </ScalarVariable>
  <ScalarVariable name="Mb" valueReference="53" causality="parameter" variability="fixed"
      description="Vehicle body (sprung) mass">
    <Real unit="kg" min="1" max="1e5" start="3400"/>
  </ScalarVariable>
  <ScalarVariable name="Ms" valueReference="54" causality="parameter" variability="fixed"
      description="Driver seat and occupant mass">
    <Real unit="kg" min="1" max="1000" start="150"/>
  </ScalarVariable>
  <ScalarVariable name="Mfl" valueReference="55" causality="parameter" variability="fixed"
      description="Front-left unsprung mass">
    <Real unit="kg" min="1" max="1e4" start="325"/>
  </ScalarVariable>
  <ScalarVariable name="Mfr" valueReference="56" causality="parameter" variability="fixed"
      description="Front-right unsprung mass">
    <Real unit="kg" min="1" max="1e4" start="325"/>
  </ScalarVariable>
  <ScalarVariable name="Mrl" valueReference="57" causality="parameter" variability="fixed"
      description="Rear-left unsprung mass">
    <Real unit="kg" min="1" max="1e4" start="525"/>
  </ScalarVariable>
  <ScalarVariable name="Mrr" valueReference="58" causality="parameter" variability="fixed"
      description="Rear-right unsprung mass">
    <Real unit="kg" min="1" max="1e4" start="525"/>
  </ScalarVariable>
  <ScalarVariable name="Ib_pitch" valueReference="59" causality="parameter" variability="fixed"
      description="Body pitch moment of inertia (the paper&#x27;s Ibx)">
    <Real unit="kg.m2" min="1" max="1e6" start="11970"/>
  </ScalarVariable>
  <ScalarVariable name="Ib_roll" valueReference="60" causality="parameter" variability="fixed"
      description="Body roll moment of inertia (the paper&#x27;s Iby)">
    <Real unit="kg.m2" min="1" max="1e6" start="1023"/>
  </ScalarVariable>
  <ScalarVariable name="Ks" valueReference="61" causality="parameter" variability="fixed"
      description="Seat stiffness">
    <Real unit="N/m" min="1" max="1e7" start="8e3"/>
  </ScalarVariable>
  <ScalarVariable name="Cs" valueReference="62" causality="parameter" variability="fixed"
      description="Seat damping">
    <Real unit="N.s/m" min="0" max="1e6" start="1e3"/>
  </ScalarVariable>
  <ScalarVariable name="Kfl" valueReference="63" causality="parameter" variability="fixed"
      description="Front-left leaf spring stiffness">
    <Real unit="N/m" min="1" max="1e8" start="1.7e5"/>
  </ScalarVariable>
  <ScalarVariable name="Kfr" valueReference="64" causality="parameter" variability="fixed"
      description="Front-right leaf spring stiffness">
    <Real unit="N/m" min="1" max="1e8" start="1.7e5"/>
  </ScalarVariable>
  <ScalarVariable name="Krl" valueReference="65" causality="parameter" variability="fixed"
      description="Rear-left leaf spring stiffness (used when rearSuspension = leaf)">
    <Real unit="N/m" min="1" max="1e8" start="4.8e5"/>
  </ScalarVariable>
  <ScalarVariable name="Krr" valueReference="66" causality="parameter" variability="fixed"
      description="Rear-right leaf spring stiffness (used when rearSuspension = leaf)">
    <Real unit="N/m" min="1" max="1e8" start="4.8e5"/>
  </ScalarVariable>
  <ScalarVariable name="Cfl" valueReference="67" causality="parameter" variability="fixed"
      description="Front-left suspension damper">
    <Real unit="N.s/m" min="0" max="1e7" start="7e3"/>
  </ScalarVariable>
  <ScalarVariable name="Cfr" valueReference="68" causality="parameter" variability="fixed"
      description="Front-right suspension damper">
    <Real unit="N.s/m" min="0" max="1e7" start="7e3"/>
  </ScalarVariable>
  <ScalarVariable name="Crl" valueReference="69" causality="parameter" variability="fixed"
      description="Rear-left suspension damper (both suspension types)">
    <Real unit="N.s/m" min="0" max="1e7" start="1.4e4"/>
  </ScalarVariable>
  <ScalarVariable name="Crr" valueReference="70" causality="parameter" variability="fixed"
      description="Rear-right suspension damper (both suspension types)">
    <Real unit="N.s/m" min="0" max="1e7" start="1.4e4"/>
  </ScalarVariable>
  <ScalarVariable name="Ktfl" valueReference="71" causality="parameter" variability="fixed"
      description="Front-left tyre vertical stiffness">
    <Real unit="N/m" min="1" max="1e9" start="9.6e5"/>
  </ScalarVariable>
  <ScalarVariable name="Ktfr" valueReference="72" causality="parameter" variability="fixed"
      description="Front-right tyre vertical stiffness">
    <Real unit="N/m" min="1" max="1e9" start="9.6e5"/>
  </ScalarVariable>
  <ScalarVariable name="Ktrl" valueReference="73" causality="parameter" variability="fixed"
      description="Rear-left tyre vertical stiffness">
    <Real unit="N/m" min="1" max="1e9" start="1.92e6"/>
  </ScalarVariable>
  <ScalarVariable name="Ktrr" valueReference="74" causality="parameter" variability="fixed"
      description="Rear-right tyre vertical stiffness">
    <Real unit="N/m" min="1" max="1e9" start="1.92e6"/>
  </ScalarVariable>
  <ScalarVariable name="Ctfl" valueReference="75" causality="parameter" variability="fixed"
      description="Front-left tyre damping">
    <Real unit="N.s/m" min="0" max="1e6" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="Ctfr" valueReference="76" causality="parameter" variability="fixed"
      description="Front-right tyre damping">
    <Real unit="N.s/m" min="0" max="1e6" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="Ctrl" valueReference="77" causality="parameter" variability="fixed"
      description="Rear-left tyre damping">
    <Real unit="N.s/m" min="0" max="1e6" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="Ctrr" valueReference="78" causality="parameter" variability="fixed"
      description="Rear-right tyre damping">
    <Real unit="N.s/m" min="0" max="1e6" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="L1" valueReference="79" causality="parameter" variability="fixed"
      description="Longitudinal distance from the front axle to the body centre of mass (pitch axis)">
    <Real unit="m" min="0.01" max="20" start="2.2"/>
  </ScalarVariable>
  <ScalarVariable name="L2" valueReference="80" causality="parameter" variability="fixed"
      description="Longitudinal distance from the rear axle to the body centre of mass (pitch axis)">
    <Real unit="m" min="0.01" max="20" start="4.3"/>
  </ScalarVariable>
  <ScalarVariable name="L3" valueReference="81" causality="parameter" variability="fixed"
      description="Lateral distance from a front suspension to the body centre of mass (roll axis)">
    <Real unit="m" min="0.01" max="5" start="0.97"/>
  </ScalarVariable>
  <ScalarVariable name="L4" valueReference="82" causality="parameter" variability="fixed"
      description="Lateral distance from a rear suspension to the body centre of mass (roll axis)">
    <Real unit="m" min="0.01" max="5" start="0.93"/>
  </ScalarVariable>
  <ScalarVariable name="L5" valueReference="83" causality="parameter" variability="fixed"
      description="Lateral distance (to the left) from the body centre of mass to the seat attachment">
    <Real unit="m" min="-5" max="5" start="0.1"/>
  </ScalarVariable>
  <ScalarVariable name="L6" valueReference="84" causality="parameter" variability="fixed"
      description="Longitudinal distance (forward) from the body centre of mass to the seat attachment">
    <Real unit="m" min="-20" max="20" start="0.3"/>
  </ScalarVariable>
  <ScalarVariable name="A0" valueReference="85" causality="parameter" variability="fixed"
      description="Air spring effective area at static equilibrium (two springs per rear side)">
    <Real unit="m2" min="1e-4" max="1" start="0.01667"/>
  </ScalarVariable>
  <ScalarVariable name="gamma" valueReference="86" causality="parameter" variability="fixed"
      description="Gas polytropic index">
    <Real unit="1" min="1" max="1.67" start="1.4"/>
  </ScalarVariable>
  <ScalarVariable name="nu" valueReference="87" causality="parameter" variability="fixed"
      description="Volume the main chamber loses per metre of compression h (V1 = V10 - nu*h)">
    <Real unit="m2" min="0" max="1" start="0.01686"/>
  </ScalarVariable>
  <ScalarVariable name="alpha" valueReference="88" causality="parameter" variability="fixed"
      description="Effective area lost per metre of compression h (Ae = A0 - alpha*h; negative: the area grows in compression and KA is positive)">
    <Real unit="m" min="-10" max="0" start="-0.1138"/>
  </ScalarVariable>
  <ScalarVariable name="V10" valueReference="89" causality="parameter" variability="fixed"
      description="Main-chamber volume at static equilibrium">
    <Real unit="m3" min="1e-5" max="1" start="0.00292"/>
  </ScalarVariable>
  <ScalarVariable name="V20" valueReference="90" causality="parameter" variability="fixed"
      description="Auxiliary-chamber volume">
    <Real unit="m3" min="1e-5" max="1" start="0.012"/>
  </ScalarVariable>
  <ScalarVariable name="R" valueReference="91" causality="parameter" variability="fixed"
      description="Specific gas constant of air">
    <Real unit="J/(kg.K)" min="1" max="1e4" start="286.9"/>
  </ScalarVariable>
  <ScalarVariable name="T0" valueReference="92" causality="parameter" variability="fixed"
      description="Gas temperature">
    <Real unit="K" displayUnit="degC" min="1" max="1000" start="293"/>
  </ScalarVariable>
  <ScalarVariable name="PA" valueReference="93" causality="parameter" variability="fixed"
      description="Atmospheric pressure">
    <Real unit="Pa" displayUnit="bar" min="0" max="1e6" start="0.10e6"/>
  </ScalarVariable>
  <ScalarVariable name="rk4_step" valueReference="94" causality="parameter" variability="fixed"
      description="Largest internal step of the rk4 integrator (a communication step is split into equal sub-steps no longer than this)">
    <Real unit="s" min="1e-6" max="1" start="0.0025"/>
  </ScalarVariable>
  <ScalarVariable name="rearSuspension" valueReference="95" causality="parameter" variability="fixed"
      description="Rear suspension type: air (frequency-dependent air springs) or leaf (the paper&#x27;s baseline)">
    <Enumeration declaredType="SuspensionType" start="1"/>
  </ScalarVariable>
  <ScalarVariable name="integrator" valueReference="96" causality="parameter" variability="fixed"
      description="Integration scheme: exact (matrix-exponential discretization of each communication step, linear mode only), rk4 (fixed-step classical Runge-Kutta) or adaptive (Dormand-Prince 5(4) to rtol)">
    <Enumeration declaredType="Integrator" start="1"/>
  </ScalarVariable>
  <ScalarVariable name="P10_static" valueReference="97" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Main-chamber pressure that carries the static rear load for the current masses and geometry (g = 9.81 m/s2)">
    <Real unit="Pa" displayUnit="bar"/>
  </ScalarVariable>
  <ScalarVariable name="Ic_pitch" valueReference="98" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Pitch moment of inertia of the lower cargo layer (uniform box of mass cargo_split*Mc)">
    <Real unit="kg.m2"/>
  </ScalarVariable>
  <ScalarVariable name="Ic_roll" valueReference="99" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Roll moment of inertia of the lower cargo layer (uniform box of mass cargo_split*Mc)">
    <Real unit="kg.m2"/>
  </ScalarVariable>
  <ScalarVariable name="static_wheel_load_fl" valueReference="100" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Static tyre force of the front-left wheel under gravity (g = 9.81 m/s2), from the masses, the geometry and the static stiffnesses">
    <Real unit="N"/>
  </ScalarVariable>
  <ScalarVariable name="static_wheel_load_fr" valueReference="101" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Static tyre force of the front-right wheel under gravity (g = 9.81 m/s2), from the masses, the geometry and the static stiffnesses">
    <Real unit="N"/>
  </ScalarVariable>
  <ScalarVariable name="static_wheel_load_rl" valueReference="102" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Static tyre force of the rear-left wheel under gravity (g = 9.81 m/s2), from the masses, the geometry and the static stiffnesses">
    <Real unit="N"/>
  </ScalarVariable>
  <ScalarVariable name="static_wheel_load_rr" valueReference="103" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Static tyre force of the rear-right wheel under gravity (g = 9.81 m/s2), from the masses, the geometry and the static stiffnesses">
    <Real unit="N"/>
  </ScalarVariable>
  <ScalarVariable name="wheel_fl_z" valueReference="104" causality="local" variability="continuous" initial="calculated"
      description="Vertical displacement of the front-left wheel from static equilibrium">
    <Real unit="m" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="wheel_fr_z" valueReference="105" causality="local" variability="continuous" initial="calculated"
      description="Vertical displacement of the front-right wheel from static equilibrium">
    <Real unit="m" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="wheel_rl_z" valueReference="106" causality="local" variability="continuous" initial="calculated"
      description="Vertical displacement of the rear-left wheel from static equilibrium">
    <Real unit="m" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="wheel_rr_z" valueReference="107" causality="local" variability="continuous" initial="calculated"
      description="Vertical displacement of the rear-right wheel from static equilibrium">
    <Real unit="m" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="seat_z" valueReference="108" causality="local" variability="continuous" initial="calculated"
      description="Vertical displacement of the seat from static equilibrium">
    <Real unit="m" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="body_z" valueReference="109" causality="local" variability="continuous" initial="calculated"
      description="Vertical displacement of the body (floor) from static equilibrium">
    <Real unit="m" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="body_pitch" valueReference="110" causality="local" variability="continuous" initial="calculated"
      description="Pitch angle (positive nose-down) of the body (floor) from static equilibrium">
    <Real unit="rad" displayUnit="deg" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="body_roll" valueReference="111" causality="local" variability="continuous" initial="calculated"
      description="Roll angle (positive left side up) of the body (floor) from static equilibrium">
    <Real unit="rad" displayUnit="deg" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="cargo1_z" valueReference="112" causality="local" variability="continuous" initial="calculated"
      description="Vertical displacement of the lower cargo layer from static equilibrium">
    <Real unit="m" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="cargo1_pitch" valueReference="113" causality="local" variability="continuous" initial="calculated"
      description="Pitch angle (positive nose-down) of the lower cargo layer from static equilibrium">
    <Real unit="rad" displayUnit="deg" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="cargo1_roll" valueReference="114" causality="local" variability="continuous" initial="calculated"
      description="Roll angle (positive left side up) of the lower cargo layer from static equilibrium">
    <Real unit="rad" displayUnit="deg" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="cargo2_z" valueReference="115" causality="local" variability="continuous" initial="calculated"
      description="Vertical displacement of the upper cargo layer from static equilibrium">
    <Real unit="m" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="cargo2_pitch" valueReference="116" causality="local" variability="continuous" initial="calculated"
      description="Pitch angle (positive nose-down) of the upper cargo layer from static equilibrium">
    <Real unit="rad" displayUnit="deg" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="cargo2_roll" valueReference="117" causality="local" variability="continuous" initial="calculated"
      description="Roll angle (positive left side up) of the upper cargo layer from static equilibrium">
    <Real unit="rad" displayUnit="deg" nominal="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="wheel_fl_z_vel" valueReference="118" causality="local" variability="continuous" initial="calculated"
      description="Vertical velocity of the front-left wheel">
    <Real unit="m/s" nominal="1e-2" derivative="wheel_fl_z"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wheel_fl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wheel_fr_z_vel" valueReference="119" causality="local" variability="continuous" initial="calculated"
      description="Vertical velocity of the front-right wheel">
    <Real unit="m/s" nominal="1e-2" derivative="wheel_fr_z"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wheel_fr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wheel_rl_z_vel" valueReference="120" causality="local" variability="continuous" initial="calculated"
      description="Vertical velocity of the rear-left wheel">
    <Real unit="m/s" nominal="1e-2" derivative="wheel_rl_z"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wheel_rl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wheel_rr_z_vel" valueReference="121" causality="local" variability="continuous" initial="calculated"
      description="Vertical velocity of the rear-right wheel">
    <Real unit="m/s" nominal="1e-2" derivative="wheel_rr_z"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="seat_z_vel" valueReference="122" causality="local" variability="continuous" initial="calculated"
      description="Vertical velocity of the seat">
    <Real unit="m/s" nominal="1e-2" derivative="seat_z"/>
    <Annotations><Tool name="directDependencies"><Knowns names="seat_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="body_z_vel" valueReference="123" causality="local" variability="continuous" initial="calculated"
      description="Vertical velocity of the body (floor)">
    <Real unit="m/s" nominal="1e-2" derivative="body_z"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="body_pitch_vel" valueReference="124" causality="local" variability="continuous" initial="calculated"
      description="Pitch rate (positive nose-down) of the body (floor)">
    <Real unit="rad/s" displayUnit="deg/s" nominal="1e-2" derivative="body_pitch"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="body_roll_vel" valueReference="125" causality="local" variability="continuous" initial="calculated"
      description="Roll rate (positive left side up) of the body (floor)">
    <Real unit="rad/s" displayUnit="deg/s" nominal="1e-2" derivative="body_roll"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_roll_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo1_z_vel" valueReference="126" causality="local" variability="continuous" initial="calculated"
      description="Vertical velocity of the lower cargo layer">
    <Real unit="m/s" nominal="1e-2" derivative="cargo1_z"/>
    <Annotations><Tool name="directDependencies"><Knowns names="cargo1_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo1_pitch_vel" valueReference="127" causality="local" variability="continuous" initial="calculated"
      description="Pitch rate (positive nose-down) of the lower cargo layer">
    <Real unit="rad/s" displayUnit="deg/s" nominal="1e-2" derivative="cargo1_pitch"/>
    <Annotations><Tool name="directDependencies"><Knowns names="cargo1_pitch_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo1_roll_vel" valueReference="128" causality="local" variability="continuous" initial="calculated"
      description="Roll rate (positive left side up) of the lower cargo layer">
    <Real unit="rad/s" displayUnit="deg/s" nominal="1e-2" derivative="cargo1_roll"/>
    <Annotations><Tool name="directDependencies"><Knowns names="cargo1_roll_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo2_z_vel" valueReference="129" causality="local" variability="continuous" initial="calculated"
      description="Vertical velocity of the upper cargo layer">
    <Real unit="m/s" nominal="1e-2" derivative="cargo2_z"/>
    <Annotations><Tool name="directDependencies"><Knowns names="cargo2_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo2_pitch_vel" valueReference="130" causality="local" variability="continuous" initial="calculated"
      description="Pitch rate (positive nose-down) of the upper cargo layer">
    <Real unit="rad/s" displayUnit="deg/s" nominal="1e-2" derivative="cargo2_pitch"/>
    <Annotations><Tool name="directDependencies"><Knowns names="cargo2_pitch_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo2_roll_vel" valueReference="131" causality="local" variability="continuous" initial="calculated"
      description="Roll rate (positive left side up) of the upper cargo layer">
    <Real unit="rad/s" displayUnit="deg/s" nominal="1e-2" derivative="cargo2_roll"/>
    <Annotations><Tool name="directDependencies"><Knowns names="cargo2_roll_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="q1_vel" valueReference="132" causality="input" variability="continuous"
      description="Road velocity under the front-left wheel, dq1/dt, for the tyre damping Ct (Model Exchange and FMI 3.0 have no input derivatives); in FMI 2.0 Co-Simulation the slope of q1 given as its input derivative is added to it">
    <Real unit="m/s" min="-1000" max="1000" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="q2_vel" valueReference="133" causality="input" variability="continuous"
      description="Road velocity under the front-right wheel, dq2/dt, for the tyre damping Ct (Model Exchange and FMI 3.0 have no input derivatives); in FMI 2.0 Co-Simulation the slope of q2 given as its input derivative is added to it">
    <Real unit="m/s" min="-1000" max="1000" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="q3_vel" valueReference="134" causality="input" variability="continuous"
      description="Road velocity under the rear-left wheel, dq3/dt, for the tyre damping Ct (Model Exchange and FMI 3.0 have no input derivatives); in FMI 2.0 Co-Simulation the slope of q3 given as its input derivative is added to it">
    <Real unit="m/s" min="-1000" max="1000" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="q4_vel" valueReference="135" causality="input" variability="continuous"
      description="Road velocity under the rear-right wheel, dq4/dt, for the tyre damping Ct (Model Exchange and FMI 3.0 have no input derivatives); in FMI 2.0 Co-Simulation the slope of q4 given as its input derivative is added to it">
    <Real unit="m/s" min="-1000" max="1000" start="0"/>
  </ScalarVariable>
  <ScalarVariable name="wheel_fl_z_acc" valueReference="136" causality="local" variability="continuous" initial="calculated"
      description="Vertical acceleration of the front-left wheel (the derivative of wheel_fl_z_vel)">
    <Real unit="m/s2" displayUnit="g" derivative="wheel_fl_z_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="q1 q1_vel body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel wheel_fl_z wheel_fl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wheel_fr_z_acc" valueReference="137" causality="local" variability="continuous" initial="calculated"
      description="Vertical acceleration of the front-right wheel (the derivative of wheel_fr_z_vel)">
    <Real unit="m/s2" displayUnit="g" derivative="wheel_fr_z_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="q2 q2_vel body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel wheel_fr_z wheel_fr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wheel_rl_z_acc" valueReference="138" causality="local" variability="continuous" initial="calculated"
      description="Vertical acceleration of the rear-left wheel (the derivative of wheel_rl_z_vel)">
    <Real unit="m/s2" displayUnit="g" derivative="wheel_rl_z_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="q3 q3_vel body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel p1_rl wheel_rl_z wheel_rl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wheel_rr_z_acc" valueReference="139" causality="local" variability="continuous" initial="calculated"
      description="Vertical acceleration of the rear-right wheel (the derivative of wheel_rr_z_vel)">
    <Real unit="m/s2" displayUnit="g" derivative="wheel_rr_z_vel"/>
    <Annotations><Tool name="directDependencies"><Knowns names="q4 q4_vel body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel p1_rr wheel_rr_z wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(p1_rl)" valueReference="140" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of the main-chamber pressure of the rear-left air springs (zero with leaf springs)">
    <Real unit="Pa/s" displayUnit="bar/s" derivative="p1_rl"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T1_rl T2_rl body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel p1_rl p2_rl wheel_rl_z wheel_rl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(p2_rl)" valueReference="141" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of the auxiliary-chamber pressure of the rear-left air springs (zero with leaf springs)">
    <Real unit="Pa/s" displayUnit="bar/s" derivative="p2_rl"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T1_rl T2_rl p1_rl p2_rl"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(p1_rr)" valueReference="142" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of the main-chamber pressure of the rear-right air springs (zero with leaf springs)">
    <Real unit="Pa/s" displayUnit="bar/s" derivative="p1_rr"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T1_rr T2_rr body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel p1_rr p2_rr wheel_rr_z wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(p2_rr)" valueReference="143" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of the auxiliary-chamber pressure of the rear-right air springs (zero with leaf springs)">
    <Real unit="Pa/s" displayUnit="bar/s" derivative="p2_rr"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T1_rr T2_rr p1_rr p2_rr"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="wk_state1" valueReference="144" causality="local" variability="continuous" initial="calculated"
      description="State 1 of the realization of the ISO 2631-1 Wk weighting filter whose output is seat_acc_z_Wk (a Model Exchange state; no physical meaning of its own)">
    <Real unit="m/s2" displayUnit="g" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="wk_state2" valueReference="145" causality="local" variability="continuous" initial="calculated"
      description="State 2 of the realization of the ISO 2631-1 Wk weighting filter whose output is seat_acc_z_Wk (a Model Exchange state; no physical meaning of its own)">
    <Real unit="m/s2" displayUnit="g" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="wk_state3" valueReference="146" causality="local" variability="continuous" initial="calculated"
      description="State 3 of the realization of the ISO 2631-1 Wk weighting filter whose output is seat_acc_z_Wk (a Model Exchange state; no physical meaning of its own)">
    <Real unit="m/s2" displayUnit="g" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="wk_state4" valueReference="147" causality="local" variability="continuous" initial="calculated"
      description="State 4 of the realization of the ISO 2631-1 Wk weighting filter whose output is seat_acc_z_Wk (a Model Exchange state; no physical meaning of its own)">
    <Real unit="m/s2" displayUnit="g" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="wk_state5" valueReference="148" causality="local" variability="continuous" initial="calculated"
      description="State 5 of the realization of the ISO 2631-1 Wk weighting filter whose output is seat_acc_z_Wk (a Model Exchange state; no physical meaning of its own)">
    <Real unit="m/s2" displayUnit="g" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="wk_state6" valueReference="149" causality="local" variability="continuous" initial="calculated"
      description="State 6 of the realization of the ISO 2631-1 Wk weighting filter whose output is seat_acc_z_Wk (a Model Exchange state; no physical meaning of its own)">
    <Real unit="m/s2" displayUnit="g" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="wk_state7" valueReference="150" causality="local" variability="continuous" initial="calculated"
      description="State 7 of the realization of the ISO 2631-1 Wk weighting filter whose output is seat_acc_z_Wk (a Model Exchange state; no physical meaning of its own)">
    <Real unit="m/s2" displayUnit="g" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="wk_state8" valueReference="151" causality="local" variability="continuous" initial="calculated"
      description="State 8 of the realization of the ISO 2631-1 Wk weighting filter whose output is seat_acc_z_Wk (a Model Exchange state; no physical meaning of its own)">
    <Real unit="m/s2" displayUnit="g" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="der(wk_state1)" valueReference="152" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of wk_state1">
    <Real unit="m/s3" derivative="wk_state1"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wk_state2"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(wk_state2)" valueReference="153" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of wk_state2">
    <Real unit="m/s3" derivative="wk_state2"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel seat_z seat_z_vel wk_state1 wk_state2"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(wk_state3)" valueReference="154" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of wk_state3">
    <Real unit="m/s3" derivative="wk_state3"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wk_state4"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(wk_state4)" valueReference="155" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of wk_state4">
    <Real unit="m/s3" derivative="wk_state4"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel seat_z seat_z_vel wk_state1 wk_state2 wk_state3 wk_state4"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(wk_state5)" valueReference="156" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of wk_state5">
    <Real unit="m/s3" derivative="wk_state5"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wk_state6"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(wk_state6)" valueReference="157" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of wk_state6">
    <Real unit="m/s3" derivative="wk_state6"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wk_state3 wk_state5 wk_state6"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(wk_state7)" valueReference="158" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of wk_state7">
    <Real unit="m/s3" derivative="wk_state7"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wk_state8"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(wk_state8)" valueReference="159" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of wk_state8">
    <Real unit="m/s3" derivative="wk_state8"/>
    <Annotations><Tool name="directDependencies"><Knowns names="wk_state5 wk_state6 wk_state7 wk_state8"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="cargo_split" valueReference="160" causality="parameter" variability="fixed"
      description="The lower cargo layer's share of Mc (the upper layer carries the rest); 0.5 splits the load equally, and each layer keeps at least 0.1 % of it">
    <Real unit="1" min="0.001" max="0.999" start="0.5"/>
  </ScalarVariable>
  <ScalarVariable name="levelling" valueReference="161" causality="parameter" variability="fixed"
      description="off: the air springs run at P10 (the paper's cases); on: a levelling valve sets them to P10_static">
    <Enumeration declaredType="Levelling" start="1"/>
  </ScalarVariable>
  <ScalarVariable name="P10_used" valueReference="162" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Main-chamber absolute pressure the air springs run at: P10, or P10_static with levelling on (P10 with leaf springs, which have no air to level)">
    <Real unit="Pa" displayUnit="bar"/>
  </ScalarVariable>
  <ScalarVariable name="Ic2_pitch" valueReference="163" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Pitch moment of inertia of the upper cargo layer (uniform box of mass (1 - cargo_split)*Mc)">
    <Real unit="kg.m2"/>
  </ScalarVariable>
  <ScalarVariable name="Ic2_roll" valueReference="164" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Roll moment of inertia of the upper cargo layer (uniform box of mass (1 - cargo_split)*Mc)">
    <Real unit="kg.m2"/>
  </ScalarVariable>
  <ScalarVariable name="rtol" valueReference="165" causality="parameter" variability="fixed"
      description="Relative tolerance of the adaptive integrator (the error of a state of size x is held below rtol*(1e-3 + |x|) per step)">
    <Real unit="1" min="1e-12" max="1e-2" start="1e-6"/>
  </ScalarVariable>
  <ScalarVariable name="modelType" valueReference="166" causality="parameter" variability="fixed"
      description="linear: the paper's linearized model; nonlinear: large motion (gas laws of the air springs, lift-off of tyres and cargo, gravity explicit; needs integrator = adaptive or rk4)">
    <Enumeration declaredType="ModelType" start="1"/>
  </ScalarVariable>
  <!-- Large motion, second pass: chambers that exchange heat and end stops (nonlinear mode). -->
  <ScalarVariable name="hA1" valueReference="167" causality="parameter" variability="fixed"
      description="Heat conductance of the main chamber's wall to the air spring's surroundings at T0 (nonlinear mode; 0: an adiabatic chamber)">
    <Real unit="W/K" min="0" max="10" start="1.5"/>
  </ScalarVariable>
  <ScalarVariable name="hA2" valueReference="168" causality="parameter" variability="fixed"
      description="Heat conductance of the auxiliary chamber's wall (the steel tank) to its surroundings at T0 (nonlinear mode; 0: an adiabatic chamber)">
    <Real unit="W/K" min="0" max="20" start="2.5"/>
  </ScalarVariable>
  <ScalarVariable name="bump_clearance_front" valueReference="169" causality="parameter" variability="fixed"
      description="Free compression travel of each front suspension from the static ride height to its bump stop (nonlinear mode)">
    <Real unit="m" min="0.001" max="0.5" start="0.08"/>
  </ScalarVariable>
  <ScalarVariable name="bump_clearance_rear" valueReference="170" causality="parameter" variability="fixed"
      description="Free compression travel of each rear suspension from the static ride height to its bump stop (nonlinear mode)">
    <Real unit="m" min="0.001" max="0.5" start="0.07"/>
  </ScalarVariable>
  <ScalarVariable name="rebound_clearance_front" valueReference="171" causality="parameter" variability="fixed"
      description="Free extension travel of each front suspension from the static ride height to its rebound limit (nonlinear mode)">
    <Real unit="m" min="0.001" max="0.5" start="0.08"/>
  </ScalarVariable>
  <ScalarVariable name="rebound_clearance_rear" valueReference="172" causality="parameter" variability="fixed"
      description="Free extension travel of each rear suspension from the static ride height to its rebound limit (the shock absorber's end or a strap; nonlinear mode)">
    <Real unit="m" min="0.001" max="0.5" start="0.07"/>
  </ScalarVariable>
  <ScalarVariable name="stop_force_fl" valueReference="173" causality="output" variability="continuous" initial="calculated"
      description="Force of the front-left end stops, F_s*(exp(d/d_s) - 1) of the penetration d: positive at the bump stop (compression), negative at the rebound limit, 0 in the free travel (always 0 in the linear mode)">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z wheel_fl_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="stop_force_fr" valueReference="174" causality="output" variability="continuous" initial="calculated"
      description="Force of the front-right end stops, F_s*(exp(d/d_s) - 1) of the penetration d: positive at the bump stop (compression), negative at the rebound limit, 0 in the free travel (always 0 in the linear mode)">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z wheel_fr_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="stop_force_rl" valueReference="175" causality="output" variability="continuous" initial="calculated"
      description="Force of the rear-left end stops, F_s*(exp(d/d_s) - 1) of the penetration d: positive at the bump stop (compression), negative at the rebound limit, 0 in the free travel (always 0 in the linear mode)">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z wheel_rl_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="stop_force_rr" valueReference="176" causality="output" variability="continuous" initial="calculated"
      description="Force of the rear-right end stops, F_s*(exp(d/d_s) - 1) of the penetration d: positive at the bump stop (compression), negative at the rebound limit, 0 in the free travel (always 0 in the linear mode)">
    <Real unit="N"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z wheel_rr_z"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="T1_rl" valueReference="177" causality="output" variability="continuous" initial="calculated"
      description="Gas temperature of the main chamber of the rear-left air springs (nonlinear mode; T0 in the linear mode and with leaf springs)">
    <Real unit="K" displayUnit="degC" nominal="300"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T1_rl"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="T2_rl" valueReference="178" causality="output" variability="continuous" initial="calculated"
      description="Gas temperature of the auxiliary chamber of the rear-left air springs (nonlinear mode; T0 in the linear mode and with leaf springs)">
    <Real unit="K" displayUnit="degC" nominal="300"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T2_rl"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="T1_rr" valueReference="179" causality="output" variability="continuous" initial="calculated"
      description="Gas temperature of the main chamber of the rear-right air springs (nonlinear mode; T0 in the linear mode and with leaf springs)">
    <Real unit="K" displayUnit="degC" nominal="300"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T1_rr"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="T2_rr" valueReference="180" causality="output" variability="continuous" initial="calculated"
      description="Gas temperature of the auxiliary chamber of the rear-right air springs (nonlinear mode; T0 in the linear mode and with leaf springs)">
    <Real unit="K" displayUnit="degC" nominal="300"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T2_rr"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(T1_rl)" valueReference="181" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of the main-chamber gas temperature of the rear-left air springs (zero in the linear mode and with leaf springs)">
    <Real unit="K/s" derivative="T1_rl"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T1_rl T2_rl body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel p1_rl p2_rl wheel_rl_z wheel_rl_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(T2_rl)" valueReference="182" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of the auxiliary-chamber gas temperature of the rear-left air springs (zero in the linear mode and with leaf springs)">
    <Real unit="K/s" derivative="T2_rl"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T1_rl T2_rl p1_rl p2_rl"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(T1_rr)" valueReference="183" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of the main-chamber gas temperature of the rear-right air springs (zero in the linear mode and with leaf springs)">
    <Real unit="K/s" derivative="T1_rr"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T1_rr T2_rr body_pitch body_pitch_vel body_roll body_roll_vel body_z body_z_vel p1_rr p2_rr wheel_rr_z wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="der(T2_rr)" valueReference="184" causality="local" variability="continuous" initial="calculated"
      description="Rate of change of the auxiliary-chamber gas temperature of the rear-right air springs (zero in the linear mode and with leaf springs)">
    <Real unit="K/s" derivative="T2_rr"/>
    <Annotations><Tool name="directDependencies"><Knowns names="T1_rr T2_rr p1_rr p2_rr"/></Tool></Annotations>
  </ScalarVariable>
  <ScalarVariable name="out_of_range" valueReference="185" causality="output" variability="continuous" initial="calculated"
      description="0 while the running mode holds, else the sum of the numbers of the conditions that fail: 1 a cushion corner lifted off (a margin at or below 0), 2 a tyre without load (total wheel load at or below 0), 4 |pitch| or |roll| of the body or a cargo layer at 0.1 rad or more, 8 a chamber pressure 20 % of P10 or more from P10, 16 a corner past its bump or rebound clearance (on an end stop the linear model does not have); the linear mode checks all, the nonlinear mode (which holds lift-off, the gas laws and the end stops) only 4. The log names the first of each (condition, element, time) once per run. Piecewise constant: its derivatives are 0 wherever they exist, but it depends on the states and road inputs its conditions read, which the dependencies list">
    <Real unit="1"/>
    <Annotations><Tool name="directDependencies"><Knowns names="body_pitch body_roll body_z cargo1_pitch cargo1_roll cargo1_z cargo2_pitch cargo2_roll cargo2_z p1_rl p1_rr p2_rl p2_rr q1 q1_vel q2 q2_vel q3 q3_vel q4 q4_vel wheel_fl_z wheel_fl_z_vel wheel_fr_z wheel_fr_z_vel wheel_rl_z wheel_rl_z_vel wheel_rr_z wheel_rr_z_vel"/></Tool></Annotations>
  </ScalarVariable>
  </ModelVariables>

</fmiModelDescription>
