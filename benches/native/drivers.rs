//! The three ways the benchmark drives a model, doing the same work: through the C ABI of the
//! packaged library ([`crate::api::Ffi`]), through the safe runtime [`Instance`] called from Rust
//! (state machine, argument and value checks, logging filter; no C ABI, no `catch_unwind`), and
//! the model alone ([`Direct`]: `Model::update` when an output is read after a change, the
//! generated variable accessors, `Model::do_step`; no runtime at all): the floor.

use sfjrm::fmi::description::VariableStore;
use sfjrm::fmi::logging::{Sink, Status};
use sfjrm::fmi::state_machine::{Call, Interface, Standard};
use sfjrm::fmi::{ContinuousStates, Instance, Model, Report, ValueRef};
use sfjrm::models::controller::vr as cvr;
use sfjrm::models::plant::vr as pvr;

use crate::master::{Fmu, Rhs, STATES};

struct QuietSink;

impl Sink for QuietSink {
    fn log(&self, _status: Status, _category: &str, _message: &str) {}
}

struct QuietReport;

impl Report for QuietReport {
    fn warning(&mut self, _message: &str) {}
}

fn ok(call: Call, status: Status) {
    assert!(
        status <= Status::Warning,
        "{} returned {status:?}",
        call.name_in(Standard::Fmi2)
    );
}

/// The safe runtime, called from Rust.
pub struct Inst<M: Model> {
    inst: Instance<M>,
    t: f64,
}

impl<M: Model> Inst<M> {
    pub fn new(name: &str) -> Self {
        Self::with_interface(name, Interface::CoSimulation)
    }

    pub fn with_interface(name: &str, interface: Interface) -> Self {
        let inst = Instance::<M>::instantiate(
            Standard::Fmi2,
            name,
            M::INFO.guid,
            interface,
            false,
            Box::new(QuietSink),
        )
        .unwrap_or_else(|(_, why)| panic!("{why}"));
        let mut this = Inst { inst, t: 0.0 };
        ok(Call::SetupExperiment, this.inst.setup_experiment(0.0, None));
        this
    }
}

impl<M: Model> Fmu for Inst<M> {
    fn enter_initialization_mode(&mut self) {
        ok(
            Call::EnterInitializationMode,
            self.inst.enter_initialization_mode(),
        );
    }

    fn exit_initialization_mode(&mut self) {
        ok(
            Call::ExitInitializationMode,
            self.inst.exit_initialization_mode(),
        );
    }

    fn set_integer(&mut self, vr: ValueRef, value: i32) {
        ok(
            Call::SetInt32,
            self.inst.set_with(Call::SetInt32, &[vr], |_| value),
        );
    }

    fn set_boolean(&mut self, vr: ValueRef, value: bool) {
        ok(
            Call::SetBoolean,
            self.inst.set_with(Call::SetBoolean, &[vr], |_| value),
        );
    }

    #[inline(always)]
    fn get_reals(&mut self, vrs: &[ValueRef], out: &mut [f64]) {
        ok(
            Call::GetFloat64,
            self.inst.get_with(Call::GetFloat64, vrs, |i, x| out[i] = x),
        );
    }

    #[inline(always)]
    fn set_reals(&mut self, vrs: &[ValueRef], values: &[f64]) {
        ok(
            Call::SetFloat64,
            self.inst.set_with(Call::SetFloat64, vrs, |i| values[i]),
        );
    }

    #[inline(always)]
    fn set_input_derivatives(&mut self, vrs: &[ValueRef], orders: &[i32], values: &[f64]) {
        ok(
            Call::SetInputDerivatives,
            self.inst.set_real_input_derivatives(vrs, orders, values),
        );
    }

    #[inline(always)]
    fn output_derivatives(&mut self, vrs: &[ValueRef], orders: &[i32], out: &mut [f64]) {
        ok(
            Call::GetOutputDerivatives,
            self.inst.get_real_output_derivatives(vrs, orders, out),
        );
    }

    #[inline(always)]
    fn do_step_at(&mut self, t: f64, h: f64) {
        ok(Call::DoStep, self.inst.do_step(t, h));
        self.t = t + h;
    }

    fn time(&self) -> f64 {
        self.t
    }
}

impl<M: Model> Rhs for Inst<M> {
    fn enter_continuous_time_mode(&mut self) {
        let event = self.inst.new_discrete_states();
        assert!(event.is_ok(), "fmi2NewDiscreteStates returned {event:?}");
        ok(
            Call::EnterContinuousTimeMode,
            self.inst.enter_continuous_time_mode(),
        );
    }

