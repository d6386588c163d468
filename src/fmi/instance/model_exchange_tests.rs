//! Tests of the model-exchange entry points through both models: the modes, the refusals (other
//! interface, wrong mode, lengths, non-finite values, time going back) that change nothing, and the
//! values against the models' equations.

use nalgebra::Vector4;

use crate::fmi::fmu_state::encode;
use crate::fmi::instance::Instance;
use crate::fmi::logging::{Recorder, Status};
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Interface, Standard, State};
use crate::models::controller::{self, SmcHgoController};
use crate::models::dynamics::Parameters;
use crate::models::plant::{self, FlexibleJointPlant};

fn instance<M: Model>(interface: Interface) -> (Instance<M>, Recorder) {
    let log = Recorder::default();
    let inst = Instance::instantiate(
        Standard::Fmi2,
        "me",
        M::INFO.guid,
        interface,
        false,
        Box::new(log.clone()),
    )
    .unwrap_or_else(|(_, why)| panic!("{why}"));
    (inst, log)
}

/// An initialized model-exchange instance in continuous-time mode.
fn continuous<M: Model>() -> (Instance<M>, Recorder) {
    let (mut inst, log) = instance::<M>(Interface::ModelExchange);
    assert_eq!(inst.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    assert_eq!(inst.state(), State::EventMode);
    assert_eq!(inst.new_discrete_states(), Ok(Default::default()));
    assert_eq!(inst.enter_continuous_time_mode(), Status::Ok);
    (inst, log)
}

fn states<M: Model>(inst: &Instance<M>) -> Vec<f64> {
    let mut x = vec![0.0; M::INFO.states.len()];
    assert_eq!(inst.get_continuous_states(&mut x), Status::Ok);
    x
}

#[test]
fn the_plant_starts_from_its_start_parameters_and_gives_eqs_3_to_6() {
    let (mut inst, _) = continuous::<FlexibleJointPlant>();
    assert_eq!(states(&inst), [0.1, 0.0, 0.0, 0.0]);
    let z = [0.3, -0.2, 0.1, 0.5];
    assert_eq!(inst.set_time(0.5), Status::Ok);
    assert_eq!(inst.set_continuous_states(&z), Status::Ok);
    let tau = 0.05;
    assert_eq!(
        inst.set_with(Call::SetFloat64, &[plant::vr::tau], |_| tau),
        Status::Ok
    );
    let mut dx = [0.0; 4];
    assert_eq!(inst.get_derivatives(&mut dx), Status::Ok);
    let want = Parameters::TABLE1.rhs(&Vector4::from(z), tau);
    assert_eq!(dx, <[f64; 4]>::from(want));
    let mut der = [0.0; 4];
    use plant::vr::{der_omega1, der_omega2, der_theta1, der_theta2};
    let vrs = [der_theta1, der_omega1, der_theta2, der_omega2];
    assert_eq!(
        inst.get_with(Call::GetFloat64, &vrs, |i, x| der[i] = x),
        Status::Ok
    );
    assert_eq!(der, dx, "der(...) as fmi2GetReal reads them");
}

type Refused = Box<dyn Fn(&mut Instance<FlexibleJointPlant>) -> Status>;

#[test]
fn refused_model_exchange_calls_change_nothing() {
    let (mut inst, log) = continuous::<FlexibleJointPlant>();
    assert_eq!(inst.set_time(1.0), Status::Ok);
    assert_eq!(inst.completed_integrator_step(), Ok((false, false)));
    let before = (states(&inst), encode(&inst.get_fmu_state().unwrap()));
    let refusals: [(&str, Refused); 6] = [
        ("nx = 3", Box::new(|i| i.set_continuous_states(&[0.0; 3]))),
        (
            "x[2] (state \"theta2\") = NaN",
            Box::new(|i| i.set_continuous_states(&[0.0, 0.0, f64::NAN, 0.0])),
        ),
        (
            "time inf is not finite",
            Box::new(|i| i.set_time(f64::INFINITY)),
        ),
        (
            "before 1, the last time accepted",
            Box::new(|i| i.set_time(0.5)),
        ),
        (
            "a co-simulation function",
            Box::new(|i| i.do_step(1.0, 0.1)),
        ),
        (
            "not allowed in state \"continuous-time mode\"",
            Box::new(|i| i.new_discrete_states().err().unwrap()),
        ),
    ];
    for (why, call) in refusals {
        assert_eq!(call(&mut inst), Status::Error, "{why}");
        assert!(log.last().contains(why), "{why} not in {}", log.last());
        assert_eq!(
            (states(&inst), encode(&inst.get_fmu_state().unwrap())),
            before,
            "{why}"
        );
    }
    // Within the step a solver may go back, not before the accepted point.
    assert_eq!(inst.set_time(1.2), Status::Ok);
    assert_eq!(inst.set_time(1.0), Status::Ok);
}

#[test]
fn a_co_simulation_instance_refuses_model_exchange_calls_and_states() {
    let (mut cs, log) = instance::<FlexibleJointPlant>(Interface::CoSimulation);
    assert_eq!(cs.set_time(0.0), Status::Error);
    assert!(
        log.last().contains(
            "a model exchange function; this instance was instantiated for co-simulation"
        )
    );
    let (me, _) = continuous::<FlexibleJointPlant>();
    let snapshot = me.get_fmu_state().unwrap();
    assert_eq!(cs.set_fmu_state(&snapshot), Status::Error);
    assert!(
        log.last().contains("continuous-time mode"),
        "{}",
        log.last()
    );
    assert_eq!(cs.state(), State::Instantiated);
}

#[test]
fn the_observer_follows_eqs_35_to_38_and_its_nominals_follow_eps() {
    let (mut inst, _) = continuous::<SmcHgoController>();
    let mut nominals = [0.0; 4];
    assert_eq!(
        inst.get_nominals_of_continuous_states(&mut nominals),
        Status::Ok
    );
    let want = [0.0, 1.0, 2.0, 3.0].map(|i: f64| 0.01f64.powf(-i));
    for (got, want) in nominals.iter().zip(want) {
        assert!(
            (got / want - 1.0).abs() < 1e-14,
            "{nominals:?}: eps^-(i-1) at eps = 0.01"
        );
    }
    let xi_hat = [0.05, -0.1, 0.3, -0.2];
    let y = 0.06;
    assert_eq!(inst.set_continuous_states(&xi_hat), Status::Ok);
    assert_eq!(
        inst.set_with(Call::SetFloat64, &[controller::vr::y], |_| y),
        Status::Ok
    );
    let mut u = 0.0;
    assert_eq!(
        inst.get_with(Call::GetFloat64, &[controller::vr::u], |_, x| u = x),
        Status::Ok
    );
    let mut dx = [0.0; 4];
    assert_eq!(inst.get_derivatives(&mut dx), Status::Ok);
    let (eps, alpha, p) = (0.01f64, [4.0, 6.0, 4.0, 1.0], Parameters::TABLE1);
    let e = y - xi_hat[0];
    let want = [
        xi_hat[1] + alpha[0] / eps * e,
        xi_hat[2] + alpha[1] / eps.powi(2) * e,
        xi_hat[3] + alpha[2] / eps.powi(3) * e,
        p.f(&Vector4::from(xi_hat)) + p.b() * u + alpha[3] / eps.powi(4) * e,
    ];
    for i in 0..4 {
        assert!(
            (dx[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1.0),
            "{i}: {} vs {}",
            dx[i],
            want[i]
        );
    }
}

#[test]
fn the_event_indicators_change_sign_at_the_kinks() {
    let (mut inst, _) = continuous::<SmcHgoController>();
    let vrs = [controller::vr::s, controller::vr::u_smc];
    let read = |inst: &mut Instance<SmcHgoController>| {
        let mut z = [0.0; 6];
        assert_eq!(inst.get_event_indicators(&mut z), Status::Ok);
        let mut su = [0.0; 2];
        assert_eq!(
            inst.get_with(Call::GetFloat64, &vrs, |i, x| su[i] = x),
            Status::Ok
        );
        (z, su)
    };
    // s = 0.01 (inside the boundary layer 0.05): z0 < 0; |u_smc| below 10: z1 < 0.
    assert_eq!(
        inst.set_continuous_states(&[0.08, -0.05, 0.3, -1.72]),
        Status::Ok
    );
    let (z, [s, u_smc]) = read(&mut inst);
    assert!(
        (z[0] - (s.abs() - 0.05)).abs() < 1e-15 && z[0] < 0.0,
        "{z:?}"
    );
    assert!(
        (z[1] - (u_smc.abs() - 10.0)).abs() < 1e-12 && z[1] < 0.0,
        "{z:?}"
    );
    assert_eq!(&z[2..], &[1.0; 4], "no estimate limits in use");
    // Far out: |s| > phi and the clamp active.
    assert_eq!(
        inst.set_continuous_states(&[0.0, 0.0, 0.0, 200.0]),
        Status::Ok
    );
    let (z, _) = read(&mut inst);
    assert!(z[0] > 0.0 && z[1] > 0.0, "{z:?}");
}
