//! The messages the instances of a run log, kept in order in one [`Log`] (the last `KEPT` of
//! them), so that an error can say what the FMUs said, including while they were freed after it.

use std::ffi::{CStr, c_char, c_int, c_void};
use std::fmt;
use std::sync::{Arc, Mutex};

const KEPT: usize = 64;

/// One message, as fmpy's log sink of the Python package records it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Record {
    pub instance: String,
    pub status: i32,
    pub category: String,
    pub message: String,
}

impl fmt::Display for Record {
    /// `[instance|Error|category] message`, the Python package's `fmu_log.LogRecord`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const LABELS: [&str; 6] = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"];
        let label = usize::try_from(self.status)
            .ok()
            .and_then(|s| LABELS.get(s));
        match label {
            Some(l) => write!(
                f,
                "[{}|{l}|{}] {}",
                self.instance, self.category, self.message
            ),
            None => write!(
                f,
                "[{}|{}|{}] {}",
                self.instance, self.status, self.category, self.message
            ),
        }
    }
}

/// The messages of every instance of a run, in the order they were logged (shared by its sinks).
#[derive(Clone, Default)]
pub struct Log(Arc<Mutex<Vec<Record>>>);

impl Log {
    fn push(&self, record: Record) {
        let mut records = self.0.lock().unwrap_or_else(|p| p.into_inner());
        if records.len() == KEPT {
            records.remove(0);
        }
        records.push(record);
    }

    /// The messages logged so far.
    pub fn records(&self) -> Vec<Record> {
        self.0.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}

/// What an instance logs to; its address is the instance's environment pointer.
pub struct Sink {
    /// The instance name, for FMI 3.0's callback, which does not pass it.
    pub(crate) instance: String,
    log: Log,
}

impl Sink {
    pub(crate) fn new(instance: &str, log: &Log) -> Box<Self> {
        Box::new(Sink {
            instance: instance.to_string(),
            log: log.clone(),
        })
    }

    fn push(&self, record: Record) {
        self.log.push(record);
    }

    /// The run's messages so far.
    pub(crate) fn records(&self) -> Vec<Record> {
        self.log.records()
    }
}

/// A C string as text ("" for null).
///
/// # Safety
/// `text` is null or a NUL-terminated string that lives for this call.
unsafe fn text(text: *const c_char) -> String {
    if text.is_null() {
        return String::new();
    }
    // SAFETY: not null and NUL-terminated by the caller's contract (the FMI logger's arguments).
    unsafe { CStr::from_ptr(text) }
        .to_string_lossy()
        .into_owned()
}

/// Called by `fmi2_logger.c` with the formatted text (FMI 2.0) and by [`fmi3_log_message`].
///
/// # Safety
/// `environment` is null or the `Sink` the instance was made with; the strings are null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sfjrm_master_record(
    environment: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: the master passes a live `Sink` as every instance's environment.
        let Some(sink) = (unsafe { environment.cast::<Sink>().as_ref() }) else {
            return;
        };
        // SAFETY: the strings are the callback's arguments, valid for the call.
        let (name, category, message) = unsafe { (text(instance), text(category), text(message)) };
        let instance = if name.is_empty() {
            sink.instance.clone()
        } else {
            name
        };
        sink.push(Record {
            instance,
            status,
            category,
            message,
        });
    });
}

unsafe extern "C" {
    /// fmi2CallbackLogger, defined in `fmi2_logger.c`.
    pub(crate) fn sfjrm_master_fmi2_logger(
        environment: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// fmi3LogMessageCallback.
///
/// # Safety
/// As [`sfjrm_master_record`].
pub(crate) unsafe extern "C" fn fmi3_log_message(
    environment: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the same arguments, with no instance name (the sink knows it).
    unsafe { sfjrm_master_record(environment, std::ptr::null(), status, category, message) }
}
