//! Model Exchange: one evaluation of the right-hand side as an importer's solver makes it,
//! `fmi2SetTime` + `fmi2SetContinuousStates` + `fmi2GetDerivatives`, on the same three drivers as
//! the co-simulation cases: the packaged library through its C ABI, the runtime's `Instance`
//! called from Rust, and the model alone (`Model::set_continuous_states` + `Model::derivatives`),
//! the floor.
//!
//! Each side is instantiated for model exchange, initialized in the master's order with the inputs
//! of a closed loop (tau = u for the plant; y and xi for the controller) and put in
//! continuous-time mode. The evaluations cycle through `POINTS` states taken along the paper's
//! closed loop (co-simulated for `WARM_UP_TIME` + `POINTS` ms, model alone) while the time
//! advances by `DT` per evaluation, so that no evaluation repeats the previous one.
//!
//! With the FMI 3.0 libraries, a fourth side makes the same evaluations through
//! `fmi3SetTime` + `fmi3SetContinuousStates` + `fmi3GetContinuousStateDerivatives`; its last
//! derivatives must equal the FMI 2.0 side's bit for bit (asserted after the timed calls).

use std::hint::black_box;

use serde_json::{Value, json};
use sfjrm::fmi::state_machine::Interface;
use sfjrm::models::controller::{self, SmcHgoController, vr as cvr};
use sfjrm::models::plant::{self, FlexibleJointPlant, vr as pvr};

use crate::api::{Ffi, Library};
use crate::api3::{Ffi3, Library3};
use crate::drivers::{CONTROLLER_INPUTS, Config, Direct, Inst};
use crate::master::{Fmu, Rhs, STATES};
use crate::{Unit, closed_loop, measure};

/// States along the closed loop the evaluations cycle through (a power of 2: a cheap index).
const POINTS: usize = 16;
/// The time between two evaluations.
const DT: f64 = 1e-7;
/// The step of the closed loop the states are taken from, one state per step.
const LOOP_STEP: f64 = 1e-3;
/// What one evaluation is, for the report.
pub const CALLS: &str = "fmi2SetTime + fmi2SetContinuousStates + fmi2GetDerivatives";
/// The same evaluation through FMI 3.0.
pub const CALLS3: &str =
    "fmi3SetTime + fmi3SetContinuousStates + fmi3GetContinuousStateDerivatives";

pub struct MeCase {
    pub unit: Unit,
    pub label: String,
    /// The controller's feedback (the plant ignores it).
    pub output_feedback: bool,
    pub eps: f64,
}

impl MeCase {
    pub fn key(&self) -> String {
        format!("modelExchange {} {}", self.unit.name(), self.label)
    }
}

pub fn cases() -> Vec<MeCase> {
    let case = |unit, label: &str, output_feedback| MeCase {
        unit,
        label: label.into(),
        output_feedback,
        eps: 0.01,
    };
    vec![
        case(Unit::Plant, "RHS", true),
        case(Unit::Controller, "RHS OFC eps=0.01", true),
        case(Unit::Controller, "RHS SFC", false),
    ]
}

/// The states the evaluations cycle through and the inputs held meanwhile.
struct Trajectory {
    states: [[f64; STATES]; POINTS],
    /// Plant: tau; controller: y, xi1..xi4.
    inputs: [f64; 5],
}

fn trajectory(case: &MeCase) -> Trajectory {
    let config = Config {
        output_feedback: case.output_feedback,
        eps: case.eps,
        order: 3,
        derivatives: false,
    };
    let mut l = closed_loop(
        Direct::<FlexibleJointPlant>::new(),
        Direct::<SmcHgoController>::new(),
        config,
        LOOP_STEP,
    );
    let mut states = [[0.0; STATES]; POINTS];
    let mut outputs = Vec::new();
    for state in states.iter_mut() {
        l.step(LOOP_STEP);
        // Plant theta1, omega1, theta2, omega2 (0..4); controller xi_hat1..4 (9 + 3..7).
        outputs = l.outputs();
        let from = match case.unit {
            Unit::Plant => 0,
            _ => 12,
        };
        state.copy_from_slice(&outputs[from..from + STATES]);
    }
    let inputs = match case.unit {
        Unit::Plant => [outputs[9], 0.0, 0.0, 0.0, 0.0],
        _ => [outputs[0], outputs[4], outputs[5], outputs[6], outputs[7]],
    };
    Trajectory { states, inputs }
}

