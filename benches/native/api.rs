//! The packaged FMU loaded as an importer loads it: `dlopen` of its shared library and `dlsym`
//! of the FMI 2.0 functions, called through C function pointers. The `unsafe` of the benchmark
//! is here, kept to the loading and the calls.

use std::ffi::{CString, c_char, c_int, c_void};
use std::path::Path;

use sfjrm::fmi::ValueRef;
use sfjrm::fmi::ffi::Component;
use sfjrm::fmi::ffi::fmi2::{CallbackFunctions, EventInfo, LoggerFn};

use crate::master::{Fmu, Rhs, STATES};

crate::dl::functions! {
    /// The functions of one loaded FMU library.
    pub struct Library {
        instantiate: unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int) -> Component = "fmi2Instantiate",
        free_instance: unsafe extern "C" fn(Component) = "fmi2FreeInstance",
        setup_experiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int = "fmi2SetupExperiment",
        enter_initialization_mode: unsafe extern "C" fn(Component) -> c_int = "fmi2EnterInitializationMode",
        exit_initialization_mode: unsafe extern "C" fn(Component) -> c_int = "fmi2ExitInitializationMode",
        get_real: unsafe extern "C" fn(Component, *const ValueRef, usize, *mut f64) -> c_int = "fmi2GetReal",
        set_real: unsafe extern "C" fn(Component, *const ValueRef, usize, *const f64) -> c_int = "fmi2SetReal",
        set_integer: unsafe extern "C" fn(Component, *const ValueRef, usize, *const c_int) -> c_int = "fmi2SetInteger",
        set_boolean: unsafe extern "C" fn(Component, *const ValueRef, usize, *const c_int) -> c_int = "fmi2SetBoolean",
        set_real_input_derivatives: unsafe extern "C" fn(Component, *const ValueRef, usize, *const c_int, *const f64) -> c_int = "fmi2SetRealInputDerivatives",
        get_real_output_derivatives: unsafe extern "C" fn(Component, *const ValueRef, usize, *const c_int, *mut f64) -> c_int = "fmi2GetRealOutputDerivatives",
        do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int = "fmi2DoStep",
        /// The model-exchange functions, when the library has them (the PythonFMU plant has not).
        me: Option<MeFunctions>,
    }
}

crate::dl::functions! {
    struct MeFunctions {
        new_discrete_states: unsafe extern "C" fn(Component, *mut EventInfo) -> c_int = "fmi2NewDiscreteStates",
        enter_continuous_time_mode: unsafe extern "C" fn(Component) -> c_int = "fmi2EnterContinuousTimeMode",
        set_time: unsafe extern "C" fn(Component, f64) -> c_int = "fmi2SetTime",
        set_continuous_states: unsafe extern "C" fn(Component, *const f64, usize) -> c_int = "fmi2SetContinuousStates",
        get_derivatives: unsafe extern "C" fn(Component, *mut f64, usize) -> c_int = "fmi2GetDerivatives",
    }
}

/// The messages are not needed here; a warning is expected for large steps (see the README).
/// The standard's logger is variadic; this one takes only the fixed arguments and is called
/// through the variadic pointer type, which the x86-64 System V ABI makes the same call (the
/// caller passes the fixed arguments in the same registers; the callee ignores the rest).
unsafe extern "C" fn quiet_logger(
    _env: *mut c_void,
    _name: *const c_char,
    _status: c_int,
    _category: *const c_char,
    _message: *const c_char,
) {
}

fn logger() -> LoggerFn {
    let f: unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char) =
        quiet_logger;
    // SAFETY: see `quiet_logger`: same fixed arguments, the variadic part is never read.
    unsafe { std::mem::transmute(f) }
}

impl Library {
    /// `dlopen` the library at `path` and resolve the functions the benchmark calls.
    pub fn open(path: &Path) -> Result<Library, String> {
        // SAFETY: each symbol is the FMI 2.0 function of that name, whose C signature is the
        // pointer type of its field (the declarations of fmi2Functions.h).
        unsafe { crate::dl::open(path) }
    }
}

/// One instance of a loaded FMU, driven through its C functions.
pub struct Ffi {
    lib: Library,
    c: Component,
    /// Kept alive as long as the instance: the FMU may keep the pointer.
    _functions: Box<CallbackFunctions>,
    t: f64,
}

/// `fmi2Type`.
const MODEL_EXCHANGE: c_int = 0;
const CO_SIMULATION: c_int = 1;

/// fmi2OK or fmi2Warning (the step-size warning), else the benchmark is broken.
fn ok(call: &str, status: c_int) {
    assert!(status <= 1, "{call} returned status {status}");
}

impl Ffi {
    /// `fmi2Instantiate` (co-simulation) and `fmi2SetupExperiment` from t = 0, no stop time.
    pub fn new(lib: Library, name: &str, guid: &str) -> Ffi {
        Ffi::with_resources(lib, name, guid, "").unwrap_or_else(|why| panic!("{why}"))
    }

    /// The same for model exchange (`fmi2Instantiate` with `fmi2ModelExchange`).
    pub fn model_exchange(lib: Library, name: &str, guid: &str) -> Ffi {
        assert!(lib.me.is_some(), "{name}: no model-exchange functions");
        Ffi::instantiate(lib, name, MODEL_EXCHANGE, guid, "").unwrap_or_else(|why| panic!("{why}"))
    }

