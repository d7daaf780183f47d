//! Reading files written by other tools, writing, round trip, GUID, and the validity checks.

use model_description::{
    content_guid, validate::validate, Causality, ModelDescription, VariableKind,
};

/// In the style of the Modelica Association's Reference FMUs (both interfaces, type
/// definitions, enumerations, vendor annotations, 0/1 booleans): fields we do not model are
/// ignored, the rest is read.
const FOREIGN: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BouncingBall" guid="{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}"
  description="This model calculates the trajectory" generationTool="Reference FMUs" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="BouncingBall" canNotUseMemoryManagementFunctions="true"/>
  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="1" canGetAndSetFMUstate="true"/>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/></Unit><Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Position"><Real unit="m"/></SimpleType></TypeDefinitions>
  <LogCategories><Category name="logEvents"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="1e-2"/>
  <VendorAnnotations><Tool name="x"><anything/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="h" valueReference="1" causality="output" variability="continuous" initial="exact"><Real declaredType="Position" start="1"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="exact"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="5" causality="parameter" variability="tunable"><Real start="0.7" min="0.5" max="1"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="1" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="2"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2"/><Unknown index="3" dependencies="" dependenciesKind=""/></Outputs>
    <Derivatives><Unknown index="3"/></Derivatives>
    <InitialUnknowns><Unknown index="2"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

#[test]
fn reads_a_file_of_another_tool() {
    let md = ModelDescription::from_xml(FOREIGN).unwrap();
    assert_eq!(md.model_name, "BouncingBall");
    let cs = md.co_simulation.as_ref().unwrap();
    assert!(cs.can_handle_variable_communication_step_size && cs.can_get_and_set_fmu_state);
    assert_eq!(
        md.default_experiment.as_ref().unwrap().step_size,
        Some(0.01)
    );
    assert_eq!(md.model_variables.variables.len(), 5);
    let e = md.variable("e").unwrap();
    assert_eq!(e.causality, Causality::Parameter);
    match &e.kind {
        VariableKind::Real(r) => {
            assert_eq!((r.start, r.min, r.max), (Some(0.7), Some(0.5), Some(1.0)))
        }
        _ => panic!("e is Real"),
    }
    assert!(matches!(
        md.variable("mode").unwrap().kind,
        VariableKind::Enumeration(_)
    ));
    let outs = md.model_structure.outputs.as_ref().unwrap();
    assert_eq!(outs.unknowns[0].dependency_indices(), None);
    assert_eq!(outs.unknowns[1].dependency_indices(), Some(vec![]));
}

#[test]
fn validation_reports_the_problems_of_a_broken_file() {
    let mut md = ModelDescription::from_xml(FOREIGN).unwrap();
    // outputs with initial=exact are not initial unknowns: the foreign file is right there, but
    // add problems: a duplicate name, a missing start of an input, an undefined unit.
    let mut dup = md.model_variables.variables[1].clone();
    dup.value_reference = 9;
    md.model_variables.variables.push(dup);
    let mut input = md.model_variables.variables[3].clone();
    input.name = "u".into();
    input.value_reference = 10;
    input.causality = Causality::Input;
    input.variability = None;
    if let VariableKind::Real(r) = &mut input.kind {
        r.start = None;
        r.unit = Some("furlong".into());
    }
    md.model_variables.variables.push(input);
    let problems = validate(&md).join("\n");
    assert!(problems.contains("\"h\" is not unique"), "{problems}");
    assert!(problems.contains("\"u\" needs a start value"), "{problems}");
    assert!(problems.contains("unit \"furlong\""), "{problems}");
    assert!(
        problems.contains("Outputs must list each output"),
        "{problems}"
    );
}

#[test]
fn rejects_other_fmi_versions_and_non_xml() {
    let v3 = FOREIGN.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"");
    assert!(ModelDescription::from_xml(&v3)
        .unwrap_err()
        .to_string()
        .contains("only FMI 2.0"));
    assert!(ModelDescription::from_xml("not xml").is_err());
    assert!(ModelDescription::from_xml(&FOREIGN[..400]).is_err());
}

#[test]
fn guid_follows_the_content() {
    let mut a = ModelDescription::from_xml(FOREIGN).unwrap();
    let mut b = a.clone();
    content_guid(&mut a).unwrap();
    content_guid(&mut b).unwrap();
    assert_eq!(a.guid, b.guid);
    b.model_variables.variables[3].description = Some("changed".into());
    content_guid(&mut b).unwrap();
    assert_ne!(a.guid, b.guid);
    assert!(a.guid.starts_with('{') && a.guid.len() == 38);
    // written and read back: the same document
    let back = ModelDescription::from_xml(&a.to_xml().unwrap()).unwrap();
    assert_eq!(back, a);
}
