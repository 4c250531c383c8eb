<?xml version="1.0" encoding="UTF-8"?>
<!-- An FMI 1.0 Co-Simulation model description, for the test that FMI 1.0 is refused. -->
<fmiModelDescription
  fmiVersion="1.0"
  modelName="gain"
  modelIdentifier="gain"
  guid="{a6f9c1d2-5b3e-4c7a-9e21-0d4b8f3a6c01}"
  generationTool="shipland tests/fmu/build.py"
  numberOfContinuousStates="0"
  numberOfEventIndicators="0">
  <UnitDefinitions>
    <BaseUnit unit="m"/>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="1.0"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" causality="input">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="3" variability="parameter">
      <Real start="2.0"/>
    </ScalarVariable>
  </ModelVariables>
  <Implementation>
    <CoSimulation_StandAlone>
      <Capabilities canHandleVariableCommunicationStepSize="true"/>
    </CoSimulation_StandAlone>
  </Implementation>
</fmiModelDescription>