/// One side: an instance in continuous-time mode, its evaluations so far and the last result.
pub struct Side<F> {
    fmu: F,
    k: u64,
    dx: [f64; STATES],
}

fn set_up<F: Fmu + Rhs>(mut fmu: F, case: &MeCase, tr: &Trajectory) -> Side<F> {
    match case.unit {
        Unit::Plant => {
            fmu.set_reals(&[pvr::theta1_start], &tr.states[0][..1]);
            fmu.enter_initialization_mode();
            fmu.exit_initialization_mode();
            fmu.set_reals(&[pvr::tau], &tr.inputs[..1]);
        }
        _ => {
            fmu.set_boolean(cvr::output_feedback, case.output_feedback);
            fmu.set_reals(&[cvr::eps], &[case.eps]);
            fmu.enter_initialization_mode();
            fmu.set_reals(&CONTROLLER_INPUTS, &tr.inputs);
            fmu.exit_initialization_mode();
        }
    }
    fmu.enter_continuous_time_mode();
    Side {
        fmu,
        k: 0,
        dx: [0.0; STATES],
    }
}

/// `n` evaluations, each at the next state of the cycle and `DT` later than the last.
#[inline(always)]
fn run<F: Rhs>(side: &mut Side<F>, states: &[[f64; STATES]; POINTS], n: u64) {
    for _ in 0..n {
        let s = black_box(&mut *side);
        let x = &states[s.k as usize % POINTS];
        let t = s.k as f64 * DT;
        s.fmu.rhs(black_box(t), black_box(x), &mut s.dx);
        black_box(&s.dx);
        s.k += 1;
    }
}

/// The evaluations counted by callgrind (`--callgrind N`): nothing else runs inside.
#[inline(never)]
fn profiled_rhs<F: Rhs>(side: &mut Side<F>, states: &[[f64; STATES]; POINTS], n: u64) {
    run(side, states, n);
}

/// One case on its three drivers, set up, with the samples so far.
pub struct MePrepared {
    case: MeCase,
    states: [[f64; STATES]; POINTS],
    ffi: Side<Ffi>,
    /// The FMI 3.0 C ABI (side 3), when its libraries were given.
    ffi3: Option<Side<Ffi3>>,
    inst: Side<Inst<FlexibleJointPlant>>,
    inst_c: Side<Inst<SmcHgoController>>,
    direct: Side<Direct<FlexibleJointPlant>>,
    direct_c: Side<Direct<SmcHgoController>>,
    pub tally: measure::Tally,
}

fn ffi_of(case: &MeCase, plant_lib: Library, ctrl_lib: Library) -> Ffi {
    match case.unit {
        Unit::Plant => Ffi::model_exchange(plant_lib, "plant", plant::GUID),
        _ => Ffi::model_exchange(ctrl_lib, "controller", controller::GUID),
    }
}

fn ffi3_of(case: &MeCase, (plant3, ctrl3): (Library3, Library3)) -> Ffi3 {
    match case.unit {
        Unit::Plant => Ffi3::model_exchange(plant3, "plant", plant::INFO.instantiation_token),
        _ => Ffi3::model_exchange(ctrl3, "controller", controller::INFO.instantiation_token),
    }
}

impl MePrepared {
    pub fn new(
        case: MeCase,
        plant_lib: Library,
        ctrl_lib: Library,
        libs3: Option<(Library3, Library3)>,
        target: std::time::Duration,
    ) -> Self {
        let tr = trajectory(&case);
        let me = Interface::ModelExchange;
        // Both models' runtime and model sides are made; the case's unit is the one run.
        let mut p = MePrepared {
            ffi: set_up(ffi_of(&case, plant_lib, ctrl_lib), &case, &tr),
            ffi3: libs3.map(|libs| set_up(ffi3_of(&case, libs), &case, &tr)),
            inst: set_up(Inst::with_interface("plant", me), &case.as_plant(), &tr),
            inst_c: set_up(Inst::with_interface("controller", me), &case.as_ctrl(), &tr),
            direct: set_up(Direct::new(), &case.as_plant(), &tr),
            direct_c: set_up(Direct::new(), &case.as_ctrl(), &tr),
            case,
            states: tr.states,
            tally: Default::default(),
        };
        p.tally.batch = measure::calibrate(&mut p, target);
        p.tally.counting = true;
        p
    }

