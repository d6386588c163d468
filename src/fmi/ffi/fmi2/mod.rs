//! The FMI 2.0 layer: its C types, the table of its C functions (`table.rs`), its generic
//! functions ([`api`]), where the C arguments become checked values, and the adapters of its own
//! functions ([`calls`], [`model_exchange`]; those both standards share are
//! [`adapters`](super::adapters)). Its names and state table are
//! [`state_machine::fmi2`](crate::fmi::state_machine::fmi2).

use std::ffi::{CStr, c_char, c_int, c_void};

pub mod api;
pub mod calls;
pub mod model_exchange;
mod table;

/// `fmi2Boolean`.
pub type Boolean = c_int;
/// `fmi2CallbackLogger`.
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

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
