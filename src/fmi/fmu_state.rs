//! FMU states (FMI 2.0, section 2.1.8): the snapshot of an instance that `fmi2GetFMUstate` takes
//! and `fmi2SetFMUstate` restores, and its versioned binary form for `fmi2SerializeFMUstate` and
//! `fmi2DeSerializeFMUstate`. Safe Rust: `ffi` only boxes snapshots behind the master's pointers.
//!
//! The serialized form, every number little-endian:
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `SFJRMFS\0` |
//! | 4 | format version (u32, [`FORMAT_VERSION`]) |
//! | 4 | length n of the GUID (u32) |
//! | n | the model's GUID (UTF-8; 38 bytes for the generated ones) |
//! | 1 | the instance's state (bit number of [`State`]: 0 instantiated .. 7 error, 9 event mode, 10 continuous-time mode) |
//! | 8 | time (f64) |
//! | 8 | start time (f64) |
//! | 1 | stop time defined (0 or 1) |
//! | 8 | stop time (f64; 0 when not defined) |
//! | 1 | dirty: outputs not recomputed since the last change (0 or 1) |
//! | 8 | accepted time (f64): model exchange's last accepted time, which `fmi2SetTime` may not go before |
//! | 8 | length p of the model's payload (u64) |
//! | p | the model's payload: [`Persist::save`](crate::fmi::persist::Persist::save) of the model |
//! | 4 | CRC-32 (IEEE) of every byte before it |
//!
//! so a state is [`FIXED_SIZE`] + n + p bytes. Each model's payload starts with its generated
//! `Variables` (every variable of the model description, in XML order: Real as f64, Integer as
//! i32, Boolean as one byte) followed by the model's internal state; caches are not written.
//! Bump [`FORMAT_VERSION`] when this layout or a model's payload changes.

use crate::fmi::model::Model;
use crate::fmi::persist::{Reader, Writer};
use crate::fmi::state_machine::State;

/// The first bytes of every serialized state.
pub const MAGIC: [u8; 8] = *b"SFJRMFS\0";
/// The layout version this binary writes and reads.
pub const FORMAT_VERSION: u32 = 2;
/// Bytes of a serialized state besides the GUID and the payload.
pub const FIXED_SIZE: usize = 8 + 4 + 4 + 1 + 8 + 8 + 1 + 8 + 1 + 8 + 8 + 4;

/// Everything an instance needs to continue from where it was: the model (variables and
/// internal state), the state machine's state, the time and the experiment's bounds.
#[derive(Clone, Debug)]
pub struct Snapshot<M: Model> {
    pub(crate) model: M,
    pub(crate) state: State,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) dirty: bool,
    pub(crate) accepted_time: f64,
}

impl<M: Model> Snapshot<M> {
    pub fn model(&self) -> &M {
        &self.model
    }

    pub fn state(&self) -> State {
        self.state
    }

    pub fn time(&self) -> f64 {
        self.time
    }
}

const STATES: [State; 11] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepMode,
    State::StepInProgress,
    State::StepFailed,
    State::StepCanceled,
    State::Terminated,
    State::Error,
    State::Fatal,
    State::EventMode,
    State::ContinuousTimeMode,
];

/// The byte of a state: the number of its bit.
fn state_code(state: State) -> u8 {
    (state as u16).trailing_zeros() as u8
}

/// The serialized form of `s` (see the module's documentation).
pub fn encode<M: Model>(s: &Snapshot<M>) -> Vec<u8> {
    let mut payload = Writer::default();
    s.model.save(&mut payload);
    let guid = M::INFO.guid.as_bytes();
    let mut w = Writer::default();
    w.raw(&MAGIC);
    w.u32(FORMAT_VERSION);
    w.u32(u32::try_from(guid.len()).expect("a GUID is short"));
    w.raw(guid);
    w.u8(state_code(s.state));
    w.f64(s.time);
    w.f64(s.start_time);
    w.bool(s.stop_time.is_some());
    w.f64(s.stop_time.unwrap_or(0.0));
    w.bool(s.dirty);
    w.f64(s.accepted_time);
    w.u64(payload.len() as u64);
    w.raw(&payload.into_bytes());
    let crc = crc32fast::hash(w.as_bytes());
    w.u32(crc);
    w.into_bytes()
}

