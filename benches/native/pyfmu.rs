//! The plant written as a PythonFMU (`tests/pyfmu/flexible_joint_plant.py`, packed by
//! `pythonfmu build`), loaded as a C importer loads it: its extracted `.fmu` directory, the
//! library `binaries/linux64/FlexibleJointPlantPy.so` opened with `dlopen` and called through
//! the same C function pointers as ours ([`Ffi`]), with `fmuResourceLocation` the `resources/`
//! directory, where the wrapper finds the Python class and the `pythonfmu` package.
//!
//! The wrapper (pythonfmu 0.7.0's C++ `libpythonfmu-export`) does not link libpython: it
//! expects the Python C API in the process, as inside a Python master, and starts the
//! interpreter itself (`Py_Initialize` when `Py_IsInitialized` is false). So libpython is
//! opened first with `RTLD_GLOBAL`.
//!
//! Its value references are its own (registration order): [`Mapped`] translates ours, by name.

use std::path::{Path, PathBuf};

use sfjrm::fmi::ValueRef;
use sfjrm::models::plant::{self, vr as pvr};

use crate::api::{Ffi, Library};
use crate::drivers::PLANT_OUTPUTS;
use crate::master::Fmu;

pub const MODEL_IDENTIFIER: &str = "FlexibleJointPlantPy";

/// A PythonFMU plant ready to be instantiated.
#[derive(Clone, Copy)]
pub struct PyPlant {
    lib: Library,
    guid: &'static str,
    resources: &'static str,
    /// The PythonFMU's value reference of each of our plant's value references (index).
    map: &'static [Option<ValueRef>],
}

/// The value of attribute `name` in an XML start tag's text.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    tag[start..].split('"').next()
}

impl PyPlant {
    /// Opens `libpython` (global symbols) and then the FMU extracted in `dir`.
    pub fn load(dir: &Path, libpython: &Path) -> Result<PyPlant, String> {
        crate::dl::dlopen(libpython, libc::RTLD_NOW | libc::RTLD_GLOBAL)?;
        let description = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&description)
            .map_err(|e| format!("{}: {e}", description.display()))?;
        let head = xml.split("<ModelVariables").next().unwrap_or("");
        let guid = head
            .find("<fmiModelDescription")
            .and_then(|i| attribute(&head[i..], "guid"))
            .ok_or_else(|| format!("{}: no guid", description.display()))?;
        let id = head
            .find("<CoSimulation")
            .and_then(|i| attribute(&head[i..], "modelIdentifier"))
            .ok_or_else(|| format!("{}: no modelIdentifier", description.display()))?;
        let theirs: Vec<(&str, ValueRef)> = xml
            .split("<ScalarVariable")
            .skip(1)
            .filter_map(|tag| {
                let tag = tag.split('>').next()?;
                Some((
                    attribute(tag, "name")?,
                    attribute(tag, "valueReference")?.parse().ok()?,
                ))
            })
            .collect();
        let size = plant::INFO
            .variables
            .iter()
            .map(|v| v.vr + 1)
            .max()
            .unwrap_or(0);
        let mut map = vec![None; size as usize];
        for v in plant::INFO.variables {
            map[v.vr as usize] = theirs.iter().find(|(n, _)| *n == v.name).map(|(_, r)| *r);
        }
        let so = dir.join("binaries/linux64").join(format!("{id}.so"));
        let lib = Library::open(&so)?;
        let resources = PathBuf::from(dir).join("resources");
        let resources = std::fs::canonicalize(&resources)
            .map_err(|e| format!("{}: {e}", resources.display()))?;
        let uri = format!("file://{}", resources.display());
        if let Some(name) = [pvr::theta1_start, pvr::tau, pvr::tau_d]
            .iter()
            .chain(&PLANT_OUTPUTS)
            .find(|vr| map[**vr as usize].is_none())
            .and_then(|vr| plant::INFO.variable(*vr))
            .map(|v| v.name)
        {
            return Err(format!("{}: no variable {name}", description.display()));
        }
        let plant = PyPlant {
            lib,
            guid: String::leak(guid.to_string()),
            resources: String::leak(uri),
            map: Vec::leak(map),
        };
        plant.trial()?;
        Ok(plant)
    }

    /// One instantiation in a child process, so that a wrapper that cannot start its interpreter
    /// or import the class is reported here: pythonfmu's wrapper may take the process down with it
    /// (a SIGSEGV when the class's script is missing from `resources/`).
    fn trial(&self) -> Result<(), String> {
        // SAFETY: the benchmark is single-threaded here (the wrapper starts threads only when
        // instantiated); the child instantiates, frees and leaves with `_exit`.
        let pid = unsafe { libc::fork() };
        if pid == 0 {
            let code = if self.try_instantiate().is_ok() { 0 } else { 1 };
            // SAFETY: ends the child without running the parent's exit handlers.
            unsafe { libc::_exit(code) }
        }
        if pid < 0 {
            return Err("fork for the trial instantiation failed".into());
        }
        let mut status = 0;
        // SAFETY: waits for the child forked above.
        if unsafe { libc::waitpid(pid, &mut status, 0) } != pid {
            return Err("waitpid for the trial instantiation failed".into());
        }
        match (libc::WIFEXITED(status), libc::WEXITSTATUS(status)) {
            (true, 0) => Ok(()),
            (true, _) => {
                Err("fmi2Instantiate or fmi2SetupExperiment failed (trial instance)".into())
            }
            _ => Err(format!(
                "a trial fmi2Instantiate died of signal {}",
                libc::WTERMSIG(status)
            )),
        }
    }

    fn try_instantiate(&self) -> Result<Mapped, String> {
        Ok(Mapped {
            inner: Ffi::with_resources(self.lib, "pyplant", self.guid, self.resources)?,
            map: self.map,
        })
    }

    /// An instance (set up from t = 0); `load` has instantiated one already.
    pub fn instantiate(&self) -> Mapped {
        self.try_instantiate()
            .unwrap_or_else(|why| panic!("the PythonFMU plant: {why}"))
    }
}

