//! FMI 3.0 Co-Simulation: the functions the master calls, loaded from the binary, and an instance.
//! Each call passes Rust slices with their lengths and turns the status into a `Result`.

use std::ffi::{CString, c_char, c_int, c_void};

use crate::api::api;
use crate::error::{Error, checked};
use crate::log::{Log, Sink, fmi3_log_message};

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
    api: &'a Api,
    instance: Instance3,
    sink: Box<Sink>,
}

impl<'a> Instance<'a> {
    /// fmi3InstantiateCoSimulation(name, token, resource path, visible, loggingOn, eventModeUsed and
    /// earlyReturnAllowed all false, no intermediate variables or update), as fmpy's FMU3Slave does.
    pub(crate) fn new(
        api: &'a Api,
        name: &str,
        token: &str,
        resource_path: &str,
        log: &Log,
    ) -> Result<Self, Error> {
        let sink = Sink::new(name, log);
        let text = |s: &str| {
            CString::new(s).map_err(|_| Error::case(format!("{s:?} contains a NUL character")))
        };
        let (c_name, c_token, c_path) = (text(name)?, text(token)?, text(resource_path)?);
        let environment = (&*sink as *const Sink).cast_mut().cast();
        // SAFETY: NUL-terminated strings; the environment is the sink, owned by the instance.
        let instance = unsafe {
            (api.instantiate)(
                c_name.as_ptr(),
                c_token.as_ptr(),
                c_path.as_ptr(),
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
        };
        if instance.is_null() {
            return Err(Error::Call {
                instance: name.into(),
                function: "fmi3InstantiateCoSimulation",
                status: None,
                logged: sink.records(),
            });
        }
        Ok(Instance {
            api,
            instance,
            sink,
        })
    }

    fn check(&self, function: &'static str, status: Status) -> Result<(), Error> {
        checked(&self.sink, function, status)
    }

    /// fmi3EnterInitializationMode without a tolerance, from `start` to `stop`.
    pub(crate) fn enter_initialization_mode(&mut self, start: f64, stop: f64) -> Result<(), Error> {
        // SAFETY: a live instance.
        let status = unsafe {
            (self.api.enter_initialization_mode)(self.instance, false, 0.0, start, true, stop)
        };
        self.check("fmi3EnterInitializationMode", status)
    }

    pub(crate) fn exit_initialization_mode(&mut self) -> Result<(), Error> {
        // SAFETY: a live instance.
        let status = unsafe { (self.api.exit_initialization_mode)(self.instance) };
        self.check("fmi3ExitInitializationMode", status)
    }

    pub(crate) fn get_float64(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), Error> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: a live instance; both arrays hold vr.len() elements.
        let status = unsafe {
            (self.api.get_float64)(
                self.instance,
                vr.as_ptr(),
                vr.len(),
                values.as_mut_ptr(),
                values.len(),
            )
        };
        self.check("fmi3GetFloat64", status)
    }

    pub(crate) fn set_float64(&mut self, vr: &[u32], values: &[f64]) -> Result<(), Error> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: a live instance; both arrays hold vr.len() elements.
        let status = unsafe {
            (self.api.set_float64)(
                self.instance,
                vr.as_ptr(),
                vr.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        self.check("fmi3SetFloat64", status)
    }

    pub(crate) fn set_int32(&mut self, vr: u32, value: i32) -> Result<(), Error> {
        // SAFETY: a live instance; one reference, one value.
        let status = unsafe { (self.api.set_int32)(self.instance, &vr, 1, &value, 1) };
        self.check("fmi3SetInt32", status)
    }

    pub(crate) fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), Error> {
        // SAFETY: a live instance; one reference, one value.
        let status = unsafe { (self.api.set_boolean)(self.instance, &vr, 1, &value, 1) };
        self.check("fmi3SetBoolean", status)
    }

    /// fmi3DoStep with noSetFMUStatePriorToCurrentPoint = true (fmpy's default); an event, a request
    /// to terminate or an early return is an error (this master handles none of them, as fmpy's).
    pub(crate) fn do_step(&mut self, t: f64, h: f64) -> Result<(), Error> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: a live instance; the four outputs are locals.
        let status = unsafe {
            (self.api.do_step)(
                self.instance,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        self.check("fmi3DoStep", status)?;
        if event || terminate || early {
            return Err(Error::case(format!(
                "fmi3DoStep at t = {t}: eventHandlingNeeded = {event}, terminateSimulation = {terminate}, \
                 earlyReturn = {early}, which this master does not handle [{}]",
                self.sink.instance
            )));
        }
        Ok(())
    }

    /// fmi3Terminate (its status ignored, as after an error it is refused), then fmi3FreeInstance.
    pub(crate) fn terminate_and_free(&mut self) {
        if self.instance.is_null() {
            return;
        }
        // SAFETY: a live instance, freed once (the pointer is cleared).
        unsafe {
            (self.api.terminate)(self.instance);
            (self.api.free_instance)(self.instance);
        }
        self.instance = std::ptr::null_mut();
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        self.terminate_and_free();
    }
}
