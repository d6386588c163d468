//! Tests of FMU states through both models: a restored instance continues bit for bit as the
//! original did, serialized states round-trip, and damaged or foreign bytes are refused.

use crate::fmi::description::VarType;
use crate::fmi::fmu_state::{FIXED_SIZE, FORMAT_VERSION, Snapshot, encode};
use crate::fmi::instance::Instance;
use crate::fmi::logging::{Recorder, Status};
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Interface, Standard, State};
use crate::models::controller::{self, SmcHgoController};
use crate::models::plant::{self, FlexibleJointPlant};

const PLANT_H: f64 = 1e-2;
/// Larger than the step the controller trusts at eps = 0.001 (4e-4 s): it warns once.
const CONTROLLER_H: f64 = 1e-3;

fn instance<M: Model>(name: &str) -> (Instance<M>, Recorder) {
    let log = Recorder::default();
    let inst = Instance::instantiate(
        Standard::Fmi2,
        name,
        M::INFO.guid,
        Interface::CoSimulation,
        false,
        Box::new(log.clone()),
    )
    .unwrap_or_else(|(_, why)| panic!("{why}"));
    (inst, log)
}

fn reals<M: Model>(inst: &mut Instance<M>) -> Vec<u64> {
    let vrs: Vec<u32> = M::INFO
        .variables
        .iter()
        .filter(|v| v.ty == VarType::Real)
        .map(|v| v.vr)
        .collect();
    let mut out = vec![0; vrs.len()];
    let status = inst.get_with(Call::GetFloat64, &vrs, |i, x: f64| out[i] = x.to_bits());
    assert_eq!(status, Status::Ok);
    out
}

fn serialized<M: Model>(inst: &Instance<M>) -> Vec<u8> {
    encode(&inst.get_fmu_state().expect("state allowed"))
}

/// One communication step, as a master does it.
trait Master: Model {
    const H: f64;
    /// A configured, initialized instance with the inputs of step 0 set.
    fn start(name: &str) -> (Instance<Self>, Recorder);
    /// Inputs (and input derivatives) for the step starting at k h.
    fn inputs(inst: &mut Instance<Self>, k: usize);
}

impl Master for FlexibleJointPlant {
    const H: f64 = PLANT_H;

    fn start(name: &str) -> (Instance<Self>, Recorder) {
        use plant::vr;
        let (mut inst, log) = instance::<Self>(name);
        assert_eq!(inst.setup_experiment(0.0, Some(10.0)), Status::Ok);
        let status = inst.set_with(
            Call::SetFloat64,
            &[vr::d_amplitude, vr::theta1_start],
            |i| [0.05, 0.2][i],
        );
        assert_eq!(status, Status::Ok);
        assert_eq!(inst.enter_initialization_mode(), Status::Ok);
        assert_eq!(inst.exit_initialization_mode(), Status::Ok);
        Self::inputs(&mut inst, 0);
        (inst, log)
    }

    fn inputs(inst: &mut Instance<Self>, k: usize) {
        use plant::vr;
        let t = k as f64 * Self::H;
        let tau = 0.3 * (5.0 * t).sin();
        assert_eq!(
            inst.set_with(Call::SetFloat64, &[vr::tau], |_| tau),
            Status::Ok
        );
        if k % 2 == 1 {
            let d = [1.5 * (5.0 * t).cos(), -7.5 * (5.0 * t).sin()];
            let status = inst.set_real_input_derivatives(&[vr::tau, vr::tau], &[1, 2], &d);
            assert_eq!(status, Status::Ok);
        }
    }
}

impl Master for SmcHgoController {
    const H: f64 = CONTROLLER_H;

    fn start(name: &str) -> (Instance<Self>, Recorder) {
        use controller::vr;
        let (mut inst, log) = instance::<Self>(name);
        assert_eq!(inst.setup_experiment(0.0, None), Status::Ok);
        assert_eq!(
            inst.set_with(Call::SetFloat64, &[vr::eps], |_| 0.001),
            Status::Ok
        );
        assert_eq!(inst.enter_initialization_mode(), Status::Ok);
        assert_eq!(inst.exit_initialization_mode(), Status::Ok);
        assert!(inst.model().variables().output_feedback);
        Self::inputs(&mut inst, 0);
        (inst, log)
    }

