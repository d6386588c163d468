//! No heap allocation on the plant's stepping path: the exported C functions (`export_fmu!`), called
//! as a master calls them, after one warm-up step.

#[path = "../../no_alloc.rs"]
mod no_alloc;

use sfjrm::models::plant::{INFO, vr};

no_alloc::fmu_under_test!(sfjrm::models::plant::FlexibleJointPlant);

/// theta1_start = 0.1 and the disturbance's amplitude 0.05.
///
/// # Safety
/// `c` is a live instance.
unsafe fn set_starts(c: sfjrm::fmi::ffi::Component) {
    let (start, amplitude) = ([vr::theta1_start, vr::d_amplitude], [0.1, 0.05]);
    // SAFETY: arrays of the given lengths, a live instance.
    let status = unsafe { fmu::fmi2SetReal(c, start.as_ptr(), 2, amplitude.as_ptr()) };
    assert_eq!(status, 0);
}

#[test]
fn stepping_getting_and_setting_allocate_nothing() {
    let callbacks = no_alloc::callbacks();
    let outputs: [u32; 9] = no_alloc::real_outputs(&INFO);
    // SAFETY (every call): arrays of the given lengths, a live instance.
    unsafe {
        let c = initializing(c"plant", 1, &callbacks, |c| set_starts(c));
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
                fmu::fmi2GetReal(c, outputs.as_ptr(), 9, out.as_mut_ptr()),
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
        no_alloc::assert_steps_allocate_nothing(|k| step(&mut t, k), "the plant moved");
        fmu::fmi2FreeInstance(c);
    }
}

/// Model exchange: the right-hand side an importer's solver evaluates (fmi2SetTime,
/// fmi2SetContinuousStates, fmi2GetDerivatives; the event indicators and accepted steps now and
/// then) allocates nothing, with the disturbance on (it depends on the time set).
#[test]
fn model_exchange_evaluations_allocate_nothing() {
    let callbacks = no_alloc::callbacks();
    // SAFETY (every call): arrays of the given lengths, a live instance.
    unsafe {
        let c = initializing(c"plant", 0, &callbacks, |c| set_starts(c));
        assert_eq!(fmu::fmi2ExitInitializationMode(c), 0);
        assert_eq!(fmu::fmi2SetReal(c, &vr::tau, 1, &0.3), 0);
        let mut info = std::mem::zeroed();
        assert_eq!(fmu::fmi2NewDiscreteStates(c, &mut info), 0);
        assert_eq!(fmu::fmi2EnterContinuousTimeMode(c), 0);
        let (n, moved) =
            no_alloc::model_exchange_allocations(&MODEL_EXCHANGE, c, [0.1, 0.0, 0.0, 0.0], 0);
        assert_eq!(n, 0, "{n} heap allocations in 2000 evaluations");
        assert!(moved, "the states moved");
        fmu::fmi2FreeInstance(c);
    }
    assert_eq!(no_alloc::messages(), 0);
}