    /// The same with `fmuResourceLocation` = `resources` (a `file://` URI), or why it failed.
    pub fn with_resources(
        lib: Library,
        name: &str,
        guid: &str,
        resources: &str,
    ) -> Result<Ffi, String> {
        Ffi::instantiate(lib, name, CO_SIMULATION, guid, resources)
    }

    fn instantiate(
        lib: Library,
        name: &str,
        kind: c_int,
        guid: &str,
        resources: &str,
    ) -> Result<Ffi, String> {
        let functions = Box::new(CallbackFunctions {
            logger: Some(logger()),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        });
        let c_name = CString::new(name).expect("no NUL");
        let c_guid = CString::new(guid).expect("no NUL");
        let c_resources = CString::new(resources).expect("no NUL");
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (lib.instantiate)(
                c_name.as_ptr(),
                kind,
                c_guid.as_ptr(),
                c_resources.as_ptr(),
                &*functions,
                0,
                0,
            )
        };
        if c.is_null() {
            return Err(format!("fmi2Instantiate of {name} returned NULL"));
        }
        let ffi = Ffi {
            lib,
            c,
            _functions: functions,
            t: 0.0,
        };
        // SAFETY: a live instance.
        let status = unsafe { (lib.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0) };
        if status > 1 {
            return Err(format!("fmi2SetupExperiment of {name} returned {status}"));
        }
        Ok(ffi)
    }
}

impl Drop for Ffi {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { (self.lib.free_instance)(self.c) }
    }
}

// SAFETY (every call below): `self.c` is a live instance and the slices give the lengths.
impl Fmu for Ffi {
    fn enter_initialization_mode(&mut self) {
        ok("fmi2EnterInitializationMode", unsafe {
            (self.lib.enter_initialization_mode)(self.c)
        });
    }

    fn exit_initialization_mode(&mut self) {
        ok("fmi2ExitInitializationMode", unsafe {
            (self.lib.exit_initialization_mode)(self.c)
        });
    }

    fn set_integer(&mut self, vr: ValueRef, value: i32) {
        ok("fmi2SetInteger", unsafe {
            (self.lib.set_integer)(self.c, &vr, 1, &value)
        });
    }

    fn set_boolean(&mut self, vr: ValueRef, value: bool) {
        ok("fmi2SetBoolean", unsafe {
            (self.lib.set_boolean)(self.c, &vr, 1, &c_int::from(value))
        });
    }

    #[inline(always)]
    fn get_reals(&mut self, vrs: &[ValueRef], out: &mut [f64]) {
        debug_assert_eq!(vrs.len(), out.len());
        ok("fmi2GetReal", unsafe {
            (self.lib.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        });
    }

    #[inline(always)]
    fn set_reals(&mut self, vrs: &[ValueRef], values: &[f64]) {
        debug_assert_eq!(vrs.len(), values.len());
        ok("fmi2SetReal", unsafe {
            (self.lib.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        });
    }

    #[inline(always)]
    fn set_input_derivatives(&mut self, vrs: &[ValueRef], orders: &[i32], values: &[f64]) {
        ok("fmi2SetRealInputDerivatives", unsafe {
            (self.lib.set_real_input_derivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        });
    }

    #[inline(always)]
    fn output_derivatives(&mut self, vrs: &[ValueRef], orders: &[i32], out: &mut [f64]) {
        ok("fmi2GetRealOutputDerivatives", unsafe {
            (self.lib.get_real_output_derivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                out.as_mut_ptr(),
            )
        });
    }

    #[inline(always)]
    fn do_step_at(&mut self, t: f64, h: f64) {
        ok("fmi2DoStep", unsafe { (self.lib.do_step)(self.c, t, h, 1) });
        self.t = t + h;
    }

    fn time(&self) -> f64 {
        self.t
    }
}

impl Ffi {
    /// The model-exchange functions (`Ffi::model_exchange` checked that there are).
    #[inline(always)]
    fn me(&self) -> &MeFunctions {
        self.lib.me.as_ref().expect("a model-exchange library")
    }
}

// SAFETY (every call below): `self.c` is a live instance and the arrays have `STATES` values.
impl Rhs for Ffi {
    fn enter_continuous_time_mode(&mut self) {
        let mut info = EventInfo {
            new_discrete_states_needed: 0,
            terminate_simulation: 0,
            nominals_of_continuous_states_changed: 0,
            values_of_continuous_states_changed: 0,
            next_event_time_defined: 0,
            next_event_time: 0.0,
        };
        ok("fmi2NewDiscreteStates", unsafe {
            (self.me().new_discrete_states)(self.c, &mut info)
        });
        ok("fmi2EnterContinuousTimeMode", unsafe {
            (self.me().enter_continuous_time_mode)(self.c)
        });
    }

    #[inline(always)]
    fn rhs(&mut self, t: f64, x: &[f64; STATES], dx: &mut [f64; STATES]) {
        let me = self.me();
        ok("fmi2SetTime", unsafe { (me.set_time)(self.c, t) });
        ok("fmi2SetContinuousStates", unsafe {
            (me.set_continuous_states)(self.c, x.as_ptr(), STATES)
        });
        ok("fmi2GetDerivatives", unsafe {
            (me.get_derivatives)(self.c, dx.as_mut_ptr(), STATES)
        });
    }
}
