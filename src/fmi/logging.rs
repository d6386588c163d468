//! Log categories and the one place where messages are filtered and sent to the master.

/// FMI 2.0 status codes, ordered by severity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

/// The categories declared in every model description (build.rs checks the XML lists exactly
/// these, in this order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    StatusWarning,
    StatusDiscard,
    StatusError,
    StatusFatal,
    FmiCalls,
}

impl Category {
    pub const ALL: [Category; 5] = [
        Category::StatusWarning,
        Category::StatusDiscard,
        Category::StatusError,
        Category::StatusFatal,
        Category::FmiCalls,
    ];

    pub const fn name(self) -> &'static str {
        match self {
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
            Category::FmiCalls => "logFmiCalls",
        }
    }

    const fn bit(self) -> u8 {
        1 << self as u8
    }

    /// The category of a message with this status (`None` for plain information).
    pub const fn of_status(status: Status) -> Option<Category> {
        match status {
            Status::Warning => Some(Category::StatusWarning),
            Status::Discard => Some(Category::StatusDiscard),
            Status::Error => Some(Category::StatusError),
            Status::Fatal => Some(Category::StatusFatal),
            Status::Ok | Status::Pending => None,
        }
    }
}

/// Name of the category that switches all the others.
pub const LOG_ALL: &str = "logAll";

/// Receives the messages that pass the filter (the FFI layer forwards them to the C callback).
pub trait Sink: Send {
    fn log(&self, status: Status, category: &str, message: &str);
}

/// Which categories are on. Status messages (warnings, errors) are on by default so that a
/// master always learns why a call failed; `logFmiCalls` follows `loggingOn`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Filter(u8);

impl Filter {
    pub fn new(logging_on: bool) -> Self {
        let status = Category::StatusWarning.bit()
            | Category::StatusDiscard.bit()
            | Category::StatusError.bit()
            | Category::StatusFatal.bit();
        Filter(if logging_on {
            status | Category::FmiCalls.bit()
        } else {
            status
        })
    }

    pub fn enabled(self, c: Category) -> bool {
        self.0 & c.bit() != 0
    }

    /// `fmi2SetDebugLogging`: with no categories, `on` applies to all; otherwise to the named
    /// ones. An unknown name is an error and changes nothing.
    pub fn set(&mut self, on: bool, names: &[&str]) -> Result<(), String> {
        let mut mask = 0u8;
        if names.is_empty() {
            mask = Category::ALL.iter().fold(0, |m, c| m | c.bit());
        }
        for name in names {
            if *name == LOG_ALL {
                mask |= Category::ALL.iter().fold(0, |m, c| m | c.bit());
            } else if let Some(c) = Category::ALL.iter().find(|c| c.name() == *name) {
                mask |= c.bit();
            } else {
                let known: Vec<_> = Category::ALL.iter().map(|c| c.name()).collect();
                return Err(format!(
                    "unknown log category \"{name}\" (declared: {}, {LOG_ALL})",
                    known.join(", ")
                ));
            }
        }
        if on {
            self.0 |= mask;
        } else {
            self.0 &= !mask;
        }
        Ok(())
    }
}

/// A sink that records every message it receives, for the tests.
#[cfg(test)]
#[derive(Clone, Default)]
pub(crate) struct Recorder(std::sync::Arc<std::sync::Mutex<Vec<(Status, String)>>>);

#[cfg(test)]
impl Sink for Recorder {
    fn log(&self, status: Status, _category: &str, message: &str) {
        self.0.lock().unwrap().push((status, message.to_owned()));
    }
}

#[cfg(test)]
impl Recorder {
    pub(crate) fn messages(&self) -> Vec<(Status, String)> {
        self.0.lock().unwrap().clone()
    }

    pub(crate) fn last(&self) -> String {
        self.messages()
            .last()
            .map(|m| m.1.clone())
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_are_reported_even_without_debug_logging() {
        let f = Filter::new(false);
        assert!(f.enabled(Category::StatusError));
        assert!(!f.enabled(Category::FmiCalls));
    }

    #[test]
    fn unknown_category_is_refused_and_changes_nothing() {
        let mut f = Filter::new(false);
        let before = f;
        assert!(f.set(true, &["logFmiCalls", "logNonsense"]).is_err());
        assert_eq!(f, before);
        f.set(true, &["logAll"]).unwrap();
        assert!(f.enabled(Category::FmiCalls));
        f.set(false, &[]).unwrap();
        assert!(!f.enabled(Category::StatusError));
    }
}
