//! Get and set of variable values, for both FMI versions: one value per value reference
//! (every variable of these FMUs is a scalar, so FMI 3.0's nValues must equal
//! nValueReferences; FMI 2.0 passes one count for both), neither array NULL when there are
//! any, a fatal instance refused before any argument is read; the types and set rules are
//! the instance's ([`crate::instance`]). The version's independent variable `time` (FMI 3.0's,
//! [`Version::time_vr`](crate::version::Version)) is read as the current communication point
//! and never set. Strings and Binary values are returned as pointers into the instance's
//! buffers, valid until the next call on the instance. A type the FMU has no variables of is
//! refused for any value reference.

use std::ffi::CString;

use crate::c_args::{slice, slice_mut};
use crate::c_types::*;
use crate::c_values::CValue;
use crate::guard::{status, with};
use crate::instance::Instance;
use crate::model::Model;
use crate::state_machine::Call;
use crate::variables::{Value, VarType};

/// The values array of a get or set must have one element per value reference.
fn check_n_values<M: Model>(
    i: &Instance<M>,
    name: &str,
    nvr: usize,
    n_values: usize,
) -> Result<(), Fmi2Status> {
    if n_values == nvr {
        Ok(())
    } else {
        Err(i.error(&format!(
            "{name}: nValues = {n_values} but nValueReferences = {nvr}; every variable of this \
             FMU is a scalar, so they must be equal"
        )))
    }
}

/// The value references and values of a get or set as slices: one value per reference
/// ([`check_n_values`]), neither NULL when there are any.
///
/// # Safety
/// `vr` has `n` elements, `values` `n_values`, where not NULL.
unsafe fn arrays<'a, M: Model, T>(
    i: &Instance<M>,
    vr: *const Fmi2ValueReference,
    n: usize,
    values: *mut T,
    n_values: usize,
    name: &str,
) -> Result<(&'a [u32], &'a mut [T]), Fmi2Status> {
    // a fatal instance answers fatal whatever the arguments (before any of them is read)
    i.alive(name)?;
    check_n_values(i, name, n, n_values)?;
    // SAFETY: as the caller guarantees
    match unsafe { (slice(vr, n), slice_mut(values, n)) } {
        (Some(vrs), Some(vals)) => Ok((vrs, vals)),
        _ => Err(i.error(&format!("{name}: vr or value is NULL with nvr = {n}"))),
    }
}

/// The value reference of the version's independent variable, if a Real access names it.
fn time_in<M: Model>(i: &Instance<M>, ty: VarType, vrs: &[u32]) -> Option<u32> {
    let time = (i.version.time_vr?)(&i.d.spec);
    (ty == VarType::Real && vrs.contains(&time)).then_some(time)
}

/// The values of `vrs` into `out` (strings: pointers to the instance's buffers, valid until
/// the next call).
fn get_values<M: Model, T: CValue>(
    i: &mut Instance<M>,
    vrs: &[u32],
    out: &mut [T],
    name: &str,
) -> Fmi2Status {
    let values = match i.get(vrs, T::TYPE, name) {
        Ok(v) => v,
        Err(s) => return s,
    };
    if T::TYPE != VarType::String {
        for (o, &vr) in out.iter_mut().zip(vrs) {
            // the types were checked by get
            if let Some(v) = values.get(vr) {
                *o = T::from_value(v);
            }
        }
        return FMI2_OK;
    }
    let texts: Vec<CString> = vrs
        .iter()
        .map(|&vr| match values.get(vr) {
            Some(Value::String(s)) => CString::new(s.replace('\0', "")).expect("NULs removed"),
            _ => CString::default(),
        })
        .collect();
    i.strings = texts;
    for (o, cs) in out.iter_mut().zip(&i.strings) {
        // SAFETY: T is the C string pointer type when TYPE is String
        unsafe { *(o as *mut T as *mut Fmi2String) = cs.as_ptr() };
    }
    FMI2_OK
}

/// The values of `vrs` with the independent variable `time` among them (the current
/// communication point).
fn get_with_time<M: Model, T: CValue>(
    i: &mut Instance<M>,
    vrs: &[u32],
    out: &mut [T],
    time: u32,
    name: &str,
) -> Fmi2Status {
    if let Err(s) = i.allow(Call::Get, name) {
        return s;
    }
    for (o, &vr) in out.iter_mut().zip(vrs) {
        if vr == time {
            *o = T::from_value(&Value::Real(i.time));
            continue;
        }
        let s = get_values(i, &[vr], std::slice::from_mut(o), name);
        if s != FMI2_OK {
            return s;
        }
    }
    FMI2_OK
}

