//! FMI 3.0 descriptions: reading a file of another tool, writing, round trip, the
//! instantiation token, version checks.

use model_description::fmi3::{
    content_token, Causality, CoSimulation, ModelDescription, ModelVariable, Start, Unknown,
    Variable,
};
use model_description::{fmi_version, Initial, Value, VarType, Variability};

/// In the style of the Modelica Association's Reference FMUs 3.0 (both interfaces, type
/// definitions, aliases, annotations, every numeric type, a clock, an array): what is not
/// modelled is ignored, the rest is read.
const FOREIGN: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Feedthrough" instantiationToken="{37B954F1-CC86-4D8F-B97F-C7C36F6670D2}"
  description="A model to test different variable types" generationTool="Reference FMUs (v0.0.30)" generationDateAndTime="2024-03-08T12:00:00Z">
  <ModelExchange modelIdentifier="Feedthrough" canGetAndSetFMUState="true"/>
  <CoSimulation modelIdentifier="Feedthrough" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesIntermediateUpdate="true" hasEventMode="true"/>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit></UnitDefinitions>
  <TypeDefinitions><Float64Type name="Position" unit="m"/><EnumerationType name="Option"><Item name="Option 1" value="1"/></EnumerationType></TypeDefinitions>
  <LogCategories><Category name="logEvents" description="Log events"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time"/>
    <Float32 name="Float32_continuous_input" valueReference="1" causality="input" start="0"/>
    <Float64 name="Float64_fixed_parameter" valueReference="5" causality="parameter" variability="fixed" start="0" declaredType="Position"><Alias name="p_alias"/></Float64>
    <Float64 name="Float64_continuous_output" valueReference="8" causality="output" initial="calculated"><Annotations><Annotation type="x"><y/></Annotation></Annotations></Float64>
    <Int8 name="Int8_input" valueReference="9" causality="input" start="0" min="-128" max="127"/>
    <UInt64 name="UInt64_input" valueReference="23" causality="input" start="18446744073709551615"/>
    <Int32 name="Int32_input" valueReference="19" causality="input" start="3"/>
    <Boolean name="Boolean_input" valueReference="27" causality="input" start="false"/>
    <String name="String_parameter" valueReference="29" causality="parameter" variability="fixed"><Start value="Set me!"/></String>
    <Binary name="Binary_input" valueReference="30" causality="input" mimeType="image/x-grey8" maxSize="16"><Start value="666f6f"/></Binary>
    <Enumeration name="Enumeration_input" valueReference="32" declaredType="Option" causality="input" start="1"/>
    <Clock name="inClock" valueReference="1001" causality="input" intervalVariability="triggered"/>
    <Float64 name="array" valueReference="40" causality="parameter" variability="tunable" start="1 2 3"><Dimension start="3"/></Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="8" dependencies="1 5" dependenciesKind="dependent constant"/>
    <InitialUnknown valueReference="8"/>
  </ModelStructure>
</fmiModelDescription>"#;

#[test]
fn reads_a_file_of_another_tool() {
    assert_eq!(fmi_version(FOREIGN).unwrap(), "3.0");
    let md = ModelDescription::from_xml(FOREIGN).unwrap();
    assert_eq!(md.model_name, "Feedthrough");
    let cs = md.co_simulation.as_ref().unwrap();
    assert!(cs.can_handle_variable_communication_step_size && cs.has_event_mode);
    assert!(cs.provides_intermediate_update && !cs.provides_adjoint_derivatives);
    assert_eq!(md.model_variables.variables.len(), 13);
    assert_eq!(md.unit_definitions.as_ref().unwrap().units[0].name, "m");
    assert_eq!(md.default_experiment.as_ref().unwrap().stop_time, Some(2.0));

    let infos: Vec<_> = md.variables().collect();
    let time = &infos[0];
    assert_eq!(
        (time.causality, time.variability, time.var_type),
        (
            Causality::Independent,
            Variability::Continuous,
            Some(VarType::Real)
        )
    );
    assert_eq!(time.initial, None);
    // types the suite does not move are listed by name with no base type
    assert_eq!((infos[1].type_name, infos[1].var_type), ("Float32", None));
    assert_eq!(infos[1].variability, Variability::Continuous);
    assert_eq!(infos[4].variability, Variability::Discrete);
    assert_eq!(
        md.variable("UInt64_input").unwrap().start_text(),
        Some("18446744073709551615")
    );
    let p = md.variable("Float64_fixed_parameter").unwrap();
    assert_eq!(p.initial(), Some(Initial::Exact));
    assert_eq!(p.start_value(), Some(Ok(Value::Real(0.0))));
    assert_eq!(
        md.variable("Float64_continuous_output").unwrap().initial(),
        Some(Initial::Calculated)
    );
    assert_eq!(
        md.variable("Int32_input").unwrap().start_value(),
        Some(Ok(Value::Integer(3)))
    );
    assert_eq!(
        md.variable("String_parameter").unwrap().start_value(),
        Some(Ok(Value::String("Set me!".into())))
    );
    let bin = md.variable_by_vr(30).unwrap();
    assert_eq!(bin.start_value(), Some(Ok(Value::Binary(b"foo".to_vec()))));
    assert_eq!(bin.attributes().mime_type.as_deref(), Some("image/x-grey8"));
    assert_eq!(bin.attributes().max_size, Some(16));
    let clock = md.variable("inClock").unwrap();
    assert_eq!((clock.type_name(), clock.initial()), ("Clock", None));
    assert_eq!(
        md.variable("array").unwrap().attributes().dimensions.len(),
        1
    );

    let out = &md.model_structure.outputs[0];
    assert_eq!(out.dependency_refs(), Some(vec![1, 5]));
    assert_eq!(
        md.model_structure.initial_unknowns[0].dependency_refs(),
        None
    );
}

