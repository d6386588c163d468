//! No heap allocation on the plant's stepping path: the exported C functions (`export_fmu!`), called
//! as a master calls them, after one warm-up step.

#[path = "../../no_alloc.rs"]
mod no_alloc;

use sfjrm::models::plant::{GUID, vr};

/// The C API exactly as the FMU's library exports it: the same macro, expanded in this test.
mod fmu {
    sfjrm::export_fmu!(sfjrm::models::plant::FlexibleJointPlant);
}

#[global_allocator]
static ALLOCATOR: no_alloc::Counting = no_alloc::Counting;

const OUTPUTS: [u32; 9] = [
    vr::theta1,
    vr::omega1,
    vr::theta2,
    vr::omega2,
    vr::xi1,
    vr::xi2,
    vr::xi3,
    vr::xi4,
    vr::d,
];

#[test]
fn stepping_getting_and_setting_allocate_nothing() {
    let callbacks = no_alloc::callbacks();
    // SAFETY (every call): valid strings, arrays of the given lengths, a live instance.
    unsafe {
        let c = no_alloc::instantiate(fmu::fmi2Instantiate, c"plant", 1, GUID, &callbacks);
        assert_eq!(fmu::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        let (start, amplitude) = ([vr::theta1_start, vr::d_amplitude], [0.1, 0.05]);
        assert_eq!(
            fmu::fmi2SetReal(c, start.as_ptr(), 2, amplitude.as_ptr()),
            0
        );
        assert_eq!(fmu::fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmu::fmi2ExitInitializationMode(c), 0);

        let mut out = [0.0; 9];
        let mut rates = [0.0; 3];
        let (mut ints, mut bools) = ([0; 1], [0; 1]);
        let orders = [1, 2, 3];
        let theta1 = [vr::theta1; 3];
        let tau = [vr::tau; 3];
        let h = 1e-3;
        let mut t = 0.0;
        let mut step = |t: &mut f64, k: usize| {
            let u = [0.2 * (k as f64 * 0.01).sin()];
            assert_eq!(fmu::fmi2SetReal(c, tau.as_ptr(), 1, u.as_ptr()), 0);
            let du = [0.1, -0.2, 0.3];
            assert_eq!(
                fmu::fmi2SetRealInputDerivatives(c, tau.as_ptr(), 3, orders.as_ptr(), du.as_ptr()),
                0
            );
            assert_eq!(
                fmu::fmi2GetReal(c, OUTPUTS.as_ptr(), 9, out.as_mut_ptr()),
                0
            );
            assert_eq!(
                fmu::fmi2GetRealOutputDerivatives(
                    c,
                    theta1.as_ptr(),
                    3,
                    orders.as_ptr(),
                    rates.as_mut_ptr()
                ),
                0
            );
            assert_eq!(fmu::fmi2GetInteger(c, [].as_ptr(), 0, ints.as_mut_ptr()), 0);
            assert_eq!(
                fmu::fmi2GetBoolean(c, [].as_ptr(), 0, bools.as_mut_ptr()),
                0
            );
            // A step of another length now and then (substeps of another length).
            let dt = if k % 7 == 3 { 2.5e-3 } else { h };
            assert_eq!(fmu::fmi2DoStep(c, *t, dt, 1), 0);
            *t += dt;
            out[0] + rates[0]
        };
        let (n, before, after) = no_alloc::count_after_warm_up(|k| step(&mut t, k));
        assert_eq!(n, 0, "{n} heap allocations in 2000 steps");
        assert!(after.is_finite() && after != before, "the plant moved");
        assert_eq!(no_alloc::messages(), 0);
        fmu::fmi2FreeInstance(c);
    }
}

/// Model exchange: the right-hand side an importer's solver evaluates (fmi2SetTime,
/// fmi2SetContinuousStates, fmi2GetDerivatives; the event indicators and accepted steps now and
/// then) allocates nothing, with the disturbance on (it depends on the time set).
#[test]
fn model_exchange_evaluations_allocate_nothing() {
    let me = no_alloc::ModelExchange {
        set_time: fmu::fmi2SetTime,
        set_continuous_states: fmu::fmi2SetContinuousStates,
        get_derivatives: fmu::fmi2GetDerivatives,
        get_event_indicators: fmu::fmi2GetEventIndicators,
        completed_integrator_step: fmu::fmi2CompletedIntegratorStep,
    };
    let callbacks = no_alloc::callbacks();
    // SAFETY (every call): valid strings, arrays of the given lengths, a live instance.
    unsafe {
        let c = no_alloc::instantiate(fmu::fmi2Instantiate, c"plant", 0, GUID, &callbacks);
        assert_eq!(fmu::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        let (start, values) = ([vr::theta1_start, vr::d_amplitude], [0.1, 0.05]);
        assert_eq!(fmu::fmi2SetReal(c, start.as_ptr(), 2, values.as_ptr()), 0);
        assert_eq!(fmu::fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmu::fmi2ExitInitializationMode(c), 0);
        assert_eq!(fmu::fmi2SetReal(c, &vr::tau, 1, &0.3), 0);
        let mut info = std::mem::zeroed();
        assert_eq!(fmu::fmi2NewDiscreteStates(c, &mut info), 0);
        assert_eq!(fmu::fmi2EnterContinuousTimeMode(c), 0);
        let (n, moved) = no_alloc::model_exchange_allocations(&me, c, [0.1, 0.0, 0.0, 0.0], 0);
        assert_eq!(n, 0, "{n} heap allocations in 2000 evaluations");
        assert!(moved, "the states moved");
        fmu::fmi2FreeInstance(c);
    }
    assert_eq!(no_alloc::messages(), 0);
}
