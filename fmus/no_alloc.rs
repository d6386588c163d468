//! Shared by the FMU crates' allocation tests: a global allocator that counts the allocations
//! made on the current thread while counting is on, the FMU's C API expanded in the test
//! ([`fmu_under_test!`]), the callbacks an importer passes, an instance made through an FMU's
//! `fmi2Instantiate`, and the count over 2000 steps after a warm-up.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{CStr, CString, c_char, c_int, c_void};

use sfjrm::fmi::ModelInfo;
use sfjrm::fmi::description::{Causality, VarType};
use sfjrm::fmi::ffi::Component;
use sfjrm::fmi::ffi::fmi2::{CallbackFunctions, LoggerFn};

/// In a test crate's root, for the model `$model`: `mod fmu`, the C API exactly as the FMU's
/// library exports it (the same macro, expanded in the test); the counting allocator as the
/// global allocator; `initializing`, an instance in initialization mode; and `MODEL_EXCHANGE`,
/// its model-exchange functions as [`model_exchange_allocations`] calls them.
#[allow(unused_macros)] // by the FMU crates' tests, not by the benchmark
macro_rules! fmu_under_test {
    ($model:ty) => {
        /// The C API exactly as the FMU's library exports it: the same macro, expanded in this test.
        mod fmu {
            sfjrm::export_fmu!($model);
        }

        #[global_allocator]
        static ALLOCATOR: crate::no_alloc::Counting = crate::no_alloc::Counting;

        /// An instance named `name` (`interface` 0: model exchange, 1: co-simulation), set up at
        /// time 0 (no tolerance, no stop time), given its start values by `starts`, in
        /// initialization mode.
        ///
        /// # Safety
        /// `callbacks` outlive the instance.
        unsafe fn initializing(
            name: &std::ffi::CStr,
            interface: std::ffi::c_int,
            callbacks: &sfjrm::fmi::ffi::fmi2::CallbackFunctions,
            starts: impl FnOnce(sfjrm::fmi::ffi::Component),
        ) -> sfjrm::fmi::ffi::Component {
            let guid = <$model as sfjrm::fmi::Model>::INFO.guid;
            // SAFETY: valid strings and callbacks, by the contract; a live instance.
            unsafe {
                let c = crate::no_alloc::instantiate(
                    fmu::fmi2Instantiate,
                    name,
                    interface,
                    guid,
                    callbacks,
                );
                assert_eq!(fmu::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
                starts(c);
                assert_eq!(fmu::fmi2EnterInitializationMode(c), 0);
                c
            }
        }

        /// The exported model-exchange functions the allocation tests call.
        #[allow(dead_code)]
        const MODEL_EXCHANGE: crate::no_alloc::ModelExchange = crate::no_alloc::ModelExchange {
            set_time: fmu::fmi2SetTime,
            set_continuous_states: fmu::fmi2SetContinuousStates,
            get_derivatives: fmu::fmi2GetDerivatives,
            get_event_indicators: fmu::fmi2GetEventIndicators,
            completed_integrator_step: fmu::fmi2CompletedIntegratorStep,
        };
    };
}
#[allow(unused_imports)]
pub(crate) use fmu_under_test;

/// The value references of the model's Real outputs, in the order of its description (asserted
/// to be `N`).
pub fn real_outputs<const N: usize>(info: &ModelInfo) -> [u32; N] {
    let vrs: Vec<u32> = info
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
        .map(|v| v.vr)
        .collect();
    let n = vrs.len();
    vrs.try_into()
        .unwrap_or_else(|_| panic!("{n} Real outputs, not {N}"))
}

pub struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the allocator may run while thread-locals are being torn down.
    if ON.try_with(Cell::get).unwrap_or(false) {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
    }
}

// SAFETY: forwards to the system allocator; the bookkeeping allocates nothing.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// The number of heap allocations `f` makes on this thread.
pub fn allocations(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    ON.with(|on| on.set(true));
    f();
    ON.with(|on| on.set(false));
    COUNT.with(Cell::get)
}

/// Runs `step(0)` (the warm-up), then `step(1)` ... `step(1999)` counting the heap allocations;
/// returns the count and the outputs of the first and the last step.
pub fn count_after_warm_up(mut step: impl FnMut(usize) -> f64) -> (usize, f64, f64) {
    let before = step(0);
    let mut after = before;
    let n = allocations(|| {
        for k in 1..2000 {
            after = step(k);
        }
    });
    (n, before, after)
}

