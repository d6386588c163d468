//! The master's logger callbacks as [`Sink`]s: FMI 2.0's `fmi2CallbackLogger` (a format string)
//! and FMI 3.0's `fmi3LogMessageCallback` (a message as it is), each with the environment the
//! master passes back to it.

use std::ffi::{CString, c_int, c_void};

use super::fmi2::{CallbackFunctions, LoggerFn};
use super::fmi3::LogMessage3;
use crate::fmi::logging::{Sink, Status};

/// `s` as a C string (NUL bytes, which C cannot hold, are dropped).
fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', "")).unwrap_or_default()
}

/// The FMI 2.0 master's logger and its `componentEnvironment`, from `fmi2CallbackFunctions`.
pub struct MasterLogger {
    logger: LoggerFn,
    environment: *mut c_void,
}

/// The logger of the callbacks at `functions`; `None` when `functions` or its logger is NULL.
///
/// # Safety
/// `functions` is NULL or points at the master's `fmi2CallbackFunctions`, whose logger accepts
/// its `componentEnvironment` for as long as the instance lives.
pub unsafe fn fmi2_logger(functions: *const CallbackFunctions) -> Option<MasterLogger> {
    // SAFETY: NULL or the master's callback struct, by the contract.
    let functions = unsafe { functions.as_ref() }?;
    Some(MasterLogger {
        logger: functions.logger?,
        environment: functions.component_environment,
    })
}

impl MasterLogger {
    /// The logger of the instance `instance_name`.
    pub fn for_instance(self, instance_name: &str) -> CLogger {
        CLogger {
            logger: self.logger,
            environment: self.environment,
            instance_name: c_text(instance_name),
        }
    }
}

/// The FMI 2.0 master's logger callback, with the environment and instance name it is called
/// with.
pub struct CLogger {
    logger: LoggerFn,
    environment: *mut c_void,
    instance_name: CString,
}

// SAFETY: FMI 2.0 lets an instance be used from any one thread at a time; the master's
// environment pointer travels with the instance it was given for.
unsafe impl Send for CLogger {}

impl Sink for CLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        // The message is the format string: escape '%' so that formatting loggers print it as is.
        let message = c_text(&message.replace('%', "%%"));
        let category = c_text(category);
        // SAFETY: the master's callback with its environment (the contract of `fmi2_logger`);
        // the strings live until it returns.
        unsafe {
            (self.logger)(
                self.environment,
                self.instance_name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// The FMI 3.0 master's `logMessage` callback and its instance environment. The message is
/// passed as it is (FMI 3.0's logger takes no format string).
pub struct CLogger3 {
    logger: LogMessage3,
    environment: *mut c_void,
}

/// The FMI 3.0 master's logger; `None` when it passed none (FMI 3.0 allows NULL).
///
/// # Safety
/// `logger` is NULL or the master's callback, which accepts `environment` for as long as the
/// instance lives.
pub unsafe fn fmi3_logger(
    environment: *mut c_void,
    logger: Option<LogMessage3>,
) -> Option<CLogger3> {
    Some(CLogger3 {
        logger: logger?,
        environment,
    })
}

// SAFETY: as for `CLogger`: an instance is used from one thread at a time, its environment with it.
unsafe impl Send for CLogger3 {}

impl Sink for CLogger3 {
    fn log(&self, status: Status, category: &str, message: &str) {
        let message = c_text(message);
        let category = c_text(category);
        // SAFETY: the master's callback with its environment (the contract of `fmi3_logger`);
        // the strings live until it returns.
        unsafe {
            (self.logger)(
                self.environment,
                status as c_int,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// Where the messages of an FMI 3.0 instance go whose master passed no `logMessage`: nowhere.
pub struct NullSink;

impl Sink for NullSink {
    fn log(&self, _status: Status, _category: &str, _message: &str) {}
}
