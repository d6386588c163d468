//! The Model Exchange entry points of the instance (FMI 2.0, chapter 3): the modes, the time, the
//! continuous states, their derivatives, nominals and the event indicators.
//!
//! At an event (a state event located by the importer's solver at a sign change of an event
//! indicator, or a time event at the `nextEventTime` the model named) `fmi2NewDiscreteStates` lets
//! the model update its discrete states (`Model::event_update`; the plant and the controller have
//! none, their indicators mark kinks of the right-hand side) and reports the next time event; one
//! call settles the event, so no further iteration is needed. The time may go back (a solver's rejected step) but
//! not before the last time the master accepted: the end of initialization, an event, or a
//! completed integrator step.

use crate::fmi::logging::Status;
use crate::fmi::model::{Interfaces, Model};
use crate::fmi::state_machine::{Call, State};

use super::{Instance, TIME_TOLERANCE, ToStatus};

/// `fmi2EventInfo` as the instance fills it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

impl<M: Model> Instance<M> {
    /// The master's array length against the model's: `Err` (logged) when they differ.
    fn check_length(
        &self,
        call: Call,
        what: &str,
        given: usize,
        model: usize,
    ) -> Result<(), Status> {
        if given == model {
            return Ok(());
        }
        Err(self.error(
            call,
            format_args!(
                "{what} = {given}, but {} has {model}",
                M::INFO.model_identifier
            ),
        ))
    }

    /// `fmi3GetNumberOfContinuousStates`, `fmi3GetNumberOfEventIndicators`.
    pub fn number_of(&self, call: Call) -> Result<usize, Status> {
        Self::entry(self, call, |_| {
            Ok(match call {
                Call::GetNumberOfContinuousStates => M::INFO.states.len(),
                _ => M::INFO.event_indicators,
            })
        })
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Status {
        self.enter_mode(Call::EnterEventMode, State::EventMode)
    }

    /// Event mode or continuous-time mode, entered by `call`: the time now is accepted.
    fn enter_mode(&mut self, call: Call, mode: State) -> Status {
        Self::entry(self, call, |inst| {
            inst.state = mode;
            inst.accepted_time = inst.time;
            Ok(())
        })
        .to_status()
    }

    /// `fmi2NewDiscreteStates`: the model updates its discrete states at the event (a sample at
    /// a time event, a count at a state event; nothing for the plant and the controller) and
    /// names the time of its next time event. One call settles the event: no further iteration.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, Status> {
        let call = Call::UpdateDiscreteStates;
        Self::entry(self, call, |inst| {
            let time = inst.time;
            let updated = M::Interfaces::event_update(&mut inst.model, time);
            updated.map_err(|why| inst.error(call, why))?;
            inst.dirty = true;
            Ok(EventInfo {
                next_event_time: M::Interfaces::next_event_time(&inst.model),
                ..EventInfo::default()
            })
        })
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Status {
        self.enter_mode(Call::EnterContinuousTimeMode, State::ContinuousTimeMode)
    }

    /// `fmi2CompletedIntegratorStep`: (enterEventMode, terminateSimulation), both false: no
    /// step event.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        Self::entry(self, Call::CompletedIntegratorStep, |inst| {
            inst.accepted_time = inst.time;
            Ok((false, false))
        })
    }

    /// `fmi2SetTime`: a finite time, not before the last accepted one.
    pub fn set_time(&mut self, t: f64) -> Status {
        let call = Call::SetTime;
        Self::entry(self, call, |inst| {
            if !t.is_finite() {
                return Err(inst.error(call, format_args!("time {t} is not finite")));
            }
            let floor = inst.accepted_time;
            if t < floor - TIME_TOLERANCE * floor.abs().max(1.0) {
                return Err(inst.error(
                    call,
                    format_args!(
                        "time {t} is before {floor}, the last time accepted (initialization, an event or fmi2CompletedIntegratorStep)"
                    ),
                ));
            }
            if t != inst.time {
                inst.time = t;
                inst.dirty = true;
            }
            Ok(())
        })
        .to_status()
    }

    /// `fmi2SetContinuousStates`: `x` must have the model's length and finite values; a refused
    /// vector changes nothing.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        let call = Call::SetContinuousStates;
        Self::entry(self, call, |inst| {
            let states = M::INFO.states;
            inst.check_length(call, "nx", x.len(), states.len())?;
            if let Some(i) = x.iter().position(|v| !v.is_finite()) {
                let name = M::INFO.variable(states[i]).map_or("?", |v| v.name);
                return Err(inst.error(
                    call,
                    format_args!("x[{i}] (state \"{name}\") = {} is not finite", x[i]),
                ));
            }
            M::Interfaces::set_continuous_states(&mut inst.model, x);
            inst.dirty = true;
            Ok(())
        })
        .to_status()
    }

    /// `fmi2GetDerivatives`.
    pub fn get_derivatives(&self, dx: &mut [f64]) -> Status {
        let call = Call::GetContinuousStateDerivatives;
        self.get_vector(call, "nx", dx, M::INFO.states.len(), |model, time, dx| {
            M::Interfaces::derivatives(model, time, dx)
        })
    }

    /// `fmi2GetEventIndicators`.
    pub fn get_event_indicators(&self, z: &mut [f64]) -> Status {
        let call = Call::GetEventIndicators;
        self.get_vector(call, "ni", z, M::INFO.event_indicators, |model, time, z| {
            M::Interfaces::event_indicators(model, time, z)
        })
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&self, x: &mut [f64]) -> Status {
        let call = Call::GetContinuousStates;
        self.get_vector(call, "nx", x, M::INFO.states.len(), |model, _, x| {
            M::Interfaces::continuous_states(model, x)
        })
    }

    /// `fmi2GetNominalsOfContinuousStates`: the model's nominals (by default the XML's).
    pub fn get_nominals_of_continuous_states(&self, x: &mut [f64]) -> Status {
        let call = Call::GetNominalsOfContinuousStates;
        self.get_vector(call, "nx", x, M::INFO.states.len(), |model, _, x| {
            M::Interfaces::nominals(model, x)
        })
    }

    /// A vector the model fills (`fill` with the model, the time and `out`), once `out` has the
    /// model's length `len` (`what` is its name in the C API).
    fn get_vector(
        &self,
        call: Call,
        what: &str,
        out: &mut [f64],
        len: usize,
        fill: impl FnOnce(&M, f64, &mut [f64]),
    ) -> Status {
        Self::entry(self, call, |inst| {
            inst.check_length(call, what, out.len(), len)?;
            fill(&inst.model, inst.time, out);
            Ok(())
        })
        .to_status()
    }
}
