//! No heap allocation on the controller's stepping path (both feedback modes, extrapolated y and
//! input derivatives, steps of changing length): the exported C functions (`export_fmu!`), called as a
//! master calls them, after one warm-up step.

#[path = "../../no_alloc.rs"]
mod no_alloc;

use sfjrm::models::controller::{GUID, vr};

/// The C API exactly as the FMU's library exports it: the same macro, expanded in this test.
mod fmu {
    sfjrm::export_fmu!(sfjrm::models::controller::SmcHgoController);
}

#[global_allocator]
static ALLOCATOR: no_alloc::Counting = no_alloc::Counting;

const OUTPUTS: [u32; 7] = [
    vr::u,
    vr::u_smc,
    vr::s,
    vr::xi_hat1,
    vr::xi_hat2,
    vr::xi_hat3,
    vr::xi_hat4,
];
const INPUTS: [u32; 5] = [vr::y, vr::xi1, vr::xi2, vr::xi3, vr::xi4];

/// Steps one controller 2000 times after a warm-up; returns the allocations counted and whether
/// u changed.
fn count(output_feedback: bool, derivatives: bool) -> (usize, bool) {
    let callbacks = no_alloc::callbacks();
    // SAFETY (every call): valid strings, arrays of the given lengths, a live instance.
    unsafe {
        let guid = std::ffi::CString::new(GUID).unwrap();
        let c = fmu::fmi2Instantiate(
            c"controller".as_ptr(),
            1,
            guid.as_ptr(),
            c"".as_ptr(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmu::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        let flag = [i32::from(output_feedback)];
        assert_eq!(
            fmu::fmi2SetBoolean(c, &vr::output_feedback, 1, flag.as_ptr()),
            0
        );
        assert_eq!(fmu::fmi2EnterInitializationMode(c), 0);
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
                fmu::fmi2GetReal(c, OUTPUTS.as_ptr(), 7, out.as_mut_ptr()),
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
        let before = step(&mut t, 0);
        let mut after = before;
        let n = no_alloc::allocations(|| {
            for k in 1..2000 {
                after = step(&mut t, k);
            }
        });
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
    let me = no_alloc::ModelExchange {
        set_time: fmu::fmi2SetTime,
        set_continuous_states: fmu::fmi2SetContinuousStates,
        get_derivatives: fmu::fmi2GetDerivatives,
        get_event_indicators: fmu::fmi2GetEventIndicators,
        completed_integrator_step: fmu::fmi2CompletedIntegratorStep,
    };
    for output_feedback in [true, false] {
        let callbacks = no_alloc::callbacks();
        // SAFETY (every call): valid strings, arrays of the given lengths, a live instance.
        unsafe {
            let guid = std::ffi::CString::new(GUID).unwrap();
            let c = fmu::fmi2Instantiate(
                c"controller".as_ptr(),
                0,
                guid.as_ptr(),
                c"".as_ptr(),
                &callbacks,
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(fmu::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
            let flag = [i32::from(output_feedback)];
            assert_eq!(
                fmu::fmi2SetBoolean(c, &vr::output_feedback, 1, flag.as_ptr()),
                0
            );
            assert_eq!(fmu::fmi2EnterInitializationMode(c), 0);
            let inputs = [0.1, 0.1, 0.0, -0.1, 0.0];
            assert_eq!(fmu::fmi2SetReal(c, INPUTS.as_ptr(), 5, inputs.as_ptr()), 0);
            assert_eq!(fmu::fmi2ExitInitializationMode(c), 0);
            let mut info = std::mem::zeroed();
            assert_eq!(fmu::fmi2NewDiscreteStates(c, &mut info), 0);
            assert_eq!(fmu::fmi2EnterContinuousTimeMode(c), 0);
            let (n, moved) = no_alloc::model_exchange_allocations(&me, c, [0.1, 0.0, 0.0, 0.0], 6);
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
