//! The C boundary: the only `unsafe` code of the crate. The crate root denies `unsafe_code`,
//! every other module forbids it, and only this module allows it, so that the compiler rejects
//! `unsafe` anywhere else. Within it, the adapters forbid it too: the unsafe code is where a raw
//! pointer becomes a checked Rust value, each unsafe operation in its own `unsafe {}` block with
//! its own `// SAFETY:` comment, checked by the lints below.
//!
//! A call from the master goes through these parts, the two standards' layers side by side over
//! what they share:
//!
//! - [`export_fmu!`](crate::export_fmu) (`export.rs`): the exported `extern "C"` functions of
//!   both layers, generated for one model type from each layer's table (`fmi2/table.rs`,
//!   `fmi3/table.rs`), each a one-line call of the layer's generic function;
//! - [`fmi2::api`], [`fmi3::api`]: the generic functions, generated from the same tables, which
//!   convert each C argument once: the instance into a [`Handle`](handle::Handle) that refuses an
//!   instance of the other standard, each pointer into a checked value of [`args`] or
//!   [`fmu_state_box`], the callbacks into a logger ([`logger`]); then call the safe adapter;
//! - the adapters, safe code under `forbid(unsafe_code)`: [`adapters`] (those both standards
//!   share), [`fmi2::calls`], [`fmi2::model_exchange`], [`fmi3::calls`]; each checks its
//!   arguments (a refusal is logged through the instance) and calls the
//!   [`Instance`](crate::fmi::instance::Instance) entry point;
//! - [`handle`]: the instance behind `fmi2Component`/`fmi3Instance`, run inside `catch_unwind`
//!   (a panic never crosses the boundary: it is logged and the instance becomes fatal);
//! - [`fmu_state_box`]: an FMU state is a boxed [`Snapshot`](crate::fmi::fmu_state::Snapshot)
//!   behind a tag derived from the model's GUID, so that a freed state, an instance or another
//!   FMU's state passed as one is refused with a logged error.

#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]
#![deny(clippy::multiple_unsafe_ops_per_block)]

pub mod adapters;
pub mod args;
mod export;
pub mod fmi2;
pub mod fmi3;
pub mod fmu_state_box;
pub mod handle;
pub mod logger;

use std::ffi::c_void;

/// What an adapter's body gives: the entry point's status, or the status of a refused argument
/// (already logged).
type Outcome = Result<crate::fmi::logging::Status, crate::fmi::logging::Status>;

/// `fmi2Component`, `fmi3Instance`: the instance handle of both standards.
pub type Component = *mut c_void;
/// `fmi2FMUstate`, `fmi3FMUState`.
pub type FmuState = *mut c_void;