    fn inputs(inst: &mut Instance<Self>, k: usize) {
        use controller::vr;
        let t = k as f64 * Self::H;
        let y = 0.1 * (3.0 * t).cos();
        assert_eq!(inst.set_with(Call::SetFloat64, &[vr::y], |_| y), Status::Ok);
        if k % 3 == 2 {
            let d = [-0.3 * (3.0 * t).sin(), -0.9 * (3.0 * t).cos()];
            let status = inst.set_real_input_derivatives(&[vr::y, vr::y], &[1, 2], &d);
            assert_eq!(status, Status::Ok);
        }
    }
}

/// What a step gives: its status, every Real variable (bits) and the whole serialized state.
type Record = (Status, Vec<u64>, Vec<u8>);

/// Steps k = ks: doStep, read everything, set the next step's inputs.
fn run<M: Master>(inst: &mut Instance<M>, ks: std::ops::Range<usize>) -> Vec<Record> {
    ks.map(|k| {
        let status = inst.do_step(k as f64 * M::H, M::H);
        let outputs = reals(inst);
        let state = serialized(inst);
        M::inputs(inst, k + 1);
        (status, outputs, state)
    })
    .collect()
}

fn warnings(log: &Recorder) -> usize {
    log.messages()
        .iter()
        .filter(|m| m.0 == Status::Warning)
        .count()
}

/// Get a state after 5 steps, go on to 15, set the state, redo: bit for bit the same, in the
/// same instance and in another one.
fn restored_state_continues_bit_for_bit<M: Master>() -> (Snapshot<M>, Vec<Record>) {
    let (mut a, _) = M::start("a");
    run(&mut a, 0..5);
    let snapshot = a.get_fmu_state().unwrap();
    let original = run(&mut a, 5..15);
    assert_eq!(a.set_fmu_state(&snapshot), Status::Ok);
    assert_eq!(a.time(), 5.0 * M::H);
    assert_eq!(run(&mut a, 5..15), original, "redo in the same instance");
    let (mut b, _) = instance::<M>("b");
    assert_eq!(b.set_fmu_state(&snapshot), Status::Ok);
    assert_eq!(b.state(), State::StepMode);
    assert_eq!(
        run(&mut b, 5..15),
        original,
        "continued in another instance"
    );
    (snapshot, original)
}

#[test]
fn plant_continues_bit_for_bit_from_a_restored_state() {
    restored_state_continues_bit_for_bit::<FlexibleJointPlant>();
}

#[test]
fn controller_continues_bit_for_bit_from_a_restored_state() {
    let (snapshot, original) = restored_state_continues_bit_for_bit::<SmcHgoController>();
    assert!(snapshot.model().variables().output_feedback);
    assert!(
        original.iter().all(|r| r.0 == Status::Ok),
        "the warning was given before the state was taken"
    );
}

/// Serialize the state after 5 steps, deserialize it in a fresh instance, set it and go on:
/// the same steps as the original's, and the same bytes when serialized again.
fn serialized_state_continues_bit_for_bit<M: Master>() -> (Vec<u8>, Recorder) {
    let (snapshot, original) = restored_state_continues_bit_for_bit::<M>();
    let (a, _) = instance::<M>("a");
    let size = a.serialized_fmu_state_size(&snapshot).unwrap();
    let mut bytes = vec![0xa5; size + 3];
    assert_eq!(a.serialize_fmu_state(&snapshot, &mut bytes), Status::Ok);
    assert!(
        bytes[size..].iter().all(|b| *b == 0xa5),
        "wrote past the size"
    );
    bytes.truncate(size);
    assert_eq!(bytes, encode(&snapshot));
    let (mut fresh, log) = instance::<M>("fresh");
    let restored = fresh.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(encode(&restored), bytes, "serialized again: the same bytes");
    assert_eq!(
        fresh.state(),
        State::Instantiated,
        "deserializing sets nothing"
    );
    assert_eq!(fresh.set_fmu_state(&restored), Status::Ok);
    assert_eq!(run(&mut fresh, 5..15), original);
    (bytes, log)
}

#[test]
fn plant_serialized_state_round_trips() {
    let (bytes, _) = serialized_state_continues_bit_for_bit::<FlexibleJointPlant>();
    assert_eq!(bytes.len(), FIXED_SIZE + 38 + 313);
    assert_eq!(bytes.len(), 414);
}

