//! The controller interface (docs/CONTROLLER_INTERFACE.md): the variables a controller FMU
//! must or may have, and the check of an FMU's description against them.
//!
//! Rules of the check, per interface variable (its FMU name is the interface name unless the
//! alias map renames it):
//! - absent: an error when required (with the FMU's nearest name when one is within two edits
//!   or differs only in case: a typo), a note when optional;
//! - present: an error when its type is not Real (FMI 3.0 Float64), its causality not the
//!   interface's, its variability not continuous or discrete, or its declared unit not the
//!   interface's; a warning when it declares no unit;
//! - the FMU: an error when it has no `<CoSimulation>` element (model exchange only);
//! - the estimate pairs: a warning when only one of a pair is declared (the pair is ignored).
//!
//! Flaws that do not affect the loop (a description a validator complains about for other
//! reasons) are not this check's business: it refuses only what would make the loop wrong.

use marths_host::fmu::{Causality, Description, VarType, Variability, Variable};

pub use crate::alias_map::Aliases;

/// One variable of the interface.
#[derive(Clone, Copy, Debug)]
pub struct Slot {
    pub name: &'static str,
    pub causality: Causality,
    pub unit: &'static str,
    pub required: bool,
    pub meaning: &'static str,
    /// The output of the system that feeds this input (instance, variable), when the shipped
    /// systems may not connect it themselves.
    pub source: Option<(&'static str, &'static str)>,
}

const fn slot(
    name: &'static str,
    causality: Causality,
    unit: &'static str,
    required: bool,
    meaning: &'static str,
) -> Slot {
    Slot {
        name,
        causality,
        unit,
        required,
        meaning,
        source: None,
    }
}

/// The controller interface, in the order of docs/CONTROLLER_INTERFACE.md.
pub const CONTROLLER: &[Slot] = &[
    slot("u1", Causality::Output, "mm", true, "command of actuator 1"),
    slot("u2", Causality::Output, "mm", true, "command of actuator 2"),
    slot(
        "x_target",
        Causality::Input,
        "m",
        true,
        "target node displacement",
    ),
    slot(
        "theta_target",
        Causality::Input,
        "rad",
        true,
        "target node rotation",
    ),
    slot(
        "stroke1_meas",
        Causality::Input,
        "mm",
        false,
        "measured stroke 1",
    ),
    slot(
        "stroke2_meas",
        Causality::Input,
        "mm",
        false,
        "measured stroke 2",
    ),
    slot(
        "x_camera",
        Causality::Input,
        "m",
        false,
        "camera-tracked node displacement",
    ),
    slot(
        "theta_camera",
        Causality::Input,
        "rad",
        false,
        "camera-tracked node rotation",
    ),
    Slot {
        source: Some(("plant", "load1")),
        ..slot(
            "load1",
            Causality::Input,
            "N",
            false,
            "load cell of actuator 1",
        )
    },
    Slot {
        source: Some(("plant", "load2")),
        ..slot(
            "load2",
            Causality::Input,
            "N",
            false,
            "load cell of actuator 2",
        )
    },
    slot(
        "stroke1_est",
        Causality::Output,
        "mm",
        false,
        "estimated stroke 1 (J4)",
    ),
    slot(
        "stroke2_est",
        Causality::Output,
        "mm",
        false,
        "estimated stroke 2 (J4)",
    ),
    slot(
        "x_est",
        Causality::Output,
        "m",
        false,
        "estimated node displacement (J5-J7, J9)",
    ),
    slot(
        "theta_est",
        Causality::Output,
        "rad",
        false,
        "estimated node rotation (J5-J7, J9)",
    ),
    slot(
        "stroke1_target",
        Causality::Output,
        "mm",
        false,
        "the controller's target 1",
    ),
    slot(
        "stroke2_target",
        Causality::Output,
        "mm",
        false,
        "the controller's target 2",
    ),
];

/// The optional outputs that count only as a pair.
const PAIRS: [[&str; 2]; 3] = [
    ["stroke1_est", "stroke2_est"],
    ["x_est", "theta_est"],
    ["stroke1_target", "stroke2_target"],
];

/// The FMU variable that plays interface variable `name`.
pub fn fmu_name<'a>(aliases: &'a Aliases, name: &'a str) -> &'a str {
    aliases.get(name).map(String::as_str).unwrap_or(name)
}

