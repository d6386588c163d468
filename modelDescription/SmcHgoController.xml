<?xml version="1.0" encoding="UTF-8"?>
<!--
  Single source of truth for the variables of SmcHgoController (see FlexibleJointPlant.xml for how
  build.rs uses it; "@GUID@" is replaced by the GUID derived from this text).
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SmcHgoController"
  guid="@GUID@"
  version="@VERSION@"
  author="the sfjrm maintainers"
  copyright="Copyright (c) the sfjrm maintainers"
  license="MIT"
  description="Sliding-mode controller with a high-gain observer for the single-link flexible-joint manipulator (Ullah et al., Sensors 2021, 21, 3252, eqs 25-39), state or output feedback"
  generationTool="sfjrm build.rs"
  variableNamingConvention="flat"
  numberOfEventIndicators="6">

  <!-- Model Exchange: the event indicators mark the kinks of the law, in this order:
       |s| - boundary_layer (s itself when boundary_layer = 0, sgn), |u_smc| - u_max (when
       saturate), |xi_hat_i| - xi_hat_limit_i for i = 1..4 (when the limit is in use, with output
       feedback); an indicator not in use is 1. The states are xi_hat1..xi_hat4; their nominals
       (fmi2GetNominalsOfContinuousStates) are eps^-(i-1), the scale of the observer's transient:
       the nominal attributes below are those at the default eps = 0.01. -->
  <ModelExchange
    modelIdentifier="SmcHgoController"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <CoSimulation
    modelIdentifier="SmcHgoController"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/><DisplayUnit name="deg/s" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/><DisplayUnit name="deg/s2" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s3"><BaseUnit rad="1" s="-3"/><DisplayUnit name="deg/s3" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s4"><BaseUnit rad="1" s="-4"/></Unit>
    <Unit name="rad/(s4.N.m)"><BaseUnit kg="-1" m="-2" s="-2" rad="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: results may be inaccurate (e.g. a communication step too large for eps)"/>
    <Category name="logStatusDiscard" description="A step or value was discarded"/>
    <Category name="logStatusError" description="Errors: a call failed; the message names the function and the variable"/>
    <Category name="logStatusFatal" description="Fatal errors: the instance cannot be used any more"/>
    <Category name="logFmiCalls" description="Every FMI function call with its arguments"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.0001"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="M" valueReference="0" causality="parameter" variability="fixed" description="Nominal link mass used by F and b"><Real unit="kg" start="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="L" valueReference="1" causality="parameter" variability="fixed" description="Nominal distance of the link's mass from the joint axis"><Real unit="m" start="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="g" valueReference="2" causality="parameter" variability="fixed" description="Nominal gravitational acceleration"><Real unit="m/s2" start="9.8"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="K" valueReference="3" causality="parameter" variability="fixed" description="Nominal joint stiffness"><Real unit="N.m/rad" start="0.3"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="I" valueReference="4" causality="parameter" variability="fixed" description="Nominal link inertia"><Real unit="kg.m2" start="0.5"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="J" valueReference="5" causality="parameter" variability="fixed" description="Nominal motor inertia"><Real unit="kg.m2" start="0.008"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="c1" valueReference="6" causality="parameter" variability="fixed" description="Sliding-surface coefficient c1 (eq 25, Table 2)"><Real start="6"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="c2" valueReference="7" causality="parameter" variability="fixed" description="Sliding-surface coefficient c2 (eq 25, Table 2)"><Real start="11"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="c3" valueReference="8" causality="parameter" variability="fixed" description="Sliding-surface coefficient c3 (eq 25, Table 2)"><Real start="6"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="reaching_gain" valueReference="9" causality="parameter" variability="fixed" description="Reaching gain k (Table 2)"><Real unit="rad/s4" start="10"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="disturbance_bound" valueReference="10" causality="parameter" variability="fixed" description="Bound L on abs(Y(t)) = abs(b d(t)) (eq 24)"><Real unit="rad/s4" start="5"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="beta" valueReference="11" causality="calculatedParameter" variability="fixed" initial="calculated" description="Switching gain beta = disturbance_bound + reaching_gain (eq 34)"><Real unit="rad/s4"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="b" valueReference="12" causality="calculatedParameter" variability="fixed" initial="calculated" description="Input gain b = K/(I J) of the nominal model (eq 19)"><Real unit="rad/(s4.N.m)"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="boundary_layer" valueReference="13" causality="parameter" variability="fixed" description="Width phi of sat(s/phi); 0 selects sgn(s) (eq 29)"><Real unit="rad/s3" start="0.05" min="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="saturate" valueReference="14" causality="parameter" variability="fixed" description="Clamp u to +-u_max"><Boolean start="true"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="u_max" valueReference="15" causality="parameter" variability="fixed" description="Control limit (Fig. 9 of the paper uses 10)"><Real unit="N.m" start="10"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="output_feedback" valueReference="16" causality="parameter" variability="fixed" description="true: the SMC uses the observer's xi_hat (OFC); false: the inputs xi1..xi4 (SFC)"><Boolean start="true"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="eps" valueReference="17" causality="parameter" variability="fixed" description="High-gain parameter epsilon of the observer (eqs 35-38)"><Real unit="s" start="0.01"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="alpha1" valueReference="18" causality="parameter" variability="fixed" description="Observer polynomial coefficient alpha1 (Table 2)"><Real start="4"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="alpha2" valueReference="19" causality="parameter" variability="fixed" description="Observer polynomial coefficient alpha2 (Table 2)"><Real start="6"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="alpha3" valueReference="20" causality="parameter" variability="fixed" description="Observer polynomial coefficient alpha3 (Table 2)"><Real start="4"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="alpha4" valueReference="21" causality="parameter" variability="fixed" description="Observer polynomial coefficient alpha4 (Table 2)"><Real start="1"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="xi_hat1_start" valueReference="22" causality="parameter" variability="fixed" description="Initial observer estimate xi_hat1"><Real unit="rad" displayUnit="deg" start="0"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="xi_hat2_start" valueReference="23" causality="parameter" variability="fixed" description="Initial observer estimate xi_hat2"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="xi_hat3_start" valueReference="24" causality="parameter" variability="fixed" description="Initial observer estimate xi_hat3"><Real unit="rad/s2" start="0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="xi_hat4_start" valueReference="25" causality="parameter" variability="fixed" description="Initial observer estimate xi_hat4"><Real unit="rad/s3" start="0"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="observer_init_from_y" valueReference="26" causality="parameter" variability="fixed" description="Start the observer at xi_hat1 = y at initialization (removes the main peaking source); the paper starts at 0"><Boolean start="false"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="xi_hat_limit1" valueReference="27" causality="parameter" variability="fixed" description="If > 0, the estimate xi_hat1 used by the control law is saturated to +-limit (peaking remedy); 0 = off"><Real unit="rad" displayUnit="deg" start="0" min="0"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="xi_hat_limit2" valueReference="28" causality="parameter" variability="fixed" description="If > 0, the estimate xi_hat2 used by the control law is saturated to +-limit (peaking remedy); 0 = off"><Real unit="rad/s" start="0" min="0"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="xi_hat_limit3" valueReference="29" causality="parameter" variability="fixed" description="If > 0, the estimate xi_hat3 used by the control law is saturated to +-limit (peaking remedy); 0 = off"><Real unit="rad/s2" start="0" min="0"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="xi_hat_limit4" valueReference="30" causality="parameter" variability="fixed" description="If > 0, the estimate xi_hat4 used by the control law is saturated to +-limit (peaking remedy); 0 = off"><Real unit="rad/s3" start="0" min="0"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="y_extrapolation_order" valueReference="31" causality="parameter" variability="fixed" description="How y is reconstructed inside a step without input derivatives: 0 = hold (plain FMI), 1..3 = polynomial through the last 1..3 samples and the current one"><Integer start="3" min="0" max="3"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="y" valueReference="40" causality="input" variability="continuous" description="Measured link angle y = theta1"><Real unit="rad" displayUnit="deg" start="0"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="xi1" valueReference="41" causality="input" variability="continuous" description="Measured normal-form state xi1 (link angle); used only when output_feedback = false"><Real unit="rad" displayUnit="deg" start="0"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="xi2" valueReference="42" causality="input" variability="continuous" description="Measured normal-form state xi2 (link rate); used only when output_feedback = false"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="xi3" valueReference="43" causality="input" variability="continuous" description="Measured normal-form state xi3 (link acceleration); used only when output_feedback = false"><Real unit="rad/s2" start="0"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="xi4" valueReference="44" causality="input" variability="continuous" description="Measured normal-form state xi4 (link jerk); used only when output_feedback = false"><Real unit="rad/s3" start="0"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="theta1_ref" valueReference="45" causality="input" variability="continuous" description="Reference link angle r to track (0: the paper's regulation)"><Real unit="rad" displayUnit="deg" start="0"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="theta1_ref_d1" valueReference="46" causality="input" variability="continuous" description="r', the first derivative of the reference"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="theta1_ref_d2" valueReference="47" causality="input" variability="continuous" description="r'', the second derivative of the reference"><Real unit="rad/s2" start="0"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="theta1_ref_d3" valueReference="48" causality="input" variability="continuous" description="r''', the third derivative of the reference"><Real unit="rad/s3" start="0"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="theta1_ref_d4" valueReference="49" causality="input" variability="continuous" description="r'''', the fourth derivative of the reference (the law's feed-forward)"><Real unit="rad/s4" start="0"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="u" valueReference="50" causality="output" variability="continuous" initial="calculated" description="Applied torque command: held over the step in co-simulation; in model exchange a continuous function of the states and inputs"><Real unit="N.m"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="u_smc" valueReference="51" causality="output" variability="continuous" initial="calculated" description="Eq 28 before the clamp"><Real unit="N.m"/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="s" valueReference="52" causality="output" variability="continuous" initial="calculated" description="Sliding variable (eq 25) on the state the SMC uses"><Real unit="rad/s3"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="xi_hat1" valueReference="53" causality="output" variability="continuous" initial="calculated" description="Observer estimate of xi1 (link angle)"><Real unit="rad" displayUnit="deg" nominal="1"/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="xi_hat2" valueReference="54" causality="output" variability="continuous" initial="calculated" description="Observer estimate of xi2 (link rate)"><Real unit="rad/s" nominal="100"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="xi_hat3" valueReference="55" causality="output" variability="continuous" initial="calculated" description="Observer estimate of xi3 (link acceleration)"><Real unit="rad/s2" nominal="10000"/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="xi_hat4" valueReference="56" causality="output" variability="continuous" initial="calculated" description="Observer estimate of xi4 (link jerk)"><Real unit="rad/s3" nominal="1000000"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="der(xi_hat1)" valueReference="60" causality="local" variability="continuous" initial="calculated" description="xi_hat1' = xi_hat2 + (alpha1/eps)(y - xi_hat1) (eq 35; Model Exchange)"><Real unit="rad/s" derivative="46"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="der(xi_hat2)" valueReference="61" causality="local" variability="continuous" initial="calculated" description="xi_hat2' = xi_hat3 + (alpha2/eps^2)(y - xi_hat1) (eq 36; Model Exchange)"><Real unit="rad/s2" derivative="47"/></ScalarVariable>
    <!-- 52 --><ScalarVariable name="der(xi_hat3)" valueReference="62" causality="local" variability="continuous" initial="calculated" description="xi_hat3' = xi_hat4 + (alpha3/eps^3)(y - xi_hat1) (eq 37; Model Exchange)"><Real unit="rad/s3" derivative="48"/></ScalarVariable>
    <!-- 53 --><ScalarVariable name="der(xi_hat4)" valueReference="63" causality="local" variability="continuous" initial="calculated" description="xi_hat4' = F(xi_hat) + b u + (alpha4/eps^4)(y - xi_hat1) (eq 38; Model Exchange)"><Real unit="rad/s4" derivative="49"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <!-- Knowns: the inputs y (33), xi1..xi4 (34-37), the reference theta1_ref..theta1_ref_d4 (38-42) and, in model exchange, the states 46-49. -->
    <Outputs>
      <Unknown index="43" dependencies="34 35 36 37 38 39 40 41 42 46 47 48 49"/>
      <Unknown index="44" dependencies="34 35 36 37 38 39 40 41 42 46 47 48 49"/>
      <Unknown index="45" dependencies="34 35 36 37 38 39 40 41 42 46 47 48 49"/>
      <Unknown index="46" dependencies="46"/>
      <Unknown index="47" dependencies="47"/>
      <Unknown index="48" dependencies="48"/>
      <Unknown index="49" dependencies="49"/>
    </Outputs>
    <Derivatives>
      <Unknown index="50" dependencies="33 46 47"/>
      <Unknown index="51" dependencies="33 46 48"/>
      <Unknown index="52" dependencies="33 46 49"/>
      <Unknown index="53" dependencies="33 34 35 36 37 38 39 40 41 42 46 47 48 49"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
