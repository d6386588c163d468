//! The sensor through the generic instance (the path the C API takes): sampling and holding,
//! direct feedthrough at a sample, the independence of the communication step, quantization with
//! floor semantics, the refusals, its Model Exchange events and its FMU states.

use super::*;
use crate::fmi::fmu_state::{decode, encode};
use crate::fmi::instance::Instance;
use crate::fmi::logging::{Recorder, Status};
use crate::fmi::state_machine::{Call, Interface, Standard, State};

type Sensor = Instance<EncoderSensor>;

fn instance(interface: Interface) -> (Sensor, Recorder) {
    let log = Recorder::default();
    let inst = Instance::instantiate(Standard::Fmi2, "enc", GUID, interface, false, Box::new(log.clone()))
        .unwrap_or_else(|(_, why)| panic!("{why}"));
    (inst, log)
}

/// An instance in initialization mode with these Real and Integer parameters set.
fn configured(
    interface: Interface,
    reals: &[(u32, f64)],
    ints: &[(u32, i32)],
) -> (Sensor, Recorder) {
    let (mut inst, log) = instance(interface);
    assert_eq!(inst.setup_experiment(0.0, None), Status::Ok);
    let (rv, rx): (Vec<u32>, Vec<f64>) = reals.iter().copied().unzip();
    let (iv, ix): (Vec<u32>, Vec<i32>) = ints.iter().copied().unzip();
    assert_eq!(inst.set_with(Call::SetFloat64, &rv, |i| rx[i]), Status::Ok);
    assert_eq!(inst.set_with(Call::SetInt32, &iv, |i| ix[i]), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    (inst, log)
}

fn started(reals: &[(u32, f64)], ints: &[(u32, i32)]) -> Sensor {
    let (mut inst, log) = configured(Interface::CoSimulation, reals, ints);
    assert_eq!(
        inst.exit_initialization_mode(),
        Status::Ok,
        "{:?}",
        log.messages()
    );
    inst
}

fn text(log: &Recorder) -> String {
    let messages = log.messages();
    messages
        .into_iter()
        .map(|m| m.1)
        .collect::<Vec<_>>()
        .join("\n")
}

/// `fmi2ExitInitializationMode` is refused with a message containing `why`, and the instance
/// stays in initialization mode.
fn exit_refused(inst: &mut Sensor, log: &Recorder, why: &str) {
    assert_eq!(inst.exit_initialization_mode(), Status::Error);
    assert_eq!(inst.state(), State::InitializationMode);
    let text = text(log);
    assert!(text.contains(why), "{text}");
}

fn set_theta(inst: &mut Sensor, theta: f64) {
    assert_eq!(
        inst.set_with(Call::SetFloat64, &[vr::theta], |_| theta),
        Status::Ok
    );
}

fn measured(inst: &mut Sensor) -> f64 {
    let mut y = f64::NAN;
    assert_eq!(
        inst.get_with(Call::GetFloat64, &[vr::theta_measured], |_, x| y = x),
        Status::Ok
    );
    y
}

/// A test input: smooth, with no special relation to the sample grid.
fn signal(t: f64) -> f64 {
    0.7 * (3.1 * t).sin() + 0.2 * t
}

/// The master's loop at step h from 0 to `end`: set theta(t), read theta_measured, step.
fn run(inst: &mut Sensor, h: f64, end: f64) -> Vec<(f64, f64)> {
    let n = (end / h).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let t = i as f64 * h;
        set_theta(inst, signal(t));
        out.push((t, measured(inst)));
        if i < n {
            assert_eq!(inst.do_step(t, h), Status::Ok);
        }
    }
    out
}

const PERIOD: f64 = 1e-3;

/// The sample a sensor of period T holds at t, computed independently of the model: the latest
/// k with k T <= t (t on the grid to 1e-9), theta(k T) read as the master set it at k T.
fn expected_clean(t: f64) -> f64 {
    let k = (t / PERIOD + 1e-9).floor();
    signal(k * PERIOD)
}