/// How one interface variable (or the FMU as a whole) fared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Declared as the interface says.
    Matched,
    /// Usable, with a remark.
    Warning,
    /// Optional and not declared.
    Absent,
    /// Required and not declared, or declared wrongly: the FMU cannot fill the slot.
    Error,
}

/// One line of the check.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Finding {
    /// The interface variable ("" for the FMU as a whole).
    pub slot: String,
    pub status: Status,
    pub message: String,
}

/// The check of one FMU against the interface.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    pub fmu: String,
    pub findings: Vec<Finding>,
}

impl Report {
    pub fn errors(&self) -> impl Iterator<Item = &Finding> {
        self.findings.iter().filter(|f| f.status == Status::Error)
    }

    pub fn warnings(&self) -> impl Iterator<Item = &Finding> {
        self.findings.iter().filter(|f| f.status == Status::Warning)
    }

    /// Whether the slot is filled (matched or with a warning).
    pub fn has(&self, slot: &str) -> bool {
        self.findings
            .iter()
            .any(|f| f.slot == slot && matches!(f.status, Status::Matched | Status::Warning))
    }

    /// The report as text, one line per finding.
    pub fn text(&self) -> String {
        let mut s = String::new();
        for f in &self.findings {
            let tag = match f.status {
                Status::Matched => "ok     ",
                Status::Warning => "warning",
                Status::Absent => "absent ",
                Status::Error => "ERROR  ",
            };
            s += &format!("{tag} {}\n", f.message);
        }
        let n = self.errors().count();
        s += &if n == 0 {
            format!("{}: fits the controller interface\n", self.fmu)
        } else {
            format!(
                "{}: {n} error(s); the FMU does not fit the controller interface (docs/CONTROLLER_INTERFACE.md)\n",
                self.fmu
            )
        };
        s
    }

    /// The errors as one message for a run that refuses the FMU.
    pub fn refusal(&self) -> Option<String> {
        let errors: Vec<&str> = self.errors().map(|f| f.message.as_str()).collect();
        (!errors.is_empty()).then(|| {
            format!(
                "controller FMU {} does not fit the controller interface (docs/CONTROLLER_INTERFACE.md; `marths check --as controller FILE` lists every variable):\n  {}",
                self.fmu,
                errors.join("\n  ")
            )
        })
    }
}

/// The aliases whose interface name is none of `slots`, each with its message.
pub fn unknown_aliases<'a>(slots: &[Slot], aliases: &'a Aliases) -> Vec<(&'a str, String)> {
    aliases
        .iter()
        .filter(|(key, _)| !slots.iter().any(|s| s.name == key.as_str()))
        .map(|(key, var)| {
            let names: Vec<&str> = slots.iter().map(|s| s.name).collect();
            (
                key.as_str(),
                format!(
                    "alias {key}={var}: {key} is not an interface variable; the interface names {}",
                    names.join(", ")
                ),
            )
        })
        .collect()
}

/// Levenshtein distance of two names (for the typo hint).
fn edits(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The FMU's variable nearest to `name` (same name up to case, or within two edits).
fn nearest<'a>(vars: &'a [Variable], name: &str) -> Option<&'a str> {
    vars.iter()
        .map(|v| {
            let d = if v.name.eq_ignore_ascii_case(name) {
                0
            } else {
                edits(&v.name, name)
            };
            (d, v.name.as_str())
        })
        .filter(|(d, _)| *d <= 2)
        .min()
        .map(|(_, n)| n)
}

fn causality_name(c: Causality) -> String {
    format!("{c:?}").to_lowercase()
}

/// The finding of one declared variable against its slot.
fn judge(s: &Slot, name: &str, v: &Variable) -> Finding {
    let shown = if name == s.name {
        name.to_string()
    } else {
        format!("{} (as {name})", s.name)
    };
    let error = |message: String| Finding {
        slot: s.name.into(),
        status: Status::Error,
        message,
    };
    if v.causality != s.causality {
        return error(format!(
            "{shown}: causality is {}, the interface needs {} ({}); declare it causality=\"{}\"",
            causality_name(v.causality),
            causality_name(s.causality),
            s.meaning,
            causality_name(s.causality)
        ));
    }
    if v.ty != VarType::Real {
        return error(format!(
            "{shown}: type is {}, the interface needs Real (FMI 3.0 Float64) [{}]; declare it as a Real",
            v.ty.name(),
            s.unit
        ));
    }
    if !matches!(
        v.variability,
        Variability::Continuous | Variability::Discrete
    ) {
        return error(format!(
            "{shown}: variability is {:?}, the interface needs continuous or discrete (a {} changes during the run)",
            v.variability,
            causality_name(s.causality)
        ));
    }
    match v.unit.as_deref() {
        Some(u) if u != s.unit => error(format!(
            "{shown}: unit is {u:?}, the interface needs {:?} ({}); convert inside the FMU and declare unit=\"{}\"",
            s.unit, s.meaning, s.unit
        )),
        None => Finding {
            slot: s.name.into(),
            status: Status::Warning,
            message: format!(
                "{shown}: {} Real without a unit: taken to be in {} ({})",
                causality_name(s.causality),
                s.unit,
                s.meaning
            ),
        },
        Some(_) => Finding {
            slot: s.name.into(),
            status: Status::Matched,
            message: format!(
                "{shown}: {} Real [{}], {}",
                causality_name(s.causality),
                s.unit,
                s.meaning
            ),
        },
    }
}

