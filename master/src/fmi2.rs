//! FMI 2.0 Co-Simulation: the functions the master calls, loaded from the binary, and an instance.
//! Each call passes Rust slices with their lengths and turns the status into a `Result`.

use std::ffi::{CString, c_char, c_int, c_void};

use crate::api::api;
use crate::error::{Error, checked};
use crate::log::{Log, Sink, sfjrm_master_fmi2_logger};

type Component = *mut c_void;
type Status = c_int;
type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// fmi2CallbackFunctions.
#[repr(C)]
struct Callbacks {
    logger: Logger,
    allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free_memory: unsafe extern "C" fn(*mut c_void),
    step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    component_environment: *mut c_void,
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc accepts any sizes (null on failure, which the FMU handles).
    unsafe { libc::calloc(n, size) }
}

unsafe extern "C" fn release(p: *mut c_void) {
    // SAFETY: p is null or came from `allocate` (the FMI contract of freeMemory).
    unsafe { libc::free(p) }
}

api! {
    "FMI 2.0";
    instantiate = "fmi2Instantiate": fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Component;
    free_instance = "fmi2FreeInstance": fn(Component);
    setup_experiment = "fmi2SetupExperiment": fn(Component, c_int, f64, f64, c_int, f64) -> Status;
    enter_initialization_mode = "fmi2EnterInitializationMode": fn(Component) -> Status;
    exit_initialization_mode = "fmi2ExitInitializationMode": fn(Component) -> Status;
    terminate = "fmi2Terminate": fn(Component) -> Status;
    get_real = "fmi2GetReal": fn(Component, *const u32, usize, *mut f64) -> Status;
    set_real = "fmi2SetReal": fn(Component, *const u32, usize, *const f64) -> Status;
    set_integer = "fmi2SetInteger": fn(Component, *const u32, usize, *const c_int) -> Status;
    set_boolean = "fmi2SetBoolean": fn(Component, *const u32, usize, *const c_int) -> Status;
    do_step = "fmi2DoStep": fn(Component, f64, f64, c_int) -> Status;
    get_real_output_derivatives = "fmi2GetRealOutputDerivatives": fn(Component, *const u32, usize, *const c_int, *mut f64) -> Status;
    set_real_input_derivatives = "fmi2SetRealInputDerivatives": fn(Component, *const u32, usize, *const c_int, *const f64) -> Status;
}

/// One FMI 2.0 co-simulation instance. Its callbacks and log live as long as it does.
pub(crate) struct Instance<'a> {
    api: &'a Api,
    component: Component,
    _callbacks: Box<Callbacks>,
    sink: Box<Sink>,
}

impl<'a> Instance<'a> {
    /// fmi2Instantiate(name, fmi2CoSimulation, guid, resources URI, callbacks, visible = false,
    /// loggingOn = false), as fmpy's FMU2Slave.instantiate calls it.
    pub(crate) fn new(
        api: &'a Api,
        name: &str,
        guid: &str,
        resource_uri: &str,
        log: &Log,
    ) -> Result<Self, Error> {
        let sink = Sink::new(name, log);
        let callbacks = Box::new(Callbacks {
            logger: sfjrm_master_fmi2_logger,
            allocate_memory: allocate,
            free_memory: release,
            step_finished: None,
            component_environment: (&*sink as *const Sink).cast_mut().cast(),
        });
        let text = |s: &str| {
            CString::new(s).map_err(|_| Error::case(format!("{s:?} contains a NUL character")))
        };
        let (c_name, c_guid, c_uri) = (text(name)?, text(guid)?, text(resource_uri)?);
        // SAFETY: NUL-terminated strings and callbacks that outlive the instance (owned by it).
        let component = unsafe {
            (api.instantiate)(
                c_name.as_ptr(),
                1,
                c_guid.as_ptr(),
                c_uri.as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        if component.is_null() {
            return Err(Error::Call {
                instance: name.into(),
                function: "fmi2Instantiate",
                status: None,
                logged: sink.records(),
            });
        }
        Ok(Instance {
            api,
            component,
            _callbacks: callbacks,
            sink,
        })
    }

    fn check(&self, function: &'static str, status: Status) -> Result<(), Error> {
        checked(&self.sink, function, status)
    }

    /// fmi2SetupExperiment without a tolerance, from `start` to `stop`.
    pub(crate) fn setup_experiment(&mut self, start: f64, stop: f64) -> Result<(), Error> {
        // SAFETY: a live instance.
        let status = unsafe { (self.api.setup_experiment)(self.component, 0, 0.0, start, 1, stop) };
        self.check("fmi2SetupExperiment", status)
    }

    pub(crate) fn enter_initialization_mode(&mut self) -> Result<(), Error> {
        // SAFETY: a live instance.
        let status = unsafe { (self.api.enter_initialization_mode)(self.component) };
        self.check("fmi2EnterInitializationMode", status)
    }

    pub(crate) fn exit_initialization_mode(&mut self) -> Result<(), Error> {
        // SAFETY: a live instance.
        let status = unsafe { (self.api.exit_initialization_mode)(self.component) };
        self.check("fmi2ExitInitializationMode", status)
    }

    pub(crate) fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), Error> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: a live instance; both arrays hold vr.len() elements.
        let status = unsafe {
            (self.api.get_real)(self.component, vr.as_ptr(), vr.len(), values.as_mut_ptr())
        };
        self.check("fmi2GetReal", status)
    }

