//! The same packaged FMU through its FMI 3.0 functions: the library of the FMI 3.0 archive
//! (`binaries/x86_64-linux` of `dist/fmi3/<Model>.fmu`) `dlopen`ed and its `fmi3*` functions
//! `dlsym`ed, called through C function pointers as an FMI 3.0 importer calls them. The calls
//! mirror [`crate::api::Ffi`]'s one for one, so that the two C ABIs do the same work:
//! `fmi3InstantiateCoSimulation` / `fmi3InstantiateModelExchange` with the instantiation token,
//! `fmi3EnterInitializationMode` with the start time 0 and no stop time (FMI 2.0's
//! `fmi2SetupExperiment`), `fmi3GetFloat64` / `fmi3SetFloat64`, `fmi3GetOutputDerivatives`,
//! `fmi3DoStep`, and for model exchange `fmi3SetTime` + `fmi3SetContinuousStates` +
//! `fmi3GetContinuousStateDerivatives`. FMI 3.0 has no input derivatives: the cases that pass
//! them have no FMI 3.0 side.

use std::ffi::{CString, c_char, c_int, c_void};
use std::path::Path;

use sfjrm::fmi::ValueRef;
use sfjrm::fmi::ffi::Component;
use sfjrm::fmi::ffi::fmi3::{Boolean3, LogMessage3};

use crate::master::{Fmu, Rhs, STATES};

crate::dl::functions! {
    /// The FMI 3.0 functions of one loaded FMU library.
    pub struct Library3 {
        instantiate_co_simulation: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, Boolean3, Boolean3, Boolean3, Boolean3, *const ValueRef, usize, *mut c_void, Option<LogMessage3>, *mut c_void) -> Component = "fmi3InstantiateCoSimulation",
        instantiate_model_exchange: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, Boolean3, Boolean3, *mut c_void, Option<LogMessage3>) -> Component = "fmi3InstantiateModelExchange",
        free_instance: unsafe extern "C" fn(Component) = "fmi3FreeInstance",
        enter_initialization_mode: unsafe extern "C" fn(Component, Boolean3, f64, f64, Boolean3, f64) -> c_int = "fmi3EnterInitializationMode",
        exit_initialization_mode: unsafe extern "C" fn(Component) -> c_int = "fmi3ExitInitializationMode",
        get_float64: unsafe extern "C" fn(Component, *const ValueRef, usize, *mut f64, usize) -> c_int = "fmi3GetFloat64",
        set_float64: unsafe extern "C" fn(Component, *const ValueRef, usize, *const f64, usize) -> c_int = "fmi3SetFloat64",
        set_int32: unsafe extern "C" fn(Component, *const ValueRef, usize, *const i32, usize) -> c_int = "fmi3SetInt32",
        set_boolean: unsafe extern "C" fn(Component, *const ValueRef, usize, *const Boolean3, usize) -> c_int = "fmi3SetBoolean",
        get_output_derivatives: unsafe extern "C" fn(Component, *const ValueRef, usize, *const i32, *mut f64, usize) -> c_int = "fmi3GetOutputDerivatives",
        do_step: unsafe extern "C" fn(Component, f64, f64, Boolean3, *mut Boolean3, *mut Boolean3, *mut Boolean3, *mut f64) -> c_int = "fmi3DoStep",
        update_discrete_states: unsafe extern "C" fn(Component, *mut Boolean3, *mut Boolean3, *mut Boolean3, *mut Boolean3, *mut Boolean3, *mut f64) -> c_int = "fmi3UpdateDiscreteStates",
        enter_continuous_time_mode: unsafe extern "C" fn(Component) -> c_int = "fmi3EnterContinuousTimeMode",
        set_time: unsafe extern "C" fn(Component, f64) -> c_int = "fmi3SetTime",
        set_continuous_states: unsafe extern "C" fn(Component, *const f64, usize) -> c_int = "fmi3SetContinuousStates",
        get_continuous_state_derivatives: unsafe extern "C" fn(Component, *mut f64, usize) -> c_int = "fmi3GetContinuousStateDerivatives",
    }
}

/// FMI 3.0's logger has no varargs: the messages are not needed here.
unsafe extern "C" fn quiet_logger(
    _env: *mut c_void,
    _status: c_int,
    _category: *const c_char,
    _message: *const c_char,
) {
}

impl Library3 {
    /// `dlopen` the library at `path` and resolve the FMI 3.0 functions the benchmark calls.
    pub fn open(path: &Path) -> Result<Library3, String> {
        // SAFETY: each symbol is the FMI 3.0 function of that name, whose C signature is the
        // pointer type of its field (the declarations of fmi3Functions.h).
        unsafe { crate::dl::open(path) }
    }
}

/// One instance of a loaded FMU, driven through its FMI 3.0 functions.
pub struct Ffi3 {
    lib: Library3,
    c: Component,
    t: f64,
}

/// fmi3OK or fmi3Warning (the step-size warning), else the benchmark is broken.
fn ok(call: &str, status: c_int) {
    assert!(status <= 1, "{call} returned status {status}");
}

impl Ffi3 {
    /// `fmi3InstantiateCoSimulation` (no event mode, no early return, no intermediate update).
    pub fn new(lib: Library3, name: &str, token: &str) -> Ffi3 {
        Ffi3::instantiate(
            lib,
            "fmi3InstantiateCoSimulation",
            name,
            token,
            |name, token| {
                // SAFETY: valid strings; the logger is a function without state.
                unsafe {
                    (lib.instantiate_co_simulation)(
                        name,
                        token,
                        c"".as_ptr(),
                        0,
                        0,
                        0,
                        0,
                        std::ptr::null(),
                        0,
                        std::ptr::null_mut(),
                        Some(quiet_logger),
                        std::ptr::null_mut(),
                    )
                }
            },
        )
    }