/// fmi2Get{Real,Integer,Boolean,String}, fmi3Get{Float64,Int32,Boolean,String}.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules: `vr` has `n` elements, `out` `n_values`.
pub unsafe fn get<M: Model, T: CValue>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    out: *mut T,
    n_values: usize,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| match arrays(i, vr, n, out, n_values, name) {
            Ok((vrs, out)) => match time_in(i, T::TYPE, vrs) {
                Some(time) => get_with_time(i, vrs, out, time, name),
                None => get_values(i, vrs, out, name),
            },
            Err(s) => s,
        })
    }
}

/// fmi2Set{Real,Integer,Boolean,String}, fmi3Set{Float64,Int32,Boolean,String}; the
/// independent variable is refused by name.
///
/// # Safety
/// FMI 2.0 / 3.0 pointer rules: `vr` has `n` elements, `values` `n_values`.
pub unsafe fn set<M: Model, T: CValue>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    values: *const T,
    n_values: usize,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            let (vrs, vals) = match arrays(i, vr, n, values as *mut T, n_values, name) {
                Ok(a) => a,
                Err(s) => return s,
            };
            if let Some(time) = time_in(i, T::TYPE, vrs) {
                return i.error(&format!(
                    "{name}: value reference {time} is the independent variable time, which only \
                     fmi3DoStep advances"
                ));
            }
            status(i.set(vrs, |k| vals[k].to_value(), name))
        })
    }
}

/// fmi3GetBinary: the sizes and pointers to copies of the bytes, valid until the next call on
/// this instance.
///
/// # Safety
/// FMI 3.0 pointer rules: `vr` has `n` elements, `sizes` and `out` `n_values`.
pub unsafe fn get_binary<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    sizes: *mut usize,
    out: *mut *const u8,
    n_values: usize,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            let (vrs, out) = match arrays(i, vr, n, out, n_values, name) {
                Ok(a) => a,
                Err(s) => return s,
            };
            let Some(sizes) = slice_mut(sizes, n) else {
                return i.error(&format!("{name}: valueSizes is NULL with nvr = {n}"));
            };
            let mut buffers = std::mem::take(&mut i.binaries);
            let values = match i.get(vrs, VarType::Binary, name) {
                Ok(v) => v,
                Err(s) => {
                    i.binaries = buffers;
                    return s;
                }
            };
            buffers.resize_with(vrs.len(), Vec::new);
            for (b, &vr) in buffers.iter_mut().zip(vrs) {
                b.clear();
                if let Some(Value::Binary(bytes)) = values.get(vr) {
                    b.extend_from_slice(bytes);
                }
            }
            for ((o, size), b) in out.iter_mut().zip(sizes.iter_mut()).zip(&buffers) {
                *o = b.as_ptr();
                *size = b.len();
            }
            i.binaries = buffers;
            FMI2_OK
        })
    }
}

/// fmi3SetBinary: each value is `sizes[k]` bytes at `values[k]` (NULL only when the size is 0).
///
/// # Safety
/// FMI 3.0 pointer rules: `vr` has `n` elements, `sizes` and `values` `n_values`, each value
/// `sizes[k]` bytes.
pub unsafe fn set_binary<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    sizes: *const usize,
    values: *const *const u8,
    n_values: usize,
    name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            let (vrs, vals) = match arrays(i, vr, n, values as *mut *const u8, n_values, name) {
                Ok(a) => a,
                Err(s) => return s,
            };
            let Some(sizes) = slice(sizes, n) else {
                return i.error(&format!("{name}: valueSizes is NULL with nvr = {n}"));
            };
            // SAFETY: the host passes sizes[k] readable bytes at vals[k] (slice checks NULL)
            let bytes = |k: usize| slice(vals[k], sizes[k]).map(|b| Value::Binary(b.to_vec()));
            status(i.set(vrs, bytes, name))
        })
    }
}

/// Get/Set of a type this FMU has no variables of (FMI 3.0's Float32, the 8-, 16- and 64-bit
/// and unsigned integers, Clock): nothing to do for no value references, else an error naming
/// what the first reference is.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn absent_type<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    name: &str,
    type_name: &str,
) -> Fmi2Status {
    unsafe {
        with::<M>(c, name, |i| {
            if let Err(s) = i.alive(name) {
                return s;
            }
            if n == 0 {
                return FMI2_OK;
            }
            let first = slice(vr, n).map(|v| v[0]);
            let time = i.version.time_vr.map(|t| t(&i.d.spec));
            let what = match first {
                None => "vr is NULL".to_string(),
                Some(r) if Some(r) == time => format!("value reference {r} is Float64"),
                Some(r) => match i.d.var(r) {
                    Some(v) => {
                        format!("value reference {r} ({:?}) is {}", v.name, v.ty.fmi3_name())
                    }
                    None => format!("value reference {r} is unknown"),
                },
            };
            i.error(&format!(
                "{name}: this FMU has no {type_name} variables ({what}); its variables are \
                 Float64, Int32, Boolean, String and Binary"
            ))
        })
    }
}
