//! One closed-loop co-simulation, as the Python master's `Case` describes it, and its communication
//! steps and points, computed as that `Case` computes them (so that the two masters' times agree bit
//! for bit).

use std::fmt;

use crate::error::Error;
use crate::reference::RestToRest;

/// A start value as the user gives it; it is set as the variable's own type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i64),
    Boolean(bool),
}

impl Start {
    pub(crate) fn as_f64(self) -> f64 {
        match self {
            Start::Real(x) => x,
            Start::Integer(n) => n as f64,
            Start::Boolean(b) => f64::from(u8::from(b)),
        }
    }

    pub(crate) fn as_bool(self) -> bool {
        match self {
            Start::Real(x) => x != 0.0,
            Start::Integer(n) => n != 0,
            Start::Boolean(b) => b,
        }
    }

    /// int(value): a Real truncated toward zero; None outside 32 bits or not finite.
    pub(crate) fn as_i32(self) -> Option<i32> {
        match self {
            Start::Real(x) if x.is_finite() => i32::try_from(x.trunc() as i64).ok(),
            Start::Real(_) => None,
            Start::Integer(n) => i32::try_from(n).ok(),
            Start::Boolean(b) => Some(i32::from(b)),
        }
    }
}

impl fmt::Display for Start {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Start::Real(x) => write!(f, "{x}"),
            Start::Integer(n) => write!(f, "{n}"),
            Start::Boolean(b) => write!(f, "{b}"),
        }
    }
}

/// A fixed communication step, or steps used in turn, cyclically, until the stop time (the last one
/// shortened to land on it).
#[derive(Clone, Debug, PartialEq)]
pub enum Steps {
    Fixed(f64),
    Cycle(Vec<f64>),
}

/// Start values by variable name, set in this order.
pub type Starts = Vec<(String, Start)>;

#[derive(Clone, Debug)]
pub struct Case {
    pub steps: Steps,
    pub stop_time: f64,
    /// False connects the plant's xi1..xi4 to the controller (state feedback).
    pub output_feedback: bool,
    /// Pass the plant's derivatives of theta1 (orders 1..3) as the controller's input derivatives of y
    /// (FMI 2.0 only).
    pub derivatives: bool,
    pub plant: Starts,
    pub ctrl: Starts,
    /// Keep y, xi1..xi4 and tau at 0 at initialization and over the first step (a Jacobi master whose
    /// connector values start at 0).
    pub inputs_start_at_zero: bool,
    /// A trajectory to track; None regulates to 0.
    pub reference: Option<RestToRest>,
    /// An encoder's start values: the sensor archive is placed between theta1 and y.
    pub sensor: Option<Starts>,
}

impl Default for Case {
    fn default() -> Self {
        Case {
            steps: Steps::Fixed(1e-4),
            stop_time: 10.0,
            output_feedback: true,
            derivatives: false,
            plant: Vec::new(),
            ctrl: Vec::new(),
            inputs_start_at_zero: false,
            reference: None,
            sensor: None,
        }
    }
}

impl Case {
    /// The refusals of the Python master's `Case`, and steps that cannot be run.
    pub fn check(&self) -> Result<(), Error> {
        if !(self.stop_time.is_finite() && self.stop_time > 0.0) {
            return Err(Error::case(format!(
                "stop_time must be > 0 and finite, got {}",
                self.stop_time
            )));
        }
        let ok = |h: f64| h.is_finite() && h > 0.0;
        match &self.steps {
            Steps::Fixed(h) if !ok(*h) => {
                return Err(Error::case(format!(
                    "the communication step must be > 0 and finite, got {h}"
                )));
            }
            Steps::Cycle(p) if p.is_empty() || !p.iter().all(|h| ok(*h)) => {
                return Err(Error::case(
                    "communication steps must be > 0 (and at least one given)",
                ));
            }
            _ => {}
        }
        if self.sensor.is_some() && self.derivatives {
            return Err(Error::case(
                "derivatives = True passes the plant's derivatives of theta1 as those of y, which a sensor's measurement does not have: use one or the other",
            ));
        }
        if self.sensor.is_some() && self.inputs_start_at_zero {
            return Err(Error::case(
                "inputs_start_at_zero is not modelled with a sensor",
            ));
        }
        Ok(())
    }

