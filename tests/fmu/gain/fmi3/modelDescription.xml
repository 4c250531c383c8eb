<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="gain"
  instantiationToken="{a6f9c1d2-5b3e-4c7a-9e21-0d4b8f3a6c03}"
  description="y = k*u; after doStep(t, h), y is k times the u set before that step"
  generationTool="shipland tests/fmu/build.py"
  variableNamingConvention="structured">

  <CoSimulation
    modelIdentifier="gain"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    hasEventMode="false"/>

  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Information: the instance was created"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi3Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi3Discard"/>
    <Category name="logStatusError" description="Messages of calls that return fmi3Error"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.01"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"
             description="simulation time"/>
    <Float64 name="u" valueReference="1" causality="input" variability="continuous" unit="m"
             start="0.0" description="the input"/>
    <Float64 name="y" valueReference="2" causality="output" variability="continuous" unit="m"
             initial="calculated" description="k times the u of the last step"/>
    <Float64 name="k" valueReference="3" causality="parameter" variability="fixed" initial="exact"
             start="2.0" description="the gain"/>
  </ModelVariables>

  <ModelStructure>
    <!-- no direct feedthrough: y changes only in doStep -->
    <Output valueReference="2" dependencies=""/>
    <InitialUnknown valueReference="2" dependencies="1 3"/>
  </ModelStructure>

</fmiModelDescription>
