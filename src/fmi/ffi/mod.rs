//! The C boundary: the only `unsafe` code of the crate. The crate root denies `unsafe_code`,
//! every other module forbids it, and only this module allows it, so that the compiler rejects
//! `unsafe` anywhere else. Here every unsafe operation has its own `unsafe {}` block with its own
//! `// SAFETY:` comment, checked by the lints below.
//!
//! A call from the master goes through these parts, one file each:
//!
//! - [`export_fmu!`](crate::export_fmu) (`export.rs`): the exported `extern "C"` functions,
//!   each a one-line delegation to its adapter, generated once for a model type;
//! - [`calls`]: one adapter per FMI function, which turns the C arguments into Rust values and
//!   calls the safe [`Instance`](crate::fmi::instance::Instance) entry point; those of the
//!   Model Exchange functions are in [`model_exchange`];
//! - `boundary.rs`: the plumbing every adapter shares: the instance handle behind
//!   `fmi2Component` and its check, C arrays and strings as checked slices and `&str`,
//!   `catch_unwind` (a panic never crosses the boundary: it is logged and the instance becomes
//!   fatal), and the master's logger as a [`Sink`](crate::fmi::logging::Sink);
//! - `fmu_state_box.rs`: an `fmi2FMUstate` is a boxed
//!   [`Snapshot`](crate::fmi::fmu_state::Snapshot) behind a tag derived from the model's GUID,
//!   so that a freed state, an instance or another FMU's state passed as one is refused with a
//!   logged error.

#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]
#![deny(clippy::multiple_unsafe_ops_per_block)]

mod boundary;
pub use boundary::refuses_standard;
pub mod calls;
mod export;
pub mod fmi3;
mod fmu_state_box;
pub mod model_exchange;

use std::ffi::{CStr, c_char, c_int, c_void};

/// What an adapter's body gives: the entry point's status, or the status of a refused argument
/// (already logged).
type Outcome = Result<crate::fmi::logging::Status, crate::fmi::logging::Status>;

/// `fmi2Component`.
pub type Component = *mut c_void;
/// `fmi2FMUstate`.
pub type FmuState = *mut c_void;
/// `fmi2Boolean`.
pub type Boolean = c_int;
/// `fmi2CallbackLogger`.
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// `fmi3Boolean`: a C `bool`, one byte, taken as `u8` so that any byte is a valid value.
pub type Boolean3 = u8;
/// `fmi3LogMessageCallback` (no varargs: the message is not a format string).
pub type LogMessage3 = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

/// `fmi2EventInfo`.
#[repr(C)]
pub struct EventInfo {
    pub new_discrete_states_needed: Boolean,
    pub terminate_simulation: Boolean,
    pub nominals_of_continuous_states_changed: Boolean,
    pub values_of_continuous_states_changed: Boolean,
    pub next_event_time_defined: Boolean,
    pub next_event_time: f64,
}

/// What `fmi2GetTypesPlatform` returns.
pub const TYPES_PLATFORM: &CStr = c"default";
/// What `fmi2GetVersion` returns.
pub const VERSION: &CStr = c"2.0";
/// What `fmi3GetVersion` returns.
pub const VERSION3: &CStr = c"3.0";

/// What an exported function returns when it refuses an instance of the other standard.
pub trait Refused {
    fn refused() -> Self;
}

impl Refused for c_int {
    fn refused() -> Self {
        crate::fmi::logging::Status::Error as c_int
    }
}

impl Refused for () {
    fn refused() -> Self {}
}

/// (The instantiate functions, which take no instance and so never refuse one.)
impl Refused for Component {
    fn refused() -> Self {
        std::ptr::null_mut()
    }
}

/// The first argument of an exported function: the instance, or (for the instantiate functions)
/// the instance name, which is none.
pub trait FirstArgument {
    fn instance(self) -> Option<Component>;
}

impl FirstArgument for Component {
    fn instance(self) -> Option<Component> {
        Some(self)
    }
}

impl FirstArgument for *const c_char {
    fn instance(self) -> Option<Component> {
        None
    }
}