/// The snapshot `bytes` hold, if they are a complete, intact state of model `M` in this format;
/// else why not. Checked in turn: the magic, the version, the length the header declares, the
/// checksum, the GUID, the instance's fields, and the model's payload (its length and values).
/// The runtime's checks of the variables' values are the instance's (`deserialize_fmu_state`).
pub fn decode<M: Model>(bytes: &[u8]) -> Result<Snapshot<M>, String> {
    let info = M::INFO;
    let mut r = Reader::new(bytes);
    let truncated =
        |why: String| format!("the buffer of {} bytes is truncated: {why}", bytes.len());
    let magic = r.raw(MAGIC.len(), "the magic").map_err(truncated)?;
    if magic != MAGIC {
        return Err(format!(
            "not a serialized FMU state of this FMU: it starts with {magic:02x?}, not the magic {MAGIC:02x?}"
        ));
    }
    let version = r.u32("the format version").map_err(truncated)?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "unknown format version {version}: this binary reads version {FORMAT_VERSION}"
        ));
    }
    let mut header = || -> Result<_, String> {
        let n = r.u32("the GUID's length")? as usize;
        let guid = r.raw(n, "the GUID")?;
        let fields = (
            r.u8("the instance state")?,
            r.f64("the time")?,
            r.f64("the start time")?,
            r.u8("the stop time flag")?,
            r.f64("the stop time")?,
            r.u8("the dirty flag")?,
            r.f64("the accepted time")?,
        );
        let p = r.u64("the payload's length")?;
        Ok((guid, fields, p, r.position()))
    };
    let (guid, fields, p, payload_start) = header().map_err(truncated)?;
    let declared = usize::try_from(p)
        .ok()
        .and_then(|p| p.checked_add(payload_start + 4));
    match declared {
        Some(n) if n == bytes.len() => {}
        Some(n) if n < bytes.len() => {
            return Err(format!(
                "the buffer holds {} bytes, {} more than the {n} its header declares",
                bytes.len(),
                bytes.len() - n
            ));
        }
        _ => {
            return Err(truncated(format!(
                "its header declares a payload of {p} bytes, {} bytes in all",
                declared.map_or_else(|| "more than 2^64".to_string(), |n| n.to_string())
            )));
        }
    }
    let (body, crc) = bytes.split_at(bytes.len() - 4);
    let stored = u32::from_le_bytes(crc.try_into().expect("4 bytes"));
    let computed = crc32fast::hash(body);
    if stored != computed {
        return Err(format!(
            "checksum mismatch: the state's CRC-32 is {stored:#010x}, its bytes give {computed:#010x} (corrupted)"
        ));
    }
    if guid != info.guid.as_bytes() {
        return Err(format!(
            "the state is of the model with GUID \"{}\", not of {} (GUID \"{}\")",
            String::from_utf8_lossy(guid),
            info.model_identifier,
            info.guid
        ));
    }
    let (code, time, start_time, stop_flag, stop_time, dirty, accepted_time) = fields;
    let state = STATES
        .get(usize::from(code))
        .copied()
        .filter(|s| !matches!(s, State::StepInProgress | State::Fatal))
        .ok_or_else(|| format!("instance state {code} is not one an FMU state can hold"))?;
    let flag = |b: u8, what: &str| match b {
        0 => Ok(false),
        1 => Ok(true),
        _ => Err(format!("the {what} {b} is not a Boolean (0 or 1)")),
    };
    let stop_defined = flag(stop_flag, "stop time flag")?;
    let dirty = flag(dirty, "dirty flag")?;
    if !(time.is_finite() && start_time.is_finite() && accepted_time.is_finite()) {
        return Err(format!(
            "time {time}, start time {start_time} or accepted time {accepted_time} is not finite"
        ));
    }
    // One encoding per state: an undefined stop time is written as +0.0, and only so read, so
    // that accepted bytes serialize back to the same bytes.
    if !stop_defined && stop_time.to_bits() != 0 {
        return Err(format!(
            "the stop time is undefined, but its field holds {stop_time:e} instead of 0"
        ));
    }
    if stop_defined && !(stop_time.is_finite() && stop_time >= start_time) {
        return Err(format!(
            "stop time {stop_time} is not a finite time >= the start time {start_time}"
        ));
    }
    let payload = &body[payload_start..];
    let mut pr = Reader::new(payload);
    let model = M::load(&mut pr).map_err(|why| {
        format!(
            "the model's payload of {} bytes does not hold a state of {}: {why}",
            payload.len(),
            info.model_identifier
        )
    })?;
    if pr.remaining() != 0 {
        return Err(format!(
            "the model's payload is {} bytes, but a state of {} is {} bytes",
            payload.len(),
            info.model_identifier,
            pr.position()
        ));
    }
    Ok(Snapshot {
        model,
        state,
        time,
        start_time,
        stop_time: stop_defined.then_some(stop_time),
        dirty,
        accepted_time,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_codes_are_bit_numbers() {
        for (i, s) in STATES.iter().enumerate() {
            assert_eq!(usize::from(state_code(*s)), i);
        }
    }
}
