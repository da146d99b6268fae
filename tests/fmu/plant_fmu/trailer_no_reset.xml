<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="rigdrive_trailer_no_reset" guid="{7b3f2a9e-rigdrive-test-plant}"
    generationTool="rigdrive tests" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="rigdrive_trailer_no_reset" canHandleVariableCommunicationStepSize="false"/>
  <UnitDefinitions><Unit name="m"/><Unit name="m/s^2"/></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Acceleration"><Real quantity="Acceleration" unit="m/s^2"/></SimpleType></TypeDefinitions>
  <DefaultExperiment startTime="0" stepSize="0.0048828125"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="ACT_L" valueReference="0" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 2 --><ScalarVariable name="ACT_R" valueReference="1" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 3 --><ScalarVariable name="SPINDLE_L_AZ" valueReference="100" causality="output" variability="continuous">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 4 --><ScalarVariable name="SPINDLE_R_AZ" valueReference="101" causality="output" variability="continuous">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 5 --><ScalarVariable name="sample_rate_hz" valueReference="200" causality="parameter" variability="fixed">
      <Real unit="Hz" start="204.8"/>
    </ScalarVariable>
    <!-- 6 --><ScalarVariable name="substeps" valueReference="201" causality="parameter" variability="fixed">
      <Real start="10"/>
    </ScalarVariable>
    <!-- 7 --><ScalarVariable name="body_mass" valueReference="202" causality="parameter" variability="fixed">
      <Real unit="kg" start="600"/>
    </ScalarVariable>
    <!-- 8 --><ScalarVariable name="time" valueReference="300" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3"/>
      <Unknown index="4"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
