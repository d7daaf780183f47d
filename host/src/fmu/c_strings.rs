//! Strings across the FMI C API (fmi2String and fmi3String are both `const char*`): values to
//! set become NUL-terminated copies (a NUL inside a value is dropped, C strings cannot hold
//! it), values got are copied out at once (they are valid only until the FMU's next call; a
//! NULL is the empty string).

use std::ffi::{c_char, CStr, CString};

/// NUL-terminated copies of `values`.
pub fn owned(values: &[&str]) -> Vec<CString> {
    values
        .iter()
        .map(|v| {
            CString::new(*v)
                .unwrap_or_else(|_| CString::new(v.replace('\0', "")).unwrap_or_default())
        })
        .collect()
}

/// The pointers to pass for `owned` (valid while it lives).
pub fn pointers(owned: &[CString]) -> Vec<*const c_char> {
    owned.iter().map(|c| c.as_ptr()).collect()
}

/// Copies of the strings an FMU returned.
///
/// # Safety
/// Each pointer is NULL or a NUL-terminated string valid for this call.
pub unsafe fn read(raw: &[*const c_char]) -> Vec<String> {
    raw.iter()
        .map(|&p| {
            if p.is_null() {
                String::new()
            } else {
                // SAFETY: see the function doc.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strings_go_out_nul_terminated_and_come_back() {
        let owned = owned(&["a", "b\0c", ""]);
        let mut ptrs = pointers(&owned);
        ptrs.push(std::ptr::null());
        // SAFETY: pointers into `owned`, alive here, and a NULL.
        let back = unsafe { read(&ptrs) };
        assert_eq!(back, ["a", "bc", "", ""]);
    }
}