#[test]
fn controller_serialized_state_round_trips_with_its_warned_flag() {
    let (bytes, log) = serialized_state_continues_bit_for_bit::<SmcHgoController>();
    assert_eq!(bytes.len(), FIXED_SIZE + 38 + 569);
    assert_eq!(bytes.len(), 670);
    assert_eq!(
        warnings(&log),
        0,
        "the restored controller has warned already"
    );
    // The same state with the flag cleared warns again at its next (too long) step.
    let warned_at = bytes.len() - 5;
    assert_eq!(bytes[warned_at], 1);
    let cleared = patched(&bytes, |b| b[warned_at] = 0);
    let (mut fresh, log) = instance::<SmcHgoController>("fresh");
    let snapshot = fresh.deserialize_fmu_state(&cleared).unwrap();
    assert_eq!(fresh.set_fmu_state(&snapshot), Status::Ok);
    assert_eq!(
        fresh.do_step(5.0 * CONTROLLER_H, CONTROLLER_H),
        Status::Warning
    );
    assert_eq!(warnings(&log), 1);
}

#[test]
fn a_state_taken_before_initialization_restores_the_state_machine() {
    let (mut inst, _) = instance::<FlexibleJointPlant>("p");
    let fresh = inst.get_fmu_state().unwrap();
    let (mut stepped, _) = FlexibleJointPlant::start("q");
    run(&mut stepped, 0..3);
    let later = stepped.get_fmu_state().unwrap();
    assert_eq!(inst.set_fmu_state(&later), Status::Ok);
    assert_eq!(inst.state(), State::StepMode);
    assert_eq!(inst.set_fmu_state(&fresh), Status::Ok);
    assert_eq!(inst.state(), State::Instantiated);
    assert_eq!(
        inst.set_with(Call::SetFloat64, &[plant::vr::K], |_| 0.4),
        Status::Ok,
        "fixed parameters may be set again"
    );
    assert_eq!(inst.do_step(0.0, PLANT_H), Status::Error);
}

#[test]
fn a_state_rolls_back_out_of_the_error_state() {
    let (mut inst, log) = FlexibleJointPlant::start("p");
    run(&mut inst, 0..2);
    let before = inst.get_fmu_state().unwrap();
    let status = inst.set_with(Call::SetFloat64, &[plant::vr::tau], |_| 1e308);
    assert_eq!(status, Status::Ok);
    assert_eq!(inst.do_step(2.0 * PLANT_H, PLANT_H), Status::Error);
    assert!(log.last().contains("non-finite"), "{}", log.last());
    assert_eq!(inst.state(), State::Error);
    let failed = inst.get_fmu_state().expect("allowed in the error state");
    let bytes = encode(&failed);
    assert!(inst.deserialize_fmu_state(&bytes).is_ok());
    assert_eq!(inst.set_fmu_state(&before), Status::Ok);
    assert_eq!(inst.state(), State::StepMode);
    let (mut twin, _) = FlexibleJointPlant::start("q");
    run(&mut twin, 0..2);
    assert_eq!(run(&mut inst, 2..4), run(&mut twin, 2..4));
}

#[test]
fn state_calls_follow_the_state_table() {
    let (mut inst, log) = FlexibleJointPlant::start("p");
    let snapshot = inst.get_fmu_state().unwrap();
    let bytes = encode(&snapshot);
    inst.set_fatal();
    assert_eq!(inst.get_fmu_state().unwrap_err(), Status::Error);
    assert!(log.last().contains("fmi2GetFMUstate") && log.last().contains("fatal"));
    assert_eq!(inst.set_fmu_state(&snapshot), Status::Error);
    assert_eq!(inst.free_fmu_state(), Status::Error);
    assert_eq!(
        inst.serialized_fmu_state_size(&snapshot),
        Err(Status::Error)
    );
    assert_eq!(
        inst.serialize_fmu_state(&snapshot, &mut [0; 400]),
        Status::Error
    );
    assert_eq!(
        inst.deserialize_fmu_state(&bytes).unwrap_err(),
        Status::Error
    );
    assert_eq!(inst.state(), State::Fatal);
}

#[test]
fn a_buffer_too_small_is_refused() {
    let (inst, log) = FlexibleJointPlant::start("p");
    let snapshot = inst.get_fmu_state().unwrap();
    let size = inst.serialized_fmu_state_size(&snapshot).unwrap();
    let mut short = vec![0; size - 1];
    assert_eq!(
        inst.serialize_fmu_state(&snapshot, &mut short),
        Status::Error
    );
    assert!(log.last().contains("too small"), "{}", log.last());
    assert!(short.iter().all(|b| *b == 0), "nothing written");
}

/// `bytes` with `edit` applied to the body and the checksum made right again.
fn patched(bytes: &[u8], edit: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut body = bytes[..bytes.len() - 4].to_vec();
    edit(&mut body);
    let crc = crc32fast::hash(&body);
    body.extend_from_slice(&crc.to_le_bytes());
    body
}

