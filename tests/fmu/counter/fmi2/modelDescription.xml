<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="counter"
  guid="{c0a47e19-2d6b-4f85-b3c1-7e9d2a5f8b02}"
  description="sums gain*x*h over its steps; counts the steps, the steps with flag set and n_in; warns, discards or fails at the steps asked"
  generationTool="shipland tests/fmu/build.py"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="counter"
    canHandleVariableCommunicationStepSize="true"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>

  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusOK" description="Information: the instance was created"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.01"/>

  <!-- Each variable's index (its place in this list, from 1) is its value reference. -->
  <ModelVariables>
    <ScalarVariable name="x" valueReference="1" causality="input" variability="continuous"
                    description="what is summed, times gain and the step size">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="n_in" valueReference="2" causality="input" variability="discrete"
                    description="added to n_total at each step">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="flag" valueReference="3" causality="input" variability="discrete"
                    description="a step taken with flag true counts in flag_count">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="gain" valueReference="4" causality="parameter" variability="tunable"
                    initial="exact" description="rate at which x is summed">
      <Real unit="1/s" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="offset_m" valueReference="5" causality="parameter" variability="fixed"
                    initial="exact" description="the value of sum before the first step">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="label" valueReference="6" causality="parameter" variability="fixed"
                    initial="exact" description="a name, at most 63 bytes">
      <String start="counter"/>
    </ScalarVariable>
    <ScalarVariable name="warn_at_step" valueReference="7" causality="parameter" variability="tunable"
                    initial="exact" description="this step (from 1) returns fmi2Warning; -1 for none">
      <Integer start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="fail_at_step" valueReference="8" causality="parameter" variability="tunable"
                    initial="exact" description="this step (from 1) returns fmi2Error; -1 for none">
      <Integer start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="discard_at_step" valueReference="9" causality="parameter" variability="tunable"
                    initial="exact" description="this step (from 1) returns fmi2Discard; -1 for none">
      <Integer start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="sum" valueReference="10" causality="output" variability="continuous"
                    initial="calculated" description="offset_m plus the sum of gain*x*h over the steps">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="steps" valueReference="11" causality="output" variability="discrete"
                    initial="calculated" description="the steps taken">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="flag_count" valueReference="12" causality="output" variability="discrete"
                    initial="calculated" description="the steps taken with flag true">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="n_total" valueReference="13" causality="output" variability="discrete"
                    initial="calculated" description="the sum of n_in over the steps">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="v[1]" valueReference="14" causality="output" variability="continuous"
                    initial="calculated" description="sum">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v[2]" valueReference="15" causality="output" variability="continuous"
                    initial="calculated" description="2 sum">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v[3]" valueReference="16" causality="output" variability="continuous"
                    initial="calculated" description="3 sum">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <!-- no direct feedthrough: the outputs change only in doStep -->
    <Outputs>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10" dependencies="5"/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies="5"/>
      <Unknown index="15" dependencies="5"/>
      <Unknown index="16" dependencies="5"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
