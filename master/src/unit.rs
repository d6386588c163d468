//! One instance of an archive, FMI 2.0 or FMI 3.0 as its description says, with the calls of the
//! master under one set of names (FMI 2.0's experiment times go to FMI 3.0's
//! fmi3EnterInitializationMode, as the Python master's `Fmi3Slave` does).

use std::path::Path;

use crate::archive::{Api, Archive};
use crate::case::Start;
use crate::description::VarType;
use crate::error::Error;
use crate::log::{Log, Sink};
use crate::{fmi2, fmi3};

enum Instance<'a> {
    Fmi2(fmi2::Instance<'a>),
    Fmi3 {
        instance: fmi3::Instance<'a>,
        experiment: (f64, f64),
    },
}

pub struct Unit<'a> {
    pub archive: &'a Archive,
    instance: Instance<'a>,
}

/// `file:///...` of a folder, as Python's `Path.as_uri()` gives it to fmpy: the path's bytes
/// percent-encoded but for letters, digits, `/-_.~` (and a Windows drive's colon).
fn file_uri(path: &Path) -> String {
    let text = path.to_string_lossy().replace('\\', "/");
    let (prefix, rest) = match text.strip_prefix('/') {
        Some(_) => ("file://".to_string(), text.as_str()),
        None => match text.split_once(':') {
            Some((drive, rest)) => (format!("file:///{drive}:"), rest),
            None => ("file:///".to_string(), text.as_str()),
        },
    };
    let mut uri = prefix;
    for byte in rest.bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                uri.push(byte as char)
            }
            _ => uri.push_str(&format!("%{byte:02X}")),
        }
    }
    uri
}

impl<'a> Unit<'a> {
    /// Instantiate `archive` as `name`, its messages going to `log`.
    pub fn new(archive: &'a Archive, name: &str, log: &Log) -> Result<Self, Error> {
        let token = &archive.description.token;
        let sink = Sink::new(name, log);
        let instance = match &archive.api {
            Api::Fmi2(api) => {
                let uri = file_uri(&archive.resources());
                Instance::Fmi2(fmi2::Instance::new(api, sink, [token, &uri])?)
            }
            Api::Fmi3(api) => {
                let mut path = archive.resources().to_string_lossy().into_owned();
                path.push(std::path::MAIN_SEPARATOR);
                Instance::Fmi3 {
                    instance: fmi3::Instance::new(api, sink, [token, &path])?,
                    experiment: (0.0, 0.0),
                }
            }
        };
        Ok(Unit { archive, instance })
    }

    /// The value references of `names`.
    pub fn vr(&self, names: &[&str]) -> Result<Vec<u32>, Error> {
        names
            .iter()
            .map(|n| {
                self.archive
                    .description
                    .variable(n)
                    .map(|v| v.value_reference)
                    .map_err(Error::Case)
            })
            .collect()
    }

    /// Set start values by name, in order, each as its variable's type (a Boolean as bool(value), an
    /// Integer as int(value), a Real as float(value), as the Python master's `Unit.set`).
    pub fn set(&mut self, values: &[(String, Start)]) -> Result<(), Error> {
        for (name, value) in values {
            let var = self
                .archive
                .description
                .variable(name)
                .map_err(Error::Case)?
                .clone();
            let vr = var.value_reference;
            match var.var_type {
                VarType::Boolean => {
                    let b = value.as_bool();
                    match &mut self.instance {
                        Instance::Fmi2(i) => i.set_boolean(vr, b)?,
                        Instance::Fmi3 { instance, .. } => instance.set_boolean(vr, b)?,
                    }
                }
                VarType::Integer => {
                    let n = value.as_i32().ok_or_else(|| {
                        Error::case(format!("{name} = {value}: not an integer of 32 bits"))
                    })?;
                    match &mut self.instance {
                        Instance::Fmi2(i) => i.set_integer(vr, n)?,
                        Instance::Fmi3 { instance, .. } => instance.set_int32(vr, n)?,
                    }
                }
                VarType::Real => self.set_real(&[vr], &[value.as_f64()])?,
                VarType::Other => {
                    return Err(Error::case(format!(
                        "{name}: this master sets Real, Integer and Boolean variables only"
                    )));
                }
            }
        }
        Ok(())
    }

    pub fn setup_experiment(&mut self, start: f64, stop: f64) -> Result<(), Error> {
        match &mut self.instance {
            Instance::Fmi2(i) => i.setup_experiment(start, stop),
            Instance::Fmi3 { experiment, .. } => {
                *experiment = (start, stop);
                Ok(())
            }
        }
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), Error> {
        match &mut self.instance {
            Instance::Fmi2(i) => i.enter_initialization_mode(),
            Instance::Fmi3 {
                instance,
                experiment,
            } => instance.enter_initialization_mode(experiment.0, experiment.1),
        }
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), Error> {
        match &mut self.instance {
            Instance::Fmi2(i) => i.exit_initialization_mode(),
            Instance::Fmi3 { instance, .. } => instance.exit_initialization_mode(),
        }
    }

    /// fmi2GetReal / fmi3GetFloat64.
    #[inline]
    pub fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), Error> {
        match &mut self.instance {
            Instance::Fmi2(i) => i.get_real(vr, values),
            Instance::Fmi3 { instance, .. } => instance.get_float64(vr, values),
        }
    }

    /// fmi2SetReal / fmi3SetFloat64.
    #[inline]
    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), Error> {
        match &mut self.instance {
            Instance::Fmi2(i) => i.set_real(vr, values),
            Instance::Fmi3 { instance, .. } => instance.set_float64(vr, values),
        }
    }

    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), Error> {
        match &mut self.instance {
            Instance::Fmi2(i) => i.do_step(t, h),
            Instance::Fmi3 { instance, .. } => instance.do_step(t, h),
        }
    }

    /// fmi2GetRealOutputDerivatives (FMI 2.0 only).
    pub fn get_real_output_derivatives(
        &mut self,
        vr: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<(), Error> {
        match &mut self.instance {
            Instance::Fmi2(i) => i.get_real_output_derivatives(vr, orders, values),
            Instance::Fmi3 { .. } => Err(Error::case(
                "FMI 3.0 has no output derivatives: use FMI 2.0 archives",
            )),
        }
    }

    /// fmi2SetRealInputDerivatives (FMI 2.0 only).
    pub fn set_real_input_derivatives(
        &mut self,
        vr: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), Error> {
        match &mut self.instance {
            Instance::Fmi2(i) => i.set_real_input_derivatives(vr, orders, values),
            Instance::Fmi3 { .. } => Err(Error::case(
                "FMI 3.0 has no input derivatives: use FMI 2.0 archives",
            )),
        }
    }

    pub fn is_fmi3(&self) -> bool {
        matches!(self.instance, Instance::Fmi3 { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::file_uri;
    use std::path::Path;

    #[test]
    fn resource_uris_are_pythons() {
        // pathlib.PurePosixPath("/tmp/a b:c/resources").as_uri()
        assert_eq!(
            file_uri(Path::new("/tmp/a b:c/resources")),
            "file:///tmp/a%20b%3Ac/resources"
        );
        // pathlib.PureWindowsPath("C:/x y/resources").as_uri()
        assert_eq!(
            file_uri(Path::new("C:/x y/resources")),
            "file:///C:/x%20y/resources"
        );
    }
}
