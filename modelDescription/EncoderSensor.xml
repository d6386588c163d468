<?xml version="1.0" encoding="UTF-8"?>
<!--
  Single source of truth for the variables of EncoderSensor.
  build.rs reads this file, generates the value references and variable tables the Rust code uses,
  fills in the crate's version at "@VERSION@", derives the GUID from the rest of the description
  (the "@GUID@" placeholder is replaced by it) and embeds the result; `cargo xtask dist` packs exactly that embedded text as modelDescription.xml.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="EncoderSensor"
  guid="@GUID@"
  version="@VERSION@"
  author="the sfjrm maintainers"
  copyright="Copyright (c) the sfjrm maintainers"
  license="MIT"
  description="Link-angle encoder: sampled and held at k*sample_period, quantized to counts_per_rev counts per revolution, with white Gaussian noise keyed on (noise_seed, k)"
  generationTool="sfjrm build.rs"
  variableNamingConvention="flat"
  numberOfEventIndicators="2">

  <ModelExchange
    modelIdentifier="EncoderSensor"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <CoSimulation
    modelIdentifier="EncoderSensor"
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
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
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
    <!-- 1 --><ScalarVariable name="counts_per_rev" valueReference="0" causality="parameter" variability="fixed" description="Encoder counts per revolution: theta_measured = q floor(theta / q), q = 2 pi / counts_per_rev; 0 = no quantization"><Integer start="0" min="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="noise_std" valueReference="1" causality="parameter" variability="fixed" description="Standard deviation of the white Gaussian noise added to each sample; 0 = no noise (required when sample_period = 0)"><Real unit="rad" start="0" min="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="noise_seed" valueReference="2" causality="parameter" variability="fixed" description="Seed of the noise: sample k's noise depends only on (noise_seed, k) (ChaCha20 keystream, Box-Muller)"><Integer start="1" min="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="sample_period" valueReference="3" causality="parameter" variability="fixed" description="The encoder is read at t = k sample_period and held in between; 0 = read at every communication point (co-simulation) or at every count change (model exchange)"><Real unit="s" start="0.001" min="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="theta" valueReference="10" causality="input" variability="continuous" description="True link angle (connect plant theta1)"><Real unit="rad" displayUnit="deg" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="theta_measured" valueReference="20" causality="output" variability="discrete" initial="calculated" description="Measured link angle: the latest sample, quantized, with noise (connect to controller y)"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <!-- Knowns: the input theta (5). -->
    <Outputs>
      <Unknown index="6" dependencies="5"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6" dependencies="1 2 3 4 5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
