//! The models: safe Rust, no FMI types. Each implements [`crate::fmi::Model`].

pub mod dynamics;

/// The items of a model's `impl Model` that bind its generated code (`Variables`, `INFO`,
/// `Interfaces`, in scope in the model's module) and give its variables, held in its field `v`.
macro_rules! generated_items {
    () => {
        type Variables = Variables;
        const INFO: &'static crate::fmi::description::ModelInfo = &INFO;
        type Interfaces = Interfaces;

        fn variables(&self) -> &Variables {
            &self.v
        }

        fn variables_mut(&mut self) -> &mut Variables {
            &mut self.v
        }
    };
}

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
