//! The one error type of the library: [`Error`]. Its variant is the kind (match on it), its
//! fields name what it is about (the FMU file, the instance, the variable, the FMI call, the
//! simulated time), and its message (`Display`) says the cause and the remedy in words.
//!
//! The messages speak of this library's names (fields of [`crate::SimulateOptions`],
//! [`crate::Limit`], methods of [`crate::System`]); an application with a command line puts
//! its own option names in front where it reports them (its start-value option before an
//! [`Error::StartValue`], its limit option before an [`Error::Limit`], the option of an
//! [`Error::Options`] field).

use std::path::PathBuf;

/// The `message` field of an [`Error`] (every variant has one), by reference or by mutable
/// reference as the expression is.
macro_rules! message_of {
    ($e:expr) => {
        match $e {
            Error::Fmu { message, .. }
            | Error::System { message, .. }
            | Error::StartValue { message, .. }
            | Error::Instance { message, .. }
            | Error::Variable { message, .. }
            | Error::Limit { message, .. }
            | Error::Call { message, .. }
            | Error::Output { message, .. }
            | Error::Options { message, .. }
            | Error::Realtime { message }
            | Error::DeadlineMissed { message, .. }
            | Error::Recording { message, .. }
            | Error::Io { message, .. }
            | Error::Timeout { message, .. } => message,
        }
    };
}

/// What went wrong in a call of this library.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An FMU could not be read or loaded: its archive or directory, modelDescription.xml,
    /// binary, exported functions or runtime.
    #[error("{message}")]
    Fmu { path: PathBuf, message: String },
    /// An SSP file could not be read, or does not describe a valid system (components,
    /// connectors, connections, parameter bindings, execution order). `path` is the .ssd or
    /// .ssp file.
    #[error("{message}")]
    System { path: PathBuf, message: String },
    /// A start value could not be applied. `assignment` is as given
    /// (`INSTANCE.VARIABLE=VALUE` for a system, `VARIABLE=VALUE` for an FMU alone); `instance`
    /// and `variable` are set once the assignment could be split.
    #[error("{assignment}: {message}")]
    StartValue {
        assignment: String,
        instance: Option<String>,
        variable: Option<String>,
        message: String,
    },
    /// An instance named by the caller is not in the system.
    #[error("{message}")]
    Instance { instance: String, message: String },
    /// A variable named by the caller does not exist, or cannot be used as asked (set, read,
    /// recorded). `instance` is the instance, or the FMU's model identifier where no instance
    /// is involved.
    #[error("{message}")]
    Variable {
        instance: String,
        variable: String,
        message: String,
    },
    /// A [`crate::Limit`] names no instance of the system or no Real output of it.
    #[error("{instance}.{variable}: {message}")]
    Limit {
        instance: String,
        variable: String,
        message: String,
    },
    /// An FMI call failed or was refused: `call` is the FMI function (`fmi2DoStep`,
    /// `fmi3EnterInitializationMode`, ...) or the host's step of the run that made it,
    /// `time` the simulated time when the run had one.
    #[error("{message}")]
    Call {
        instance: String,
        call: String,
        time: Option<f64>,
        message: String,
    },
    /// An output of an instance diverged (not finite) or left its interlock range, which
    /// stops a run ([`crate::divergence`], [`crate::interlock`]).
    #[error("{message}")]
    Output {
        instance: String,
        variable: String,
        time: Option<f64>,
        value: f64,
        message: String,
    },
    /// An option of a run is out of range: `option` names the field (of
    /// [`crate::SimulateOptions`], [`crate::Realtime`], [`crate::cosim::Config`]), `value` is
    /// the value given.
    #[error("{option} = {value}: {message}")]
    Options {
        option: &'static str,
        value: String,
        message: String,
    },
    /// A paced run could not get its real-time rights ([`crate::realtime_rights`]).
    #[error("{message}")]
    Realtime { message: String },
    /// Step `step` (ending at simulated time `time_s`) of a paced run missed its deadline
    /// under the overrun policy [`crate::pacing::OnOverrun::Stop`]; the rows so far are kept.
    #[error("{message}")]
    DeadlineMissed {
        step: u64,
        time_s: f64,
        message: String,
    },
    /// A column of a [`crate::Recording`] does not fit what was asked of it (a column to set
    /// with another number of rows, an output to select that was not recorded).
    #[error("{message}")]
    Recording { column: String, message: String },
    /// A file could not be read or written.
    #[error("{message}")]
    Io { path: PathBuf, message: String },
    /// A run stopped before its stop time because its wall-time budget
    /// ([`crate::SimulateOptions::timeout`]) ran out; the rows so far are kept.
    #[error("{message}")]
    Timeout { seconds: f64, message: String },
}

impl Error {
    pub(crate) fn fmu(path: impl AsRef<std::path::Path>, message: impl Into<String>) -> Error {
        Error::Fmu {
            path: path.as_ref().to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn system(path: impl AsRef<std::path::Path>, message: impl Into<String>) -> Error {
        Error::System {
            path: path.as_ref().to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn io(path: impl AsRef<std::path::Path>, message: impl Into<String>) -> Error {
        Error::Io {
            path: path.as_ref().to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn options(
        option: &'static str,
        value: impl std::fmt::Display,
        message: impl Into<String>,
    ) -> Error {
        Error::Options {
            option,
            value: value.to_string(),
            message: message.into(),
        }
    }

    pub(crate) fn variable(
        instance: impl Into<String>,
        variable: impl Into<String>,
        message: impl Into<String>,
    ) -> Error {
        Error::Variable {
            instance: instance.into(),
            variable: variable.into(),
            message: message.into(),
        }
    }

    /// The same error with its message put after `context` (`CONTEXT: MESSAGE`), its kind
    /// and fields kept.
    pub fn context(mut self, context: impl std::fmt::Display) -> Error {
        if let Some(m) = self.message_mut() {
            *m = format!("{context}: {m}");
        }
        self
    }

    /// The message without the parts that the variant's `Display` adds in front.
    pub fn message(&self) -> &str {
        message_of!(self)
    }

    /// Add `more` to the end of the message (a note of the run that the error stopped).
    pub(crate) fn append(&mut self, more: std::fmt::Arguments) {
        if let Some(m) = self.message_mut() {
            m.push_str(&more.to_string());
        }
    }

    fn message_mut(&mut self) -> Option<&mut String> {
        match self {
            // their Display starts with what they are about (the assignment, the limit's
            // output, the option): they keep their message
            Error::StartValue { .. } | Error::Limit { .. } | Error::Options { .. } => None,
            other => Some(message_of!(other)),
        }
    }
}

/// For applications whose errors are text: `?` turns an [`Error`] into its message.
impl From<Error> for String {
    fn from(e: Error) -> String {
        e.to_string()
    }
}

/// The result of a call of this library.
pub type Result<T, E = Error> = std::result::Result<T, E>;
