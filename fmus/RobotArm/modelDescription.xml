<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="RobotArm"
  guid="{e65266fe-1764-4441-a1f2-eb0a80734982}"
  description="Paper 002 Example 2, single-link arm: J x1'' = -D x1' - M g0 L sin(x1) + (u - u_f)"
  generationTool="cosim"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="RobotArm"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <ModelExchange
    modelIdentifier="RobotArm"
    completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
  </UnitDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="1e-3"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="x[1]" valueReference="0" causality="output" variability="continuous" initial="calculated" description="arm angle theta">
      <Real unit="rad"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="x[2]" valueReference="1" causality="output" variability="continuous" initial="calculated" description="angular velocity">
      <Real unit="rad/s"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="u" valueReference="2" causality="input" variability="continuous" description="applied torque">
      <Real unit="N.m" start="0.0"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="u_f" valueReference="3" causality="input" variability="continuous" description="additive actuator fault (u - u_f enters the plant)">
      <Real unit="N.m" start="0.0"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="D" valueReference="4" causality="parameter" variability="fixed" description="viscous friction">
      <Real unit="N.m.s/rad" start="2.0"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="M" valueReference="5" causality="parameter" variability="fixed" description="payload mass">
      <Real unit="kg" start="10.0"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="J" valueReference="6" causality="parameter" variability="fixed" description="moment of inertia (the paper's g)">
      <Real unit="kg.m2" start="10.0"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="g0" valueReference="7" causality="parameter" variability="fixed" description="gravitational acceleration">
      <Real unit="m/s2" start="9.81"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="L" valueReference="8" causality="parameter" variability="fixed" description="arm length">
      <Real unit="m" start="0.5"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="x0[1]" valueReference="9" causality="parameter" variability="fixed" description="initial angle">
      <Real unit="rad" start="0.52"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="x0[2]" valueReference="10" causality="parameter" variability="fixed" description="initial angular velocity">
      <Real unit="rad/s" start="-0.28"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="dt" valueReference="11" causality="parameter" variability="fixed" description="internal fixed integration step">
      <Real unit="s" start="1e-3"/></ScalarVariable>
    <!-- index 13 --><ScalarVariable name="seed" valueReference="12" causality="parameter" variability="fixed" description="unused (deterministic plant)">
      <Integer start="0"/></ScalarVariable>
    <!-- index 14 --><ScalarVariable name="der(x[1])" valueReference="100000" causality="local" variability="continuous" initial="calculated" description="derivative of x[1] (Model Exchange)">
      <Real unit="rad/s" derivative="1"/></ScalarVariable>
    <!-- index 15 --><ScalarVariable name="der(x[2])" valueReference="100001" causality="local" variability="continuous" initial="calculated" description="derivative of x[2] (Model Exchange)">
      <Real unit="rad/s2" derivative="2"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="14"/>
      <Unknown index="15"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="1" dependencies="10"/>
      <Unknown index="2" dependencies="11"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
