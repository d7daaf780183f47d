//! Where FMU log messages go (FMI 2.0 section 2.1.5, fmi2CallbackLogger; FMI 3.0 section
//! 2.3.1, fmi3LogMessageCallback).
//!
//! FMI 2.0: the variadic C logger in `logger.c` formats each message and calls
//! [`marths_log_sink`] with the `componentEnvironment` it was given, which is a pointer to
//! this instance's [`LogSink`]. FMI 3.0's callback is not variadic (the message comes
//! formatted): [`fmi3_logger`] takes it directly, with the instanceEnvironment pointing to the
//! sink. The sink keeps the most recent messages (so that an error can quote what the
//! FMU said before it failed) and echoes warnings and errors to stderr when asked to.

use std::collections::VecDeque;
use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

use super::ffi;

/// One FMI call the host made and what it returned, as an FMI call logger sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FmiCall<'a> {
    /// The instance name.
    pub instance: &'a str,
    /// The FMI function (`fmi2DoStep`, `fmi3GetFloat64`, ...).
    pub call: &'static str,
    /// The status it returned (`fmi2OK`, `fmi3Discard`, ...).
    pub status: &'static str,
}

impl std::fmt::Display for FmiCall<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {} -> {}", self.instance, self.call, self.status)
    }
}

/// An FMI call logger: called after every FMI call an instance makes through the checked API
/// ([`super::Instance`], [`super::Instance3`]; the raw calls of the misuse check are not
/// logged), on the thread that made it.
pub type CallLogger = std::sync::Arc<dyn Fn(&FmiCall) + Send + Sync>;

/// How many recent messages an instance keeps for error reports.
const KEEP: usize = 32;

/// One message an FMU logged.
#[derive(Clone, Debug, PartialEq)]
pub struct LogRecord {
    pub status: ffi::Status,
    pub category: String,
    pub text: String,
}

impl std::fmt::Display for LogRecord {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "[{}] {}: {}",
            ffi::status_name(self.status),
            self.category,
            self.text
        )
    }
}

/// The receiving end of one instance's log.
#[derive(Debug)]
pub struct LogSink {
    /// Instance name, used when echoing.
    pub instance: String,
    /// Print messages of status warning and worse to stderr as they arrive.
    pub echo: bool,
    recent: Mutex<VecDeque<LogRecord>>,
}

impl LogSink {
    pub fn new(instance: &str, echo: bool) -> LogSink {
        LogSink {
            instance: instance.to_string(),
            echo,
            recent: Mutex::new(VecDeque::new()),
        }
    }

    fn push(&self, record: LogRecord) {
        if self.echo && record.status != ffi::OK {
            eprintln!("{}: {record}", self.instance);
        }
        let mut q = self.recent.lock().unwrap_or_else(|p| p.into_inner());
        if q.len() == KEEP {
            q.pop_front();
        }
        q.push_back(record);
    }

    /// The messages kept so far (oldest first).
    pub fn recent(&self) -> Vec<LogRecord> {
        self.recent
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .iter()
            .cloned()
            .collect()
    }

    /// Take the kept messages, leaving none.
    pub fn drain(&self) -> Vec<LogRecord> {
        self.recent
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .drain(..)
            .collect()
    }
}

extern "C" {
    /// The variadic logger of `logger.c`.
    fn marths_fmi2_logger(
        env: ffi::ComponentEnvironment,
        instance: ffi::FmiString,
        status: ffi::Status,
        category: ffi::FmiString,
        message: ffi::FmiString,
        ...
    );
}

/// The logger function to put into `fmi2CallbackFunctions`.
pub fn c_logger() -> ffi::CallbackLogger {
    Some(marths_fmi2_logger)
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: logger.c passes NUL-terminated strings (or ""), valid for this call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// Called by `logger.c` with the formatted message. Never unwinds into C.
///
/// # Safety
/// `env` is null or the `LogSink` pointer the master passed as componentEnvironment; the
/// strings are NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn marths_log_sink(
    env: *mut c_void,
    _instance: *const c_char,
    status: ffi::Status,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: as this function's.
    unsafe { deliver(env, status, category, message) }
}

/// The fmi3LogMessageCallback to pass to fmi3InstantiateCoSimulation. Never unwinds into C.
///
/// # Safety
/// `env` is null or the `LogSink` pointer the master passed as instanceEnvironment; the
/// strings are null or NUL-terminated.
pub unsafe extern "C" fn fmi3_logger(
    env: *mut c_void,
    status: ffi::Status,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: as this function's.
    unsafe { deliver(env, status, category, message) }
}

/// Push one message into the sink `env` points to (stderr when it is null).
///
/// # Safety
/// As [`marths_log_sink`].
unsafe fn deliver(
    env: *mut c_void,
    status: ffi::Status,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        let record = LogRecord {
            status,
            category: text(category),
            text: text(message),
        };
        if env.is_null() {
            eprintln!("FMU log (no environment): {record}");
            return;
        }
        // SAFETY: see the function doc: env points to a live LogSink.
        let sink = unsafe { &*(env as *const LogSink) };
        sink.push(record);
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CString;

    #[test]
    fn c_logger_formats_printf_arguments() {
        let sink = LogSink::new("t", false);
        let fmt = CString::new("x = %d, s = %s, %.3f").unwrap();
        let s = CString::new("hello").unwrap();
        let cat = CString::new("logInfo").unwrap();
        let inst = CString::new("t").unwrap();
        // SAFETY: the sink outlives the call; the format matches the arguments.
        unsafe {
            marths_fmi2_logger(
                &sink as *const LogSink as *mut c_void,
                inst.as_ptr(),
                ffi::WARNING,
                cat.as_ptr(),
                fmt.as_ptr(),
                42i32,
                s.as_ptr(),
                1.5f64,
            );
        }
        let r = sink.recent();
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].text, "x = 42, s = hello, 1.500");
        assert_eq!(r[0].category, "logInfo");
        assert_eq!(r[0].status, ffi::WARNING);
    }

    #[test]
    fn the_fmi3_logger_takes_the_message_as_it_is() {
        let sink = LogSink::new("t", false);
        let msg = CString::new("100% done").unwrap();
        let cat = CString::new("logStatusWarning").unwrap();
        // SAFETY: the sink outlives the call.
        unsafe {
            fmi3_logger(
                &sink as *const LogSink as *mut c_void,
                ffi::WARNING,
                cat.as_ptr(),
                msg.as_ptr(),
            );
            fmi3_logger(
                &sink as *const LogSink as *mut c_void,
                ffi::OK,
                std::ptr::null(),
                std::ptr::null(),
            );
        }
        let r = sink.drain();
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].text, "100% done");
        assert_eq!(r[0].category, "logStatusWarning");
        assert_eq!((r[1].text.as_str(), r[1].category.as_str()), ("", ""));
    }

    #[test]
    fn long_messages_are_not_truncated_and_old_ones_are_dropped() {
        let sink = LogSink::new("t", false);
        let long = "y".repeat(5000);
        let arg = CString::new(long.clone()).unwrap();
        let fmt = CString::new("%s!").unwrap();
        for _ in 0..(KEEP + 3) {
            // SAFETY: as above.
            unsafe {
                marths_fmi2_logger(
                    &sink as *const LogSink as *mut c_void,
                    std::ptr::null(),
                    ffi::OK,
                    std::ptr::null(),
                    fmt.as_ptr(),
                    arg.as_ptr(),
                );
            }
        }
        let r = sink.drain();
        assert_eq!(r.len(), KEEP);
        assert_eq!(r[0].text, format!("{long}!"));
        assert!(sink.recent().is_empty());
    }
}
