<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="CartPendulum"
  guid="{3f9a2c71-8d4e-4b6a-a1c5-7e20d94b5f18}"
  description="Vehicle with an inverted pendulum hinged at its centre (paper 001): M(q) qdd + C(q, qd) qd + G(q) + tau(t) = u, q = [x, theta], u = [F, tau]"
  generationTool="cosim"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="CartPendulum"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <ModelExchange
    modelIdentifier="CartPendulum"
    completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
  </UnitDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="1e-3"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="q[1]" valueReference="0" causality="output" variability="continuous" initial="calculated" description="cart position x">
      <Real unit="m"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="q[2]" valueReference="1" causality="output" variability="continuous" initial="calculated" description="pendulum angle theta from the horizontal (pi/2 = upright)">
      <Real unit="rad"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="qd[1]" valueReference="2" causality="output" variability="continuous" initial="calculated" description="cart velocity">
      <Real unit="m/s"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="qd[2]" valueReference="3" causality="output" variability="continuous" initial="calculated" description="pendulum angular velocity">
      <Real unit="rad/s"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="u[1]" valueReference="4" causality="input" variability="continuous" description="force on the cart F">
      <Real unit="N" start="0.0"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="u[2]" valueReference="5" causality="input" variability="continuous" description="torque on the pendulum tau">
      <Real unit="N.m" start="0.0"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="tau_d[1]" valueReference="6" causality="output" variability="continuous" initial="calculated" description="disturbance applied to the cart">
      <Real unit="N"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="tau_d[2]" valueReference="7" causality="output" variability="continuous" initial="calculated" description="disturbance applied to the pendulum">
      <Real unit="N.m"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="M" valueReference="8" causality="parameter" variability="fixed" description="cart mass">
      <Real unit="kg" start="10.0"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="m" valueReference="9" causality="parameter" variability="fixed" description="pendulum mass">
      <Real unit="kg" start="1.0"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="l" valueReference="10" causality="parameter" variability="fixed" description="pendulum length (hinge to point mass)">
      <Real unit="m" start="1.0"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="g" valueReference="11" causality="parameter" variability="fixed" description="gravitational acceleration">
      <Real unit="m/s2" start="10.0"/></ScalarVariable>
    <!-- index 13 --><ScalarVariable name="x0" valueReference="12" causality="parameter" variability="fixed" description="initial cart position">
      <Real unit="m" start="0.5"/></ScalarVariable>
    <!-- index 14 --><ScalarVariable name="theta0" valueReference="13" causality="parameter" variability="fixed" description="initial pendulum angle">
      <Real unit="rad" start="1.0"/></ScalarVariable>
    <!-- index 15 --><ScalarVariable name="xdot0" valueReference="14" causality="parameter" variability="fixed" description="initial cart velocity">
      <Real unit="m/s" start="0.0"/></ScalarVariable>
    <!-- index 16 --><ScalarVariable name="thetadot0" valueReference="15" causality="parameter" variability="fixed" description="initial pendulum angular velocity">
      <Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- index 17 --><ScalarVariable name="dist_amplitude_x" valueReference="16" causality="parameter" variability="tunable" description="disturbance amplitude on the cart">
      <Real unit="N" start="0.0"/></ScalarVariable>
    <!-- index 18 --><ScalarVariable name="dist_amplitude_theta" valueReference="17" causality="parameter" variability="tunable" description="disturbance amplitude on the pendulum">
      <Real unit="N.m" start="0.0"/></ScalarVariable>
    <!-- index 19 --><ScalarVariable name="dist_omega" valueReference="18" causality="parameter" variability="tunable" description="disturbance angular frequency (sinusoid)">
      <Real unit="rad/s" start="1.0"/></ScalarVariable>
    <!-- index 20 --><ScalarVariable name="dist_time" valueReference="19" causality="parameter" variability="tunable" description="disturbance onset time">
      <Real unit="s" start="0.0"/></ScalarVariable>
    <!-- index 21 --><ScalarVariable name="dt" valueReference="20" causality="parameter" variability="fixed" description="internal fixed integration step (RK4)">
      <Real unit="s" start="1e-3"/></ScalarVariable>
    <!-- index 22 --><ScalarVariable name="model" valueReference="21" causality="parameter" variability="fixed" description="0: Lagrangian-consistent matrices (M12 = -m l sin th, C12 = -m l thd cos th); 1: literal printed matrices (M12 = m l sin th, C12 = m l thd sin th)">
      <Integer start="0"/></ScalarVariable>
    <!-- index 23 --><ScalarVariable name="disturbance" valueReference="22" causality="parameter" variability="tunable" description="disturbance tau(t): 0 off, 1 sinusoid A sin(w t), 2 step A, from dist_time on">
      <Integer start="0"/></ScalarVariable>
    <!-- index 24 --><ScalarVariable name="seed" valueReference="23" causality="parameter" variability="fixed" description="unused (deterministic plant); kept for the shared runtime">
      <Integer start="0"/></ScalarVariable>
    <!-- index 25 --><ScalarVariable name="der(q[1])" valueReference="100000" causality="local" variability="continuous" initial="calculated" description="derivative of q[1] (Model Exchange)">
      <Real unit="m/s" derivative="1"/></ScalarVariable>
    <!-- index 26 --><ScalarVariable name="der(q[2])" valueReference="100001" causality="local" variability="continuous" initial="calculated" description="derivative of q[2] (Model Exchange)">
      <Real unit="rad/s" derivative="2"/></ScalarVariable>
    <!-- index 27 --><ScalarVariable name="der(qd[1])" valueReference="100002" causality="local" variability="continuous" initial="calculated" description="derivative of qd[1] (Model Exchange)">
      <Real unit="m/s2" derivative="3"/></ScalarVariable>
    <!-- index 28 --><ScalarVariable name="der(qd[2])" valueReference="100003" causality="local" variability="continuous" initial="calculated" description="derivative of qd[2] (Model Exchange)">
      <Real unit="rad/s2" derivative="4"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="1" dependencies="13"/>
      <Unknown index="2" dependencies="14"/>
      <Unknown index="3" dependencies="15"/>
      <Unknown index="4" dependencies="16"/>
      <Unknown index="7" dependencies="17 19 20 23"/>
      <Unknown index="8" dependencies="18 19 20 23"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
