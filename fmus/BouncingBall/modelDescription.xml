<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="BouncingBall"
  guid="{3e9b7a52-1c4d-4f0e-8b6a-9d2c5e7f1a08}"
  description="Bouncing ball with state events: dh/dt = v, dv/dt = -g; at h = 0, v := -e v (rests below v_min)"
  generationTool="cosim"
  variableNamingConvention="structured"
  numberOfEventIndicators="1">

  <ModelExchange
    modelIdentifier="BouncingBall"
    completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <CoSimulation
    modelIdentifier="BouncingBall"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="3.0" stepSize="1e-2"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="h" valueReference="0" causality="output" variability="continuous" initial="calculated" description="height">
      <Real unit="m"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="v" valueReference="1" causality="output" variability="continuous" initial="calculated" description="vertical velocity">
      <Real unit="m/s"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="t_bounce" valueReference="2" causality="output" variability="discrete" initial="calculated" description="time of the last bounce (0 before the first)">
      <Real unit="s"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="h0" valueReference="3" causality="parameter" variability="fixed" description="initial height">
      <Real unit="m" start="1.0"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="g" valueReference="4" causality="parameter" variability="fixed" description="gravity">
      <Real unit="m/s2" start="9.81"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="e" valueReference="5" causality="parameter" variability="tunable" description="coefficient of restitution">
      <Real unit="1" start="0.8" min="0.0" max="1.0"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="v_min" valueReference="6" causality="parameter" variability="fixed" description="rebound speed below which the ball rests">
      <Real unit="m/s" start="0.1"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="dt" valueReference="7" causality="parameter" variability="fixed" description="internal fixed integration step (Co-Simulation)">
      <Real unit="s" start="1e-3"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="bounces" valueReference="8" causality="output" variability="discrete" initial="calculated" description="number of bounces so far">
      <Integer/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="resting" valueReference="9" causality="output" variability="discrete" initial="calculated" description="the ball lies on the ground">
      <Boolean/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="der(h)" valueReference="100000" causality="local" variability="continuous" initial="calculated" description="derivative of h">
      <Real unit="m/s" derivative="1"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="der(v)" valueReference="100001" causality="local" variability="continuous" initial="calculated" description="derivative of v">
      <Real unit="m/s2" derivative="2"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="1" dependencies="4"/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
