<?xml version="1.0" encoding="UTF-8"?>
<!--
  Single source of truth for the variables of {{Name}} (written by `cargo xtask new-model`: a
  first-order lag, to be replaced by the model's own variables). build.rs reads this file and
  generates the value references and variable tables the Rust code uses; "@VERSION@" becomes the
  crate's version and "@GUID@" the GUID derived from the rest of the description.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="{{Name}}"
  guid="@GUID@"
  version="@VERSION@"
  author="the sfjrm maintainers"
  copyright="Copyright (c) the sfjrm maintainers"
  license="MIT"
  description="First-order lag: der(y) = (u - y) / tau"
  generationTool="sfjrm build.rs"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <ModelExchange
    modelIdentifier="{{Name}}"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <CoSimulation
    modelIdentifier="{{Name}}"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: results may be inaccurate"/>
    <Category name="logStatusDiscard" description="A step or value was discarded"/>
    <Category name="logStatusError" description="Errors: a call failed; the message names the function and the variable"/>
    <Category name="logStatusFatal" description="Fatal errors: the instance cannot be used any more"/>
    <Category name="logFmiCalls" description="Every FMI function call with its arguments"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.01"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="tau" valueReference="0" causality="parameter" variability="fixed" description="Time constant (> 0)"><Real unit="s" start="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="y_start" valueReference="1" causality="parameter" variability="fixed" description="Initial output"><Real start="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="u" valueReference="10" causality="input" variability="continuous" description="Input (held over a co-simulation step)"><Real start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="y" valueReference="20" causality="output" variability="continuous" initial="calculated" description="Output, the continuous state"><Real/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="der(y)" valueReference="30" causality="local" variability="continuous" initial="calculated" description="der(y) = (u - y) / tau (Model Exchange)"><Real derivative="4"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <!-- Knowns: the input u (3) and, in model exchange, the state y (4). -->
    <Outputs>
      <Unknown index="4" dependencies="4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="5" dependencies="1 3 4"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4" dependencies="2"/>
      <Unknown index="5" dependencies="1 2 3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
