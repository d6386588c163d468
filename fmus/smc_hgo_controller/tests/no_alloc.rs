//! No heap allocation on the controller's stepping path (both feedback modes, extrapolated y and
//! input derivatives, steps of changing length): the exported C functions (`export_fmu!`), called as a
//! master calls them, after one warm-up step.

#[path = "../../no_alloc.rs"]
mod no_alloc;

use sfjrm::models::controller::{INFO, vr};

no_alloc::fmu_under_test!(sfjrm::models::controller::SmcHgoController);

const INPUTS: [u32; 5] = [vr::y, vr::xi1, vr::xi2, vr::xi3, vr::xi4];

/// A controller named `controller` (interface 0: ME, 1: CS) in initialization mode, in output
/// feedback or not.
///
/// # Safety
/// As every FMI call: the callbacks outlive the instance.
unsafe fn initializing_with_feedback(
    output_feedback: bool,
    interface: i32,
    callbacks: &sfjrm::fmi::ffi::fmi2::CallbackFunctions,
) -> sfjrm::fmi::ffi::Component {
    // SAFETY: one value reference, one value, a live instance.
    unsafe {
        initializing(c"controller", interface, callbacks, |c| {
            let flag = [i32::from(output_feedback)];
            assert_eq!(
                fmu::fmi2SetBoolean(c, &vr::output_feedback, 1, flag.as_ptr()),
                0
            );
        })
    }
}

/// Steps one controller 2000 times after a warm-up; returns the allocations counted and whether
/// u changed.
fn count(output_feedback: bool, derivatives: bool) -> (usize, bool) {
    let callbacks = no_alloc::callbacks();
    let outputs: [u32; 7] = no_alloc::real_outputs(&INFO);
    // SAFETY (every call): arrays of the given lengths, a live instance.
    unsafe {
        let c = initializing_with_feedback(output_feedback, 1, &callbacks);
        assert_eq!(fmu::fmi2ExitInitializationMode(c), 0);
        let mut out = [0.0; 7];
        let (mut ints, mut bools) = ([0; 1], [0; 2]);
        let booleans = [vr::output_feedback, vr::saturate];
        let orders = [1, 2, 3];
        let y3 = [vr::y; 3];
        let mut t = 0.0;
        let mut step = |t: &mut f64, k: usize| {
            let s = *t;
            let x = [
                0.1 * s.cos(),
                -0.1 * s.sin(),
                -0.1 * s.cos(),
                0.1 * s.sin(),
                0.1,
            ];
            assert_eq!(fmu::fmi2SetReal(c, INPUTS.as_ptr(), 5, x.as_ptr()), 0);
            if derivatives {
                assert_eq!(
                    fmu::fmi2SetRealInputDerivatives(
                        c,
                        y3.as_ptr(),
                        3,
                        orders.as_ptr(),
                        x[1..].as_ptr()
                    ),
                    0
                );
            }
            assert_eq!(
                fmu::fmi2GetReal(c, outputs.as_ptr(), 7, out.as_mut_ptr()),
                0
            );
            assert_eq!(
                fmu::fmi2GetInteger(c, &vr::y_extrapolation_order, 1, ints.as_mut_ptr()),
                0
            );
            assert_eq!(
                fmu::fmi2GetBoolean(c, booleans.as_ptr(), 2, bools.as_mut_ptr()),
                0
            );
            // Steps whose length changes in the last bits, as a master working in integer
            // nanoseconds gives them, and now and then a longer one (observer substeps of
            // another length: its propagator is recomputed).
            let dt = match k % 5 {
                0 => 2e-4,
                1 => 1e-4 * (1.0 + 1e-15),
                _ => 1e-4,
            };
            assert_eq!(fmu::fmi2DoStep(c, *t, dt, 1), 0);
            *t += dt;
            out[0]
        };
        let (n, before, after) = no_alloc::count_after_warm_up(|k| step(&mut t, k));
        assert_eq!(
            no_alloc::messages(),
            0,
            "no warning expected at these steps"
        );
        fmu::fmi2FreeInstance(c);
        (n, after.is_finite() && after != before)
    }
}

#[test]
fn stepping_getting_and_setting_allocate_nothing() {
    for output_feedback in [true, false] {
        for derivatives in [false, true] {
            let (n, moved) = count(output_feedback, derivatives);
            assert_eq!(
                n, 0,
                "output_feedback = {output_feedback}, derivatives = {derivatives}: {n} heap allocations in 2000 steps"
            );
            assert!(moved, "u changed");
        }
    }
}

