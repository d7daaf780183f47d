//! The C arguments of an entry point as Rust values: an array (pointer and length) as a
//! slice, a string as `&str`. The FMI calling convention (both versions): an array of n > 0
//! elements must not be NULL, one of 0 elements may be; a string is NUL-terminated.
//! A NULL where it is not allowed is `None`, which the entry point reports in its own words.

use std::ffi::{c_char, CStr};

/// A slice from a C array; NULL with n > 0 is `None`.
///
/// # Safety
/// `p` must point to `n` valid elements when non-NULL.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the host guarantees n elements behind p (FMI calling convention).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A writable slice from a C array; NULL with n > 0 is `None`.
///
/// # Safety
/// `p` must point to `n` writable elements when non-NULL.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as above, writable.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A C string as UTF-8; NULL or not UTF-8 is `None`.
///
/// # Safety
/// `s` must be NULL or a NUL-terminated string.
pub(crate) unsafe fn text<'a>(s: *const c_char) -> Option<&'a str> {
    // SAFETY: checked for NULL; the host passes NUL-terminated strings.
    (!s.is_null())
        .then(|| unsafe { CStr::from_ptr(s) }.to_str().ok())
        .flatten()
}
