//! The closed loop, call for call as the Python master's `run_units`: at each communication point
//! read the plant's outputs; with a sensor set its theta and read its theta_measured; set the
//! controller's y (and its derivatives), in state feedback xi1..xi4, the reference; read u and set
//! the plant's tau; record; then doStep plant, controller (and sensor) over [t, t + h].

use crate::archive::Archive;
use crate::case::Case;
use crate::error::Error;
use crate::log::Log;
use crate::unit::Unit;

const PLANT_OUTPUTS: [&str; 9] = [
    "theta1", "omega1", "theta2", "omega2", "xi1", "xi2", "xi3", "xi4", "d",
];
const CONTROLLER_OUTPUTS: [&str; 7] = [
    "u", "u_smc", "s", "xi_hat1", "xi_hat2", "xi_hat3", "xi_hat4",
];
const XI: [&str; 4] = ["xi1", "xi2", "xi3", "xi4"];
const REFERENCE_INPUTS: [&str; 5] = [
    "theta1_ref",
    "theta1_ref_d1",
    "theta1_ref_d2",
    "theta1_ref_d3",
    "theta1_ref_d4",
];
/// Where xi1..xi4 are among the plant's outputs.
const XI_INDEX: [usize; 4] = [4, 5, 6, 7];
const N_P: usize = PLANT_OUTPUTS.len();
const N_C: usize = CONTROLLER_OUTPUTS.len();

/// The columns of a row: time, the plant's outputs, the controller's, the reference r and y.
pub const COLUMNS: [&str; 19] = [
    "time",
    "theta1",
    "omega1",
    "theta2",
    "omega2",
    "xi1",
    "xi2",
    "xi3",
    "xi4",
    "d",
    "u",
    "u_smc",
    "s",
    "xi_hat1",
    "xi_hat2",
    "xi_hat3",
    "xi_hat4",
    "theta1_ref",
    "y",
];
const WIDTH: usize = COLUMNS.len();

/// One row per communication point, `COLUMNS` in each, row after row.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    pub values: Vec<f64>,
}

impl Trace {
    pub fn rows(&self) -> impl Iterator<Item = &[f64]> {
        self.values.chunks_exact(WIDTH)
    }

    pub fn len(&self) -> usize {
        self.values.len() / WIDTH
    }

    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// The units of a case, initialized, with the value references of the connections: `step` runs the
/// loop one communication step at a time (the benchmark times it), `cosimulate` runs it all.
pub struct Loop<'a> {
    case: &'a Case,
    plant: Unit<'a>,
    ctrl: Unit<'a>,
    sensor: Option<Unit<'a>>,
    vr_plant_outputs: Vec<u32>,
    vr_ctrl_outputs: Vec<u32>,
    vr_y: Vec<u32>,
    vr_xi: Vec<u32>,
    vr_tau: Vec<u32>,
    vr_ref: Vec<u32>,
    vr_theta1_3: Vec<u32>,
    vr_y3: Vec<u32>,
    vr_theta: Vec<u32>,
    vr_measured: Vec<u32>,
    steps: Vec<f64>,
    times: Vec<f64>,
}