#[test]
fn the_output_holds_the_latest_sample_and_reads_theta_at_a_sample() {
    let mut inst = started(&[], &[]);
    for (t, y) in run(&mut inst, 1e-4, 0.05) {
        let k = (t / PERIOD + 1e-9).floor();
        // The master set theta(t) at every point, so the sample at k T read theta(k T).
        let want = expected_clean(t);
        assert!(
            (y - want).abs() <= 1e-12,
            "t = {t}: {y} vs {want} (k = {k})"
        );
    }
}

#[test]
fn the_samples_do_not_depend_on_the_communication_step() {
    let params = [(vr::noise_std, 1e-3)];
    let ints = [(vr::counts_per_rev, 4096)];
    let fine = run(&mut started(&params, &ints), 1e-4, 0.2);
    let coarse = run(&mut started(&params, &ints), 1e-3, 0.2);
    // Variable steps whose points include every multiple of 1e-3.
    let mut inst = started(&params, &ints);
    let mut t = 0.0;
    let mut varying = vec![];
    for k in 0..200 {
        for (j, h) in [3e-4, 5e-4, 2e-4].into_iter().enumerate() {
            set_theta(&mut inst, signal(t));
            if j == 0 {
                varying.push(measured(&mut inst));
            }
            assert_eq!(inst.do_step(t, h), Status::Ok);
            t = if j == 2 { (k + 1) as f64 * 1e-3 } else { t + h };
        }
    }
    let at_ms: Vec<f64> = fine.iter().step_by(10).map(|p| p.1).collect();
    let coarse: Vec<f64> = coarse.iter().map(|p| p.1).collect();
    assert_eq!(at_ms, coarse, "h = 1e-4 and h = 1e-3 at the common points");
    assert_eq!(varying[..], coarse[..200]);
    // Between samples the fine run holds: 10 equal values per period.
    for chunk in fine[..2000].chunks(10) {
        assert!(chunk.iter().all(|p| p.1.to_bits() == chunk[0].1.to_bits()));
    }
}

#[test]
fn a_sample_inside_a_step_reads_theta_as_held_from_the_step_start() {
    // T = 1e-3, steps of 2.5e-3: samples at 1e-3 and 2e-3 fall inside [0, 2.5e-3].
    let mut inst = started(&[], &[]);
    set_theta(&mut inst, 0.3);
    assert_eq!(measured(&mut inst), 0.3);
    assert_eq!(inst.do_step(0.0, 2.5e-3), Status::Ok);
    set_theta(&mut inst, 0.9);
    assert_eq!(
        measured(&mut inst),
        0.3,
        "sample 2 read theta as held from t = 0"
    );
    assert_eq!(inst.do_step(2.5e-3, 0.5e-3), Status::Ok);
    set_theta(&mut inst, 1.1);
    assert_eq!(
        measured(&mut inst),
        1.1,
        "sample 3 at the communication point reads theta now"
    );
    set_theta(&mut inst, 1.2);
    assert_eq!(
        measured(&mut inst),
        1.2,
        "and again when theta is set again at the same time"
    );
}

#[test]
fn sample_period_0_reads_at_every_communication_point() {
    let mut inst = started(&[(vr::sample_period, 0.0)], &[(vr::counts_per_rev, 1000)]);
    let q = std::f64::consts::TAU / 1000.0;
    let mut t = 0.0;
    for h in [1e-4, 3e-3, 7e-5] {
        let theta = signal(t);
        set_theta(&mut inst, theta);
        let y = measured(&mut inst);
        let n = (y / q).round();
        assert_eq!(y, n * q);
        assert!(y <= theta && theta < (n + 1.0) * q, "{y} {theta}");
        assert_eq!(inst.do_step(t, h), Status::Ok);
        t += h;
    }
}

