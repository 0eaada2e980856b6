<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="LagWithStop"
  guid="{8d41f2c7-6a3e-4b9d-a1f5-0e7c3b2d9a64}"
  description="First-order lag dy/dt = (u - y)/tau that asks the importer to end the simulation at t_stop"
  generationTool="cosim"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange
    modelIdentifier="LagWithStop"
    completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <CoSimulation
    modelIdentifier="LagWithStop"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="3.0" stepSize="1e-2"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="y" valueReference="0" causality="output" variability="continuous" initial="calculated" description="lag output">
      <Real unit="1"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="u" valueReference="1" causality="input" variability="continuous" description="input">
      <Real unit="1" start="1.0"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="tau" valueReference="2" causality="parameter" variability="fixed" description="time constant">
      <Real unit="s" start="0.5" min="0.0"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="y0" valueReference="3" causality="parameter" variability="fixed" description="initial output">
      <Real unit="1" start="0.0"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="t_stop" valueReference="4" causality="parameter" variability="fixed" description="time at which the plant asks to end the simulation">
      <Real unit="s" start="1.5"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="dt" valueReference="5" causality="parameter" variability="fixed" description="internal fixed integration step (Co-Simulation)">
      <Real unit="s" start="1e-3"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="der(y)" valueReference="100000" causality="local" variability="continuous" initial="calculated" description="derivative of y">
      <Real unit="1/s" derivative="1"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="7"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="1" dependencies="4"/>
      <Unknown index="7"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
