<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="ArrayLag3"
  instantiationToken="{0b6f3e52-81c4-4d27-a9e5-37c1d2f8a640}"
  description="Three first-order lags dy/dt = (u - y)/T with FMI 3.0 array variables u[3], y[3]"
  generationTool="cosim"
  variableNamingConvention="structured">

  <CoSimulation
    modelIdentifier="ArrayLag3"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    fixedInternalStepSize="1e-3"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <DefaultExperiment startTime="0.0" stopTime="2.0" stepSize="1e-2"/>

  <ModelVariables>
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous" description="simulation time"/>
    <Float64 name="y" valueReference="0" causality="output" variability="continuous" initial="calculated" unit="1" description="lag outputs">
      <Dimension valueReference="12"/>
    </Float64>
    <Float64 name="u" valueReference="3" causality="input" variability="continuous" unit="1" start="0 0 0" description="lag inputs">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="ysum" valueReference="6" causality="output" variability="continuous" initial="calculated" unit="1" description="y[0] + y[1] + y[2]"/>
    <Float64 name="T" valueReference="7" causality="parameter" variability="fixed" unit="s" start="0.5" min="1e-9" description="time constant"/>
    <Float64 name="dt" valueReference="8" causality="parameter" variability="fixed" unit="s" start="1e-3" description="internal fixed integration step"/>
    <Int32 name="above" valueReference="9" causality="output" variability="discrete" initial="calculated" description="y[k] above 0.5 (1) or not (0)">
      <Dimension start="3"/>
    </Int32>
    <UInt64 name="n" valueReference="12" causality="structuralParameter" variability="fixed" start="3" min="3" max="3" description="number of lags"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <InitialUnknown valueReference="0" dependencies=""/>
    <InitialUnknown valueReference="6" dependencies=""/>
    <InitialUnknown valueReference="9" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
