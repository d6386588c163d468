//! A reusable FMI 2.0 co-simulation runtime: the model trait, the generic instance with its
//! state machine and checks, the log filter, and the C boundary.

pub mod description;
pub mod ffi;
pub mod fmu_state;
pub mod instance;
pub mod logging;
pub mod model;
pub mod state_machine;

#[cfg(test)]
mod fmu_state_tests;
#[cfg(test)]
mod instance_tests;

pub use description::{ModelInfo, ValueRef, Variable, VariableStore};
pub use fmu_state::{Persist, Reader, Snapshot, Writer};
pub use instance::Instance;
pub use logging::Status;
pub use model::{Model, Report, Value};
