//! The C boundary: the only `unsafe` code of the crate. The crate root denies `unsafe_code`,
//! every other module forbids it, and only this module allows it, so that the compiler rejects
//! `unsafe` anywhere else. Here every unsafe operation has its own `unsafe {}` block with its own
//! `// SAFETY:` comment, checked by the lints below.
//!
//! A call from the master goes through these parts, the two standards' layers side by side over
//! what they share:
//!
//! - [`export_fmu!`](crate::export_fmu) (`export.rs`): the exported `extern "C"` functions of both
//!   layers (`fmi2/export.rs`, `fmi3/export.rs`), each a one-line delegation to its adapter,
//!   generated once for a model type, after refusing an instance of the other standard
//!   ([`refuses_standard`]);
//! - [`fmi2`] and [`fmi3`]: each standard's C types and the adapters of its own functions
//!   ([`fmi2::calls`], [`fmi2::model_exchange`], [`fmi3::calls`]);
//! - [`adapters`]: the adapters both standards share; an adapter turns the C arguments into Rust
//!   values and calls the safe [`Instance`](crate::fmi::instance::Instance) entry point;
//! - `boundary.rs`: the plumbing every adapter shares: the instance handle behind
//!   `fmi2Component`/`fmi3Instance` and its check, C arrays and strings as checked slices and
//!   `&str`, `catch_unwind` (a panic never crosses the boundary: it is logged and the instance
//!   becomes fatal), and the master's logger as a [`Sink`](crate::fmi::logging::Sink);
//! - `fmu_state_box.rs`: an FMU state is a boxed
//!   [`Snapshot`](crate::fmi::fmu_state::Snapshot) behind a tag derived from the model's GUID,
//!   so that a freed state, an instance or another FMU's state passed as one is refused with a
//!   logged error.

#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]
#![deny(clippy::multiple_unsafe_ops_per_block)]

pub mod adapters;
mod boundary;
pub use boundary::refuses_standard;
mod export;
pub mod fmi2;
pub mod fmi3;
mod fmu_state_box;

use std::ffi::{c_char, c_int, c_void};

/// What an adapter's body gives: the entry point's status, or the status of a refused argument
/// (already logged).
type Outcome = Result<crate::fmi::logging::Status, crate::fmi::logging::Status>;

/// `fmi2Component`, `fmi3Instance`: the instance handle of both standards.
pub type Component = *mut c_void;
/// `fmi2FMUstate`, `fmi3FMUState`.
pub type FmuState = *mut c_void;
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
