//! [`Described`]: everything the layer derives from a variable table, once per FMU type and
//! shared by the instances of both FMI versions: both versions' modelDescription.xml with
//! their identifiers (GUID, instantiationToken), the variable of each value reference, when
//! each may be set (FMI 2.0 section 4.2.4, FMI 3.0 section 4.2: inputs and tunable parameters
//! always, fixed parameters before initialization ends, nothing else), and the pairs of a
//! String parameter and the Integer that numbers it, kept in step.

use crate::model::FmuSpec;
use crate::variables::{Causality, Value, Var, VarType, Variability};

/// When a variable may be set (FMI 2.0 section 4.2.4's rules as `Instance::set` applies them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Settable {
    /// Inputs and tunable parameters: in every state that allows fmi2Set*.
    Always,
    /// Fixed parameters: before fmi2ExitInitializationMode only.
    BeforeInit,
    /// Outputs, locals, calculated parameters.
    Never,
}

/// What the per-call get/set checks need of one variable, packed in one small record (the
/// full [`Var`] is read only to word an error).
#[derive(Clone, Copy, Debug)]
pub struct Access {
    pub ty: VarType,
    pub settable: Settable,
    /// The declared range (infinite where none is declared).
    pub min: f64,
    pub max: f64,
}

impl Access {
    fn of(v: &Var) -> Access {
        Access {
            ty: v.ty,
            settable: match (v.causality, v.variability) {
                (Causality::Input, _) | (Causality::Parameter, Variability::Tunable) => {
                    Settable::Always
                }
                (Causality::Parameter, _) => Settable::BeforeInit,
                _ => Settable::Never,
            },
            min: v.min.unwrap_or(f64::NEG_INFINITY),
            max: v.max.unwrap_or(f64::INFINITY),
        }
    }
}

/// Check every [`Var::number_of`] pair (an Integer parameter naming a String parameter), give
/// each number the start that names its String's start, and return the partner of each value
/// reference.
fn number_the_strings(spec: &mut FmuSpec) -> Result<Vec<Option<u32>>, String> {
    let n = spec.variables.len();
    let mut partner = vec![None; n];
    let pairs: Vec<(usize, u32, Vec<String>)> = spec
        .variables
        .iter()
        .enumerate()
        .filter_map(|(i, v)| v.number_of.clone().map(|(s, names)| (i, s, names)))
        .collect();
    for (i, s, names) in pairs {
        let v = &spec.variables[i];
        let Some(sv) = spec.variables.iter().find(|w| w.vr == s) else {
            return Err(format!(
                "{}: numbers value reference {s}, which is no variable",
                v.name
            ));
        };
        if v.ty != VarType::Integer
            || v.causality != Causality::Parameter
            || sv.ty != VarType::String
            || sv.causality != Causality::Parameter
        {
            return Err(format!(
                "{}: number_of needs an Integer parameter naming a String parameter ({} is not)",
                v.name, sv.name
            ));
        }
        let start = match &sv.start {
            Some(Value::String(x)) => names.iter().position(|n| n == x).map_or(0, |k| k + 1),
            _ => 0,
        };
        let (vr, svr) = (v.vr as usize, sv.vr as usize);
        if vr >= n || svr >= n || partner[vr].is_some() || partner[svr].is_some() {
            return Err(format!("{}: a String has one number at most", v.name));
        }
        partner[vr] = Some(sv.vr);
        partner[svr] = Some(v.vr);
        spec.variables[i].start = Some(Value::Integer(start as i32));
    }
    Ok(partner)
}

/// A spec with everything the layer derives from it, built once per FMU type.
pub struct Described {
    pub spec: FmuSpec,
    pub xml: String,
    pub guid: String,
    /// NUL-terminated modelDescription.xml, served by `marthsModelDescription()`.
    pub xml_c: std::ffi::CString,
    /// The FMI 3.0 modelDescription.xml and its instantiationToken.
    pub xml3: String,
    pub token: String,
    /// NUL-terminated FMI 3.0 modelDescription.xml, served by `marthsModelDescription3()`.
    pub xml3_c: std::ffi::CString,
    /// Position in `spec.variables` of each value reference.
    by_vr: Vec<usize>,
    /// The access record of each value reference.
    access: Vec<Access>,
    /// The partner of each value reference that is half of a String parameter and its number
    /// ([`Var::number_of`]).
    partner: Vec<Option<u32>>,
}

