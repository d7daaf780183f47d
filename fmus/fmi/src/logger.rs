//! Logging to the host through fmi2CallbackLogger or fmi3LogMessageCallback.
//!
//! FMI 2.0: the message is formatted in Rust and passed as the *format string* with every `%`
//! doubled and no variadic arguments: a host that printf-expands it shows the text, and a host
//! that cannot expand varargs (fmpy) shows it too. FMI 3.0's callback is not variadic and takes
//! the message as it is, where `#` marks a `#<valueReference>#` reference: every `#` is doubled
//! (its escape). Interior NULs are replaced. Errors and warnings always reach the host;
//! `logInfo`/`logCalls` only after fmi2SetDebugLogging / fmi3SetDebugLogging turned them on.
//! The status values are the same numbers in both versions (OK 0 .. Fatal 4).

use std::ffi::CString;

use crate::c_types::{
    Fmi2CallbackLogger, Fmi2ComponentEnvironment, Fmi2Status, FMI2_DISCARD, FMI2_ERROR, FMI2_FATAL,
    FMI2_OK, FMI2_WARNING,
};
use model_description::fmi3::c_types::Fmi3LogMessageCallback;

/// Log categories the suite's FMUs declare in modelDescription.xml.
pub const CATEGORIES: &[(&str, &str)] = &[
    ("logStatusWarning", "warnings"),
    (
        "logStatusError",
        "errors: illegal calls, bad arguments, failed steps",
    ),
    ("logStatusFatal", "fatal errors"),
    (
        "logStatusDiscard",
        "discarded steps (the instance is in stepFailed)",
    ),
    ("logInfo", "informational messages of the model"),
    ("logCalls", "every FMI call (debug)"),
];

/// The host's callback, of the version that instantiated.
#[derive(Clone, Copy)]
enum Sink {
    Fmi2(Fmi2CallbackLogger),
    Fmi3(Fmi3LogMessageCallback),
}

/// The host's logger and the debug-logging switches.
#[derive(Clone)]
pub struct Logger {
    sink: Sink,
    env: Fmi2ComponentEnvironment,
    pub(crate) debug: bool,
    /// Categories switched on by fmi2SetDebugLogging (empty = all of them).
    pub(crate) enabled: Vec<String>,
}

// The host's environment pointer is opaque to us and only handed back to the host's callback;
// FMI 2.0 lets an instance be used from any one thread at a time.
unsafe impl Send for Logger {}

impl Default for Logger {
    fn default() -> Logger {
        Logger {
            sink: Sink::Fmi2(None),
            env: std::ptr::null_mut(),
            debug: false,
            enabled: Vec::new(),
        }
    }
}

/// `%` doubled, NUL replaced: text safe to pass as a printf format with no arguments.
pub fn escape_format(message: &str) -> CString {
    escape(message, '%')
}

/// `#` doubled, NUL replaced: FMI 3.0 message text that shows as written.
pub fn escape_references(message: &str) -> CString {
    escape(message, '#')
}

fn escape(message: &str, special: char) -> CString {
    let s = message
        .replace(special, &format!("{special}{special}"))
        .replace('\0', "\\0");
    CString::new(s).expect("NULs were replaced")
}

impl Logger {
    pub(crate) fn new(
        callback: Fmi2CallbackLogger,
        env: Fmi2ComponentEnvironment,
        debug: bool,
    ) -> Logger {
        Logger {
            sink: Sink::Fmi2(callback),
            env,
            debug,
            enabled: Vec::new(),
        }
    }

    /// A logger through an FMI 3.0 host's fmi3LogMessageCallback.
    pub(crate) fn fmi3(
        callback: Fmi3LogMessageCallback,
        env: Fmi2ComponentEnvironment,
        debug: bool,
    ) -> Logger {
        Logger {
            sink: Sink::Fmi3(callback),
            env,
            debug,
            enabled: Vec::new(),
        }
    }

    #[inline]
    fn category_on(&self, category: &str) -> bool {
        self.debug && (self.enabled.is_empty() || self.enabled.iter().any(|c| c == category))
    }

    /// Pass one message to the host (if it gave a logger).
    pub fn log(&self, instance: &str, status: Fmi2Status, category: &str, message: &str) {
        match self.sink {
            Sink::Fmi2(Some(cb)) => {
                let name = escape_format(instance);
                let cat = escape_format(category);
                let msg = escape_format(message);
                // SAFETY: a host-provided fmi2CallbackLogger, called with valid NUL-terminated
                // strings and a format that has no conversion specifications left (every % is
                // doubled).
                unsafe { cb(self.env, name.as_ptr(), status, cat.as_ptr(), msg.as_ptr()) };
            }
            Sink::Fmi3(Some(cb)) => {
                let cat = escape_references(category);
                let msg = escape_references(message);
                // SAFETY: a host-provided fmi3LogMessageCallback, called with valid
                // NUL-terminated strings that live until it returns.
                unsafe { cb(self.env, status, cat.as_ptr(), msg.as_ptr()) };
            }
            Sink::Fmi2(None) | Sink::Fmi3(None) => {}
        }
    }

    /// An informational message, if debug logging is on for `category`.
    #[inline]
    pub fn log_ok(&self, instance: &str, category: &str, message: &str) {
        if self.category_on(category) {
            self.log(instance, FMI2_OK, category, message);
        }
    }

    /// A warning (always passed on).
    pub fn log_warning(&self, instance: &str, category: &str, message: &str) {
        self.log(instance, FMI2_WARNING, category, message);
    }

    /// An error (always passed on).
    pub fn log_error(&self, instance: &str, message: &str) {
        self.log(instance, FMI2_ERROR, "logStatusError", message);
    }

    /// A discarded step (always passed on).
    pub fn log_discard(&self, instance: &str, message: &str) {
        self.log(instance, FMI2_DISCARD, "logStatusDiscard", message);
    }

    /// A fatal error (always passed on).
    pub fn log_fatal(&self, instance: &str, message: &str) {
        self.log(instance, FMI2_FATAL, "logStatusFatal", message);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_is_doubled_and_nul_replaced() {
        assert_eq!(
            escape_format("100 % of %s\0x").to_str().unwrap(),
            "100 %% of %%s\\0x"
        );
        assert_eq!(
            escape_references("#3# is 100 %\0").to_str().unwrap(),
            "##3## is 100 %\\0"
        );
    }
}
