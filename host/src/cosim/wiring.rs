//! The values a run moves between the instances of a [`System`]: per instance the outputs it
//! reads (one vector per type), the connected inputs it sets and where each one's value comes
//! from (the source instance and the slot in its output vector), and the recorded columns.
//!
//! Rules: an output is read once per step however many inputs it feeds; the inputs of one
//! type are set in one fmi2Set/fmi3Set call; every Real/Integer/Boolean output is recorded, in
//! .ssd order of the components and modelDescription order of the variables (Boolean as 0/1,
//! Integer as a number); String outputs are read and never recorded; Binary outputs (FMI 3.0)
//! are read only when connected, into buffers reused from step to step, and never recorded.
//! During initialization an instance's inputs are set only from instances already read in
//! that pass ([`set_inputs`] with `ready`), and again in later passes only when the values
//! they would get changed ([`InputValues`]).

use model_description::Causality;

use super::Naming;
use crate::fmu::instance::CallError;
use crate::fmu::{AnyInstance, VarType};
use crate::recording::Recording;
use crate::system::System;

/// Values moved for one instance: which outputs to read, which inputs to set from where.
#[derive(Default)]
pub(super) struct Io {
    pub out_real: Vec<u32>,
    pub out_int: Vec<u32>,
    pub out_bool: Vec<u32>,
    pub out_str: Vec<u32>,
    pub out_bin: Vec<u32>,
    pub real: Vec<f64>,
    pub int: Vec<i32>,
    pub boolean: Vec<bool>,
    pub string: Vec<String>,
    pub binary: Vec<Vec<u8>>,
    /// connected inputs per type
    in_real: Inputs,
    in_int: Inputs,
    in_bool: Inputs,
    in_str: Inputs,
    in_bin: Inputs,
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

    /// The value references of the inputs whose source instance is ready (all when `ready`
    /// is None); the filtered ones are gathered in `buf`.
    fn chosen<'a>(&'a self, ready: Option<&[bool]>, buf: &'a mut Vec<u32>) -> &'a [u32] {
        match ready {
            None => &self.vrs,
            Some(r) => {
                buf.clear();
                buf.extend(
                    self.vrs
                        .iter()
                        .zip(&self.from)
                        .filter(|(_, &(f, _))| r[f])
                        .map(|(&v, _)| v),
                );
                buf
            }
        }
    }

    /// The sources (instance, slot) of the inputs [`Self::chosen`] gives, in its order.
    fn sources<'a>(
        &'a self,
        ready: Option<&'a [bool]>,
    ) -> impl Iterator<Item = (usize, usize)> + 'a {
        self.from
            .iter()
            .copied()
            .filter(move |&(f, _)| ready.is_none_or(|r| r[f]))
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
                // read when connected (below), never recorded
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
        let s = match l.ty {
            VarType::Real => slot(&mut io[l.from].out_real, l.from_vr),
            VarType::Integer => slot(&mut io[l.from].out_int, l.from_vr),
            VarType::Boolean => slot(&mut io[l.from].out_bool, l.from_vr),
            VarType::String => slot(&mut io[l.from].out_str, l.from_vr),
            VarType::Binary => slot(&mut io[l.from].out_bin, l.from_vr),
        };
        let target = &mut io[l.to];
        match l.ty {
            VarType::Real => target.in_real.push(l.to_vr, l.from, s),
            VarType::Integer => target.in_int.push(l.to_vr, l.from, s),
            VarType::Boolean => target.in_bool.push(l.to_vr, l.from, s),
            VarType::String => target.in_str.push(l.to_vr, l.from, s),
            VarType::Binary => target.in_bin.push(l.to_vr, l.from, s),
        }
    }
    for x in &mut io {
        x.real = vec![0.0; x.out_real.len()];
        x.int = vec![0; x.out_int.len()];
        x.boolean = vec![false; x.out_bool.len()];
        x.string = vec![String::new(); x.out_str.len()];
        x.binary = vec![Vec::new(); x.out_bin.len()];
    }
    (io, columns)
}

pub(super) fn read_outputs(inst: &mut AnyInstance, io: &mut Io) -> Result<(), CallError> {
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
    if !io.out_bin.is_empty() {
        inst.get_binary(&io.out_bin, &mut io.binary)?;
    }
    Ok(())
}