    /// The communication steps in order, and the communication points (one more): k h for a fixed
    /// step (no accumulated rounding), else the running sums.
    pub fn steps_and_times(&self) -> (Vec<f64>, Vec<f64>) {
        match &self.steps {
            Steps::Fixed(h) => {
                // Python's round(): half to even.
                let n = (self.stop_time / h).round_ties_even() as usize;
                let times = (0..=n).map(|k| k as f64 * h).collect();
                (vec![*h; n], times)
            }
            Steps::Cycle(pattern) => {
                let target = self.stop_time * (1.0 - 1e-12);
                let (mut steps, mut end) = (Vec::new(), 0.0);
                for h in pattern.iter().cycle() {
                    end += h;
                    steps.push(*h);
                    if end >= target {
                        break;
                    }
                }
                *steps.last_mut().expect("at least one step") -= end - self.stop_time;
                let mut times = Vec::with_capacity(steps.len() + 1);
                let mut t = 0.0;
                times.push(t);
                for h in &steps {
                    t += h;
                    times.push(t);
                }
                (steps, times)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fixed_step_gives_k_h_and_python_rounding() {
        let case = Case {
            steps: Steps::Fixed(0.3),
            stop_time: 0.45,
            ..Case::default()
        };
        // 0.45 / 0.3 = 1.5 (rounded to even: 2, as Python's round), the points k h.
        let (steps, times) = case.steps_and_times();
        assert_eq!(steps, vec![0.3, 0.3]);
        assert_eq!(times, vec![0.0, 0.3, 2.0 * 0.3]);
    }

    #[test]
    fn cyclic_steps_land_on_the_stop_time() {
        // 0.4, 0.1, 0.4, 0.1 end at 1.0; the fifth, 0.4, would end at 1.4: shortened to 0.2.
        let case = Case {
            steps: Steps::Cycle(vec![0.4, 0.1]),
            stop_time: 1.2,
            ..Case::default()
        };
        let (steps, times) = case.steps_and_times();
        assert_eq!(steps[..4], [0.4, 0.1, 0.4, 0.1]);
        assert_eq!(steps.len(), 5);
        assert!((steps[4] - 0.2).abs() < 1e-15, "{}", steps[4]);
        assert_eq!(times.len(), 6);
        assert!((times[5] - 1.2).abs() < 1e-15 && times.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn start_values_convert_as_python_does() {
        assert_eq!(Start::Real(4096.9).as_i32(), Some(4096));
        assert_eq!(Start::Real(-2.5).as_i32(), Some(-2));
        assert_eq!(Start::Real(f64::INFINITY).as_i32(), None);
        assert_eq!(Start::Integer(1 << 40).as_i32(), None);
        assert!(Start::Real(0.5).as_bool() && !Start::Integer(0).as_bool());
        assert_eq!(Start::Boolean(true).as_f64(), 1.0);
    }

    #[test]
    fn refusals() {
        let bad = |c: Case| c.check().unwrap_err().to_string();
        assert!(
            bad(Case {
                steps: Steps::Fixed(0.0),
                ..Case::default()
            })
            .contains("> 0")
        );
        assert!(
            bad(Case {
                steps: Steps::Cycle(vec![]),
                ..Case::default()
            })
            .contains("at least one")
        );
        assert!(
            bad(Case {
                stop_time: f64::NAN,
                ..Case::default()
            })
            .contains("stop_time")
        );
        let sensor = Some(Vec::new());
        assert!(
            bad(Case {
                sensor: sensor.clone(),
                derivatives: true,
                ..Case::default()
            })
            .contains("one or the other")
        );
        assert!(
            bad(Case {
                sensor,
                inputs_start_at_zero: true,
                ..Case::default()
            })
            .contains("not modelled")
        );
    }
}
