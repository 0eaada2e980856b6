<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="MassSpringDamper3"
  instantiationToken="{a3f0c2e1-7d4b-4c59-8e1f-5b2d9c6a4e70}"
  description="FMI 3.0 twin of MassSpringDamper: dx = v dt, dv = (F - c v - k x)/m dt + sigma dW"
  generationTool="cosim"
  variableNamingConvention="structured">

  <ModelExchange
    modelIdentifier="MassSpringDamper3"
    needsCompletedIntegratorStep="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"/>

  <CoSimulation
    modelIdentifier="MassSpringDamper3"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    fixedInternalStepSize="1e-3"/>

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
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous" description="simulation time"/>
    <Float64 name="x" valueReference="0" causality="output" variability="continuous" initial="calculated" unit="m" description="position"/>
    <Float64 name="v" valueReference="1" causality="output" variability="continuous" initial="calculated" unit="m/s" description="velocity"/>
    <Float64 name="F" valueReference="2" causality="input" variability="continuous" unit="N" start="0.0" description="applied force"/>
    <Float64 name="m" valueReference="3" causality="parameter" variability="fixed" unit="kg" start="1.0" description="mass"/>
    <Float64 name="c" valueReference="4" causality="parameter" variability="tunable" unit="N.s/m" start="0.5" description="damping coefficient"/>
    <Float64 name="k" valueReference="5" causality="parameter" variability="tunable" unit="N/m" start="2.0" description="spring stiffness"/>
    <Float64 name="sigma" valueReference="6" causality="parameter" variability="tunable" unit="m/s1.5" start="0.0" description="noise intensity on the velocity"/>
    <Float64 name="x0" valueReference="7" causality="parameter" variability="fixed" unit="m" start="0.0" description="initial position"/>
    <Float64 name="v0" valueReference="8" causality="parameter" variability="fixed" unit="m/s" start="0.0" description="initial velocity"/>
    <Float64 name="dt" valueReference="9" causality="parameter" variability="fixed" unit="s" start="1e-3" description="internal fixed integration step"/>
    <Int32 name="seed" valueReference="10" causality="parameter" variability="fixed" start="0" description="noise seed (counter-based generator key)"/>
    <Float64 name="der(x)" valueReference="100000" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="0" description="derivative of x (Model Exchange)"/>
    <Float64 name="der(v)" valueReference="100001" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="1" description="derivative of v (Model Exchange)"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
    <Output valueReference="1" dependencies=""/>
    <ContinuousStateDerivative valueReference="100000"/>
    <ContinuousStateDerivative valueReference="100001"/>
    <InitialUnknown valueReference="0" dependencies="7"/>
    <InitialUnknown valueReference="1" dependencies="8"/>
    <InitialUnknown valueReference="100000"/>
    <InitialUnknown valueReference="100001"/>
  </ModelStructure>
</fmiModelDescription>