/// Reusable buffers for input values (no allocation per step).
#[derive(Default)]
pub(super) struct Scratch {
    vrs: Vec<u32>,
    real: Vec<f64>,
    int: Vec<i32>,
    boolean: Vec<bool>,
}

/// How many Binary inputs one fmi3SetBinary call takes (their slices sit on the stack).
const BINARY_CHUNK: usize = 16;

/// Set instance `i`'s connected inputs from the outputs in `io`; with `ready`, only those
/// whose source instance `f` has `ready[f]` (initialization: the instances read so far).
pub(super) fn set_inputs(
    inst: &mut AnyInstance,
    io: &[Io],
    i: usize,
    s: &mut Scratch,
    ready: Option<&[bool]>,
) -> Result<(), CallError> {
    let me = &io[i];
    let vrs = me.in_real.chosen(ready, &mut s.vrs);
    if !vrs.is_empty() {
        s.real.clear();
        s.real
            .extend(me.in_real.sources(ready).map(|(f, k)| io[f].real[k]));
        inst.set_real(vrs, &s.real)?;
    }
    let vrs = me.in_int.chosen(ready, &mut s.vrs);
    if !vrs.is_empty() {
        s.int.clear();
        s.int
            .extend(me.in_int.sources(ready).map(|(f, k)| io[f].int[k]));
        inst.set_integer(vrs, &s.int)?;
    }
    let vrs = me.in_bool.chosen(ready, &mut s.vrs);
    if !vrs.is_empty() {
        s.boolean.clear();
        s.boolean
            .extend(me.in_bool.sources(ready).map(|(f, k)| io[f].boolean[k]));
        inst.set_boolean(vrs, &s.boolean)?;
    }
    let vrs = me.in_str.chosen(ready, &mut s.vrs);
    if !vrs.is_empty() {
        let vals: Vec<&str> = me
            .in_str
            .sources(ready)
            .map(|(f, k)| io[f].string[k].as_str())
            .collect();
        inst.set_string(vrs, &vals)?;
    }
    let vrs = me.in_bin.chosen(ready, &mut s.vrs);
    let mut from = me.in_bin.sources(ready);
    for chunk in vrs.chunks(BINARY_CHUNK) {
        let mut vals: [&[u8]; BINARY_CHUNK] = [&[]; BINARY_CHUNK];
        for v in vals.iter_mut().take(chunk.len()) {
            if let Some((f, k)) = from.next() {
                *v = &io[f].binary[k];
            }
        }
        inst.set_binary(chunk, &vals[..chunk.len()])?;
    }
    Ok(())
}

/// The values instance `i`'s connected inputs would be set to from the ready sources (Real by
/// its bits, so that a NaN compares equal to itself): the initialization sets an instance's
/// inputs again only when these changed.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct InputValues {
    real: Vec<u64>,
    int: Vec<i32>,
    boolean: Vec<bool>,
    string: Vec<String>,
    binary: Vec<Vec<u8>>,
}

impl InputValues {
    /// The values of instance `i`'s inputs whose source is ready.
    pub(super) fn of(io: &[Io], i: usize, ready: &[bool]) -> InputValues {
        let me = &io[i];
        let r = Some(ready);
        InputValues {
            real: me
                .in_real
                .sources(r)
                .map(|(f, k)| io[f].real[k].to_bits())
                .collect(),
            int: me.in_int.sources(r).map(|(f, k)| io[f].int[k]).collect(),
            boolean: me
                .in_bool
                .sources(r)
                .map(|(f, k)| io[f].boolean[k])
                .collect(),
            string: me
                .in_str
                .sources(r)
                .map(|(f, k)| io[f].string[k].clone())
                .collect(),
            binary: me
                .in_bin
                .sources(r)
                .map(|(f, k)| io[f].binary[k].clone())
                .collect(),
        }
    }
}

pub(super) fn record(rec: &mut Recording, t: f64, io: &[Io]) {
    rec.data.push(t);
    for x in io {
        rec.data.extend(x.rec.iter().map(|&(ty, s)| match ty {
            VarType::Real => x.real[s],
            VarType::Integer => x.int[s] as f64,
            VarType::Boolean => f64::from(u8::from(x.boolean[s])),
            // never in `rec` (module doc)
            VarType::String | VarType::Binary => f64::NAN,
        }));
    }
}