impl<'a> Loop<'a> {
    /// Instantiate (plant, controller, sensor, as the Python master names them), set the start
    /// values and initialize, as `run_units` does up to the first step; the FMUs log to `log`.
    pub fn new(
        case: &'a Case,
        plant: &'a Archive,
        ctrl: &'a Archive,
        sensor: Option<&'a Archive>,
        log: &Log,
    ) -> Result<Self> {
        case.check()?;
        match (&case.sensor, sensor) {
            (Some(_), None) => {
                return Err(Error::case(
                    "the case has sensor start values but no sensor archive was given",
                ));
            }
            (None, Some(_)) => {
                return Err(Error::case(
                    "a sensor archive was given but the case has no sensor start values",
                ));
            }
            _ => {}
        }
        let plant = Unit::new(plant, "plant", log)?;
        let ctrl = Unit::new(ctrl, "controller", log)?;
        let sensor = sensor.map(|s| Unit::new(s, "sensor", log)).transpose()?;
        if case.derivatives && (plant.is_fmi3() || ctrl.is_fmi3()) {
            return Err(Error::case(
                "derivatives = True passes input derivatives of y, which FMI 3.0 does not have: use FMI 2.0 archives, \
                 or let the controller extrapolate y (y_extrapolation_order)",
            ));
        }
        let (steps, times) = case.steps_and_times();
        let vr_y = ctrl.vr(&["y"])?;
        let (vr_theta, vr_measured) = match &sensor {
            Some(s) => (s.vr(&["theta"])?, s.vr(&["theta_measured"])?),
            None => (Vec::new(), Vec::new()),
        };
        let mut this = Loop {
            vr_plant_outputs: plant.vr(&PLANT_OUTPUTS)?,
            vr_ctrl_outputs: ctrl.vr(&CONTROLLER_OUTPUTS)?,
            vr_xi: ctrl.vr(&XI)?,
            vr_tau: plant.vr(&["tau"])?,
            vr_ref: if case.reference.is_some() {
                ctrl.vr(&REFERENCE_INPUTS)?
            } else {
                Vec::new()
            },
            vr_theta1_3: plant.vr(&["theta1"; 3])?,
            vr_y3: vec![vr_y[0]; 3],
            vr_y,
            vr_theta,
            vr_measured,
            case,
            plant,
            ctrl,
            sensor,
            steps,
            times,
        };
        this.initialize()?;
        Ok(this)
    }

    fn initialize(&mut self) -> Result<()> {
        let case = self.case;
        let stop = *self.times.last().expect("at least the start time");
        let stop_time = stop * (1.0 + 1e-12) + 1e-12;
        let mut ctrl_values = vec![(
            "output_feedback".to_string(),
            crate::Start::Boolean(case.output_feedback),
        )];
        for (name, value) in &case.ctrl {
            match ctrl_values.iter_mut().find(|(n, _)| n == name) {
                Some(slot) => slot.1 = *value,
                None => ctrl_values.push((name.clone(), *value)),
            }
        }
        self.plant.setup_experiment(0.0, stop_time)?;
        self.plant.set(&case.plant)?;
        self.plant.enter_initialization_mode()?;
        self.ctrl.setup_experiment(0.0, stop_time)?;
        self.ctrl.set(&ctrl_values)?;
        self.ctrl.enter_initialization_mode()?;
        if let (Some(sensor), Some(values)) = (&mut self.sensor, &case.sensor) {
            sensor.setup_experiment(0.0, stop_time)?;
            sensor.set(values)?;
            sensor.enter_initialization_mode()?;
        }
        self.plant.exit_initialization_mode()?;
        // The controller reads y (and xi) before it leaves initialization: observer_init_from_y uses it.
        let mut p0 = [0.0; N_P];
        self.plant.get_real(&self.vr_plant_outputs, &mut p0)?;
        if case.inputs_start_at_zero {
            p0 = [0.0; N_P];
        }
        if let Some(sensor) = &mut self.sensor {
            sensor.set_real(&self.vr_theta, &[p0[0]])?;
            sensor.exit_initialization_mode()?;
        }
        let y = self.measure(p0[0])?;
        self.ctrl.set_real(&self.vr_y, &[y])?;
        if !case.output_feedback {
            self.ctrl.set_real(&self.vr_xi, &XI_INDEX.map(|i| p0[i]))?;
        }
        self.set_reference(0.0)?;
        self.ctrl.exit_initialization_mode()
    }

    /// y as the controller gets it: theta1, or the sensor's reading of it now.
    #[inline]
    fn measure(&mut self, theta1: f64) -> Result<f64> {
        let Some(sensor) = &mut self.sensor else {
            return Ok(theta1);
        };
        sensor.set_real(&self.vr_theta, &[theta1])?;
        let mut measured = [0.0];
        sensor.get_real(&self.vr_measured, &mut measured)?;
        Ok(measured[0])
    }