/// Check `desc` against `slots` with `aliases` (module doc).
pub fn check(desc: &Description, slots: &[Slot], aliases: &Aliases) -> Report {
    let fmu = format!(
        "{} ({}, FMI {})",
        desc.source.display(),
        desc.info.model_name,
        desc.info.fmi_version
    );
    let mut findings = Vec::new();
    if desc.co_simulation.is_none() {
        findings.push(Finding {
            slot: String::new(),
            status: Status::Error,
            message: format!(
                "the FMU has no <CoSimulation> element{}: marths runs co-simulation FMUs; export it as Co-Simulation (Simulink: FMU Export, Co-Simulation; OpenModelica: buildModelFMU(..., fmuType=\"cs\"))",
                if desc.model_exchange {
                    " (it is a model-exchange FMU only)"
                } else {
                    ""
                }
            ),
        });
    }
    for (key, message) in unknown_aliases(slots, aliases) {
        findings.push(Finding {
            slot: key.to_string(),
            status: Status::Error,
            message,
        });
    }
    for s in slots {
        let name = fmu_name(aliases, s.name);
        let finding = match desc.variable(name) {
            Some(v) => judge(s, name, v),
            None if s.required => {
                let hint = match nearest(&desc.variables, name) {
                    Some(n) => format!(
                        "; it has {n:?}: a typo? rename it to {:?} or map it with --map controller.{}={n}",
                        s.name, s.name
                    ),
                    None => format!(
                        "; add a {} Real {:?} [{}] or map one with --map controller.{}=VARIABLE",
                        causality_name(s.causality),
                        s.name,
                        s.unit,
                        s.name
                    ),
                };
                Finding {
                    slot: s.name.into(),
                    status: Status::Error,
                    message: format!(
                        "{}: missing: the FMU has no {} {name:?} ({}){hint}",
                        s.name,
                        causality_name(s.causality),
                        s.meaning
                    ),
                }
            }
            None => Finding {
                slot: s.name.into(),
                status: Status::Absent,
                message: format!("{}: not declared (optional: {})", s.name, s.meaning),
            },
        };
        findings.push(finding);
    }
    let mut report = Report { fmu, findings };
    for pair in PAIRS {
        let [a, b] = pair.map(|n| report.has(n));
        if a != b {
            report.findings.push(Finding {
                slot: pair[usize::from(a)].into(),
                status: Status::Warning,
                message: format!(
                    "{} is declared without {}: the pair is ignored",
                    pair[usize::from(!a)],
                    pair[usize::from(a)]
                ),
            });
        }
    }
    report
}