/// Where the payload starts and its declared length.
fn payload_at(bytes: &[u8]) -> (usize, usize) {
    let guid = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let start = 16 + guid + 1 + 8 + 8 + 1 + 8 + 1 + 8 + 8;
    let len = u64::from_le_bytes(bytes[start - 8..start].try_into().unwrap());
    (start, len as usize)
}

/// `bytes` with the payload edited, its length and the checksum made right again.
fn with_payload(bytes: &[u8], edit: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let (start, len) = payload_at(bytes);
    let mut payload = bytes[start..start + len].to_vec();
    edit(&mut payload);
    patched(&bytes[..start + 4], |body| {
        body.truncate(start);
        let n = body.len();
        body[n - 8..].copy_from_slice(&(payload.len() as u64).to_le_bytes());
        body.extend_from_slice(&payload);
    })
}

/// `bytes` with the payload's bytes from `at` on replaced by `new` (its length and the checksum
/// made right again).
fn with_payload_bytes(bytes: &[u8], at: usize, new: &[u8]) -> Vec<u8> {
    with_payload(bytes, |p| p[at..at + new.len()].copy_from_slice(new))
}

/// `bytes` are refused with an `Error` whose message names the call and `why`; the instance
/// is left as it was.
fn refused<M: Master>(inst: &mut Instance<M>, log: &Recorder, bytes: &[u8], why: &str) {
    let before = (inst.state(), reals(inst), serialized(inst));
    assert_eq!(inst.deserialize_fmu_state(bytes).err(), Some(Status::Error));
    let message = log.last();
    assert!(
        message.starts_with("fmi2DeSerializeFMUstate: ") && message.contains(why),
        "expected \"{why}\" in: {message}"
    );
    assert_eq!((inst.state(), reals(inst), serialized(inst)), before);
}

