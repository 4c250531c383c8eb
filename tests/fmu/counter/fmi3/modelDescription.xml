<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="counter"
  instantiationToken="{c0a47e19-2d6b-4f85-b3c1-7e9d2a5f8b03}"
  description="sums gain*x*h over its steps; counts the steps, the steps with flag set and n_in; warns, discards or fails at the steps asked"
  generationTool="shipland tests/fmu/build.py"
  variableNamingConvention="structured">

  <CoSimulation
    modelIdentifier="counter"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    hasEventMode="false"/>

  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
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
    <Float64 name="x" valueReference="1" causality="input" variability="continuous" unit="m"
             start="0.0" description="what is summed, times gain and the step size"/>
    <Int32 name="n_in" valueReference="2" causality="input" variability="discrete" start="0"
           description="added to n_total at each step"/>
    <Boolean name="flag" valueReference="3" causality="input" variability="discrete" start="false"
             description="a step taken with flag true counts in flag_count"/>
    <Float64 name="gain" valueReference="4" causality="parameter" variability="tunable"
             initial="exact" unit="1/s" start="1.0" description="rate at which x is summed"/>
    <Float64 name="offset_m" valueReference="5" causality="parameter" variability="fixed"
             initial="exact" unit="m" start="0.0" description="the value of sum before the first step"/>
    <String name="label" valueReference="6" causality="parameter" variability="fixed" initial="exact"
            description="a name, at most 63 bytes">
      <Start value="counter"/>
    </String>
    <Int32 name="warn_at_step" valueReference="7" causality="parameter" variability="tunable"
           initial="exact" start="-1" description="this step (from 1) returns fmi3Warning; -1 for none"/>
    <Int32 name="fail_at_step" valueReference="8" causality="parameter" variability="tunable"
           initial="exact" start="-1" description="this step (from 1) returns fmi3Error; -1 for none"/>
    <Int32 name="discard_at_step" valueReference="9" causality="parameter" variability="tunable"
           initial="exact" start="-1" description="this step (from 1) returns fmi3Discard; -1 for none"/>
    <Float64 name="sum" valueReference="10" causality="output" variability="continuous" unit="m"
             initial="calculated" description="offset_m plus the sum of gain*x*h over the steps"/>
    <Int32 name="steps" valueReference="11" causality="output" variability="discrete"
           initial="calculated" description="the steps taken"/>
    <Int32 name="flag_count" valueReference="12" causality="output" variability="discrete"
           initial="calculated" description="the steps taken with flag true"/>
    <Int32 name="n_total" valueReference="13" causality="output" variability="discrete"
           initial="calculated" description="the sum of n_in over the steps"/>
    <Float64 name="v" valueReference="14" causality="output" variability="continuous" unit="m"
             initial="calculated" description="[sum, 2 sum, 3 sum]">
      <Dimension start="3"/>
    </Float64>
  </ModelVariables>

  <ModelStructure>
    <!-- no direct feedthrough: the outputs change only in doStep -->
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <Output valueReference="14" dependencies=""/>
    <InitialUnknown valueReference="10" dependencies="5"/>
    <InitialUnknown valueReference="11" dependencies=""/>
    <InitialUnknown valueReference="12" dependencies=""/>
    <InitialUnknown valueReference="13" dependencies=""/>
    <InitialUnknown valueReference="14" dependencies="5"/>
  </ModelStructure>

</fmiModelDescription>
