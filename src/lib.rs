//! FMI 2.0 and FMI 3.0 FMUs (Co-Simulation and Model Exchange) of a single-link flexible-joint
//! robot manipulator (SFJRM), of its sliding-mode controller with a high-gain observer (Ullah et
//! al., Sensors 2021, 21, 3252) and of a link encoder between them.
//!
//! `fmi` is the runtime, `models` the models (plain Rust), `numerics` their integrators. The only
//! `unsafe` code is the C boundary `fmi::ffi`, and the compiler holds to that: the crate denies
//! `unsafe_code`, `fmi::ffi` alone allows it, and every other module forbids it (a `forbid`
//! cannot be lifted inside the module). See `docs/architecture.md`.

#![deny(unsafe_code)]

pub mod fmi;
#[forbid(unsafe_code)]
pub mod models;
#[forbid(unsafe_code)]
pub mod numerics;

/// Every model this crate exports as an FMU, for packaging.
pub fn fmus() -> [&'static fmi::ModelInfo; 3] {
    [
        &models::plant::INFO,
        &models::controller::INFO,
        &models::sensor::INFO,
    ]
}
