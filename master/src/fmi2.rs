//! FMI 2.0 Co-Simulation: the functions the master calls, loaded from the binary, and an instance.
//! Each call passes Rust slices with their lengths and turns the status into a `Result`.

use std::ffi::{c_char, c_int, c_void};

use crate::api::{Handle, api};
use crate::error::Error;
use crate::log::{Sink, sfjrm_master_fmi2_logger};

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

/// One FMI 2.0 co-simulation instance. Its callbacks and log live as long as it does (the
/// callbacks are dropped after the handle has freed the instance).
pub(crate) struct Instance<'a> {
    handle: Handle<'a, Api>,
    _callbacks: Box<Callbacks>,
}

/// The signature of fmi2GetRealOutputDerivatives and fmi2SetRealInputDerivatives, with `values`
/// `*mut f64` or `*const f64`.
type Derivatives<V> = unsafe extern "C" fn(Component, *const u32, usize, *const c_int, V) -> Status;

impl<'a> Instance<'a> {
    /// fmi2Instantiate(name, fmi2CoSimulation, guid, resources URI, callbacks, visible = false,
    /// loggingOn = false), as fmpy's FMU2Slave.instantiate calls it; `texts`: the guid and the URI.
    pub(crate) fn new(api: &'a Api, sink: Box<Sink>, texts: [&str; 2]) -> Result<Self, Error> {
        let callbacks = Box::new(Callbacks {
            logger: sfjrm_master_fmi2_logger,
            allocate_memory: allocate,
            free_memory: release,
            step_finished: None,
            component_environment: (&*sink as *const Sink).cast_mut().cast(),
        });
        let handle = Handle::new(api, sink, "fmi2Instantiate", texts, |[name, guid, uri]| {
            // SAFETY: NUL-terminated strings and callbacks that outlive the instance (owned by it).
            unsafe { (api.instantiate)(name, 1, guid, uri, &*callbacks, 0, 0) }
        })?;
        Ok(Instance {
            handle,
            _callbacks: callbacks,
        })
    }

    /// fmi2SetupExperiment without a tolerance, from `start` to `stop`.
    pub(crate) fn setup_experiment(&mut self, start: f64, stop: f64) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.handle.call("fmi2SetupExperiment", |api, c| unsafe {
            (api.setup_experiment)(c, 0, 0.0, start, 1, stop)
        })
    }

    pub(crate) fn enter_initialization_mode(&mut self) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.handle
            .call("fmi2EnterInitializationMode", |api, c| unsafe {
                (api.enter_initialization_mode)(c)
            })
    }

    pub(crate) fn exit_initialization_mode(&mut self) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.handle
            .call("fmi2ExitInitializationMode", |api, c| unsafe {
                (api.exit_initialization_mode)(c)
            })
    }

    pub(crate) fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> Result<(), Error> {
        // SAFETY: a live instance; both arrays hold vr.len() elements.
        self.handle
            .call_on("fmi2GetReal", vr, values.len(), |api, c, vr, n| unsafe {
                (api.get_real)(c, vr, n, values.as_mut_ptr())
            })
    }

    pub(crate) fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), Error> {
        // SAFETY: a live instance; both arrays hold vr.len() elements.
        self.handle
            .call_on("fmi2SetReal", vr, values.len(), |api, c, vr, n| unsafe {
                (api.set_real)(c, vr, n, values.as_ptr())
            })
    }

    pub(crate) fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), Error> {
        // SAFETY: a live instance; one reference, one value.
        self.handle.call("fmi2SetInteger", |api, c| unsafe {
            (api.set_integer)(c, &vr, 1, &value)
        })
    }

    pub(crate) fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), Error> {
        let value = c_int::from(value);
        // SAFETY: a live instance; one reference, one value.
        self.handle.call("fmi2SetBoolean", |api, c| unsafe {
            (api.set_boolean)(c, &vr, 1, &value)
        })
    }

    /// fmi2DoStep with noSetFMUStatePriorToCurrentPoint = true (fmpy's default).
    pub(crate) fn do_step(&mut self, t: f64, h: f64) -> Result<(), Error> {
        // SAFETY: a live instance.
        self.handle
            .call("fmi2DoStep", |api, c| unsafe { (api.do_step)(c, t, h, 1) })
    }

    /// `function` (fmi2GetRealOutputDerivatives or fmi2SetRealInputDerivatives, `f`) on `vr`,
    /// `orders` and `values`, `n` of them.
    fn derivatives<V>(
        &self,
        function: &'static str,
        f: Derivatives<V>,
        vr: &[u32],
        orders: &[c_int],
        values: V,
        n: usize,
    ) -> Result<(), Error> {
        assert!(vr.len() == orders.len() && vr.len() == n);
        // SAFETY: a live instance; the three arrays hold vr.len() elements.
        self.handle.call(function, |_, c| unsafe {
            f(c, vr.as_ptr(), vr.len(), orders.as_ptr(), values)
        })
    }

    pub(crate) fn get_real_output_derivatives(
        &mut self,
        vr: &[u32],
        orders: &[c_int],
        values: &mut [f64],
    ) -> Result<(), Error> {
        let f = self.handle.api.get_real_output_derivatives;
        let n = values.len();
        self.derivatives(
            "fmi2GetRealOutputDerivatives",
            f,
            vr,
            orders,
            values.as_mut_ptr(),
            n,
        )
    }

    pub(crate) fn set_real_input_derivatives(
        &mut self,
        vr: &[u32],
        orders: &[c_int],
        values: &[f64],
    ) -> Result<(), Error> {
        let f = self.handle.api.set_real_input_derivatives;
        let n = values.len();
        self.derivatives(
            "fmi2SetRealInputDerivatives",
            f,
            vr,
            orders,
            values.as_ptr(),
            n,
        )
    }
}
