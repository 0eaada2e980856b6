<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Hanger"
  guid="{5e1b9a44-2c6d-4f0a-8d3e-b7c2a9e41f05}"
  description="Test-only mass-spring-damper whose doStep never returns once t >= t_hang, and whose x is NaN from t >= nan_at"
  generationTool="cosim"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="Hanger"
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
    <!-- index 7 --><ScalarVariable name="t_hang" valueReference="6" causality="parameter" variability="fixed" description="time from which doStep spins forever">
      <Real unit="s" start="1e300"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="dt" valueReference="7" causality="parameter" variability="fixed" description="internal fixed integration step">
      <Real unit="s" start="1e-3"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="nan_at" valueReference="8" causality="parameter" variability="fixed" description="time from which the output x is NaN">
      <Real unit="s" start="1e300"/></ScalarVariable>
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