    #[inline(always)]
    fn rhs(&mut self, t: f64, x: &[f64; STATES], dx: &mut [f64; STATES]) {
        ok(Call::SetTime, self.inst.set_time(t));
        ok(
            Call::SetContinuousStates,
            self.inst.set_continuous_states(x),
        );
        ok(
            Call::GetContinuousStateDerivatives,
            self.inst.get_derivatives(dx),
        );
    }
}

/// The model alone: the floor.
pub struct Direct<M: Model> {
    m: M,
    t: f64,
    dirty: bool,
}

impl<M: Model> Direct<M> {
    pub fn new() -> Self {
        Direct {
            m: M::new(M::Variables::default()),
            t: 0.0,
            dirty: true,
        }
    }

    fn refresh(&mut self) {
        if self.dirty {
            self.m.update(self.t);
            self.dirty = false;
        }
    }
}

impl<M: Model> Fmu for Direct<M> {
    fn enter_initialization_mode(&mut self) {}

    fn exit_initialization_mode(&mut self) {
        self.m
            .initialize(self.t, &mut QuietReport)
            .expect("initialize");
        self.dirty = true;
    }

    fn set_integer(&mut self, vr: ValueRef, value: i32) {
        *self.m.variables_mut().integer_mut(vr).expect("known") = value;
        self.m.value_set(vr);
        self.dirty = true;
    }

    fn set_boolean(&mut self, vr: ValueRef, value: bool) {
        *self.m.variables_mut().boolean_mut(vr).expect("known") = value;
        self.m.value_set(vr);
        self.dirty = true;
    }

    #[inline(always)]
    fn get_reals(&mut self, vrs: &[ValueRef], out: &mut [f64]) {
        self.refresh();
        for (slot, vr) in out.iter_mut().zip(vrs) {
            *slot = self.m.variables().real(*vr).expect("known");
        }
    }

    #[inline(always)]
    fn set_reals(&mut self, vrs: &[ValueRef], values: &[f64]) {
        for (vr, x) in vrs.iter().zip(values) {
            *self.m.variables_mut().real_mut(*vr).expect("known") = *x;
            self.m.value_set(*vr);
        }
        self.dirty = true;
    }

    #[inline(always)]
    fn set_input_derivatives(&mut self, vrs: &[ValueRef], orders: &[i32], values: &[f64]) {
        for ((vr, order), x) in vrs.iter().zip(orders).zip(values) {
            self.m.set_input_derivative(*vr, *order, *x);
        }
    }

    #[inline(always)]
    fn output_derivatives(&mut self, vrs: &[ValueRef], orders: &[i32], out: &mut [f64]) {
        self.refresh();
        for ((vr, order), slot) in vrs.iter().zip(orders).zip(out.iter_mut()) {
            *slot = self.m.output_derivative(*vr, *order).expect("declared");
        }
    }

    #[inline(always)]
    fn do_step_at(&mut self, t: f64, h: f64) {
        self.m.do_step(t, h, &mut QuietReport).expect("the step");
        self.t = t + h;
        self.dirty = true;
    }

    fn time(&self) -> f64 {
        self.t
    }
}

/// The model's own arithmetic of one evaluation: the states set, the derivatives at `t`.
impl<M: ContinuousStates> Rhs for Direct<M> {
    fn enter_continuous_time_mode(&mut self) {}

    #[inline(always)]
    fn rhs(&mut self, t: f64, x: &[f64; STATES], dx: &mut [f64; STATES]) {
        self.m.set_continuous_states(x);
        self.m.derivatives(t, dx);
    }
}

pub const PLANT_OUTPUTS: [ValueRef; 9] = [
    pvr::theta1,
    pvr::omega1,
    pvr::theta2,
    pvr::omega2,
    pvr::xi1,
    pvr::xi2,
    pvr::xi3,
    pvr::xi4,
    pvr::d,
];
pub const PLANT_INPUTS: [ValueRef; 2] = [pvr::tau, pvr::tau_d];
pub const CONTROLLER_OUTPUTS: [ValueRef; 7] = [
    cvr::u,
    cvr::u_smc,
    cvr::s,
    cvr::xi_hat1,
    cvr::xi_hat2,
    cvr::xi_hat3,
    cvr::xi_hat4,
];
pub const CONTROLLER_INPUTS: [ValueRef; 5] = [cvr::y, cvr::xi1, cvr::xi2, cvr::xi3, cvr::xi4];
const ORDERS: [i32; 3] = [1, 2, 3];
const THETA1_3: [ValueRef; 3] = [pvr::theta1; 3];
const Y_3: [ValueRef; 3] = [cvr::y; 3];

