//! The values a run moves between the instances of a [`System`]: per instance the outputs it
//! reads (one vector per type), the connected inputs it sets and where each one's value comes
//! from (the source instance and the slot in its output vector), and the recorded columns.
//!
//! Rules: an output is read once per step however many inputs it feeds; the inputs of one
//! type are set in one fmi2Set call; every Real/Integer/Boolean output is recorded, in .ssd
//! order of the components and modelDescription order of the variables (Boolean as 0/1,
//! Integer as a number); String outputs are read when connected and never recorded.

use model_description::Causality;

use super::Naming;
use crate::fmu::instance::CallError;
use crate::fmu::{Instance, VarType};
use crate::recording::Recording;
use crate::system::System;

/// Values moved for one instance: which outputs to read, which inputs to set from where.
#[derive(Default)]
pub(super) struct Io {
    pub out_real: Vec<u32>,
    pub out_int: Vec<u32>,
    pub out_bool: Vec<u32>,
    pub out_str: Vec<u32>,
    pub real: Vec<f64>,
    pub int: Vec<i32>,
    pub boolean: Vec<bool>,
    pub string: Vec<String>,
    /// connected inputs per type
    in_real: Inputs,
    in_int: Inputs,
    in_bool: Inputs,
    in_str: Inputs,
    /// recorded outputs: (type, slot)
    rec: Vec<(VarType, usize)>,
}

/// The connected inputs of one type of an instance: set in one call with `vrs`, the values
/// taken from `from` = (source instance, slot in the source's output vector), in order.
#[derive(Default)]
struct Inputs {
    vrs: Vec<u32>,
    from: Vec<(usize, usize)>,
}

impl Inputs {
    fn push(&mut self, vr: u32, source: usize, slot: usize) {
        self.vrs.push(vr);
        self.from.push((source, slot));
    }
}

fn slot(list: &mut Vec<u32>, vr: u32) -> usize {
    match list.iter().position(|&v| v == vr) {
        Some(i) => i,
        None => {
            list.push(vr);
            list.len() - 1
        }
    }
}

/// The wiring of `sys`: one [`Io`] per component (value buffers zeroed) and the recorded
/// column names (`time` first).
pub(super) fn wire(sys: &System, naming: Naming) -> (Vec<Io>, Vec<String>) {
    let mut io: Vec<Io> = (0..sys.components.len()).map(|_| Io::default()).collect();
    let mut columns = vec!["time".to_string()];
    for (i, c) in sys.components.iter().enumerate() {
        for v in c.fmu.variables_with(Causality::Output) {
            let ty = v.ty;
            let vr = v.value_reference;
            let io = &mut io[i];
            let s = match ty {
                VarType::Real => slot(&mut io.out_real, vr),
                VarType::Integer => slot(&mut io.out_int, vr),
                VarType::Boolean => slot(&mut io.out_bool, vr),
                VarType::String => {
                    slot(&mut io.out_str, vr);
                    continue;
                }
                // an FMI 2.0 description has no Binary variables (VarType::of never gives one)
                VarType::Binary => continue,
            };
            io.rec.push((ty, s));
            columns.push(match naming {
                Naming::Prefixed => format!("{}.{}", c.name, v.name),
                Naming::Plain => v.name.clone(),
            });
        }
    }
    for l in &sys.links {
        if l.ty == VarType::Binary {
            continue; // as above: no FMI 2.0 link carries a Binary
        }
        let s = match l.ty {
            VarType::Real => slot(&mut io[l.from].out_real, l.from_vr),
            VarType::Integer => slot(&mut io[l.from].out_int, l.from_vr),
            VarType::Boolean => slot(&mut io[l.from].out_bool, l.from_vr),
            VarType::String | VarType::Binary => slot(&mut io[l.from].out_str, l.from_vr),
        };
        let target = &mut io[l.to];
        match l.ty {
            VarType::Real => target.in_real.push(l.to_vr, l.from, s),
            VarType::Integer => target.in_int.push(l.to_vr, l.from, s),
            VarType::Boolean => target.in_bool.push(l.to_vr, l.from, s),
            VarType::String | VarType::Binary => target.in_str.push(l.to_vr, l.from, s),
        }
    }
    for x in &mut io {
        x.real = vec![0.0; x.out_real.len()];
        x.int = vec![0; x.out_int.len()];
        x.boolean = vec![false; x.out_bool.len()];
        x.string = vec![String::new(); x.out_str.len()];
    }
    (io, columns)
}

pub(super) fn read_outputs(inst: &mut Instance, io: &mut Io) -> Result<(), CallError> {
    if !io.out_real.is_empty() {
        inst.get_real(&io.out_real, &mut io.real)?;
    }
    if !io.out_int.is_empty() {
        inst.get_integer(&io.out_int, &mut io.int)?;
    }
    if !io.out_bool.is_empty() {
        inst.get_boolean(&io.out_bool, &mut io.boolean)?;
    }
    if !io.out_str.is_empty() {
        io.string = inst.get_string(&io.out_str)?;
    }
    Ok(())
}

/// Reusable buffers for input values (no allocation per step).
#[derive(Default)]
pub(super) struct Scratch {
    real: Vec<f64>,
    int: Vec<i32>,
    boolean: Vec<bool>,
}

pub(super) fn set_inputs(
    inst: &mut Instance,
    io: &[Io],
    i: usize,
    s: &mut Scratch,
) -> Result<(), CallError> {
    let me = &io[i];
    if !me.in_real.vrs.is_empty() {
        s.real.clear();
        s.real
            .extend(me.in_real.from.iter().map(|&(f, k)| io[f].real[k]));
        inst.set_real(&me.in_real.vrs, &s.real)?;
    }
    if !me.in_int.vrs.is_empty() {
        s.int.clear();
        s.int
            .extend(me.in_int.from.iter().map(|&(f, k)| io[f].int[k]));
        inst.set_integer(&me.in_int.vrs, &s.int)?;
    }
    if !me.in_bool.vrs.is_empty() {
        s.boolean.clear();
        s.boolean
            .extend(me.in_bool.from.iter().map(|&(f, k)| io[f].boolean[k]));
        inst.set_boolean(&me.in_bool.vrs, &s.boolean)?;
    }
    if !me.in_str.vrs.is_empty() {
        let vals: Vec<&str> = me
            .in_str
            .from
            .iter()
            .map(|&(f, k)| io[f].string[k].as_str())
            .collect();
        inst.set_string(&me.in_str.vrs, &vals)?;
    }
    Ok(())
}

pub(super) fn record(rec: &mut Recording, t: f64, io: &[Io]) {
    rec.data.push(t);
    for x in io {
        rec.data.extend(x.rec.iter().map(|&(ty, s)| match ty {
            VarType::Real => x.real[s],
            VarType::Integer => x.int[s] as f64,
            VarType::Boolean => f64::from(u8::from(x.boolean[s])),
            VarType::String | VarType::Binary => f64::NAN,
        }));
    }
}