#[test]
fn quantization_has_floor_semantics_at_negative_angles_and_cell_edges() {
    let sensor = EncoderSensor::new(Variables {
        counts_per_rev: 360,
        ..Variables::default()
    });
    let q = std::f64::consts::TAU / 360.0;
    for n in -400..400 {
        let edge = f64::from(n) * q;
        assert_eq!(
            sensor.measure(edge, 0).value,
            edge,
            "at the edge of count {n}"
        );
        let below = edge.next_down();
        assert_eq!(
            sensor.measure(below, 0).value,
            f64::from(n - 1) * q,
            "below count {n}"
        );
        let mid = (f64::from(n) + 0.5) * q;
        assert_eq!(sensor.measure(mid, 0).count, f64::from(n));
    }
    assert_eq!(sensor.measure(-1e-300, 0).value, -q);
    assert_eq!(sensor.measure(0.0, 0).value, 0.0);
    let huge = sensor.measure(1e300, 0);
    assert!(huge.value.is_finite() && huge.value <= 1e300);
}

#[test]
fn noise_is_the_keyed_deviate_scaled() {
    let mut inst = started(&[(vr::noise_std, 0.01)], &[(vr::noise_seed, 42)]);
    let samples = run(&mut inst, 1e-3, 0.02);
    for (k, (t, y)) in samples.into_iter().enumerate() {
        let want = signal(t) + 0.01 * noise::gaussian(42, k as i64);
        assert_eq!(y, want, "sample {k}");
    }
}

#[test]
fn noise_without_a_sample_period_is_refused_and_the_instance_stays_usable() {
    let (mut inst, log) = configured(
        Interface::CoSimulation,
        &[(vr::noise_std, 1e-3), (vr::sample_period, 0.0)],
        &[],
    );
    exit_refused(
        &mut inst,
        &log,
        "fmi2ExitInitializationMode: noise_std = 0.001 needs sample_period > 0",
    );
    assert_eq!(
        inst.set_with(Call::SetFloat64, &[vr::theta], |_| 0.5),
        Status::Ok
    );
    assert_eq!(inst.reset(), Status::Ok);
}

#[test]
fn negative_parameters_are_refused() {
    let (mut inst, log) = instance(Interface::CoSimulation);
    for (vr, x) in [(vr::noise_std, -1.0), (vr::sample_period, -1e-3)] {
        assert_eq!(inst.set_with(Call::SetFloat64, &[vr], |_| x), Status::Error);
    }
    for (vr, x) in [(vr::counts_per_rev, -1), (vr::noise_seed, -5)] {
        assert_eq!(inst.set_with(Call::SetInt32, &[vr], |_| x), Status::Error);
    }
    assert_eq!(log.messages().len(), 4);
    assert_eq!(inst.model().variables().sample_period, 1e-3);
}

#[test]
fn a_rollback_redoes_the_same_samples() {
    let mut inst = started(&[(vr::noise_std, 0.02)], &[(vr::counts_per_rev, 2048)]);
    run(&mut inst, 1e-4, 0.0123);
    let t0 = inst.time();
    let snapshot = inst.get_fmu_state().unwrap();
    let bytes = encode(&snapshot);
    let go = |inst: &mut Sensor| {
        let mut out = vec![];
        let mut t = t0;
        for _ in 0..37 {
            set_theta(inst, signal(t));
            out.push(measured(inst));
            assert_eq!(inst.do_step(t, 3e-4), Status::Ok);
            t += 3e-4;
        }
        out
    };
    let first = go(&mut inst);
    assert_eq!(inst.set_fmu_state(&snapshot), Status::Ok);
    assert_eq!(go(&mut inst), first);
    let restored = decode::<EncoderSensor>(&bytes).unwrap();
    assert_eq!(inst.set_fmu_state(&restored), Status::Ok);
    assert_eq!(go(&mut inst), first);
    assert_eq!(
        encode(&restored),
        bytes,
        "accepted bytes serialize back to the same bytes"
    );
}