    fn plant(&self) -> bool {
        matches!(self.case.unit, Unit::Plant)
    }

    /// The last derivatives and the number of evaluations of each side.
    fn results(&self) -> [([f64; STATES], u64); 3] {
        let (inst, direct) = if self.plant() {
            ((self.inst.dx, self.inst.k), (self.direct.dx, self.direct.k))
        } else {
            (
                (self.inst_c.dx, self.inst_c.k),
                (self.direct_c.dx, self.direct_c.k),
            )
        };
        [(self.ffi.dx, self.ffi.k), inst, direct]
    }

    /// The native file's entry, with the medians of the samples.
    pub fn entry(&mut self) -> (Value, String) {
        let results = self.results();
        let same = results.iter().all(|(dx, k)| {
            *k == results[0].1
                && dx
                    .iter()
                    .zip(&results[0].0)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
        });
        // The FMI 3.0 side made the same evaluations: the same derivatives.
        if let Some(side) = &self.ffi3 {
            assert!(
                side.k == self.ffi.k
                    && side
                        .dx
                        .iter()
                        .zip(&self.ffi.dx)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{}: the FMI 3.0 side's derivatives {:?} after {} evaluations differ from FMI 2.0's \
                 {:?} after {}",
                self.case.key(),
                side.dx,
                side.k,
                self.ffi.dx,
                self.ffi.k
            );
        }
        let case = &self.case;
        let (mut entry, line) =
            self.tally
                .report("modelExchange", case.unit.name(), &case.label, same);
        entry["h"] = Value::Null;
        entry["calls"] = json!(CALLS);
        if self.ffi3.is_some() {
            entry["calls_fmi3"] = json!(CALLS3);
        }
        if !self.plant() {
            entry["output_feedback"] = json!(case.output_feedback);
            entry["eps"] = json!(case.eps);
        }
        (entry, line)
    }
}

impl MeCase {
    fn as_plant(&self) -> MeCase {
        MeCase {
            unit: Unit::Plant,
            label: String::new(),
            ..*self
        }
    }

    fn as_ctrl(&self) -> MeCase {
        MeCase {
            unit: Unit::Controller,
            label: String::new(),
            ..*self
        }
    }
}

impl measure::Sides for MePrepared {
    fn sides(&self) -> usize {
        3 + usize::from(self.ffi3.is_some())
    }

    fn run(&mut self, side: usize, n: u64) {
        let plant = self.plant();
        let states = &self.states;
        let mut go = |side: usize| match (side, plant) {
            (0, _) => run(&mut self.ffi, states, n),
            (3, _) => run(self.ffi3.as_mut().expect("an FMI 3.0 side"), states, n),
            (1, true) => run(&mut self.inst, states, n),
            (1, false) => run(&mut self.inst_c, states, n),
            (_, true) => run(&mut self.direct, states, n),
            (_, false) => run(&mut self.direct_c, states, n),
        };
        self.tally.run(side, n, || go(side));
    }
}

/// `--callgrind N`: `n` evaluations of the case inside `profiled_rhs`, through the C ABI
/// (`model` false) or on the model alone, after a tenth as many outside.
pub fn callgrind(case: &MeCase, plant_lib: Library, ctrl_lib: Library, model: bool, n: u64) {
    let tr = trajectory(case);
    let warm = n / 10 + 1;
    if model {
        if matches!(case.unit, Unit::Plant) {
            let mut side = set_up(Direct::<FlexibleJointPlant>::new(), case, &tr);
            run(&mut side, &tr.states, warm);
            profiled_rhs(&mut side, &tr.states, n);
        } else {
            let mut side = set_up(Direct::<SmcHgoController>::new(), case, &tr);
            run(&mut side, &tr.states, warm);
            profiled_rhs(&mut side, &tr.states, n);
        }
    } else {
        let mut side = set_up(ffi_of(case, plant_lib, ctrl_lib), case, &tr);
        run(&mut side, &tr.states, warm);
        profiled_rhs(&mut side, &tr.states, n);
    }
}
