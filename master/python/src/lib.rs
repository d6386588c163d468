//! `sfjrm_native`: the Rust master (`sfjrm_master`) for the Python package. `cosimulate` takes a
//! case as plain values (what `sfjrm_cosim.masters.native` makes of a `Case`) and writes the rows into a
//! C-contiguous float64 array of shape (points, columns) that the caller made; the archives are
//! opened once per process and kept (`forget_archives` closes them).

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use pyo3::buffer::PyBuffer;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use sfjrm_master::{Archive, Case, Error, RestToRest, Start, Steps};

pyo3::create_exception!(
    sfjrm_native,
    MasterError,
    PyRuntimeError,
    "The master or an FMU failed."
);

static ARCHIVES: Mutex<Option<HashMap<PathBuf, Arc<Archive>>>> = Mutex::new(None);

fn archive(path: &str) -> Result<Arc<Archive>, Error> {
    let key = PathBuf::from(path);
    let mut cache = ARCHIVES.lock().unwrap_or_else(|p| p.into_inner());
    let cache = cache.get_or_insert_with(HashMap::new);
    if let Some(a) = cache.get(&key) {
        return Ok(a.clone());
    }
    let a = Arc::new(Archive::open(&key)?);
    cache.insert(key, a.clone());
    Ok(a)
}

/// Close every archive opened so far (their instances are gone; their folders are removed).
#[pyfunction]
fn forget_archives() {
    ARCHIVES.lock().unwrap_or_else(|p| p.into_inner()).take();
}

/// A start value from Python: bool before int (a bool is an int in Python), then int, then float.
fn start(value: &Bound<'_, PyAny>) -> PyResult<Start> {
    if let Ok(b) = value.extract::<bool>() {
        return Ok(Start::Boolean(b));
    }
    if let Ok(n) = value.extract::<i64>() {
        return Ok(Start::Integer(n));
    }
    Ok(Start::Real(value.extract::<f64>()?))
}

fn starts(values: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<Vec<(String, Start)>> {
    values
        .into_iter()
        .map(|(n, v)| Ok((n, start(&v)?)))
        .collect()
}

/// The error as `MasterError(text)`, with `function`, `status` and `logged` (the FMU's messages of
/// status Discard and above, each "[instance|Error|category] message") for a failed FMI call.
fn to_py(py: Python<'_>, e: Error) -> PyErr {
    let err = MasterError::new_err(e.to_string());
    if let Error::Call {
        function,
        status,
        logged,
        ..
    } = &e
    {
        let value = err.value(py);
        let _ = value.setattr("function", *function);
        let _ = value.setattr("status", *status);
        let _ = value.setattr(
            "logged",
            logged
                .iter()
                .filter(|r| r.status >= 2)
                .map(ToString::to_string)
                .collect::<Vec<_>>(),
        );
    }
    err
}

/// Run one case into `out`, a writable C-contiguous float64 array of (communication points) x
/// (columns) elements; a MasterError if its size is not the case's.
#[pyfunction]
#[pyo3(signature = (out, plant_fmu, controller_fmu, sensor_fmu, steps, stop_time, output_feedback, derivatives,
    inputs_start_at_zero, plant, ctrl, sensor, reference))]
#[allow(clippy::too_many_arguments)]
fn cosimulate<'py>(
    py: Python<'py>,
    out: PyBuffer<f64>,
    plant_fmu: &str,
    controller_fmu: &str,
    sensor_fmu: Option<&str>,
    steps: Vec<f64>,
    stop_time: f64,
    output_feedback: bool,
    derivatives: bool,
    inputs_start_at_zero: bool,
    plant: Vec<(String, Bound<'py, PyAny>)>,
    ctrl: Vec<(String, Bound<'py, PyAny>)>,
    sensor: Option<Vec<(String, Bound<'py, PyAny>)>>,
    reference: Option<(f64, f64, f64, f64)>,
) -> PyResult<()> {
    if out.readonly() || !out.is_c_contiguous() {
        return Err(PyValueError::new_err(
            "out must be a writable, C-contiguous float64 array",
        ));
    }
    let (address, length) = (out.buf_ptr() as usize, out.item_count());
    let steps = match steps.as_slice() {
        [h] => Steps::Fixed(*h),
        _ => Steps::Cycle(steps),
    };
    let reference = reference
        .map(|(r0, r1, start, duration)| RestToRest::new(r0, r1, start, duration))
        .transpose()
        .map_err(PyValueError::new_err)?;
    let case = Case {
        steps,
        stop_time,
        output_feedback,
        derivatives,
        plant: starts(plant)?,
        ctrl: starts(ctrl)?,
        inputs_start_at_zero,
        reference,
        sensor: sensor.map(starts).transpose()?,
    };
    let paths = (
        plant_fmu.to_string(),
        controller_fmu.to_string(),
        sensor_fmu.map(str::to_string),
    );
    let outcome = py.detach(move || -> Result<(), Error> {
        let (p, c) = (archive(&paths.0)?, archive(&paths.1)?);
        let s = paths.2.as_deref().map(archive).transpose()?;
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            sfjrm_master::complete(|log| {
                let mut run = sfjrm_master::Loop::new(&case, &p, &c, s.as_deref(), log)?;
                let wanted = (run.len() + 1) * sfjrm_master::COLUMNS.len();
                if length != wanted {
                    return Err(Error::Case(format!(
                        "out holds {length} values; the case has {wanted}"
                    )));
                }
                // SAFETY: `out` is a writable, C-contiguous buffer of `length` f64s (checked above),
                // exported to us (and so kept alive and unresized) until `out` is dropped after this call.
                let rows = unsafe { std::slice::from_raw_parts_mut(address as *mut f64, length) };
                run.run_into(rows)
            })
        }));
        run.unwrap_or_else(|_| {
            Err(Error::Case(
                "the master panicked (a bug: please report the case)".into(),
            ))
        })
    });
    outcome.map_err(|e| to_py(py, e))
}

#[pymodule]
fn sfjrm_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cosimulate, m)?)?;
    m.add_function(wrap_pyfunction!(forget_archives, m)?)?;
    m.add("MasterError", m.py().get_type::<MasterError>())?;
    m.add("COLUMNS", sfjrm_master::COLUMNS.to_vec())?;
    Ok(())
}