#[test]
fn damaged_sensor_states_are_refused() {
    let sensor = |reals: &[(u32, f64)], ints: &[(u32, i32)]| {
        let mut inst = started(reals, ints);
        set_theta(&mut inst, 0.4);
        measured(&mut inst);
        inst.get_fmu_state().unwrap().model().clone()
    };
    let good = sensor(&[], &[(vr::counts_per_rev, 100)]);
    let payload = |m: &EncoderSensor| {
        let mut w = Writer::default();
        m.save(&mut w);
        w.into_bytes()
    };
    let ok = payload(&good);
    assert!(EncoderSensor::load(&mut Reader::new(&ok)).is_ok());
    let held = good.held.unwrap();
    let bad = [
        (
            "value off its count",
            Sample {
                value: held.value + 1e-9,
                ..held
            },
        ),
        (
            "fractional count",
            Sample {
                count: held.count + 0.5,
                ..held
            },
        ),
        (
            "index beyond 2^52",
            Sample {
                index: i64::MAX,
                ..held
            },
        ),
    ];
    for (what, s) in bad {
        let m = EncoderSensor {
            held: Some(s),
            ..good.clone()
        };
        assert!(
            EncoderSensor::load(&mut Reader::new(&payload(&m))).is_err(),
            "{what}"
        );
    }
    let unquantized = sensor(&[(vr::sample_period, 0.0)], &[]);
    let m = EncoderSensor {
        held: Some(Sample {
            count: 3.0,
            ..unquantized.held.unwrap()
        }),
        ..unquantized.clone()
    };
    assert!(
        EncoderSensor::load(&mut Reader::new(&payload(&m))).is_err(),
        "a count without counts"
    );
    let m = EncoderSensor {
        held: Some(Sample {
            index: 4,
            ..unquantized.held.unwrap()
        }),
        ..unquantized
    };
    assert!(
        EncoderSensor::load(&mut Reader::new(&payload(&m))).is_err(),
        "an index without a period"
    );
    // Undefined, but with a value.
    let mut bytes = payload(&EncoderSensor::new(Variables::default()));
    let n = bytes.len();
    bytes[n - 32..n - 24].copy_from_slice(&1.5f64.to_le_bytes()); // the value, before the 3 rates
    assert!(
        EncoderSensor::load(&mut Reader::new(&bytes)).is_err(),
        "undefined with a value"
    );
}

/// Model Exchange: time events at k T, each sample reads theta at the event.
#[test]
fn model_exchange_samples_at_time_events() {
    let (mut inst, _) = configured(Interface::ModelExchange, &[(vr::sample_period, 0.01)], &[]);
    set_theta(&mut inst, signal(0.0));
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    let mut event = inst.new_discrete_states().unwrap();
    assert_eq!(event.next_event_time, Some(0.01));
    assert_eq!(inst.enter_continuous_time_mode(), Status::Ok);
    for k in 1..=20 {
        let t_event = event.next_event_time.unwrap();
        assert_eq!(t_event, k as f64 * 0.01);
        // The solver's points up to the event: the output holds the previous sample.
        for s in [0.25, 0.5, 1.0] {
            let t = (k as f64 - 1.0 + s) * 0.01;
            assert_eq!(inst.set_time(t), Status::Ok);
            set_theta(&mut inst, signal(t));
            assert_eq!(
                measured(&mut inst),
                signal((k - 1) as f64 * 0.01),
                "k = {k}, s = {s}"
            );
        }
        assert_eq!(inst.enter_event_mode(), Status::Ok);
        event = inst.new_discrete_states().unwrap();
        assert_eq!(measured(&mut inst), signal(t_event));
        assert_eq!(inst.enter_continuous_time_mode(), Status::Ok);
    }
}

