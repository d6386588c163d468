<?xml version="1.0" encoding="UTF-8"?>
<!-- A first-order lag, der(x) = (u - x) / tau, y = x: the code generator's golden model. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Lag"
  guid="@GUID@"
  version="@VERSION@"
  description="First-order lag &amp; hold"
  generationTool="sfjrm build.rs"
  variableNamingConvention="flat"
  numberOfEventIndicators="1">

  <ModelExchange
    modelIdentifier="Lag"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <CoSimulation
    modelIdentifier="Lag"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusWarning"/>
    <Category name="logStatusDiscard"/>
    <Category name="logStatusError"/>
    <Category name="logStatusFatal"/>
    <Category name="logFmiCalls"/>
    <Category name="logAll"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="tau" valueReference="0" causality="parameter" variability="fixed" description="Time constant"><Real unit="s" start="0.5" min="1e-6" max="1e3"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="order" valueReference="1" causality="parameter" variability="fixed" description="An Integer parameter"><Integer start="-3"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="hold" valueReference="2" causality="parameter" variability="fixed" description="A Boolean parameter &lt;hold&gt;"><Boolean start="true"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="u" valueReference="10" causality="input" variability="continuous" description="Input"><Real start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="x" valueReference="20" causality="local" variability="continuous" initial="exact" description="State"><Real start="1" nominal="2"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="der(x)" valueReference="21" causality="local" variability="continuous" initial="calculated" description="Its derivative"><Real derivative="5"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="y" valueReference="30" causality="output" variability="continuous" initial="calculated" description="Output"><Real/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies="5"/>
    </Outputs>
    <Derivatives>
      <Unknown index="6" dependencies="1 4 5"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="6" dependencies="1 4 5"/>
      <Unknown index="7" dependencies="5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
