<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="StochasticMassSpringDamper"
  guid="{3e9d4a70-1c2b-4e8f-a6d5-0b9c8f7e6a43}"
  description="Example 2 of paper 000: dx1 = h1(t) x2 dt, dx2 = [h2(t) u(v) - (k x1 + c x2)]/m dt + g_a x1 x2 dW, actuator u(v)"
  generationTool="cosim"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="StochasticMassSpringDamper"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="20.0" stepSize="1e-3"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="x[1]" valueReference="0" causality="output" variability="continuous" initial="calculated" description="state x1 = y (plant output)">
      <Real unit="m"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="x[2]" valueReference="1" causality="output" variability="continuous" initial="calculated" description="state x2">
      <Real unit="m/s"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="u" valueReference="2" causality="output" variability="continuous" initial="calculated" description="actuator output u(v) applied over the last step">
      <Real unit="N"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="v_applied" valueReference="3" causality="output" variability="continuous" initial="calculated" description="actuator input v applied over the last step">
      <Real unit="N"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="v" valueReference="4" causality="input" variability="continuous" description="control input v (before the actuator nonlinearity)">
      <Real unit="N" start="0.0"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="h1_off" valueReference="5" causality="parameter" variability="tunable" description="control direction h1(t) = h1_off + h1_amp sin(h1_freq t + h1_phase): offset">
      <Real start="-2.0"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="h1_amp" valueReference="6" causality="parameter" variability="tunable" description="h1: amplitude">
      <Real start="0.5"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="h1_freq" valueReference="7" causality="parameter" variability="tunable" description="h1: angular frequency">
      <Real unit="rad/s" start="5.0"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="h1_phase" valueReference="8" causality="parameter" variability="tunable" description="h1: phase">
      <Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="h2_off" valueReference="9" causality="parameter" variability="tunable" description="control direction h2(t) = h2_off + h2_amp sin(h2_freq t + h2_phase): offset">
      <Real start="-2.0"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="h2_amp" valueReference="10" causality="parameter" variability="tunable" description="h2: amplitude">
      <Real start="0.1"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="h2_freq" valueReference="11" causality="parameter" variability="tunable" description="h2: angular frequency">
      <Real unit="rad/s" start="3.0"/></ScalarVariable>
    <!-- index 13 --><ScalarVariable name="h2_phase" valueReference="12" causality="parameter" variability="tunable" description="h2: phase">
      <Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- index 14 --><ScalarVariable name="m" valueReference="13" causality="parameter" variability="tunable" description="mass">
      <Real unit="kg" start="2.0"/></ScalarVariable>
    <!-- index 15 --><ScalarVariable name="k" valueReference="14" causality="parameter" variability="tunable" description="spring stiffness (PLACEHOLDER)">
      <Real unit="N/m" start="1.0"/></ScalarVariable>
    <!-- index 16 --><ScalarVariable name="c" valueReference="15" causality="parameter" variability="tunable" description="damping (PLACEHOLDER)">
      <Real unit="N.s/m" start="0.5"/></ScalarVariable>
    <!-- index 17 --><ScalarVariable name="g_a" valueReference="16" causality="parameter" variability="tunable" description="diffusion on x2: g = g_a x1 x2">
      <Real start="0.6"/></ScalarVariable>
    <!-- index 18 --><ScalarVariable name="noise" valueReference="17" causality="parameter" variability="tunable" description="scale of the diffusion term (0 = deterministic, RK4)">
      <Real start="1.0"/></ScalarVariable>
    <!-- index 19 --><ScalarVariable name="x1_0" valueReference="18" causality="parameter" variability="fixed" description="initial position (PLACEHOLDER)">
      <Real unit="m" start="0.2"/></ScalarVariable>
    <!-- index 20 --><ScalarVariable name="x2_0" valueReference="19" causality="parameter" variability="fixed" description="initial velocity">
      <Real unit="m/s" start="0.0"/></ScalarVariable>
    <!-- index 21 --><ScalarVariable name="sat_max" valueReference="20" causality="parameter" variability="tunable" description="saturation: |u| &lt;= sat_max">
      <Real unit="N" start="10.0"/></ScalarVariable>
    <!-- index 22 --><ScalarVariable name="dz_br" valueReference="21" causality="parameter" variability="tunable" description="dead-zone: right break point b_r">
      <Real start="0.5"/></ScalarVariable>
    <!-- index 23 --><ScalarVariable name="dz_bl" valueReference="22" causality="parameter" variability="tunable" description="dead-zone: left break point b_l (u = 0 for -b_l &lt; v &lt; b_r)">
      <Real start="0.5"/></ScalarVariable>
    <!-- index 24 --><ScalarVariable name="dz_mr0" valueReference="23" causality="parameter" variability="tunable" description="dead-zone: right slope m_r(v) = dz_mr0 + dz_mr1 sin(v)">
      <Real start="1.0"/></ScalarVariable>
    <!-- index 25 --><ScalarVariable name="dz_mr1" valueReference="24" causality="parameter" variability="tunable" description="dead-zone: right slope sine amplitude">
      <Real start="-0.3"/></ScalarVariable>
    <!-- index 26 --><ScalarVariable name="dz_ml0" valueReference="25" causality="parameter" variability="tunable" description="dead-zone: left slope m_l(v) = dz_ml0 + dz_ml1 cos(v)">
      <Real start="0.8"/></ScalarVariable>
    <!-- index 27 --><ScalarVariable name="dz_ml1" valueReference="26" causality="parameter" variability="tunable" description="dead-zone: left slope cosine amplitude">
      <Real start="-0.2"/></ScalarVariable>
    <!-- index 28 --><ScalarVariable name="bl_m" valueReference="27" causality="parameter" variability="tunable" description="backlash: slope m">
      <Real start="1.0"/></ScalarVariable>
    <!-- index 29 --><ScalarVariable name="bl_br" valueReference="28" causality="parameter" variability="tunable" description="backlash: right gap B_r (u = m (v - B_r) moving right)">
      <Real start="0.2"/></ScalarVariable>
    <!-- index 30 --><ScalarVariable name="bl_bl" valueReference="29" causality="parameter" variability="tunable" description="backlash: left gap B_l (u = m (v + B_l) moving left)">
      <Real start="0.2"/></ScalarVariable>
    <!-- index 31 --><ScalarVariable name="hy_a" valueReference="30" causality="parameter" variability="tunable" description="hysteresis (Su et al. 2000): du/dt = a |dv/dt| (c v - u) + B1 dv/dt, a">
      <Real start="1.0"/></ScalarVariable>
    <!-- index 32 --><ScalarVariable name="hy_c" valueReference="31" causality="parameter" variability="tunable" description="hysteresis: slope c (c &gt; B1)">
      <Real start="3.1635"/></ScalarVariable>
    <!-- index 33 --><ScalarVariable name="hy_b1" valueReference="32" causality="parameter" variability="tunable" description="hysteresis: B1">
      <Real start="0.345"/></ScalarVariable>
    <!-- index 34 --><ScalarVariable name="act_u" valueReference="33" causality="local" variability="discrete" initial="calculated" description="actuator memory: last output u (backlash, hysteresis)">
      <Real unit="N"/></ScalarVariable>
    <!-- index 35 --><ScalarVariable name="act_v" valueReference="34" causality="local" variability="discrete" initial="calculated" description="actuator memory: last input v (hysteresis)">
      <Real unit="N"/></ScalarVariable>
    <!-- index 36 --><ScalarVariable name="dt" valueReference="35" causality="parameter" variability="fixed" description="internal fixed integration step (Euler-Maruyama)">
      <Real unit="s" start="0.001"/></ScalarVariable>
    <!-- index 37 --><ScalarVariable name="seed" valueReference="36" causality="parameter" variability="fixed" description="noise seed (counter-based generator key)">
      <Integer start="0"/></ScalarVariable>
    <!-- index 38 --><ScalarVariable name="actuator" valueReference="37" causality="parameter" variability="fixed" description="actuator model: 0 none, 1 saturation, 2 dead-zone, 3 backlash, 4 hysteresis">
      <Integer start="2"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1" dependencies="19"/>
      <Unknown index="2" dependencies="20"/>
      <Unknown index="3" dependencies="5 21 22 23 24 25 26 27 28 29 30 31 32 33 38"/>
      <Unknown index="4" dependencies="5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
