<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="rigdrive_corners" guid="{7b3f2a9e-rigdrive-test-plant}"
    generationTool="rigdrive tests" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="rigdrive_corners" canHandleVariableCommunicationStepSize="false"/>
  <UnitDefinitions><Unit name="m"/><Unit name="m/s^2"/></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Acceleration"><Real quantity="Acceleration" unit="m/s^2"/></SimpleType></TypeDefinitions>
  <DefaultExperiment startTime="0" stepSize="0.0048828125"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="ACT_LF" valueReference="0" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 2 --><ScalarVariable name="ACT_RF" valueReference="1" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 3 --><ScalarVariable name="ACT_LR" valueReference="2" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 4 --><ScalarVariable name="ACT_RR" valueReference="3" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 5 --><ScalarVariable name="LF_SPINDLE_AZ" valueReference="100" causality="output" variability="continuous">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 6 --><ScalarVariable name="RF_SPINDLE_AZ" valueReference="101" causality="output" variability="continuous">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 7 --><ScalarVariable name="LR_SPINDLE_AZ" valueReference="102" causality="output" variability="continuous">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 8 --><ScalarVariable name="RR_SPINDLE_AZ" valueReference="103" causality="output" variability="continuous">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 9 --><ScalarVariable name="LF_BODY_AZ" valueReference="104" causality="output" variability="continuous">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 10 --><ScalarVariable name="RF_BODY_AZ" valueReference="105" causality="output" variability="continuous">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 11 --><ScalarVariable name="LR_BODY_AZ" valueReference="106" causality="output" variability="continuous">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 12 --><ScalarVariable name="RR_BODY_AZ" valueReference="107" causality="output" variability="continuous">
      <Real declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- 13 --><ScalarVariable name="sample_rate_hz" valueReference="200" causality="parameter" variability="fixed">
      <Real unit="Hz" start="204.8"/>
    </ScalarVariable>
    <!-- 14 --><ScalarVariable name="substeps" valueReference="201" causality="parameter" variability="fixed">
      <Real start="10"/>
    </ScalarVariable>
    <!-- 15 --><ScalarVariable name="body_mass" valueReference="202" causality="parameter" variability="fixed">
      <Real unit="kg" start="1400"/>
    </ScalarVariable>
    <!-- 16 --><ScalarVariable name="time" valueReference="300" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
