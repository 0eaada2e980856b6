<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Crasher"
  guid="{a3f0c2d1-7b44-4c1e-9e0b-5d2c8f1a6e90}"
  description="Test-only mass-spring-damper that crashes its process (SIGSEGV or SIGABRT) at t >= crash_at"
  generationTool="cosim"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="Crasher"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="1e-3"/>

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
    <!-- index 7 --><ScalarVariable name="crash_at" valueReference="6" causality="parameter" variability="fixed" description="time at which the plant crashes its process">
      <Real unit="s" start="1e300"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="dt" valueReference="7" causality="parameter" variability="fixed" description="internal fixed integration step">
      <Real unit="s" start="1e-3"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="mode" valueReference="8" causality="parameter" variability="fixed" description="0: SIGSEGV, 1: SIGABRT">
      <Integer start="0"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