    pub(crate) fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), Error> {
        assert_eq!(vr.len(), values.len());
        // SAFETY: a live instance; both arrays hold vr.len() elements.
        let status =
            unsafe { (self.api.set_real)(self.component, vr.as_ptr(), vr.len(), values.as_ptr()) };
        self.check("fmi2SetReal", status)
    }

    pub(crate) fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), Error> {
        // SAFETY: a live instance; one reference, one value.
        let status = unsafe { (self.api.set_integer)(self.component, &vr, 1, &value) };
        self.check("fmi2SetInteger", status)
    }

    pub(crate) fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), Error> {
        let value = c_int::from(value);
        // SAFETY: a live instance; one reference, one value.
        let status = unsafe { (self.api.set_boolean)(self.component, &vr, 1, &value) };
        self.check("fmi2SetBoolean", status)
    }

    /// fmi2DoStep with noSetFMUStatePriorToCurrentPoint = true (fmpy's default).
    pub(crate) fn do_step(&mut self, t: f64, h: f64) -> Result<(), Error> {
        // SAFETY: a live instance.
        let status = unsafe { (self.api.do_step)(self.component, t, h, 1) };
        self.check("fmi2DoStep", status)
    }

    pub(crate) fn get_real_output_derivatives(
        &mut self,
        vr: &[u32],
        orders: &[c_int],
        values: &mut [f64],
    ) -> Result<(), Error> {
        assert!(vr.len() == orders.len() && vr.len() == values.len());
        // SAFETY: a live instance; the three arrays hold vr.len() elements.
        let status = unsafe {
            (self.api.get_real_output_derivatives)(
                self.component,
                vr.as_ptr(),
                vr.len(),
                orders.as_ptr(),
                values.as_mut_ptr(),
            )
        };
        self.check("fmi2GetRealOutputDerivatives", status)
    }

    pub(crate) fn set_real_input_derivatives(
        &mut self,
        vr: &[u32],
        orders: &[c_int],
        values: &[f64],
    ) -> Result<(), Error> {
        assert!(vr.len() == orders.len() && vr.len() == values.len());
        // SAFETY: a live instance; the three arrays hold vr.len() elements.
        let status = unsafe {
            (self.api.set_real_input_derivatives)(
                self.component,
                vr.as_ptr(),
                vr.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        };
        self.check("fmi2SetRealInputDerivatives", status)
    }

    /// fmi2Terminate (its status ignored, as after an error it is refused), then fmi2FreeInstance.
    pub(crate) fn terminate_and_free(&mut self) {
        if self.component.is_null() {
            return;
        }
        // SAFETY: a live instance, freed once (the pointer is cleared).
        unsafe {
            (self.api.terminate)(self.component);
            (self.api.free_instance)(self.component);
        }
        self.component = std::ptr::null_mut();
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        self.terminate_and_free();
    }
}
