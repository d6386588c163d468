//! What the two fuzz targets share: the FMI 2.0 and FMI 3.0 C APIs of a model called in-process
//! through the adapters the exported `extern "C"` functions delegate to (`sfjrm::fmi::ffi::fmi2::calls`
//! and `sfjrm::fmi::ffi::fmi3::calls`, one line each in `export_fmu!`), the loggers of both standards,
//! and the invariants the standards and docs/fmi-behaviour.md guarantee for every call.
//!
//! A status outside 0..=4 or `fmi2Fatal` is a finding (`Fatal` means the runtime caught a panic;
//! libFuzzer's panic hook also aborts on the panic itself, before it is caught). A call that
//! returns `fmi2Error` must leave the instance's serialized FMU state byte-identical.

#![allow(dead_code)]

use std::ffi::{CStr, c_char, c_int, c_void};
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering};

use sfjrm::fmi::Model;
use sfjrm::fmi::description::{Causality, VarType};
use sfjrm::fmi::ffi::fmi2::CallbackFunctions;
use sfjrm::fmi::ffi::fmi3::LogMessage3;
use sfjrm::fmi::ffi::{Component, FmuState};
use sfjrm::fmi::ffi::fmi2::calls;
use sfjrm::fmi::ffi::fmi3::calls as fmi3;
use sfjrm::fmi::state_machine::{Call, Interface};

pub use sfjrm::models::controller::SmcHgoController as Controller;
pub use sfjrm::models::plant::FlexibleJointPlant as Plant;
pub use sfjrm::models::sensor::EncoderSensor as Sensor;

pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const DISCARD: c_int = 2;
pub const ERROR: c_int = 3;
pub const FATAL: c_int = 4;
pub const ME: c_int = 0;
pub const CS: c_int = 1;

/// Messages of status Error or worse that the instances logged (all of this process).
pub static ERRORS_LOGGED: AtomicUsize = AtomicUsize::new(0);

/// The master's logger. The runtime passes the message as the format string (with '%'
/// escaped) and no further arguments, so the variadic part is never read.
unsafe extern "C" fn logger(
    _env: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    _category: *const c_char,
    message: *const c_char,
    _args: ...
) {
    if status >= ERROR {
        ERRORS_LOGGED.fetch_add(1, Ordering::Relaxed);
    }
    // The message must be a valid C string.
    assert!(!message.is_null(), "the logger got a NULL message");
    // SAFETY: non-null, NUL-terminated by the runtime.
    let _ = unsafe { CStr::from_ptr(message) };
}

