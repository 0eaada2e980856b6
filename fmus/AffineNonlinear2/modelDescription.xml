<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="AffineNonlinear2"
  guid="{08f16a0b-ec81-48ad-80a7-ce4f7737a109}"
  description="Paper 002 Example 1: dx = f(x) + g (u - u_f), f = [-0.5x1 + x2(1 + 0.5x2^2); -0.8(x1 + x2) + 0.5x2(1 - 0.3x2^2)], g = [g1; g2]"
  generationTool="cosim"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="AffineNonlinear2"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <ModelExchange
    modelIdentifier="AffineNonlinear2"
    completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
  </UnitDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="70.0" stepSize="1e-3"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="x[1]" valueReference="0" causality="output" variability="continuous" initial="calculated" description="state x1">
      <Real/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="x[2]" valueReference="1" causality="output" variability="continuous" initial="calculated" description="state x2">
      <Real/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="u" valueReference="2" causality="input" variability="continuous" description="control input">
      <Real start="0.0"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="u_f" valueReference="3" causality="input" variability="continuous" description="additive actuator fault (u - u_f enters the plant)">
      <Real start="0.0"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="g[1]" valueReference="4" causality="parameter" variability="fixed" description="input gain g1">
      <Real start="-0.9"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="g[2]" valueReference="5" causality="parameter" variability="fixed" description="input gain g2">
      <Real start="-0.4"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="x0[1]" valueReference="6" causality="parameter" variability="fixed" description="initial x1">
      <Real start="0.32"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="x0[2]" valueReference="7" causality="parameter" variability="fixed" description="initial x2">
      <Real start="-0.48"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="dt" valueReference="8" causality="parameter" variability="fixed" description="internal fixed integration step">
      <Real unit="s" start="1e-3"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="seed" valueReference="9" causality="parameter" variability="fixed" description="unused (deterministic plant)">
      <Integer start="0"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="der(x[1])" valueReference="100000" causality="local" variability="continuous" initial="calculated" description="derivative of x[1] (Model Exchange)">
      <Real unit="1/s" derivative="1"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="der(x[2])" valueReference="100001" causality="local" variability="continuous" initial="calculated" description="derivative of x[2] (Model Exchange)">
      <Real unit="1/s" derivative="2"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="1" dependencies="7"/>
      <Unknown index="2" dependencies="8"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