#[test]
fn an_fmi2_file_is_refused_with_the_version_it_names() {
    let fmi2 = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" instantiationToken="x"><ModelVariables/><ModelStructure/></fmiModelDescription>"#;
    assert_eq!(fmi_version(fmi2).unwrap(), "2.0");
    let e = ModelDescription::from_xml(fmi2).unwrap_err().to_string();
    assert!(e.contains("FMI 3.0") && e.contains("\"2.0\""), "{e}");
    assert!(fmi_version("<a/>").is_err());
    assert!(fmi_version("not xml").is_err());
}

fn small() -> ModelDescription {
    let var = |name: &str, vr, causality, variability| Variable {
        name: name.into(),
        value_reference: vr,
        causality: Some(causality),
        variability: Some(variability),
        ..Default::default()
    };
    ModelDescription {
        fmi_version: "3.0".into(),
        model_name: "small".into(),
        co_simulation: Some(CoSimulation {
            model_identifier: "small".into(),
            can_handle_variable_communication_step_size: true,
            ..Default::default()
        }),
        model_variables: model_description::fmi3::ModelVariables {
            variables: vec![
                ModelVariable::new(
                    VarType::Real,
                    var("time", 0, Causality::Independent, Variability::Continuous),
                ),
                ModelVariable::new(
                    VarType::Real,
                    Variable {
                        start: Some("0.25".into()),
                        unit: Some("m".into()),
                        initial: Some(Initial::Exact),
                        ..var("k", 1, Causality::Parameter, Variability::Fixed)
                    },
                ),
                ModelVariable::new(
                    VarType::Binary,
                    Variable {
                        starts: vec![Start {
                            value: "00ff10".into(),
                        }],
                        mime_type: Some("application/octet-stream".into()),
                        max_size: Some(4),
                        ..var("frame", 2, Causality::Input, Variability::Discrete)
                    },
                ),
                ModelVariable::new(
                    VarType::String,
                    Variable {
                        starts: vec![Start {
                            value: "a <b> & \"c\"".into(),
                        }],
                        ..var("label", 3, Causality::Parameter, Variability::Fixed)
                    },
                ),
                ModelVariable::new(
                    VarType::Integer,
                    var("count", 4, Causality::Output, Variability::Discrete),
                ),
            ],
        },
        model_structure: model_description::fmi3::ModelStructure {
            outputs: vec![Unknown {
                value_reference: 4,
                dependencies: Some(String::new()),
                ..Default::default()
            }],
            initial_unknowns: vec![Unknown {
                value_reference: 4,
                dependencies: Some("1 2".into()),
                ..Default::default()
            }],
            ..Default::default()
        },
        ..Default::default()
    }
}

#[test]
fn writes_and_reads_back_the_same_description() {
    let mut md = small();
    content_token(&mut md).unwrap();
    let xml = md.to_xml().unwrap();
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription"));
    assert!(xml.contains("<Float64 name=\"time\""), "{xml}");
    assert!(xml.contains("<Start value=\"00ff10\"/>"), "{xml}");
    assert!(
        xml.contains("<Output valueReference=\"4\" dependencies=\"\"/>"),
        "{xml}"
    );
    let back = ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(back, md);
    assert_eq!(
        back.variable("frame").unwrap().start_value(),
        Some(Ok(Value::Binary(vec![0, 255, 16])))
    );
    assert_eq!(
        back.variable("label").unwrap().start_value(),
        Some(Ok(Value::String("a <b> & \"c\"".into())))
    );
}

#[test]
fn the_token_follows_the_content() {
    let mut a = small();
    content_token(&mut a).unwrap();
    let mut again = small();
    again.instantiation_token = "something else".into();
    content_token(&mut again).unwrap();
    assert_eq!(a.instantiation_token, again.instantiation_token);
    assert!(a.instantiation_token.starts_with('{') && a.instantiation_token.ends_with('}'));
    let mut b = small();
    b.model_variables.variables[1].attributes_mut().start = Some("0.5".into());
    content_token(&mut b).unwrap();
    assert_ne!(a.instantiation_token, b.instantiation_token);
}

#[test]
fn a_bad_start_is_named() {
    let mut md = small();
    md.model_variables.variables[2].attributes_mut().starts[0].value = "abc".into();
    let e = md
        .variable("frame")
        .unwrap()
        .start_value()
        .unwrap()
        .unwrap_err();
    assert!(e.contains("frame") && e.contains("hexadecimal"), "{e}");
}