    /// `fmi3InstantiateModelExchange`.
    pub fn model_exchange(lib: Library3, name: &str, token: &str) -> Ffi3 {
        Ffi3::instantiate(
            lib,
            "fmi3InstantiateModelExchange",
            name,
            token,
            |name, token| {
                // SAFETY: as in `new`.
                unsafe {
                    (lib.instantiate_model_exchange)(
                        name,
                        token,
                        c"".as_ptr(),
                        0,
                        0,
                        std::ptr::null_mut(),
                        Some(quiet_logger),
                    )
                }
            },
        )
    }

    /// The instance that `instantiate` (the C function `function`) makes from the C strings of
    /// `name` and `token`; none is a panic.
    fn instantiate(
        lib: Library3,
        function: &str,
        name: &str,
        token: &str,
        instantiate: impl FnOnce(*const c_char, *const c_char) -> Component,
    ) -> Ffi3 {
        let c_name = CString::new(name).expect("no NUL");
        let c_token = CString::new(token).expect("no NUL");
        let c = instantiate(c_name.as_ptr(), c_token.as_ptr());
        assert!(!c.is_null(), "{function} of {name} returned NULL");
        Ffi3 { lib, c, t: 0.0 }
    }
}

impl Drop for Ffi3 {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { (self.lib.free_instance)(self.c) }
    }
}

// SAFETY (every call below): `self.c` is a live instance and the slices give the lengths.
impl Fmu for Ffi3 {
    fn enter_initialization_mode(&mut self) {
        // FMI 2.0's fmi2SetupExperiment(t = 0, no tolerance, no stop time) and
        // fmi2EnterInitializationMode in one call.
        ok("fmi3EnterInitializationMode", unsafe {
            (self.lib.enter_initialization_mode)(self.c, 0, 0.0, 0.0, 0, 0.0)
        });
    }

    fn exit_initialization_mode(&mut self) {
        ok("fmi3ExitInitializationMode", unsafe {
            (self.lib.exit_initialization_mode)(self.c)
        });
    }

    fn set_integer(&mut self, vr: ValueRef, value: i32) {
        ok("fmi3SetInt32", unsafe {
            (self.lib.set_int32)(self.c, &vr, 1, &value, 1)
        });
    }

    fn set_boolean(&mut self, vr: ValueRef, value: bool) {
        ok("fmi3SetBoolean", unsafe {
            (self.lib.set_boolean)(self.c, &vr, 1, &Boolean3::from(value), 1)
        });
    }

    #[inline(always)]
    fn get_reals(&mut self, vrs: &[ValueRef], out: &mut [f64]) {
        debug_assert_eq!(vrs.len(), out.len());
        ok("fmi3GetFloat64", unsafe {
            (self.lib.get_float64)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        });
    }

    #[inline(always)]
    fn set_reals(&mut self, vrs: &[ValueRef], values: &[f64]) {
        debug_assert_eq!(vrs.len(), values.len());
        ok("fmi3SetFloat64", unsafe {
            (self.lib.set_float64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        });
    }

    fn set_input_derivatives(&mut self, _vrs: &[ValueRef], _orders: &[i32], _values: &[f64]) {
        panic!("FMI 3.0 has no input derivatives: this case has no FMI 3.0 side");
    }

    #[inline(always)]
    fn output_derivatives(&mut self, vrs: &[ValueRef], orders: &[i32], out: &mut [f64]) {
        ok("fmi3GetOutputDerivatives", unsafe {
            (self.lib.get_output_derivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                out.as_mut_ptr(),
                out.len(),
            )
        });
    }

    #[inline(always)]
    fn do_step_at(&mut self, t: f64, h: f64) {
        let (mut event, mut terminate, mut early) = (0, 0, 0);
        let mut reached = 0.0;
        ok("fmi3DoStep", unsafe {
            (self.lib.do_step)(
                self.c,
                t,
                h,
                1,
                &mut event,
                &mut terminate,
                &mut early,
                &mut reached,
            )
        });
        self.t = t + h;
    }

    fn time(&self) -> f64 {
        self.t
    }
}

// SAFETY (every call below): `self.c` is a live instance and the arrays have `STATES` values.
impl Rhs for Ffi3 {
    fn enter_continuous_time_mode(&mut self) {
        let mut flags: [Boolean3; 5] = [0; 5];
        let mut next_event_time = 0.0;
        let [a, b, c, d, e] = &mut flags;
        ok("fmi3UpdateDiscreteStates", unsafe {
            (self.lib.update_discrete_states)(self.c, a, b, c, d, e, &mut next_event_time)
        });
        ok("fmi3EnterContinuousTimeMode", unsafe {
            (self.lib.enter_continuous_time_mode)(self.c)
        });
    }

    #[inline(always)]
    fn rhs(&mut self, t: f64, x: &[f64; STATES], dx: &mut [f64; STATES]) {
        let lib = &self.lib;
        ok("fmi3SetTime", unsafe { (lib.set_time)(self.c, t) });
        ok("fmi3SetContinuousStates", unsafe {
            (lib.set_continuous_states)(self.c, x.as_ptr(), STATES)
        });
        ok("fmi3GetContinuousStateDerivatives", unsafe {
            (lib.get_continuous_state_derivatives)(self.c, dx.as_mut_ptr(), STATES)
        });
    }
}
