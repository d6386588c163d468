//! FMI 2.0 co-simulation FMUs of a single-link flexible-joint robot manipulator (SFJRM) and of
//! its sliding-mode controller with a high-gain observer (Ullah et al., Sensors 2021, 21, 3252).
//!
//! `fmi` is the runtime (the only `unsafe` code is in `fmi::ffi`); `models` are plain Rust.

pub mod fmi;
pub mod models;
pub mod numerics;

/// Every model this crate exports as an FMU, for packaging.
pub fn fmus() -> [&'static fmi::ModelInfo; 2] {
    [&models::plant::INFO, &models::controller::INFO]
}