/// A PythonFMU instance addressed with our plant's value references.
pub struct Mapped {
    inner: Ffi,
    map: &'static [Option<ValueRef>],
}

impl Mapped {
    fn translate<'a>(&self, vrs: &[ValueRef], buf: &'a mut [ValueRef; 16]) -> &'a [ValueRef] {
        for (slot, vr) in buf.iter_mut().zip(vrs) {
            *slot = self.map[*vr as usize]
                .unwrap_or_else(|| panic!("the PythonFMU has no variable of value reference {vr}"));
        }
        &buf[..vrs.len()]
    }
}

impl Fmu for Mapped {
    fn enter_initialization_mode(&mut self) {
        self.inner.enter_initialization_mode();
    }

    fn exit_initialization_mode(&mut self) {
        self.inner.exit_initialization_mode();
    }

    fn set_integer(&mut self, _vr: ValueRef, _value: i32) {
        unreachable!("the plant has no integer variables")
    }

    fn set_boolean(&mut self, _vr: ValueRef, _value: bool) {
        unreachable!("the plant has no boolean variables")
    }

    fn get_reals(&mut self, vrs: &[ValueRef], out: &mut [f64]) {
        let mut buf = [0; 16];
        let vrs = self.translate(vrs, &mut buf);
        self.inner.get_reals(vrs, out);
    }

    fn set_reals(&mut self, vrs: &[ValueRef], values: &[f64]) {
        let mut buf = [0; 16];
        let vrs = self.translate(vrs, &mut buf);
        self.inner.set_reals(vrs, values);
    }

    fn set_input_derivatives(&mut self, _: &[ValueRef], _: &[i32], _: &[f64]) {
        unreachable!("the PythonFMU plant takes no input derivatives")
    }

    fn output_derivatives(&mut self, _: &[ValueRef], _: &[i32], _: &mut [f64]) {
        unreachable!("the PythonFMU plant gives no output derivatives")
    }

    #[inline(always)]
    fn do_step_at(&mut self, t: f64, h: f64) {
        self.inner.do_step_at(t, h);
    }

    fn time(&self) -> f64 {
        self.inner.time()
    }
}
