//! The models: safe Rust, no FMI types. Each implements [`crate::fmi::Model`].

pub mod dynamics;

/// Declares each model's module and lists its generated metadata in [`ALL`], in the order given.
macro_rules! models {
    ($($module:ident),+ $(,)?) => {
        $(pub mod $module;)+

        /// Every model this crate exports as an FMU (one `fmus/<name>/` crate each).
        pub static ALL: &[&crate::fmi::ModelInfo] = &[$(&$module::INFO),+];
    };
}

// The models, one module each (`cargo xtask new-model` adds a line).
models! {
    plant,
    controller,
    sensor,
}
