<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="ModeCounter3"
  instantiationToken="{5d7e2b90-3c4f-4a1e-9b6d-8f0a2c4e6b13}"
  description="FMI 3.0 twin of ModeCounter (Model Exchange and Co-Simulation): Int32, Boolean and String variables"
  generationTool="cosim"
  variableNamingConvention="structured">

  <ModelExchange
    modelIdentifier="ModeCounter3"
    needsCompletedIntegratorStep="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"/>

  <CoSimulation
    modelIdentifier="ModeCounter3"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    fixedInternalStepSize="1e-3"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="3.0" stepSize="1e-2"/>

  <ModelVariables>
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous" description="simulation time"/>
    <Float64 name="level" valueReference="0" causality="output" variability="continuous" initial="calculated" unit="1" description="fill level"/>
    <Float64 name="rate" valueReference="1" causality="parameter" variability="fixed" unit="1/s" start="0.7" description="fill rate while enabled"/>
    <Float64 name="capacity" valueReference="2" causality="parameter" variability="fixed" unit="1" start="0.3" min="1e-9" description="level at which the counter counts"/>
    <Float64 name="dt" valueReference="3" causality="parameter" variability="fixed" unit="s" start="1e-3" description="internal fixed integration step"/>
    <Int32 name="count" valueReference="4" causality="output" variability="discrete" initial="calculated" description="counter"/>
    <Int32 name="total" valueReference="5" causality="output" variability="discrete" initial="calculated" description="count + offset"/>
    <Int32 name="increment" valueReference="6" causality="parameter" variability="fixed" start="1" min="0" max="1000" description="counter step"/>
    <Int32 name="offset" valueReference="7" causality="input" variability="discrete" start="0" description="added to count in total"/>
    <Int32 name="mode" valueReference="8" causality="parameter" variability="fixed" start="1" min="1" max="2" description="counting direction: 1 up, 2 down"/>
    <Boolean name="enable" valueReference="9" causality="input" variability="discrete" start="true" description="the level rises only while true"/>
    <Boolean name="odd" valueReference="10" causality="output" variability="discrete" initial="calculated" description="count is odd"/>
    <String name="label" valueReference="11" causality="parameter" variability="fixed" description="free text, read back unchanged">
      <Start value="counter"/>
    </String>
    <Float64 name="der(level)" valueReference="100000" causality="local" variability="continuous" initial="calculated" unit="1/s" derivative="0" description="derivative of level (Model Exchange)"/>
    <Float64 name="indicator" valueReference="200000" causality="local" variability="continuous" initial="calculated" unit="1" description="event indicator: capacity - level (Model Exchange)"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies="7"/>
    <Output valueReference="10" dependencies=""/>
    <ContinuousStateDerivative valueReference="100000"/>
    <InitialUnknown valueReference="0" dependencies=""/>
    <InitialUnknown valueReference="4" dependencies=""/>
    <InitialUnknown valueReference="5" dependencies="7"/>
    <InitialUnknown valueReference="10" dependencies=""/>
    <InitialUnknown valueReference="100000"/>
    <EventIndicator valueReference="200000"/>
  </ModelStructure>
</fmiModelDescription>
