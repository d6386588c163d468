//! A reusable FMI 2.0 and FMI 3.0 runtime (co-simulation and model exchange): the model trait, the
//! generic instance with its state machines and checks, the log filter, and the C boundary.

#[forbid(unsafe_code)]
pub mod description;
// The C boundary: the only module allowed `unsafe` code.
#[allow(unsafe_code)]
pub mod ffi;
#[forbid(unsafe_code)]
pub mod fmu_state;
#[forbid(unsafe_code)]
pub mod instance;
#[forbid(unsafe_code)]
pub mod logging;
#[forbid(unsafe_code)]
pub mod model;
#[forbid(unsafe_code)]
pub mod persist;
#[forbid(unsafe_code)]
pub mod state_machine;

#[cfg(test)]
#[forbid(unsafe_code)]
mod fmu_state_tests;

pub use description::{ModelInfo, ValueRef, Variable, VariableStore};
pub use fmu_state::Snapshot;
pub use instance::Instance;
pub use logging::Status;
pub use model::{ContinuousStates, Model, ModelExchange, Report, Value};
pub use persist::{Persist, Reader, Writer};