/// The FMI 3.0 master's `logMessage` (no varargs, the instance environment first).
unsafe extern "C" fn log_message(
    _env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if status >= ERROR {
        ERRORS_LOGGED.fetch_add(1, Ordering::Relaxed);
    }
    assert!(
        !message.is_null() && !category.is_null(),
        "logMessage got a NULL message or category"
    );
    // SAFETY: non-null, NUL-terminated by the runtime.
    let _ = unsafe { (CStr::from_ptr(message), CStr::from_ptr(category)) };
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: plain libc calloc, as a master would pass it.
    unsafe { libc_calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut c_void) {
    // SAFETY: memory from `allocate` or NULL.
    unsafe { libc_free(p) }
}

unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

pub fn callbacks() -> CallbackFunctions {
    CallbackFunctions {
        logger: Some(logger),
        allocate_memory: Some(allocate),
        free_memory: Some(free),
        step_finished: None,
        component_environment: null_mut(),
    }
}

/// The checks every status must pass.
#[track_caller]
pub fn status_ok(what: &str, status: c_int) -> c_int {
    assert!(
        (OK..=FATAL).contains(&status),
        "{what} returned {status}, not an fmi2Status"
    );
    assert_ne!(status, FATAL, "{what} returned fmi2Fatal (a caught panic)");
    status
}

/// One model's C API.
pub struct Api<M: Model> {
    pub callbacks: CallbackFunctions,
    pub guid: std::ffi::CString,
    /// FMI 3.0's instantiationToken.
    pub token: std::ffi::CString,
    /// A Real output (read before a fingerprint, so that lazily computed outputs are fresh).
    pub output: u32,
    _model: std::marker::PhantomData<M>,
}

impl<M: Model> Api<M> {
    pub fn new() -> Self {
        let output = M::INFO
            .variables
            .iter()
            .find(|v| v.causality == Causality::Output && v.ty == VarType::Real)
            .expect("a Real output")
            .vr;
        Api {
            callbacks: callbacks(),
            guid: std::ffi::CString::new(M::INFO.guid).expect("GUID"),
            token: std::ffi::CString::new(M::INFO.instantiation_token).expect("token"),
            output,
            _model: std::marker::PhantomData,
        }
    }

    pub fn nx(&self) -> usize {
        M::INFO.states.len()
    }

    pub fn ni(&self) -> usize {
        M::INFO.event_indicators
    }

    pub fn instantiate(&self, name: &CStr, kind: c_int, guid: &CStr, logging: bool) -> Component {
        // SAFETY: valid strings and callbacks that outlive the instance.
        unsafe {
            calls::instantiate::<M>(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                &self.callbacks,
                logging.into(),
            )
        }
    }

    /// `fmi3InstantiateCoSimulation` or `fmi3InstantiateModelExchange`, with or without a logger.
    pub fn instantiate3(
        &self,
        name: &CStr,
        interface: Interface,
        token: &CStr,
        logging: bool,
        logger: bool,
    ) -> Component {
        let logger = logger.then_some(log_message as LogMessage3);
        // SAFETY: valid strings, a callback that outlives the instance.
        unsafe {
            fmi3::instantiate::<M>(
                interface,
                name.as_ptr(),
                token.as_ptr(),
                logging.into(),
                null_mut(),
                logger,
            )
        }
    }

    pub fn free_instance(&self, c: Component) {
        // SAFETY: an instance of this model or NULL.
        unsafe { calls::free_instance::<M>(c) }
    }

    /// The serialized FMU state of `c` after a read of an output, or `None` where the instance
    /// refuses to give one (as a master sees it).
    pub fn fingerprint(&self, c: Component) -> Option<Vec<u8>> {
        let mut x = 0.0;
        // SAFETY: one value reference, one value.
        let _ = unsafe { calls::get::<M, f64>(c, Call::GetFloat64, &self.output, 1, &mut x) };
        let mut s: FmuState = null_mut();
        // SAFETY: a writable slot.
        if unsafe { calls::get_fmu_state::<M>(c, &mut s) } != OK {
            return None;
        }
        let bytes = self.serialize(c, s);
        self.free_state(c, &mut s);
        bytes
    }

    /// The FMU state of `c` after a read of an output (the fingerprint's, not yet serialized).
    pub fn snapshot(&self, c: Component) -> Option<FmuState> {
        let mut x = 0.0;
        // SAFETY: one value reference, one value.
        let _ = unsafe { calls::get::<M, f64>(c, Call::GetFloat64, &self.output, 1, &mut x) };
        let mut s: FmuState = null_mut();
        // SAFETY: a writable slot.
        (unsafe { calls::get_fmu_state::<M>(c, &mut s) } == OK).then_some(s)
    }

    pub fn serialize(&self, c: Component, s: FmuState) -> Option<Vec<u8>> {
        let mut size = 0usize;
        // SAFETY: a state of this instance, a writable size.
        if unsafe { calls::serialized_fmu_state_size::<M>(c, s, &mut size) } != OK {
            return None;
        }
        let mut buf = vec![0u8; size];
        // SAFETY: `size` writable bytes.
        let st = unsafe { calls::serialize_fmu_state::<M>(c, s, buf.as_mut_ptr().cast(), size) };
        (st == OK).then_some(buf)
    }

    pub fn deserialize(&self, c: Component, bytes: &[u8], out: &mut FmuState) -> c_int {
        let p = if bytes.is_empty() {
            null()
        } else {
            bytes.as_ptr()
        };
        // SAFETY: `bytes.len()` readable bytes, a writable slot.
        unsafe { calls::deserialize_fmu_state::<M>(c, p.cast(), bytes.len(), out) }
    }

    pub fn set_state(&self, c: Component, s: FmuState) -> c_int {
        // SAFETY: a state got from this model (or NULL), checked by the runtime.
        unsafe { calls::set_fmu_state::<M>(c, s) }
    }

    pub fn get_state(&self, c: Component, s: &mut FmuState) -> c_int {
        // SAFETY: a writable slot.
        unsafe { calls::get_fmu_state::<M>(c, s) }
    }

    pub fn free_state(&self, c: Component, s: &mut FmuState) -> c_int {
        // SAFETY: a writable slot holding NULL or a state of this model.
        unsafe { calls::free_fmu_state::<M>(c, s) }
    }

    /// Setup, initialization mode and its end, as a master starts an instance.
    pub fn start(&self, c: Component) -> bool {
        // SAFETY: an instance of this model.
        unsafe {
            calls::setup_experiment::<M>(c, 0.0, 0, 0.0) == OK
                && calls::simple::<M>(c, Call::EnterInitializationMode) == OK
                && matches!(
                    calls::simple::<M>(c, Call::ExitInitializationMode),
                    OK | WARNING
                )
        }
    }
}