/// Model Exchange with sample_period = 0: state events at the cell edges.
#[test]
fn model_exchange_counts_change_at_the_indicators_sign_changes() {
    let (mut inst, _) = configured(
        Interface::ModelExchange,
        &[(vr::sample_period, 0.0)],
        &[(vr::counts_per_rev, 8)],
    );
    let q = std::f64::consts::TAU / 8.0;
    set_theta(&mut inst, 0.5 * q);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    assert_eq!(inst.new_discrete_states().unwrap().next_event_time, None);
    assert_eq!(inst.enter_continuous_time_mode(), Status::Ok);
    let mut z = [0.0; 2];
    assert_eq!(inst.get_event_indicators(&mut z), Status::Ok);
    assert_eq!(z, [0.5 * q, q - 0.5 * q]);
    set_theta(&mut inst, 1.25 * q);
    assert_eq!(inst.get_event_indicators(&mut z), Status::Ok);
    assert!(z[0] > 0.0 && z[1] < 0.0, "crossed the upper edge: {z:?}");
    assert_eq!(
        measured(&mut inst),
        0.0,
        "the count changes at the event only"
    );
    assert_eq!(inst.enter_event_mode(), Status::Ok);
    inst.new_discrete_states().unwrap();
    assert_eq!(measured(&mut inst), q);
    assert_eq!(inst.get_event_indicators(&mut z), Status::Ok);
    assert!(z[0] > 0.0 && z[1] > 0.0, "inside the new cell: {z:?}");
    set_theta(&mut inst, -0.1);
    inst.new_discrete_states().unwrap();
    assert_eq!(measured(&mut inst), -q);
}

#[test]
fn model_exchange_refuses_a_continuous_pass_through() {
    let (mut inst, log) = configured(Interface::ModelExchange, &[(vr::sample_period, 0.0)], &[]);
    exit_refused(
        &mut inst,
        &log,
        "connect plant theta1 directly to controller y",
    );
    // The same parameters are a valid co-simulation sensor: theta at every communication point.
    let mut cs = started(&[(vr::sample_period, 0.0)], &[]);
    set_theta(&mut cs, 0.123);
    assert_eq!(measured(&mut cs), 0.123);
}

#[test]
fn a_sample_inside_a_step_follows_the_input_derivatives() {
    let mut inst = started(&[], &[]);
    set_theta(&mut inst, 0.3);
    let rates = [vr::theta, vr::theta, vr::theta];
    let d = [2.0, -4.0, 60.0];
    let status = inst.set_real_input_derivatives(&rates, &[1, 2, 3], &d);
    assert_eq!(status, Status::Ok);
    assert_eq!(inst.do_step(0.0, 2.5e-3), Status::Ok);
    let s = 2e-3; // sample 2, inside the step
    let want = 0.3 + d[0] * s + d[1] * s * s / 2.0 + d[2] * s * s * s / 6.0;
    assert!(
        (measured(&mut inst) - want).abs() < 1e-15,
        "{}",
        measured(&mut inst)
    );
    // The derivatives applied to that step only: the next one holds theta.
    assert_eq!(inst.do_step(2.5e-3, 1e-3), Status::Ok);
    assert_eq!(
        measured(&mut inst),
        0.3,
        "sample 3 read theta as held from 2.5e-3"
    );
}

#[test]
fn a_step_beyond_the_sample_indices_is_refused_and_a_non_finite_reading_fails() {
    let (mut inst, log) = configured(Interface::CoSimulation, &[(vr::sample_period, 1e-300)], &[]);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    let before = encode(&inst.get_fmu_state().unwrap());
    assert_eq!(inst.do_step(0.0, 1e-3), Status::Error);
    assert_eq!(inst.state(), State::StepMode, "refused, not failed");
    assert_eq!(encode(&inst.get_fmu_state().unwrap()), before);
    assert!(
        text(&log).contains("sample indices are limited to 2^52"),
        "{}",
        text(&log)
    );
    // A count beyond a double's range: the step fails into the error state.
    let mut inst = started(&[], &[(vr::counts_per_rev, i32::MAX)]);
    set_theta(&mut inst, 1e308);
    assert_eq!(inst.do_step(0.0, 1e-2), Status::Error);
    assert_eq!(inst.state(), State::Error);
}
