//! FMI 3.0 Co-Simulation: the functions the master calls, loaded from the binary, and an instance.
//! Each call passes Rust slices with their lengths and turns the status into a `Result`.

use std::ffi::{c_char, c_int, c_void};

use crate::api::{Handle, api};
use crate::error::Error;
use crate::log::{Sink, fmi3_log_message};

type Instance3 = *mut c_void;
type Status = c_int;
type LogMessage = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);
type IntermediateUpdate =
    Option<unsafe extern "C" fn(*mut c_void, f64, bool, bool, bool, bool, *mut bool, *mut f64)>;

api! {
    "FMI 3.0";
    instantiate = "fmi3InstantiateCoSimulation": fn(*const c_char, *const c_char, *const c_char, bool, bool, bool, bool,
        *const u32, usize, *mut c_void, LogMessage, IntermediateUpdate) -> Instance3;
    free_instance = "fmi3FreeInstance": fn(Instance3);
    enter_initialization_mode = "fmi3EnterInitializationMode": fn(Instance3, bool, f64, f64, bool, f64) -> Status;
    exit_initialization_mode = "fmi3ExitInitializationMode": fn(Instance3) -> Status;
    terminate = "fmi3Terminate": fn(Instance3) -> Status;
    get_float64 = "fmi3GetFloat64": fn(Instance3, *const u32, usize, *mut f64, usize) -> Status;
    set_float64 = "fmi3SetFloat64": fn(Instance3, *const u32, usize, *const f64, usize) -> Status;
    set_int32 = "fmi3SetInt32": fn(Instance3, *const u32, usize, *const i32, usize) -> Status;
    set_boolean = "fmi3SetBoolean": fn(Instance3, *const u32, usize, *const bool, usize) -> Status;
    do_step = "fmi3DoStep": fn(Instance3, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> Status;
}

/// One FMI 3.0 co-simulation instance. Its log lives as long as it does.
pub(crate) struct Instance<'a> {
    handle: Handle<'a, Api>,
}

impl<'a> Instance<'a> {
    /// fmi3InstantiateCoSimulation(name, token, resource path, visible, loggingOn, eventModeUsed and
    /// earlyReturnAllowed all false, no intermediate variables or update), as fmpy's FMU3Slave does;
    /// `texts`: the token and the resource path.
    pub(crate) fn new(api: &'a Api, sink: Box<Sink>, texts: [&str; 2]) -> Result<Self, Error> {
        let environment = (&*sink as *const Sink).cast_mut().cast();
        let function = "fmi3InstantiateCoSimulation";
        let handle = Handle::new(api, sink, function, texts, |[name, token, path]| {
            // SAFETY: NUL-terminated strings; the environment is the sink, owned by the instance.
            unsafe {
                (api.instantiate)(
                    name,
                    token,
                    path,
                    false,
                    false,
                    false,
                    false,
                    std::ptr::null(),
                    0,
                    environment,
                    fmi3_log_message,
                    None,
                )
            }
        })?;
        Ok(Instance { handle })
    }

    /// fmi3EnterInitializationMode without a tolerance, from `start` to `stop`.
    pub(crate) fn enter_initialization_mode(&mut self, start: f64, stop: f64) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.handle
            .call("fmi3EnterInitializationMode", |api, c| unsafe {
                (api.enter_initialization_mode)(c, false, 0.0, start, true, stop)
            })
    }

    pub(crate) fn exit_initialization_mode(&mut self) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.handle
            .call("fmi3ExitInitializationMode", |api, c| unsafe {
                (api.exit_initialization_mode)(c)
            })
    }

    pub(crate) fn get_float64(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), Error> {
        let n = values.len();
        // SAFETY: a live instance; both arrays hold vr.len() elements.
        self.handle
            .call_on("fmi3GetFloat64", vr, n, |api, c, vr, nvr| unsafe {
                (api.get_float64)(c, vr, nvr, values.as_mut_ptr(), n)
            })
    }

    pub(crate) fn set_float64(&mut self, vr: &[u32], values: &[f64]) -> Result<(), Error> {
        let n = values.len();
        // SAFETY: a live instance; both arrays hold vr.len() elements.
        self.handle
            .call_on("fmi3SetFloat64", vr, n, |api, c, vr, nvr| unsafe {
                (api.set_float64)(c, vr, nvr, values.as_ptr(), n)
            })
    }

    pub(crate) fn set_int32(&mut self, vr: u32, value: i32) -> Result<(), Error> {
        // SAFETY: a live instance; one reference, one value.
        self.handle.call("fmi3SetInt32", |api, c| unsafe {
            (api.set_int32)(c, &vr, 1, &value, 1)
        })
    }

    pub(crate) fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), Error> {
        // SAFETY: a live instance; one reference, one value.
        self.handle.call("fmi3SetBoolean", |api, c| unsafe {
            (api.set_boolean)(c, &vr, 1, &value, 1)
        })
    }

    /// fmi3DoStep with noSetFMUStatePriorToCurrentPoint = true (fmpy's default); an event, a request
    /// to terminate or an early return is an error (this master handles none of them, as fmpy's).
    pub(crate) fn do_step(&mut self, t: f64, h: f64) -> Result<(), Error> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: a live instance; the four outputs are locals.
        self.handle.call("fmi3DoStep", |api, c| unsafe {
            (api.do_step)(
                c,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        })?;
        if event || terminate || early {
            return Err(Error::case(format!(
                "fmi3DoStep at t = {t}: eventHandlingNeeded = {event}, terminateSimulation = {terminate}, \
                 earlyReturn = {early}, which this master does not handle [{}]",
                self.handle.sink.instance
            )));
        }
        Ok(())
    }
}