    /// Set r(t) and its derivatives on the controller (when tracking); r(t), 0 when regulating.
    #[inline]
    fn set_reference(&mut self, t: f64) -> Result<f64> {
        let Some(reference) = &self.case.reference else {
            return Ok(0.0);
        };
        let r = reference.at(t);
        self.ctrl.set_real(&self.vr_ref, &r)?;
        Ok(r[0])
    }

    /// Plant outputs -> (sensor ->) controller inputs -> u -> plant input, at point k; writes the row.
    #[inline]
    fn exchange(&mut self, k: usize, row: &mut [f64]) -> Result<()> {
        let t = self.times[k];
        let mut p = [0.0; N_P];
        self.plant.get_real(&self.vr_plant_outputs, &mut p)?;
        let zero = self.case.inputs_start_at_zero && k == 0;
        let p_in = if zero { [0.0; N_P] } else { p };
        let y = self.measure(p_in[0])?;
        self.ctrl.set_real(&self.vr_y, &[y])?;
        if self.case.derivatives && !zero {
            let mut d = [0.0; 3];
            self.plant
                .get_real_output_derivatives(&self.vr_theta1_3, &[1, 2, 3], &mut d)?;
            self.ctrl
                .set_real_input_derivatives(&self.vr_y3, &[1, 2, 3], &d)?;
        }
        if !self.case.output_feedback {
            self.ctrl
                .set_real(&self.vr_xi, &XI_INDEX.map(|i| p_in[i]))?;
        }
        let r = self.set_reference(t)?;
        let mut c = [0.0; N_C];
        self.ctrl.get_real(&self.vr_ctrl_outputs, &mut c)?;
        self.plant
            .set_real(&self.vr_tau, &[if zero { 0.0 } else { c[0] }])?;
        row[0] = t;
        row[1..1 + N_P].copy_from_slice(&p);
        row[1 + N_P..1 + N_P + N_C].copy_from_slice(&c);
        row[WIDTH - 2] = r;
        row[WIDTH - 1] = y;
        Ok(())
    }

    /// The number of communication steps.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// Exchange at point k (writing row k) and step every unit over [t_k, t_k + h_k]; at k = len(),
    /// the last exchange only (the outputs at the stop time).
    #[inline]
    pub fn step(&mut self, k: usize, row: &mut [f64]) -> Result<()> {
        self.exchange(k, row)?;
        if k == self.steps.len() {
            return Ok(());
        }
        let (t, h) = (self.times[k], self.steps[k]);
        self.plant.do_step(t, h)?;
        self.ctrl.do_step(t, h)?;
        if let Some(sensor) = &mut self.sensor {
            sensor.do_step(t, h)?;
        }
        Ok(())
    }

    /// Every step into `values` (len() + 1 rows of `COLUMNS`); no allocation.
    pub fn run_into(&mut self, values: &mut [f64]) -> Result<()> {
        assert_eq!(values.len(), (self.steps.len() + 1) * WIDTH);
        for (k, row) in values.chunks_exact_mut(WIDTH).enumerate() {
            self.step(k, row)?;
        }
        Ok(())
    }
}

type Result<T> = std::result::Result<T, Error>;

/// Run the closed loop of `case` on the archives (the sensor's when the case has one); one row per
/// communication point. The instances are freed at the end, also after an error.
pub fn cosimulate(
    case: &Case,
    plant: &Archive,
    ctrl: &Archive,
    sensor: Option<&Archive>,
) -> Result<Trace> {
    let mut values = Vec::new();
    complete(|log| {
        let mut run = Loop::new(case, plant, ctrl, sensor, log)?;
        values = vec![0.0; (run.len() + 1) * WIDTH];
        run.run_into(&mut values)
    })?;
    Ok(Trace { values })
}

/// Run `body` with a fresh log; after a failed FMI call, once `body` has freed its instances, the
/// error holds every message of the run, those logged while freeing included (as the Python
/// master's log holds them).
pub fn complete(body: impl FnOnce(&Log) -> Result<()>) -> Result<()> {
    let log = Log::default();
    let mut outcome = body(&log);
    if let Err(Error::Call { logged, .. }) = &mut outcome {
        *logged = log.records();
    }
    outcome
}
