<?xml version="1.0" encoding="UTF-8"?>
<!--
  Single source of truth for the variables of FlexibleJointPlant.
  build.rs reads this file, generates the value references and variable tables the Rust code uses,
  fills in the crate's version at "@VERSION@", derives the GUID from the rest of the description
  (the "@GUID@" placeholder is replaced by it) and embeds the result; `cargo xtask dist` packs exactly that embedded text as modelDescription.xml.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="FlexibleJointPlant"
  guid="@GUID@"
  version="@VERSION@"
  author="the sfjrm maintainers"
  copyright="Copyright (c) the sfjrm maintainers"
  license="MIT"
  description="Single-link flexible-joint robot manipulator (Ullah et al., Sensors 2021, 21, 3252, eqs 3-6) with a matched torque disturbance at the motor shaft"
  generationTool="sfjrm build.rs"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <ModelExchange
    modelIdentifier="FlexibleJointPlant"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <CoSimulation
    modelIdentifier="FlexibleJointPlant"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="3"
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
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: results may be inaccurate"/>
    <Category name="logStatusDiscard" description="A step or value was discarded"/>
    <Category name="logStatusError" description="Errors: a call failed; the message names the function and the variable"/>
    <Category name="logStatusFatal" description="Fatal errors: the instance cannot be used any more"/>
    <Category name="logFmiCalls" description="Every FMI function call with its arguments"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="M" valueReference="0" causality="parameter" variability="fixed" description="Link mass"><Real unit="kg" start="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="L" valueReference="1" causality="parameter" variability="fixed" description="Distance of the link's mass from the joint axis"><Real unit="m" start="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="g" valueReference="2" causality="parameter" variability="fixed" description="Gravitational acceleration"><Real unit="m/s2" start="9.8"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="K" valueReference="3" causality="parameter" variability="fixed" description="Joint (spring) stiffness"><Real unit="N.m/rad" start="0.3"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="I" valueReference="4" causality="parameter" variability="fixed" description="Link inertia"><Real unit="kg.m2" start="0.5"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="J" valueReference="5" causality="parameter" variability="fixed" description="Motor inertia"><Real unit="kg.m2" start="0.008"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="theta1_start" valueReference="6" causality="parameter" variability="fixed" description="Initial link angle (the paper's x1(0))"><Real unit="rad" displayUnit="deg" start="0.1"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="omega1_start" valueReference="7" causality="parameter" variability="fixed" description="Initial link angular velocity"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="theta2_start" valueReference="8" causality="parameter" variability="fixed" description="Initial motor angle"><Real unit="rad" displayUnit="deg" start="0"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="omega2_start" valueReference="9" causality="parameter" variability="fixed" description="Initial motor angular velocity"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="d_amplitude" valueReference="10" causality="parameter" variability="tunable" description="Amplitude of the built-in sinusoidal disturbance torque d_amplitude*sin(d_frequency*t)"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="d_frequency" valueReference="11" causality="parameter" variability="tunable" description="Angular frequency of the built-in disturbance"><Real unit="rad/s" start="2"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="max_step" valueReference="12" causality="parameter" variability="fixed" description="Longest internal RK4 substep; any communication step is split into substeps no longer than this"><Real unit="s" start="0.001"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="tau" valueReference="20" causality="input" variability="continuous" description="Actuator torque u at the motor shaft"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="tau_d" valueReference="21" causality="input" variability="continuous" description="External disturbance torque at the motor shaft, added to the built-in one"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="theta1" valueReference="30" causality="output" variability="continuous" initial="calculated" description="Link angle: the measured output y"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="omega1" valueReference="31" causality="output" variability="continuous" initial="calculated" description="Link angular velocity"><Real unit="rad/s"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="theta2" valueReference="32" causality="output" variability="continuous" initial="calculated" description="Motor angle"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="omega2" valueReference="33" causality="output" variability="continuous" initial="calculated" description="Motor angular velocity"><Real unit="rad/s"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="xi1" valueReference="34" causality="output" variability="continuous" initial="calculated" description="Normal-form state xi1 = theta1 (eq 12): link angle"><Real unit="rad"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="xi2" valueReference="35" causality="output" variability="continuous" initial="calculated" description="Normal-form state xi2 = omega1 (eq 13): link rate"><Real unit="rad/s"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="xi3" valueReference="36" causality="output" variability="continuous" initial="calculated" description="Normal-form state xi3 (eq 14): link acceleration"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="xi4" valueReference="37" causality="output" variability="continuous" initial="calculated" description="Normal-form state xi4 (eq 15): link jerk"><Real unit="rad/s3"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="d" valueReference="38" causality="output" variability="continuous" initial="calculated" description="Total disturbance torque acting now: tau_d + d_amplitude*sin(d_frequency*t)"><Real unit="N.m"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="der(theta1)" valueReference="40" causality="local" variability="continuous" initial="calculated" description="theta1' = omega1 (eq 3; Model Exchange)"><Real unit="rad/s" derivative="16"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="der(omega1)" valueReference="41" causality="local" variability="continuous" initial="calculated" description="omega1' = -(M g L/I) sin(theta1) - (K/I)(theta1 - theta2) (eq 4; Model Exchange)"><Real unit="rad/s2" derivative="17"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="der(theta2)" valueReference="42" causality="local" variability="continuous" initial="calculated" description="theta2' = omega2 (eq 5; Model Exchange)"><Real unit="rad/s" derivative="18"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="der(omega2)" valueReference="43" causality="local" variability="continuous" initial="calculated" description="omega2' = (K/J)(theta1 - theta2) + (tau + d)/J (eq 6; Model Exchange)"><Real unit="rad/s2" derivative="19"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <!-- Knowns: the inputs tau (14), tau_d (15) and, in model exchange, the states 16-19. -->
    <Outputs>
      <Unknown index="16" dependencies="16"/>
      <Unknown index="17" dependencies="17"/>
      <Unknown index="18" dependencies="18"/>
      <Unknown index="19" dependencies="19"/>
      <Unknown index="20" dependencies="16"/>
      <Unknown index="21" dependencies="17"/>
      <Unknown index="22" dependencies="16 18"/>
      <Unknown index="23" dependencies="16 17 19"/>
      <Unknown index="24" dependencies="15"/>
    </Outputs>
    <Derivatives>
      <Unknown index="25" dependencies="17"/>
      <Unknown index="26" dependencies="16 18"/>
      <Unknown index="27" dependencies="19"/>
      <Unknown index="28" dependencies="14 15 16 18"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="16" dependencies="7"/>
      <Unknown index="17" dependencies="8"/>
      <Unknown index="18" dependencies="9"/>
      <Unknown index="19" dependencies="10"/>
      <Unknown index="20" dependencies="7"/>
      <Unknown index="21" dependencies="8"/>
      <Unknown index="22" dependencies="1 2 3 4 5 7 9"/>
      <Unknown index="23" dependencies="1 2 3 4 5 7 8 10"/>
      <Unknown index="24" dependencies="11 12 15"/>
      <Unknown index="25" dependencies="8"/>
      <Unknown index="26" dependencies="1 2 3 4 5 7 9"/>
      <Unknown index="27" dependencies="10"/>
      <Unknown index="28" dependencies="4 6 7 9 11 12 14 15"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