/// Asserts that `step` (as [`count_after_warm_up`] runs it) allocates nothing in 2000 steps after
/// its warm-up, that its output moved (`moved`: what the message says moved) and that nothing
/// was logged.
#[allow(dead_code)] // the controller's test counts its own way
pub fn assert_steps_allocate_nothing(step: impl FnMut(usize) -> f64, moved: &str) {
    let (n, before, after) = count_after_warm_up(step);
    assert_eq!(n, 0, "{n} heap allocations in 2000 steps");
    assert!(after.is_finite() && after != before, "{moved}");
    assert_eq!(messages(), 0);
}

/// `fmi2Instantiate` as an FMU exports it.
pub type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    c_int,
    c_int,
) -> Component;

/// An instance named `name` (`interface` 0: model exchange, 1: co-simulation) of the FMU whose
/// GUID is `guid`, made by its `instantiate`; asserted non-NULL.
///
/// # Safety
/// `instantiate` is an FMU's `fmi2Instantiate`; `callbacks` outlive the instance.
pub unsafe fn instantiate(
    instantiate: Instantiate,
    name: &CStr,
    interface: c_int,
    guid: &str,
    callbacks: &CallbackFunctions,
) -> Component {
    let guid = CString::new(guid).unwrap();
    // SAFETY: valid strings and callbacks, by the contract.
    let c = unsafe {
        instantiate(
            name.as_ptr(),
            interface,
            guid.as_ptr(),
            c"".as_ptr(),
            callbacks,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    c
}

thread_local! {
    static MESSAGES: Cell<usize> = const { Cell::new(0) };
}

/// Counts the messages (the standard's logger is variadic; this one reads only the fixed
/// arguments and is called through the variadic pointer type, the same call on x86-64 System V).
unsafe extern "C" fn counting_logger(
    _env: *mut c_void,
    _name: *const c_char,
    _status: c_int,
    _category: *const c_char,
    _message: *const c_char,
) {
    MESSAGES.with(|m| m.set(m.get() + 1));
}

/// The messages logged so far on this thread.
pub fn messages() -> usize {
    MESSAGES.with(Cell::get)
}

type FixedLogger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

pub fn callbacks() -> CallbackFunctions {
    CallbackFunctions {
        // SAFETY: see `counting_logger`.
        logger: Some(unsafe { std::mem::transmute::<FixedLogger, LoggerFn>(counting_logger) }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

/// The exported model-exchange functions of one FMU, as the allocation tests call them.
pub struct ModelExchange {
    pub set_time: unsafe extern "C" fn(*mut c_void, f64) -> c_int,
    pub set_continuous_states: unsafe extern "C" fn(*mut c_void, *const f64, usize) -> c_int,
    pub get_derivatives: unsafe extern "C" fn(*mut c_void, *mut f64, usize) -> c_int,
    pub get_event_indicators: unsafe extern "C" fn(*mut c_void, *mut f64, usize) -> c_int,
    pub completed_integrator_step:
        unsafe extern "C" fn(*mut c_void, c_int, *mut c_int, *mut c_int) -> c_int,
}

/// The heap allocations of 2000 right-hand-side evaluations of an instance `c` in
/// continuous-time mode (fmi2SetTime + fmi2SetContinuousStates + fmi2GetDerivatives, with the
/// event indicators and an accepted step every 10th), from `x0` with an explicit Euler step
/// (states and time change at every evaluation), after one warm-up evaluation; and whether the
/// states moved.
///
/// # Safety
/// `c` is a live model-exchange instance in continuous-time mode of the library `me` belongs to,
/// with 4 states and `ni` event indicators (at most 8).
pub unsafe fn model_exchange_allocations(
    me: &ModelExchange,
    c: *mut c_void,
    x0: [f64; 4],
    ni: usize,
) -> (usize, bool) {
    let mut x = x0;
    let mut dx = [0.0; 4];
    let mut z = [0.0; 8];
    let (mut event, mut stop) = (0, 0);
    let h = 1e-5;
    let mut t = 0.0;
    // SAFETY (every call): the contract above; arrays of the given lengths.
    let mut evaluate = |k: usize| unsafe {
        assert_eq!((me.set_time)(c, t), 0);
        assert_eq!((me.set_continuous_states)(c, x.as_ptr(), 4), 0);
        assert_eq!((me.get_derivatives)(c, dx.as_mut_ptr(), 4), 0);
        if k.is_multiple_of(10) {
            assert_eq!((me.get_event_indicators)(c, z.as_mut_ptr(), ni), 0);
            assert_eq!(
                (me.completed_integrator_step)(c, 1, &mut event, &mut stop),
                0
            );
        }
        for (xi, di) in x.iter_mut().zip(&dx) {
            *xi += h * di;
        }
        t += h;
    };
    evaluate(0);
    let n = allocations(|| {
        for k in 1..2000 {
            evaluate(k);
        }
    });
    (n, x != x0)
}
