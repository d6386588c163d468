//! Tests of the instance (state machine, checks, logging) through the plant model, with a sink
//! that records the messages.

use crate::fmi::instance::Instance;
use crate::fmi::logging::{Recorder, Sink, Status};
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Interface, Standard, State};
use crate::models::plant::{FlexibleJointPlant, GUID, vr};

fn instance() -> (Instance<FlexibleJointPlant>, Recorder) {
    let log = Recorder::default();
    let inst = Instance::instantiate(
        Standard::Fmi2,
        "plant",
        GUID,
        Interface::CoSimulation,
        false,
        Box::new(log.clone()),
    )
    .unwrap_or_else(|(_, why)| panic!("{why}"));
    (inst, log)
}

fn initialized() -> (Instance<FlexibleJointPlant>, Recorder) {
    let (mut inst, log) = instance();
    assert_eq!(inst.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    (inst, log)
}

fn get(inst: &mut Instance<FlexibleJointPlant>, v: u32) -> f64 {
    let mut x = f64::NAN;
    assert_eq!(
        inst.get_with(Call::GetFloat64, &[v], |_, y| x = y),
        Status::Ok
    );
    x
}

/// `fmi2SetReal` of these value references and values.
fn set_reals(inst: &mut Instance<FlexibleJointPlant>, values: &[(u32, f64)]) -> Status {
    let vrs: Vec<u32> = values.iter().map(|(v, _)| *v).collect();
    inst.set_with(Call::SetFloat64, &vrs, |i| values[i].1)
}

#[test]
fn wrong_guid_and_empty_name_are_refused_both_interfaces_accepted() {
    let fmi2 = |name: &str, guid: &str, interface| {
        let sink = Box::new(Recorder::default());
        Instance::<FlexibleJointPlant>::instantiate(
            Standard::Fmi2,
            name,
            guid,
            interface,
            false,
            sink,
        )
    };
    let why = |r: Result<Instance<FlexibleJointPlant>, (Box<dyn Sink>, String)>| r.err().unwrap().1;
    let cs = Interface::CoSimulation;
    assert!(why(fmi2("p", "{0}", cs)).contains("GUID"));
    assert!(why(fmi2("", GUID, cs)).contains("name"));
    for interface in [cs, Interface::ModelExchange] {
        let inst = fmi2("p", GUID, interface);
        assert_eq!(inst.map(|i| i.interface()).ok(), Some(interface));
    }
}

#[test]
fn calls_in_the_wrong_state_are_refused_and_change_nothing() {
    let (mut inst, log) = instance();
    assert_eq!(inst.do_step(0.0, 1e-3), Status::Error);
    assert!(
        log.last().contains("fmi2DoStep") && log.last().contains("instantiated"),
        "{}",
        log.last()
    );
    assert_eq!(inst.state(), State::Instantiated);
    assert_eq!(inst.exit_initialization_mode(), Status::Error);
    assert_eq!(inst.terminate(), Status::Error);
}

#[test]
fn bad_values_are_refused_atomically() {
    let (mut inst, log) = instance();
    let status = set_reals(&mut inst, &[(vr::K, 0.7), (vr::M, -1.0)]);
    assert_eq!(status, Status::Error);
    assert!(
        log.last().contains("\"M\"") && log.last().contains("> 0"),
        "{}",
        log.last()
    );
    assert_eq!(
        inst.model().variables().K,
        0.3,
        "nothing of a refused call is stored"
    );
    assert_eq!(set_reals(&mut inst, &[(vr::tau, f64::NAN)]), Status::Error);
    assert!(log.last().contains("not finite"));
    assert_eq!(set_reals(&mut inst, &[(999, 1.0)]), Status::Error);
    assert!(log.last().contains("unknown value reference 999"));
    assert_eq!(set_reals(&mut inst, &[(vr::theta1, 1.0)]), Status::Error);
    assert!(log.last().contains("\"theta1\" (output)"));
    assert_eq!(
        inst.set_with(Call::SetInt32, &[vr::K], |_| 1i32),
        Status::Error
    );
    assert!(log.last().contains("is Real, not Integer"));
}

#[test]
fn fixed_parameters_only_before_initialization_inputs_always() {
    let (mut inst, log) = initialized();
    assert_eq!(set_reals(&mut inst, &[(vr::K, 0.4)]), Status::Error);
    assert!(
        log.last().contains("\"K\" (fixed parameter)"),
        "{}",
        log.last()
    );
    assert_eq!(
        set_reals(&mut inst, &[(vr::tau, 0.1), (vr::d_amplitude, 0.2)]),
        Status::Ok
    );
    assert_eq!(get(&mut inst, vr::d), 0.0, "sin(0) = 0, tau_d = 0");
}

#[test]
fn outputs_are_consistent_at_initialization_and_after_steps() {
    let (mut inst, _) = instance();
    assert_eq!(
        set_reals(&mut inst, &[(vr::theta1_start, 0.2), (vr::tau_d, 0.01)]),
        Status::Ok
    );
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(get(&mut inst, vr::theta1), 0.2);
    let p = inst.model().parameters();
    let expected_xi3 = -p.gravity() * 0.2f64.sin() - p.K / p.I * 0.2;
    assert!((get(&mut inst, vr::xi3) - expected_xi3).abs() < 1e-15);
    assert_eq!(get(&mut inst, vr::d), 0.01);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    assert_eq!(inst.do_step(0.0, 0.1), Status::Ok);
    let z = inst.model().state();
    assert_eq!(get(&mut inst, vr::omega2), z[3]);
}

#[test]
fn do_step_checks_communication_point_step_and_stop_time() {
    let (mut inst, log) = instance();
    assert_eq!(inst.setup_experiment(0.0, Some(1.0)), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert_eq!(inst.do_step(0.0, h), Status::Error, "h = {h}");
        assert!(log.last().contains("communicationStepSize"));
    }
    assert_eq!(inst.do_step(0.5, 0.1), Status::Error);
    assert!(log.last().contains("does not continue"));
    assert_eq!(inst.do_step(0.0, 2.0), Status::Error);
    assert!(log.last().contains("stopTime"));
    assert_eq!(
        inst.state(),
        State::StepMode,
        "refused steps change nothing"
    );
    assert_eq!(inst.do_step(0.0, 0.5), Status::Ok);
    assert_eq!(inst.do_step(0.5, 0.5), Status::Ok);
    assert_eq!(inst.status_real(Call::GetRealStatus, 2), Ok(1.0));
}

#[test]
fn reset_brings_back_the_start_values() {
    let (mut inst, _) = instance();
    assert_eq!(set_reals(&mut inst, &[(vr::theta1_start, 0.5)]), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    assert_eq!(inst.do_step(0.0, 0.3), Status::Ok);
    assert_eq!(inst.reset(), Status::Ok);
    assert_eq!(inst.state(), State::Instantiated);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(
        get(&mut inst, vr::theta1),
        0.1,
        "the XML's start value, not 0.5"
    );
}

#[test]
fn unknown_log_category_is_an_error() {
    let (mut inst, log) = instance();
    assert_eq!(inst.set_debug_logging(true, &["logNothing"]), Status::Error);
    assert!(log.last().contains("fmi2SetDebugLogging") && log.last().contains("logNothing"));
    assert_eq!(inst.set_debug_logging(true, &["logFmiCalls"]), Status::Ok);
}

#[test]
fn input_derivatives_are_used_over_one_step() {
    // tau(t) = 0.3 t over one step of 0.2 s, against 2000 short steps holding the ramp's
    // midpoint value (a second-order approximation of the same ramp).
    let (mut ramp, _) = initialized();
    assert_eq!(
        ramp.set_real_input_derivatives(&[vr::tau], &[1], &[0.3]),
        Status::Ok
    );
    assert_eq!(ramp.do_step(0.0, 0.2), Status::Ok);
    let (mut held, _) = initialized();
    let h = 1e-4;
    for k in 0..2000 {
        let t = k as f64 * h;
        assert_eq!(
            set_reals(&mut held, &[(vr::tau, 0.3 * (t + h / 2.0))]),
            Status::Ok
        );
        assert_eq!(held.do_step(t, h), Status::Ok);
    }
    let dz = ramp.model().state() - held.model().state();
    assert!(dz.norm() < 1e-7, "{dz:?}");
    let (mut hold, _) = initialized();
    assert_eq!(hold.do_step(0.0, 0.2), Status::Ok);
    assert!(
        (ramp.model().state() - hold.model().state()).norm() > 0.1,
        "the ramp made a difference"
    );
    assert_eq!(
        ramp.set_real_input_derivatives(&[vr::theta1], &[1], &[0.3]),
        Status::Error
    );
    assert_eq!(
        ramp.set_real_input_derivatives(&[vr::tau], &[4], &[0.3]),
        Status::Error
    );
}

#[test]
fn every_entry_point_goes_through_the_gate() {
    let (mut inst, log) = initialized();
    let snapshot = inst.get_fmu_state().unwrap();
    let bytes = crate::fmi::fmu_state::encode(&snapshot);
    inst.set_fatal();
    let refused = |status: Status, call: Call| {
        assert_eq!(status, Status::Error, "{call:?}");
        let want = format!(
            "{}: not allowed in state \"fatal\"",
            call.name_in(Standard::Fmi2)
        );
        assert_eq!(log.last(), want);
    };
    refused(inst.set_debug_logging(true, &[]), Call::SetDebugLogging);
    refused(inst.setup_experiment(0.0, None), Call::SetupExperiment);
    refused(
        inst.enter_initialization_mode(),
        Call::EnterInitializationMode,
    );
    refused(
        inst.exit_initialization_mode(),
        Call::ExitInitializationMode,
    );
    refused(inst.terminate(), Call::Terminate);
    refused(inst.reset(), Call::Reset);
    refused(
        inst.get_with(Call::GetFloat64, &[vr::theta1], |_, _: f64| {}),
        Call::GetFloat64,
    );
    refused(
        inst.set_with(Call::SetFloat64, &[vr::tau], |_| 0.0),
        Call::SetFloat64,
    );
    refused(inst.string_access(Call::GetString, &[]), Call::GetString);
    let derivatives = inst.set_real_input_derivatives(&[vr::tau], &[1], &[0.0]);
    refused(derivatives, Call::SetInputDerivatives);
    let derivatives = inst.get_real_output_derivatives(&[vr::theta1], &[1], &mut [0.0]);
    refused(derivatives, Call::GetOutputDerivatives);
    refused(inst.do_step(0.0, 1e-3), Call::DoStep);
    refused(inst.get_fmu_state().unwrap_err(), Call::GetFmuState);
    refused(inst.set_fmu_state(&snapshot), Call::SetFmuState);
    refused(inst.free_fmu_state(), Call::FreeFmuState);
    let size = inst.serialized_fmu_state_size(&snapshot);
    refused(size.unwrap_err(), Call::SerializedFmuStateSize);
    let serialized = inst.serialize_fmu_state(&snapshot, &mut [0; 1024]);
    refused(serialized, Call::SerializeFmuState);
    let deserialized = inst.deserialize_fmu_state(&bytes);
    refused(deserialized.unwrap_err(), Call::DeserializeFmuState);
    let call = Call::GetDirectionalDerivative;
    refused(inst.unsupported(call, "not provided"), call);
    let kind = 2; // fmi2LastSuccessfulTime
    refused(
        inst.status_real(Call::GetRealStatus, kind).unwrap_err(),
        Call::GetRealStatus,
    );
    let status = inst.status_boolean(Call::GetBooleanStatus, kind);
    refused(status.unwrap_err(), Call::GetBooleanStatus);
    refused(inst.status_none(Call::GetStatus, kind), Call::GetStatus);
    assert_eq!(inst.state(), State::Fatal);
}

// --- FMI 3.0 ---------------------------------------------------------------------------------

fn instance3(interface: Interface) -> (Instance<FlexibleJointPlant>, Recorder) {
    let log = Recorder::default();
    let token = crate::models::plant::INFO.instantiation_token;
    let inst = Instance::instantiate(
        Standard::Fmi3,
        "plant3",
        token,
        interface,
        false,
        Box::new(log.clone()),
    )
    .unwrap_or_else(|(_, why)| panic!("{why}"));
    (inst, log)
}

#[test]
fn fmi3_takes_the_token_not_the_guid() {
    let sink = || Box::new(Recorder::default()) as Box<dyn Sink>;
    let refused = Instance::<FlexibleJointPlant>::instantiate(
        Standard::Fmi3,
        "p",
        GUID,
        Interface::CoSimulation,
        false,
        sink(),
    );
    let why = refused.err().unwrap().1;
    assert!(
        why.starts_with("fmi3InstantiateCoSimulation: instantiationToken"),
        "{why}"
    );
    assert_ne!(crate::models::plant::INFO.instantiation_token, GUID);
}

#[test]
fn fmi3_messages_name_fmi3_functions_and_states() {
    let (mut inst, log) = instance3(Interface::CoSimulation);
    assert_eq!(inst.do_step(0.0, 1e-3), Status::Error);
    assert_eq!(
        log.last(),
        "fmi3DoStep: not allowed in state \"instantiated\""
    );
    assert_eq!(
        inst.enter_initialization_mode_with(0.0, Some(-1.0)),
        Status::Error
    );
    assert!(
        log.last()
            .starts_with("fmi3EnterInitializationMode: stopTime -1")
    );
    assert_eq!(inst.state(), State::Instantiated);
    assert_eq!(
        inst.enter_initialization_mode_with(0.5, Some(1.0)),
        Status::Ok
    );
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Error);
    assert_eq!(
        log.last(),
        "fmi3EnterInitializationMode: not allowed in state \"step mode\""
    );
    // The experiment of fmi3EnterInitializationMode: the step starts at 0.5.
    assert_eq!(inst.do_step(0.5, 1e-3), Status::Ok);
    assert_eq!(inst.time(), 0.5 + 1e-3);
}

#[test]
fn fmi3_reads_time_and_event_indicators_as_variables() {
    use crate::models::controller::{INFO, SmcHgoController};
    let log = Recorder::default();
    let mut inst = Instance::<SmcHgoController>::instantiate(
        Standard::Fmi3,
        "c3",
        INFO.instantiation_token,
        Interface::ModelExchange,
        false,
        Box::new(log.clone()),
    )
    .unwrap_or_else(|(_, why)| panic!("{why}"));
    assert_eq!(inst.enter_initialization_mode_with(0.0, None), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    assert_eq!(inst.set_time(0.25), Status::Ok);
    let mut z = vec![0.0; INFO.event_indicators];
    assert_eq!(inst.get_event_indicators(&mut z), Status::Ok);
    let vrs: Vec<u32> = INFO.fmi3_variables.iter().map(|v| v.vr).collect();
    let mut got = vec![f64::NAN; vrs.len()];
    assert_eq!(
        inst.get_with(Call::GetFloat64, &vrs, |i, x| got[i] = x),
        Status::Ok
    );
    assert_eq!(got[0], 0.25);
    assert_eq!(got[1..], z[..]);
    // Not settable, and unknown to an FMI 2.0 instance.
    assert_eq!(
        inst.set_with(Call::SetFloat64, &vrs[..1], |_| 1.0),
        Status::Error
    );
    assert!(log.last().contains("cannot be set"), "{}", log.last());
    assert_eq!(inst.number_of(Call::GetNumberOfEventIndicators), Ok(6));
    assert_eq!(inst.number_of(Call::GetNumberOfContinuousStates), Ok(4));
    let (mut fmi2, log2) = initialized();
    assert_eq!(get_status(&mut fmi2, 1000), Status::Error);
    assert_eq!(log2.last(), "fmi2GetReal: unknown value reference 1000");
}

fn get_status(inst: &mut Instance<FlexibleJointPlant>, v: u32) -> Status {
    inst.get_with(Call::GetFloat64, &[v], |_, _: f64| {})
}
