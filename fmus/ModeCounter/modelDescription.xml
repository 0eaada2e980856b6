<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="ModeCounter"
  guid="{c52e8f14-9b7a-4d3c-8e61-2a4f0d9b7c35}"
  description="A level rising at rate while enable is true; each time it reaches capacity it restarts and count steps up or down (mode); every FMI 2.0 variable type"
  generationTool="cosim"
  variableNamingConvention="structured"
  numberOfEventIndicators="1">

  <ModelExchange
    modelIdentifier="ModeCounter"
    completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <CoSimulation
    modelIdentifier="ModeCounter"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="CountDirection">
      <Enumeration>
        <Item name="up" value="1" description="count += increment"/>
        <Item name="down" value="2" description="count -= increment"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="3.0" stepSize="1e-2"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="level" valueReference="0" causality="output" variability="continuous" initial="calculated" description="fill level">
      <Real unit="1"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="rate" valueReference="1" causality="parameter" variability="fixed" description="fill rate while enabled">
      <Real unit="1/s" start="0.7"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="capacity" valueReference="2" causality="parameter" variability="fixed" description="level at which the counter counts">
      <Real unit="1" start="0.3" min="1e-9"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="dt" valueReference="3" causality="parameter" variability="fixed" description="internal fixed integration step (Co-Simulation)">
      <Real unit="s" start="1e-3"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="count" valueReference="4" causality="output" variability="discrete" initial="calculated" description="counter">
      <Integer/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="total" valueReference="5" causality="output" variability="discrete" initial="calculated" description="count + offset">
      <Integer/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="increment" valueReference="6" causality="parameter" variability="fixed" description="counter step">
      <Integer start="1" min="0" max="1000"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="offset" valueReference="7" causality="input" variability="discrete" description="added to count in total">
      <Integer start="0"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="mode" valueReference="8" causality="parameter" variability="fixed" description="counting direction">
      <Enumeration declaredType="CountDirection" start="1"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="enable" valueReference="9" causality="input" variability="discrete" description="the level rises only while true">
      <Boolean start="true"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="odd" valueReference="10" causality="output" variability="discrete" initial="calculated" description="count is odd">
      <Boolean/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="label" valueReference="11" causality="parameter" variability="fixed" description="free text, read back unchanged">
      <String start="counter"/></ScalarVariable>
    <!-- index 13 --><ScalarVariable name="der(level)" valueReference="100000" causality="local" variability="continuous" initial="calculated" description="derivative of level">
      <Real unit="1/s" derivative="1"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies="8"/>
      <Unknown index="11" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="13"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="1" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies="8"/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="13"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
