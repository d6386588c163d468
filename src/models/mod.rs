//! The models: safe Rust, no FMI types. Each implements [`crate::fmi::Model`].

pub mod controller;
pub mod dynamics;
pub mod plant;
pub mod sensor;
