//! The FMU-state entry points of the instance: a [`Snapshot`] taken and restored, and its
//! serialized form written and read (the form itself is `fmu_state`'s).

use crate::fmi::description::{Causality, Variable};
use crate::fmi::fmu_state::{self, Snapshot};
use crate::fmi::logging::Status;
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Interface, State};

use super::values::{check_value, value_of};
use super::{Instance, ToStatus};

impl<M: Model> Instance<M> {
    /// Refuses a snapshot taken in a state of the other interface (a step state in a model
    /// exchange instance, an event or continuous-time mode in a co-simulation one).
    fn check_interface_of(&self, call: Call, state: State) -> Result<(), Status> {
        let theirs = match state {
            State::StepMode | State::StepInProgress | State::StepFailed | State::StepCanceled => {
                Interface::CoSimulation
            }
            State::EventMode | State::ContinuousTimeMode => Interface::ModelExchange,
            _ => return Ok(()),
        };
        if theirs == self.interface {
            return Ok(());
        }
        Err(self.error(
            call,
            format_args!(
                "the state was taken in {} (\"{}\"), but this instance was instantiated for {}",
                theirs.name(),
                state.name_in(self.standard),
                self.interface.name()
            ),
        ))
    }

    /// `fmi2GetFMUstate`: a copy of everything the instance needs to continue from now.
    pub fn get_fmu_state(&self) -> Result<Snapshot<M>, Status> {
        Self::entry(self, Call::GetFmuState, |inst| {
            Ok(Snapshot {
                model: inst.model.clone(),
                state: inst.state,
                time: inst.time,
                start_time: inst.start_time,
                stop_time: inst.stop_time,
                dirty: inst.dirty,
                accepted_time: inst.accepted_time,
            })
        })
    }

    /// `fmi2SetFMUstate`: continue from `snapshot` (which stays valid).
    pub fn set_fmu_state(&mut self, snapshot: &Snapshot<M>) -> Status {
        let call = Call::SetFmuState;
        Self::entry(self, call, |inst| {
            inst.check_interface_of(call, snapshot.state)?;
            inst.model.clone_from(&snapshot.model);
            inst.state = snapshot.state;
            inst.time = snapshot.time;
            inst.start_time = snapshot.start_time;
            inst.stop_time = snapshot.stop_time;
            inst.dirty = snapshot.dirty;
            inst.accepted_time = snapshot.accepted_time;
            Ok(())
        })
        .to_status()
    }

    /// `fmi2FreeFMUstate`: the state check (the FFI layer frees the snapshot when it passes).
    pub fn free_fmu_state(&self) -> Status {
        Self::entry(self, Call::FreeFmuState, |_| Ok(())).to_status()
    }

    /// `fmi2SerializedFMUstateSize`.
    pub fn serialized_fmu_state_size(&self, snapshot: &Snapshot<M>) -> Result<usize, Status> {
        Self::entry(self, Call::SerializedFmuStateSize, |_| {
            Ok(fmu_state::encode(snapshot).len())
        })
    }

    /// `fmi2SerializeFMUstate`: writes the serialized state at the start of `out`, which must be
    /// at least `fmi2SerializedFMUstateSize` bytes long.
    pub fn serialize_fmu_state(&self, snapshot: &Snapshot<M>, out: &mut [u8]) -> Status {
        let call = Call::SerializeFmuState;
        Self::entry(self, call, |inst| {
            let bytes = fmu_state::encode(snapshot);
            let Some(head) = out.get_mut(..bytes.len()) else {
                return Err(inst.error(
                    call,
                    format_args!(
                        "the buffer of {} bytes is too small for the state's {} bytes (fmi2SerializedFMUstateSize)",
                        out.len(),
                        bytes.len()
                    ),
                ));
            };
            head.copy_from_slice(&bytes);
            Ok(())
        })
        .to_status()
    }

    /// `fmi2DeSerializeFMUstate`: the snapshot `bytes` hold, if they are an intact state of this
    /// model whose parameters and inputs pass the checks of a set value; else a logged `Error`.
    pub fn deserialize_fmu_state(&self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        let call = Call::DeserializeFmuState;
        Self::entry(self, call, |inst| {
            let snapshot = fmu_state::decode::<M>(bytes).map_err(|why| inst.error(call, why))?;
            inst.check_interface_of(call, snapshot.state)?;
            let settable =
                |v: &&Variable| matches!(v.causality, Causality::Parameter | Causality::Input);
            for v in M::INFO.variables.iter().filter(settable) {
                let value = value_of(snapshot.model.variables(), v)
                    .expect("generated table and store agree");
                check_value(&snapshot.model, v, value)
                    .map_err(|why| inst.error(call, format_args!("the state's {why}")))?;
            }
            Ok(snapshot)
        })
    }
}