fn damaged_states_are_refused<M: Master>() -> (Instance<M>, Recorder, Vec<u8>) {
    let (mut source, _) = M::start("source");
    run(&mut source, 0..3);
    let bytes = serialized(&source);
    let (mut inst, log) = M::start("target");
    run(&mut inst, 0..1);
    let n = bytes.len();
    refused(&mut inst, &log, &bytes[..n - 1], "truncated");
    refused(&mut inst, &log, &bytes[..7], "truncated");
    refused(&mut inst, &log, &[], "truncated");
    let mut extra = bytes.clone();
    extra.push(0);
    refused(&mut inst, &log, &extra, "1 more than");
    let (start, len) = payload_at(&bytes);
    for at in [start, start + len / 2, start + len - 1] {
        let mut flipped = bytes.clone();
        flipped[at] ^= 0x10;
        refused(&mut inst, &log, &flipped, "checksum mismatch");
    }
    let mut crc = bytes.clone();
    crc[n - 1] ^= 1;
    refused(&mut inst, &log, &crc, "checksum mismatch");
    let mut magic = bytes.clone();
    magic[0] = b'X';
    refused(&mut inst, &log, &magic, "magic");
    let mut version = bytes.clone();
    version[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    refused(
        &mut inst,
        &log,
        &version,
        &format!("unknown format version {}", FORMAT_VERSION + 1),
    );
    let short = with_payload(&bytes, |p| {
        p.pop();
    });
    refused(&mut inst, &log, &short, "does not hold a state");
    let long = with_payload(&bytes, |p| p.push(0));
    refused(&mut inst, &log, &long, "payload is");
    // The instance's fields: state, time, start time, stop flag, stop time, dirty, accepted
    // time, payload length.
    let in_progress = patched(&bytes, |b| b[start - 43] = 3);
    refused(&mut inst, &log, &in_progress, "instance state 3");
    let nan_time = patched(&bytes, |b| {
        b[start - 42..start - 34].copy_from_slice(&f64::NAN.to_le_bytes())
    });
    refused(&mut inst, &log, &nan_time, "not finite");
    let nan_accepted = patched(&bytes, |b| {
        b[start - 16..start - 8].copy_from_slice(&f64::NAN.to_le_bytes())
    });
    refused(
        &mut inst,
        &log,
        &nan_accepted,
        "accepted time NaN is not finite",
    );
    // An undefined stop time (flag 0) whose field is not +0.0: another encoding of the same
    // state, refused so that accepted bytes re-serialize identically (found by the fuzzer).
    let stray_stop = patched(&bytes, |b| {
        b[start - 26] = 0;
        b[start - 24] |= 8;
    });
    refused(&mut inst, &log, &stray_stop, "stop time is undefined");
    // A co-simulation instance refuses a state taken in event mode (model exchange's).
    let event_mode = patched(&bytes, |b| b[start - 43] = 9);
    refused(
        &mut inst,
        &log,
        &event_mode,
        "instantiated for co-simulation",
    );
    // The first variable of both models is the mass M (> 0, finite).
    let nan_mass = with_payload_bytes(&bytes, 0, &f64::NAN.to_le_bytes());
    refused(
        &mut inst,
        &log,
        &nan_mass,
        "variable \"M\": value NaN is not finite",
    );
    let negative = with_payload_bytes(&bytes, 0, &(-1.0f64).to_le_bytes());
    refused(&mut inst, &log, &negative, "variable \"M\": must be > 0");
    assert!(
        inst.deserialize_fmu_state(&bytes).is_ok(),
        "the intact state"
    );
    (inst, log, bytes)
}

#[test]
fn damaged_plant_states_are_refused() {
    let (mut inst, log, bytes) = damaged_states_are_refused::<FlexibleJointPlant>();
    // After the 28 variables (f64) and z's flag: z[2].
    let at = 28 * 8 + 1 + 2 * 8;
    let inf_z = with_payload_bytes(&bytes, at, &f64::INFINITY.to_le_bytes());
    refused(
        &mut inst,
        &log,
        &inf_z,
        "the state z[2] = inf is not finite",
    );
    let flag = with_payload(&bytes, |p| p[28 * 8] = 2);
    refused(&mut inst, &log, &flag, "not a Boolean");
    // Before initialization z is undefined and written as zeros: another value there is another
    // encoding of the same state, refused so that accepted bytes re-serialize identically
    // (found by the fuzzer).
    let (fresh, _) = instance::<FlexibleJointPlant>("fresh");
    let undefined = serialized(&fresh);
    assert_eq!(
        with_payload(&undefined, |p| assert_eq!(p[28 * 8], 0)),
        undefined
    );
    let stray = with_payload(&undefined, |p| p[at + 1] = 5);
    refused(&mut inst, &log, &stray, "the state z is undefined");
}

#[test]
fn damaged_controller_states_are_refused() {
    let (mut inst, log, bytes) = damaged_states_are_refused::<SmcHgoController>();
    // 49 Real, 1 Integer, 3 Boolean variables, then the observer's flag, d, chain.
    let vars = 49 * 8 + 4 + 3;
    let at = vars + 1 + 8;
    let nan_d = with_payload_bytes(&bytes, at, &f64::NAN.to_le_bytes());
    refused(
        &mut inst,
        &log,
        &nan_d,
        "the observer's deviation d[1] = NaN is not finite",
    );
    let len_at = vars + 1 + 64 + 64;
    let samples = with_payload_bytes(&bytes, len_at, &9u64.to_le_bytes());
    refused(&mut inst, &log, &samples, "9 samples of y, at most 4");
    // y_extrapolation_order, the only Integer, is in 0..=3 by the XML; after 28 Real and 3 Boolean variables.
    let order_at = 28 * 8 + 3;
    let order = with_payload_bytes(&bytes, order_at, &7i32.to_le_bytes());
    refused(
        &mut inst,
        &log,
        &order,
        "\"y_extrapolation_order\": value 7 is outside [0, 3]",
    );
    // Before initialization the observer is undefined and its fields are zeros: another value
    // there is another encoding of the same state, refused so that accepted bytes re-serialize
    // identically (found by the fuzzer).
    let (fresh, _) = instance::<SmcHgoController>("fresh");
    let undefined = serialized(&fresh);
    assert_eq!(
        with_payload(&undefined, |p| assert_eq!(p[vars], 0)),
        undefined
    );
    let stray = with_payload(&undefined, |p| p[at + 2] = 6);
    refused(&mut inst, &log, &stray, "the observer is undefined");
}

#[test]
fn another_models_state_is_refused_by_its_guid() {
    let (plant, _) = FlexibleJointPlant::start("plant");
    let (mut ctrl, log) = SmcHgoController::start("controller");
    refused(&mut ctrl, &log, &serialized(&plant), plant::GUID);
    assert!(
        log.last().contains("not of SmcHgoController"),
        "{}",
        log.last()
    );
    let (mut plant, log) = FlexibleJointPlant::start("plant");
    refused(&mut plant, &log, &serialized(&ctrl), controller::GUID);
}
