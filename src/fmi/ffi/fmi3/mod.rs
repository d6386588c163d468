//! The FMI 3.0 layer: its C types, the table of its C functions (`table.rs`), its generic
//! functions ([`api`]) and the adapters of its functions ([`calls`]; those both standards share
//! are [`adapters`](super::adapters)). Its names,
//! state table and the functions for what these FMUs do not have are
//! [`state_machine::fmi3`](crate::fmi::state_machine::fmi3).

use std::ffi::{CStr, c_char, c_int, c_void};

pub mod api;
pub mod calls;
mod table;

/// `fmi3Boolean`: a C `bool`, one byte, taken as `u8` so that any byte is a valid value.
pub type Boolean3 = u8;
/// `fmi3LogMessageCallback` (no varargs: the message is not a format string).
pub type LogMessage3 = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// What `fmi3GetVersion` returns.
pub const VERSION: &CStr = c"3.0";