impl Described {
    /// Describe a spec; an inconsistent table is a programming error caught by each FMU's tests.
    pub fn new(mut spec: FmuSpec) -> Result<Described, String> {
        let partner = number_the_strings(&mut spec)?;
        let d = crate::describe::fmi2::model_description(&spec)?;
        let xml = d.to_xml().map_err(|e| e.to_string())?;
        let xml_c = std::ffi::CString::new(xml.clone()).map_err(|e| e.to_string())?;
        let d3 = crate::describe::fmi3::model_description(&spec)?;
        let xml3 = d3.to_xml().map_err(|e| e.to_string())?;
        let xml3_c = std::ffi::CString::new(xml3.clone()).map_err(|e| e.to_string())?;
        let mut by_vr = vec![0; spec.variables.len()];
        for (i, v) in spec.variables.iter().enumerate() {
            by_vr[v.vr as usize] = i;
        }
        let access = by_vr
            .iter()
            .map(|&i| Access::of(&spec.variables[i]))
            .collect();
        Ok(Described {
            spec,
            guid: d.guid,
            xml,
            xml_c,
            token: d3.instantiation_token,
            xml3,
            xml3_c,
            by_vr,
            access,
            partner,
        })
    }

    /// The other half of a String parameter and its number ([`Var::number_of`]), if `vr` is one.
    #[inline]
    pub fn partner(&self, vr: u32) -> Option<u32> {
        self.partner.get(vr as usize).copied().flatten()
    }

    /// The value of `partner(vr)` that goes with `value` of `vr`: the String of a number, the
    /// number of a String (0 for none of the names); None if `vr` has no partner.
    pub fn partner_value(&self, vr: u32, value: &Value) -> Option<(u32, Value)> {
        let other = self.partner(vr)?;
        let (numbered, names) = match (self.var(vr)?.number_of.as_ref(), value) {
            (Some((_, names)), Value::Integer(_)) => (true, names),
            (None, Value::String(_)) => (false, &self.var(other)?.number_of.as_ref()?.1),
            _ => return None,
        };
        Some(match value {
            Value::Integer(k) if numbered => {
                let k = usize::try_from(*k).ok().filter(|&k| k >= 1)?;
                (other, Value::String(names.get(k - 1)?.clone()))
            }
            Value::String(s) => {
                let k = names.iter().position(|n| n == s).map_or(0, |k| k + 1);
                (other, Value::Integer(k as i32))
            }
            _ => return None,
        })
    }

    /// The access record of value reference `vr`, if there is such a variable.
    #[inline]
    pub fn access(&self, vr: u32) -> Option<&Access> {
        self.access.get(vr as usize)
    }

    /// The variable with value reference `vr`.
    pub fn var(&self, vr: u32) -> Option<&Var> {
        self.by_vr
            .get(vr as usize)
            .map(|&i| &self.spec.variables[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Int, Str};

    const MODE: Str = Str::new(0, "mode");
    const MODE_ID: Int = Int::new(1, "mode_id");

    fn spec(start: &str) -> FmuSpec {
        FmuSpec::new(
            "numbered",
            "a String parameter and its number",
            vec![
                Var::of(MODE).parameter().start(start).doc("a or b"),
                Var::of(MODE_ID).parameter().number_of(MODE, &["a", "b"]),
            ],
        )
    }

    #[test]
    fn a_string_and_its_number_name_each_other() {
        let d = Described::new(spec("b")).unwrap();
        let n = d.var(1).unwrap();
        // the start names the String's start; the bounds and the description list the names
        assert_eq!(n.start, Some(Value::Integer(2)));
        assert_eq!((n.min, n.max), (Some(0.0), Some(2.0)));
        assert!(
            n.description
                .contains("1 = a, 2 = b (0: another value of mode)"),
            "{}",
            n.description
        );
        assert!(
            d.xml.contains("name=\"mode_id\""),
            "the FMI 2.0 description lists it"
        );
        assert!(
            d.xml3.contains("name=\"mode_id\""),
            "the FMI 3.0 description lists it"
        );
        assert_eq!((d.partner(0), d.partner(1)), (Some(1), Some(0)));
        assert_eq!(
            d.partner_value(1, &Value::Integer(1)),
            Some((0, Value::String("a".into())))
        );
        assert_eq!(
            d.partner_value(0, &Value::String("b".into())),
            Some((1, Value::Integer(2)))
        );
        assert_eq!(
            d.partner_value(0, &Value::String("file.csv".into())),
            Some((1, Value::Integer(0)))
        );
        // 0 (another value) leaves the String as it is
        assert_eq!(d.partner_value(1, &Value::Integer(0)), None);
        // a String that is none of the names starts as number 0
        assert_eq!(
            Described::new(spec("c")).unwrap().var(1).unwrap().start,
            Some(Value::Integer(0))
        );
    }

    #[test]
    fn a_number_of_anything_but_a_string_parameter_is_refused() {
        let x = Int::new(0, "x");
        let bad = FmuSpec::new(
            "numbered",
            "",
            vec![
                Var::of(x).parameter().start(0),
                Var::of(MODE_ID)
                    .parameter()
                    .number_of(Str::new(0, "x"), &["a"]),
            ],
        );
        let e = Described::new(bad).err().unwrap();
        assert!(
            e.contains("number_of needs an Integer parameter naming a String parameter"),
            "{e}"
        );
    }
}
