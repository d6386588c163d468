//! No heap allocation on the sensor's stepping path (CS) and on its event loop (ME): the exported
//! C functions (`export_fmu!`), called as a master calls them, after one warm-up step.

#[path = "../../no_alloc.rs"]
// The shared helpers for a model-exchange loop over continuous states (the sensor has none) and for
// the Real outputs (it reads its one output by name).
#[allow(dead_code)]
mod no_alloc;

use sfjrm::models::sensor::vr;

no_alloc::fmu_under_test!(sfjrm::models::sensor::EncoderSensor);

const REALS: [u32; 2] = [vr::noise_std, vr::sample_period];
const INTS: [u32; 2] = [vr::counts_per_rev, vr::noise_seed];

/// An initialized instance with noise and quantization on (interface 0: ME, 1: CS).
///
/// # Safety
/// As every FMI call: the callbacks outlive the instance.
unsafe fn started(
    interface: i32,
    callbacks: &sfjrm::fmi::ffi::fmi2::CallbackFunctions,
    period: f64,
) -> sfjrm::fmi::ffi::Component {
    // SAFETY: valid strings, arrays of the given lengths, a live instance.
    unsafe {
        let c = initializing(c"enc", interface, callbacks, |c| {
            let noise = if period > 0.0 { 1e-3 } else { 0.0 };
            assert_eq!(
                fmu::fmi2SetReal(c, REALS.as_ptr(), 2, [noise, period].as_ptr()),
                0
            );
            assert_eq!(
                fmu::fmi2SetInteger(c, INTS.as_ptr(), 2, [4096, 7].as_ptr()),
                0
            );
        });
        assert_eq!(fmu::fmi2ExitInitializationMode(c), 0);
        c
    }
}

#[test]
fn stepping_getting_and_setting_allocate_nothing() {
    let callbacks = no_alloc::callbacks();
    // SAFETY (every call): valid arrays of the given lengths, a live instance.
    unsafe {
        let c = started(1, &callbacks, 1e-3);
        let mut out = [0.0];
        let mut t = 0.0;
        let mut step = |t: &mut f64, k: usize| {
            let theta = [(k as f64 * 0.01).sin()];
            assert_eq!(fmu::fmi2SetReal(c, &vr::theta, 1, theta.as_ptr()), 0);
            assert_eq!(
                fmu::fmi2GetReal(c, &vr::theta_measured, 1, out.as_mut_ptr()),
                0
            );
            let h = if k % 7 == 3 { 2.5e-3 } else { 4e-4 };
            assert_eq!(fmu::fmi2DoStep(c, *t, h, 1), 0);
            *t += h;
            out[0]
        };
        no_alloc::assert_steps_allocate_nothing(|k| step(&mut t, k), "the output moved");
        fmu::fmi2FreeInstance(c);
    }
}

/// Model exchange, both kinds of event: time events at k T, and the count's state events with
/// sample_period = 0 (set time, set theta, event indicators, event mode and back).
#[test]
fn model_exchange_events_allocate_nothing() {
    let callbacks = no_alloc::callbacks();
    for period in [1e-3, 0.0] {
        // SAFETY (every call): valid arrays of the given lengths, a live instance.
        unsafe {
            let c = started(0, &callbacks, period);
            let mut info = std::mem::zeroed();
            assert_eq!(fmu::fmi2NewDiscreteStates(c, &mut info), 0);
            assert_eq!(fmu::fmi2EnterContinuousTimeMode(c), 0);
            let (mut z, mut out) = ([0.0; 2], [0.0]);
            let mut last = f64::NAN;
            let n = no_alloc::allocations(|| {
                for k in 1..2000 {
                    let t = k as f64 * 5e-4;
                    assert_eq!(fmu::fmi2SetTime(c, t), 0);
                    assert_eq!(fmu::fmi2SetReal(c, &vr::theta, 1, &(3.0 * t).sin()), 0);
                    assert_eq!(fmu::fmi2GetEventIndicators(c, z.as_mut_ptr(), 2), 0);
                    if k % 2 == 0 || z.iter().any(|x| *x < 0.0) {
                        assert_eq!(fmu::fmi2EnterEventMode(c), 0);
                        assert_eq!(fmu::fmi2NewDiscreteStates(c, &mut info), 0);
                        assert_eq!(fmu::fmi2EnterContinuousTimeMode(c), 0);
                    }
                    assert_eq!(
                        fmu::fmi2GetReal(c, &vr::theta_measured, 1, out.as_mut_ptr()),
                        0
                    );
                    last = out[0];
                }
            });
            assert_eq!(
                n, 0,
                "{n} heap allocations in 2000 evaluations (period {period})"
            );
            assert!(last != 0.0 && last.is_finite(), "the output moved");
            fmu::fmi2FreeInstance(c);
        }
    }
    assert_eq!(no_alloc::messages(), 0);
}
