//! What the two fuzz targets share: the FMI 2.0 and FMI 3.0 C APIs of a model called in-process
//! through the generic C functions the exported `extern "C"` functions call
//! (`sfjrm::fmi::ffi::fmi2::api::fmi2DoStep::<M>` and the rest, `sfjrm::fmi::ffi::fmi3::api::fmi3*`,
//! one line each in `export_fmu!`), so exactly the exported code path; the loggers of both
//! standards, and the invariants the standards and docs/fmi-behaviour.md guarantee for every call.
//! Each instance is only given its own standard's functions ([`Api::fmi3`]), which the runtime
//! checks: an instance given the other standard's function is refused.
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
use sfjrm::fmi::ffi::fmi2::api as fmi2;
use sfjrm::fmi::ffi::fmi3::LogMessage3;
use sfjrm::fmi::ffi::fmi3::api as fmi3;
use sfjrm::fmi::ffi::{Component, FmuState};
use sfjrm::fmi::state_machine::Interface;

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

/// Methods of [`Api`], one a line: `fn name(arguments) -> status => fmi3Function(its arguments) |
/// fmi2Function(its arguments);`, each calling the function of the instance's standard.
macro_rules! by_standard {
    ($(
        $(#[$doc:meta])*
        fn $name:ident($($arg:ident: $ty:ty),*) $(-> $ret:ty)?
            => $f3:ident($($a3:expr),*) | $f2:ident($($a2:expr),*);
    )*) => {
        $(
            $(#[$doc])*
            pub fn $name(&self, $($arg: $ty),*) $(-> $ret)? {
                // SAFETY: the instance and the FMU states are this model's, NULL, or garbage the
                // runtime refuses by its tag; every other pointer is a reference's or NULL.
                unsafe {
                    if self.fmi3 {
                        fmi3::$f3::<M>($($a3),*)
                    } else {
                        fmi2::$f2::<M>($($a2),*)
                    }
                }
            }
        )*
    };
}

/// The bytes' address, NULL when there are none.
fn non_empty(bytes: &[u8]) -> *const u8 {
    if bytes.is_empty() {
        null()
    } else {
        bytes.as_ptr()
    }
}

/// The slot's address, NULL when `None`.
fn or_null<T>(slot: Option<&mut T>) -> *mut T {
    slot.map_or(null_mut(), |s| s as *mut T)
}

/// The C signature of the vector getters (`fmi2GetDerivatives`, `fmi3GetEventIndicators`, ...).
pub type GetVector = unsafe fn(Component, *mut f64, usize) -> c_int;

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

/// What `fmi2Instantiate` passes for `fmuResourceLocation` (a URI; these FMUs read no resources).
pub const RESOURCES2: &CStr = c"file:///nonexistent/resources/";
/// What `fmi3Instantiate...` passes for `resourcePath` (a path ending in a separator).
pub const RESOURCES3: &CStr = c"/nonexistent/resources/";

/// One model's C API, in one standard: every call goes to the `fmi2*` functions, or, when
/// [`fmi3`](Api::fmi3) is set, to the `fmi3*` functions of the same meaning.
pub struct Api<M: Model> {
    /// FMI 3.0: the instances are made by `fmi3Instantiate...` and given the `fmi3*` functions.
    pub fmi3: bool,
    pub callbacks: CallbackFunctions,
    pub guid: std::ffi::CString,
    /// FMI 3.0's instantiationToken.
    pub token: std::ffi::CString,
    /// A Real output (read before a fingerprint, so that lazily computed outputs are fresh).
    pub output: u32,
    _model: std::marker::PhantomData<M>,
}

impl<M: Model> Api<M> {
    /// The standard of the run's instances, whose names and interfaces the checks use.
    pub fn standard(&self) -> sfjrm::fmi::state_machine::Standard {
        if self.fmi3 {
            sfjrm::fmi::state_machine::Standard::Fmi3
        } else {
            sfjrm::fmi::state_machine::Standard::Fmi2
        }
    }

    /// The API of FMI 3.0 if `fmi3`, else of FMI 2.0.
    pub fn new(fmi3: bool) -> Self {
        let output = M::INFO
            .variables
            .iter()
            .find(|v| v.causality == Causality::Output && v.ty == VarType::Real)
            .expect("a Real output")
            .vr;
        Api {
            fmi3,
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

    /// `fmi2Instantiate` (an FMI 2.0 API only).
    pub fn instantiate(&self, name: &CStr, kind: c_int, guid: &CStr, logging: bool) -> Component {
        assert!(!self.fmi3, "fmi2Instantiate through the FMI 3.0 API");
        // SAFETY: valid strings and callbacks that outlive the instance.
        unsafe {
            fmi2::fmi2Instantiate::<M>(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                RESOURCES2.as_ptr(),
                &self.callbacks,
                0,
                logging.into(),
            )
        }
    }

    /// `fmi3InstantiateCoSimulation` or `fmi3InstantiateModelExchange`, with or without a logger
    /// (an FMI 3.0 API only).
    pub fn instantiate3(
        &self,
        name: &CStr,
        interface: Interface,
        token: &CStr,
        logging: bool,
        logger: bool,
    ) -> Component {
        assert!(self.fmi3, "fmi3Instantiate... through the FMI 2.0 API");
        let logger = logger.then_some(log_message as LogMessage3);
        // SAFETY: valid strings, a callback that outlives the instance, no required
        // intermediate variables and no intermediate-update callback.
        unsafe {
            match interface {
                Interface::ModelExchange => fmi3::fmi3InstantiateModelExchange::<M>(
                    name.as_ptr(),
                    token.as_ptr(),
                    RESOURCES3.as_ptr(),
                    0,
                    logging.into(),
                    null_mut(),
                    logger,
                ),
                Interface::CoSimulation => fmi3::fmi3InstantiateCoSimulation::<M>(
                    name.as_ptr(),
                    token.as_ptr(),
                    RESOURCES3.as_ptr(),
                    0,
                    logging.into(),
                    0,
                    0,
                    null(),
                    0,
                    null_mut(),
                    logger,
                    null_mut(),
                ),
            }
        }
    }

    /// The serialized FMU state of `c` after a read of an output, or `None` where the instance
    /// refuses to give one (as a master sees it).
    pub fn fingerprint(&self, c: Component) -> Option<Vec<u8>> {
        let mut s = self.snapshot(c)?;
        let bytes = self.serialize(c, s);
        self.free_state(c, &mut s);
        bytes
    }

    /// The FMU state of `c` after a read of an output (the fingerprint's, not yet serialized).
    pub fn snapshot(&self, c: Component) -> Option<FmuState> {
        let mut x = 0.0;
        let _ = self.get_real(c, self.output, &mut x);
        let mut s: FmuState = null_mut();
        (self.get_state(c, &mut s) == OK).then_some(s)
    }

    pub fn serialize(&self, c: Component, s: FmuState) -> Option<Vec<u8>> {
        let mut size = 0usize;
        if self.serialized_size(c, s, &mut size) != OK {
            return None;
        }
        let mut buf = vec![0u8; size];
        (self.serialize_into(c, s, &mut buf) == OK).then_some(buf)
    }

    pub fn get_state(&self, c: Component, s: &mut FmuState) -> c_int {
        self.get_state_into(c, Some(s))
    }

    by_standard! {
        fn free_instance(c: Component) => fmi3FreeInstance(c) | fmi2FreeInstance(c);
        /// `fmi2GetReal` or `fmi3GetFloat64` of one value.
        fn get_real(c: Component, vr: u32, x: &mut f64) -> c_int => fmi3GetFloat64(c, &vr, 1, x, 1) | fmi2GetReal(c, &vr, 1, x);
        fn serialized_size(c: Component, s: FmuState, size: &mut usize) -> c_int => fmi3SerializedFMUStateSize(c, s, size) | fmi2SerializedFMUstateSize(c, s, size);
        /// `fmi2SerializeFMUstate` or `fmi3SerializeFMUState` into all of `buf`.
        fn serialize_into(c: Component, s: FmuState, buf: &mut [u8]) -> c_int => fmi3SerializeFMUState(c, s, buf.as_mut_ptr(), buf.len()) | fmi2SerializeFMUstate(c, s, buf.as_mut_ptr().cast(), buf.len());
        /// `fmi2DeSerializeFMUstate` or `fmi3DeserializeFMUState` of `bytes` (NULL when empty).
        fn deserialize(c: Component, bytes: &[u8], out: &mut FmuState) -> c_int => fmi3DeserializeFMUState(c, non_empty(bytes), bytes.len(), out) | fmi2DeSerializeFMUstate(c, non_empty(bytes).cast(), bytes.len(), out);
        fn set_state(c: Component, s: FmuState) -> c_int => fmi3SetFMUState(c, s) | fmi2SetFMUstate(c, s);
        /// `fmi2GetFMUstate` or `fmi3GetFMUState` into `slot` (NULL when `None`).
        fn get_state_into(c: Component, slot: Option<&mut FmuState>) -> c_int => fmi3GetFMUState(c, or_null(slot)) | fmi2GetFMUstate(c, or_null(slot));
        fn free_state(c: Component, s: &mut FmuState) -> c_int => fmi3FreeFMUState(c, s) | fmi2FreeFMUstate(c, s);
        fn exit_initialization_mode(c: Component) -> c_int => fmi3ExitInitializationMode(c) | fmi2ExitInitializationMode(c);
        fn terminate(c: Component) -> c_int => fmi3Terminate(c) | fmi2Terminate(c);
        fn reset(c: Component) -> c_int => fmi3Reset(c) | fmi2Reset(c);
        fn enter_event_mode(c: Component) -> c_int => fmi3EnterEventMode(c) | fmi2EnterEventMode(c);
        fn enter_continuous_time_mode(c: Component) -> c_int => fmi3EnterContinuousTimeMode(c) | fmi2EnterContinuousTimeMode(c);
        fn set_time(c: Component, t: f64) -> c_int => fmi3SetTime(c, t) | fmi2SetTime(c, t);
    }

    /// Setup, initialization mode and its end, as a master starts an instance (FMI 3.0:
    /// `fmi3EnterInitializationMode`, which takes the experiment, and its end).
    pub fn start(&self, c: Component) -> bool {
        // SAFETY: an instance of this model.
        unsafe {
            if self.fmi3 {
                fmi3::fmi3EnterInitializationMode::<M>(c, 0, 0.0, 0.0, 0, 0.0) == OK
                    && matches!(fmi3::fmi3ExitInitializationMode::<M>(c), OK | WARNING)
            } else {
                fmi2::fmi2SetupExperiment::<M>(c, 0, 0.0, 0.0, 0, 0.0) == OK
                    && fmi2::fmi2EnterInitializationMode::<M>(c) == OK
                    && matches!(fmi2::fmi2ExitInitializationMode::<M>(c), OK | WARNING)
            }
        }
    }
}
