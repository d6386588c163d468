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

/// Every model this crate exports as an FMU, for packaging ([`models::ALL`]).
pub fn fmus() -> &'static [&'static fmi::ModelInfo] {
    models::ALL
}

#[cfg(test)]
mod tests {
    /// Every description in `modelDescription/` is a model of the list, and the reverse.
    #[test]
    fn the_model_list_is_the_set_of_model_descriptions() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
        let mut described: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| {
                let path = e.unwrap().path();
                let xml = path.extension().is_some_and(|x| x == "xml");
                xml.then(|| path.file_stem().unwrap().to_string_lossy().into_owned())
            })
            .collect();
        let mut listed: Vec<String> = super::fmus()
            .iter()
            .map(|m| m.model_identifier.to_string())
            .collect();
        described.sort();
        listed.sort();
        assert_eq!(listed, described);
    }
}
