use super::*;
use crate::fmi::model::Report;

struct Quiet;
impl Report for Quiet {
    fn warning(&mut self, message: &str) {
        panic!("unexpected warning: {message}");
    }
}

fn plant(v: Variables) -> FlexibleJointPlant {
    let mut p = FlexibleJointPlant::new(v);
    p.initialize(0.0, &mut Quiet).unwrap();
    p
}

/// With no torque, no disturbance and no damping, eqs 3-6 conserve the mechanical energy.
#[test]
fn energy_is_conserved_without_torque() {
    let v = Variables {
        theta1_start: 0.8,
        omega2_start: -1.5,
        ..Variables::default()
    };
    let mut p = plant(v);
    let e0 = p.parameters().energy(&p.state());
    let h = 1e-2;
    let mut max_drift: f64 = 0.0;
    for k in 0..1000 {
        p.do_step(k as f64 * h, h, &mut Quiet).unwrap();
        max_drift = max_drift.max((p.parameters().energy(&p.state()) - e0).abs());
    }
    assert!(max_drift < 1e-9 * e0, "energy drift {max_drift:e} of {e0}");
}

/// One step of h equals h / max_step steps of max_step (the substeps are what is integrated).
#[test]
fn a_long_step_is_the_same_as_its_substeps() {
    let v = Variables {
        d_amplitude: 0.05,
        tau: 0.02,
        ..Variables::default()
    };
    let mut long = plant(v.clone());
    let mut short = plant(v);
    long.do_step(0.0, 0.05, &mut Quiet).unwrap();
    for k in 0..50 {
        short.do_step(k as f64 * 1e-3, 1e-3, &mut Quiet).unwrap();
    }
    assert!((long.state() - short.state()).norm() < 1e-14);
}

/// The output derivatives of theta1 are the normal-form state, and d/dt xi4 = F + b (tau + d).
#[test]
fn output_derivatives_follow_the_normal_form() {
    let mut p = plant(Variables {
        tau: 0.1,
        tau_d: 0.02,
        omega1_start: 0.3,
        ..Variables::default()
    });
    p.update(0.0);
    let xi = p.parameters().normal_form(&p.state());
    for (order, want) in [(1, xi[1]), (2, xi[2]), (3, xi[3])] {
        assert_eq!(p.output_derivative(vr::theta1, order), Some(want));
    }
    let jerk_rate = p.parameters().f(&xi) + p.parameters().b() * 0.12;
    assert!((p.output_derivative(vr::xi4, 1).unwrap() - jerk_rate).abs() < 1e-12);
    assert_eq!(p.output_derivative(vr::xi4, 3), None);
}

#[test]
fn non_physical_parameters_are_refused() {
    let p = FlexibleJointPlant::new(Variables::default());
    for v in [vr::M, vr::L, vr::g, vr::K, vr::I, vr::J, vr::max_step] {
        assert!(p.check(v, Value::Real(0.0)).is_err());
        assert!(p.check(v, Value::Real(-1.0)).is_err());
        assert!(p.check(v, Value::Real(0.5)).is_ok());
    }
    assert!(p.check(vr::theta1_start, Value::Real(-1.0)).is_ok());
}

#[test]
fn huge_steps_are_refused_before_they_start() {
    let p = plant(Variables::default());
    assert!(p.check_step(1.0).is_ok());
    assert!(p.check_step(1e300).is_err());
}
