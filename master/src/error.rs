//! What can go wrong, said so that the user knows which file or call to look at.

use std::fmt;
use std::path::PathBuf;

use crate::log::{Record, Sink};

#[derive(Debug)]
pub enum Error {
    /// The archive cannot be opened or unpacked.
    Archive { path: PathBuf, reason: String },
    /// The archive's modelDescription.xml is missing or not a description this master can use.
    Description { path: PathBuf, reason: String },
    /// The platform's binary is missing, cannot be loaded or lacks a function.
    Binary { path: PathBuf, reason: String },
    /// An FMI function returned a status above Warning (or an instance could not be made): the
    /// function, the status (3 Error, 4 Fatal, 2 Discard; None for a null instance) and the
    /// messages the FMU logged before it returned.
    Call {
        instance: String,
        function: &'static str,
        status: Option<i32>,
        logged: Vec<Record>,
    },
    /// A case this master cannot run as given.
    Case(String),
}

impl Error {
    pub(crate) fn case(text: impl Into<String>) -> Self {
        Error::Case(text.into())
    }
}

/// Ok for OK and Warning; above (Discard too, as fmpy), the failed call with the run's messages.
pub(crate) fn checked(sink: &Sink, function: &'static str, status: i32) -> Result<(), Error> {
    if status <= 1 {
        return Ok(());
    }
    Err(Error::Call {
        instance: sink.instance.clone(),
        function,
        status: Some(status),
        logged: sink.records(),
    })
}

/// fmpy's names of the statuses (its FMICallException says "failed with status 3 (error)").
pub fn status_label(status: i32) -> &'static str {
    match status {
        0 => "ok",
        1 => "warning",
        2 => "discard",
        3 => "error",
        4 => "fatal",
        5 => "pending",
        _ => "illegal return code",
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Archive { path, reason } => write!(f, "{}: {reason}", path.display()),
            Error::Description { path, reason } => {
                write!(f, "{}: modelDescription.xml: {reason}", path.display())
            }
            Error::Binary { path, reason } => write!(f, "{}: {reason}", path.display()),
            Error::Call {
                instance,
                function,
                status,
                logged,
            } => {
                match status {
                    Some(s) => write!(
                        f,
                        "{function} failed with status {s} ({})",
                        status_label(*s)
                    )?,
                    None => write!(f, "{function} returned no instance")?,
                }
                write!(f, " [{instance}]")?;
                for record in logged.iter().filter(|r| r.status >= 2) {
                    write!(f, "; {record}")?;
                }
                Ok(())
            }
            Error::Case(text) => f.write_str(text),
        }
    }
}

impl std::error::Error for Error {}