/// The controller's configuration in a benchmark case.
#[derive(Clone, Copy, Debug)]
pub struct Config {
    pub output_feedback: bool,
    pub eps: f64,
    pub order: i32,
    /// The master passes the plant's derivatives of theta1 as input derivatives of y.
    pub derivatives: bool,
}

/// The plant and the controller connected as `python/sfjrm_cosim/masters/cosim.py` connects them, from the
/// paper's x(0) = (0.1, 0, 0, 0).
pub struct Loop<P: Fmu, C: Fmu> {
    pub plant: P,
    pub ctrl: C,
    pub config: Config,
    pub p: [f64; 9],
    pub c: [f64; 7],
    pub dy: [f64; 3],
}

impl<P: Fmu, C: Fmu> Loop<P, C> {
    /// Instantiated instances set up and initialized in the master's order.
    pub fn new(mut plant: P, mut ctrl: C, config: Config) -> Self {
        plant.set_reals(&[pvr::theta1_start], &[0.1]);
        ctrl.set_boolean(cvr::output_feedback, config.output_feedback);
        ctrl.set_reals(&[cvr::eps], &[config.eps]);
        ctrl.set_integer(cvr::y_extrapolation_order, config.order);
        plant.enter_initialization_mode();
        ctrl.enter_initialization_mode();
        plant.exit_initialization_mode();
        let mut p = [0.0; 9];
        plant.get_reals(&PLANT_OUTPUTS, &mut p);
        ctrl.set_reals(&[cvr::y], &p[..1]);
        if !config.output_feedback {
            ctrl.set_reals(&CONTROLLER_INPUTS[1..], &p[4..8]);
        }
        ctrl.exit_initialization_mode();
        Loop {
            plant,
            ctrl,
            config,
            p,
            c: [0.0; 7],
            dy: [0.0; 3],
        }
    }

    /// One communication step of the master: plant outputs -> controller inputs (and the
    /// derivatives of y) -> u -> plant input, then both step over h.
    #[inline(always)]
    pub fn step(&mut self, h: f64) {
        self.plant.get_reals(&PLANT_OUTPUTS, &mut self.p);
        self.ctrl.set_reals(&[cvr::y], &self.p[..1]);
        if self.config.derivatives {
            self.plant
                .output_derivatives(&THETA1_3, &ORDERS, &mut self.dy);
            self.ctrl.set_input_derivatives(&Y_3, &ORDERS, &self.dy);
        }
        if !self.config.output_feedback {
            self.ctrl.set_reals(&CONTROLLER_INPUTS[1..], &self.p[4..8]);
        }
        self.ctrl.get_reals(&CONTROLLER_OUTPUTS, &mut self.c);
        self.plant.set_reals(&[pvr::tau], &self.c[..1]);
        self.plant.do_step(h);
        self.ctrl.do_step(h);
    }

    /// The controller's doStep alone, with the input derivatives of y set before it when the
    /// configuration passes them (they hold for one step only).
    #[inline(always)]
    pub fn controller_step(&mut self, h: f64) {
        if self.config.derivatives {
            self.ctrl.set_input_derivatives(&Y_3, &ORDERS, &self.dy);
        }
        self.ctrl.do_step(h);
    }

    /// The controller's doStep alone as a master that counts time in integer nanoseconds calls
    /// it (libcosim): from t_k = k ns 1e-9 over t_(k+1) - t_k, so that h varies in its last bits.
    #[inline(always)]
    pub fn controller_step_ns(&mut self, ns: u64) {
        let seconds = |k: u64| (k * ns) as f64 * 1e-9;
        let k = (self.ctrl.time() / seconds(1)).round() as u64;
        let t = seconds(k);
        self.ctrl.do_step_at(t, seconds(k + 1) - t);
    }

    /// Every output of both, for checking that two loops did the same work.
    pub fn outputs(&mut self) -> Vec<f64> {
        let mut p = [0.0; 9];
        let mut c = [0.0; 7];
        self.plant.get_reals(&PLANT_OUTPUTS, &mut p);
        self.ctrl.get_reals(&CONTROLLER_OUTPUTS, &mut c);
        p.iter().chain(&c).copied().collect()
    }
}
