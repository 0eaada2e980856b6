<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="MassSpringDamper"
  guid="{6c1d5f8e-3b0a-4d7e-9a51-2f0c8e4b7d13}"
  description="Mass-spring-damper with optional additive velocity noise: dx = v dt, dv = (F - c v - k x)/m dt + sigma dW"
  generationTool="cosim"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="MassSpringDamper"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <ModelExchange
    modelIdentifier="MassSpringDamper"
    completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="m/s1.5"/> <!-- m.s^-1.5: not expressible with integer BaseUnit exponents -->
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="1e-3"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="calculated" description="position">
      <Real unit="m"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="v" valueReference="1" causality="output" variability="continuous" initial="calculated" description="velocity">
      <Real unit="m/s"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="F" valueReference="2" causality="input" variability="continuous" description="applied force">
      <Real unit="N" start="0.0"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="m" valueReference="3" causality="parameter" variability="fixed" description="mass">
      <Real unit="kg" start="1.0"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="c" valueReference="4" causality="parameter" variability="tunable" description="damping coefficient">
      <Real unit="N.s/m" start="0.5"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="k" valueReference="5" causality="parameter" variability="tunable" description="spring stiffness">
      <Real unit="N/m" start="2.0"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="sigma" valueReference="6" causality="parameter" variability="tunable" description="noise intensity on the velocity">
      <Real unit="m/s1.5" start="0.0"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="x0" valueReference="7" causality="parameter" variability="fixed" description="initial position">
      <Real unit="m" start="0.0"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="v0" valueReference="8" causality="parameter" variability="fixed" description="initial velocity">
      <Real unit="m/s" start="0.0"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="dt" valueReference="9" causality="parameter" variability="fixed" description="internal fixed integration step">
      <Real unit="s" start="1e-3"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="seed" valueReference="10" causality="parameter" variability="fixed" description="noise seed (counter-based generator key)">
      <Integer start="0"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="der(x)" valueReference="100000" causality="local" variability="continuous" initial="calculated" description="derivative of x (Model Exchange)">
      <Real unit="m/s" derivative="1"/></ScalarVariable>
    <!-- index 13 --><ScalarVariable name="der(v)" valueReference="100001" causality="local" variability="continuous" initial="calculated" description="derivative of v (Model Exchange)">
      <Real unit="m/s2" derivative="2"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="12"/>
      <Unknown index="13"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="1" dependencies="8"/>
      <Unknown index="2" dependencies="9"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