/// Model exchange: the right-hand side an importer's solver evaluates (fmi2SetTime,
/// fmi2SetContinuousStates, fmi2GetDerivatives; the event indicators and accepted steps now and
/// then) allocates nothing, in both feedback modes.
#[test]
fn model_exchange_evaluations_allocate_nothing() {
    for output_feedback in [true, false] {
        let callbacks = no_alloc::callbacks();
        // SAFETY (every call): arrays of the given lengths, a live instance.
        unsafe {
            let c = initializing_with_feedback(output_feedback, 0, &callbacks);
            let inputs = [0.1, 0.1, 0.0, -0.1, 0.0];
            assert_eq!(fmu::fmi2SetReal(c, INPUTS.as_ptr(), 5, inputs.as_ptr()), 0);
            assert_eq!(fmu::fmi2ExitInitializationMode(c), 0);
            let mut info = std::mem::zeroed();
            assert_eq!(fmu::fmi2NewDiscreteStates(c, &mut info), 0);
            assert_eq!(fmu::fmi2EnterContinuousTimeMode(c), 0);
            let (n, moved) =
                no_alloc::model_exchange_allocations(&MODEL_EXCHANGE, c, [0.1, 0.0, 0.0, 0.0], 6);
            assert_eq!(
                n, 0,
                "{n} heap allocations in 2000 evaluations (output_feedback = {output_feedback})"
            );
            assert!(moved, "the states moved");
            fmu::fmi2FreeInstance(c);
        }
    }
    assert_eq!(no_alloc::messages(), 0);
}

/// The FMI 3.0 entry points of the same library: co-simulation steps (fmi3SetFloat64,
/// fmi3GetFloat64, fmi3DoStep) and model-exchange evaluations (fmi3SetTime,
/// fmi3SetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators) allocate
/// nothing after a warm-up, as their FMI 2.0 twins do.
#[test]
fn fmi3_stepping_and_evaluations_allocate_nothing() {
    let outputs: [u32; 7] = no_alloc::real_outputs(&INFO);
    let token = std::ffi::CString::new(INFO.instantiation_token).unwrap();
    // SAFETY (every call): valid strings, arrays of the given lengths, a live instance; no logger.
    unsafe {
        let cs = fmu::fmi3InstantiateCoSimulation(
            c"controller3".as_ptr(),
            token.as_ptr(),
            c"".as_ptr(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            std::ptr::null_mut(),
        );
        assert!(!cs.is_null());
        assert_eq!(fmu::fmi3EnterInitializationMode(cs, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmu::fmi3ExitInitializationMode(cs), 0);
        let mut out = [0.0; 7];
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        let mut t = 0.0;
        let mut step = |t: &mut f64, k: usize| {
            let y = [0.1 * (k as f64 * 1e-3).cos(), 0.0, 0.0, 0.0, 0.0];
            assert_eq!(
                fmu::fmi3SetFloat64(cs, INPUTS.as_ptr(), 5, y.as_ptr(), 5),
                0
            );
            assert_eq!(
                fmu::fmi3GetFloat64(cs, outputs.as_ptr(), 7, out.as_mut_ptr(), 7),
                0
            );
            let h = if k % 5 == 2 { 2e-3 } else { 1e-3 };
            assert_eq!(
                fmu::fmi3DoStep(
                    cs,
                    *t,
                    h,
                    1,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last
                ),
                0
            );
            *t += h;
            out[0]
        };
        let (n, before, after) = no_alloc::count_after_warm_up(|k| step(&mut t, k));
        assert_eq!(n, 0, "{n} heap allocations in 2000 FMI 3.0 steps");
        assert!(
            after != before && event == 0 && terminate == 0 && early == 0,
            "u changed, no event"
        );
        fmu::fmi3FreeInstance(cs);

        let me = fmu::fmi3InstantiateModelExchange(
            c"controller3me".as_ptr(),
            token.as_ptr(),
            c"".as_ptr(),
            0,
            0,
            std::ptr::null_mut(),
            None,
        );
        assert!(!me.is_null());
        assert_eq!(fmu::fmi3EnterInitializationMode(me, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmu::fmi3ExitInitializationMode(me), 0);
        let (mut a, mut b, mut c, mut d, mut e, mut next) = (0u8, 0u8, 0u8, 0u8, 0u8, 0.0);
        assert_eq!(
            fmu::fmi3UpdateDiscreteStates(me, &mut a, &mut b, &mut c, &mut d, &mut e, &mut next),
            0
        );
        assert_eq!(fmu::fmi3EnterContinuousTimeMode(me), 0);
        let (mut x, mut dx, mut z) = ([0.05, 0.0, 0.0, 0.0], [0.0; 4], [0.0; 6]);
        let mut evaluate = |k: usize| {
            assert_eq!(fmu::fmi3SetTime(me, k as f64 * 1e-4), 0);
            assert_eq!(fmu::fmi3SetContinuousStates(me, x.as_ptr(), 4), 0);
            assert_eq!(fmu::fmi3SetFloat64(me, &vr::y, 1, &0.1, 1), 0);
            assert_eq!(
                fmu::fmi3GetContinuousStateDerivatives(me, dx.as_mut_ptr(), 4),
                0
            );
            assert_eq!(fmu::fmi3GetEventIndicators(me, z.as_mut_ptr(), 6), 0);
            for (xi, di) in x.iter_mut().zip(dx) {
                *xi += 1e-6 * di;
            }
        };
        evaluate(0);
        let n = no_alloc::allocations(|| (1..2000).for_each(&mut evaluate));
        assert_eq!(n, 0, "{n} heap allocations in 2000 FMI 3.0 evaluations");
        assert!(x[1] != 0.0, "the states moved");
        fmu::fmi3FreeInstance(me);
    }
}