/// Check the FMU at `path` against the controller interface; `maps` as `marths run --map`
/// takes them, the instance prefix `controller.` optional.
pub fn check_file(path: &std::path::Path, maps: &[String]) -> Result<Report, String> {
    let maps: Vec<String> = maps
        .iter()
        .map(|m| match m.split_once('=') {
            Some((lhs, _)) if !lhs.contains('.') => {
                format!("{}.{m}", crate::vmarths::instance::CONTROLLER)
            }
            _ => m.clone(),
        })
        .collect();
    let aliases = crate::alias_map::parse_maps(&maps)?;
    let desc = marths_host::fmu::describe(path)?;
    let none = Aliases::new();
    let a = aliases
        .get(crate::vmarths::instance::CONTROLLER)
        .unwrap_or(&none);
    Ok(check(&desc, CONTROLLER, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn var(name: &str, c: Causality, ty: VarType, unit: Option<&str>) -> Variable {
        Variable {
            name: name.into(),
            value_reference: 0,
            ty,
            causality: c,
            variability: if c == Causality::Parameter {
                Variability::Fixed
            } else {
                Variability::Continuous
            },
            start: None,
            unit: unit.map(String::from),
            description: None,
            min: None,
            max: None,
            depends_on_input: false,
        }
    }

    fn minimal() -> Vec<Variable> {
        use Causality::*;
        vec![
            var("u1", Output, VarType::Real, Some("mm")),
            var("u2", Output, VarType::Real, Some("mm")),
            var("x_target", Input, VarType::Real, Some("m")),
            var("theta_target", Input, VarType::Real, Some("rad")),
        ]
    }

    fn desc(variables: Vec<Variable>) -> Description {
        Description {
            source: "c.fmu".into(),
            info: Default::default(),
            variables,
            co_simulation: Some("c".into()),
            model_exchange: false,
            platforms: vec![],
        }
    }

    fn errors(r: &Report) -> Vec<String> {
        r.errors().map(|f| f.message.clone()).collect()
    }

    #[test]
    fn the_minimal_controller_fits_and_the_optional_ones_are_absent() {
        let r = check(&desc(minimal()), CONTROLLER, &Aliases::new());
        assert!(errors(&r).is_empty(), "{}", r.text());
        assert!(r.has("u1") && !r.has("stroke1_est"));
        assert_eq!(
            r.findings
                .iter()
                .filter(|f| f.status == Status::Absent)
                .count(),
            CONTROLLER.len() - 4
        );
    }

    #[test]
    fn each_flaw_has_its_own_message() {
        type Spoil = Box<dyn Fn(&mut Vec<Variable>)>;
        let cases: Vec<(Spoil, &str)> = vec![
            (Box::new(|v| drop(v.remove(1))), "u2: missing"),
            (
                Box::new(|v| v[0].causality = Causality::Local),
                "causality is local, the interface needs output",
            ),
            (
                Box::new(|v| v[0].ty = VarType::Integer),
                "type is Integer, the interface needs Real",
            ),
            (
                Box::new(|v| v[0].unit = Some("m".into())),
                "unit is \"m\", the interface needs \"mm\"",
            ),
            (
                Box::new(|v| v[2].name = "x_targt".into()),
                "it has \"x_targt\": a typo?",
            ),
        ];
        for (spoil, want) in cases {
            let mut v = minimal();
            spoil(&mut v);
            let e = errors(&check(&desc(v), CONTROLLER, &Aliases::new()));
            assert_eq!(e.len(), 1, "{e:?}");
            assert!(e[0].contains(want), "{want:?} not in {e:?}");
        }
        let mut me = desc(minimal());
        me.co_simulation = None;
        me.model_exchange = true;
        let e = errors(&check(&me, CONTROLLER, &Aliases::new()));
        assert!(e[0].contains("model-exchange FMU only"), "{e:?}");
    }

    #[test]
    fn aliases_rename_and_unknown_aliases_are_refused() {
        let mut v = minimal();
        v[0].name = "u[1]".into();
        let mut a = Aliases::new();
        assert_eq!(errors(&check(&desc(v.clone()), CONTROLLER, &a)).len(), 1);
        a.insert("u1".into(), "u[1]".into());
        let r = check(&desc(v.clone()), CONTROLLER, &a);
        assert!(errors(&r).is_empty(), "{}", r.text());
        assert!(r.text().contains("u1 (as u[1])"));
        a.insert("u9".into(), "x".into());
        let e = errors(&check(&desc(v), CONTROLLER, &a));
        assert!(e[0].contains("u9 is not an interface variable"), "{e:?}");
    }

    #[test]
    fn a_unitless_variable_warns_and_half_a_pair_is_ignored() {
        let mut v = minimal();
        v[0].unit = None;
        v.push(var("x_est", Causality::Output, VarType::Real, Some("m")));
        let r = check(&desc(v), CONTROLLER, &Aliases::new());
        assert!(errors(&r).is_empty());
        let w: Vec<_> = r.warnings().map(|f| f.message.clone()).collect();
        assert!(w.iter().any(|m| m.contains("without a unit")), "{w:?}");
        assert!(
            w.iter()
                .any(|m| m.contains("x_est is declared without theta_est")),
            "{w:?}"
        );
    }

    #[test]
    fn typo_distance() {
        assert_eq!(edits("u1", "u1"), 0);
        assert_eq!(edits("x_target", "x_targt"), 1);
        assert_eq!(edits("abc", "xyz"), 3);
    }
}
