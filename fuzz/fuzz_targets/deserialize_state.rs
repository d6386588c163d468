//! `fmi2DeSerializeFMUstate` on arbitrary bytes, for the three models and both interfaces.
//!
//! Input: one selector byte, then the bytes handed to the deserializer. Selector bit 0: the plant
//! or the controller; bit 7: the encoder instead; bit 1: a co-simulation or a model-exchange instance; bit 2: the instance is
//! initialized first (else it is freshly instantiated); bit 3: the last 4 bytes are replaced by
//! the CRC-32 of the others, so that mutated fields get past the checksum to the checks of what
//! they hold (the format: `sfjrm::fmi::fmu_state`).
//!
//! Invariants: the status is OK or Error (never Warning, Discard, Fatal); either way the instance
//! is unchanged (its own serialized state is the same bytes) and a refusal is logged; an accepted
//! buffer gives a non-NULL state that re-serializes to exactly the bytes given, that
//! `fmi2SetFMUstate` takes (the interface was checked by the deserializer), after which the
//! instance serializes to those same bytes; then reads, a time and mode changes on the restored
//! instance never end in Fatal.

#![no_main]
#![feature(c_variadic)]

mod common;

use std::ffi::c_int;
use std::ptr::null_mut;
use std::sync::atomic::Ordering;

use common::*;
use libfuzzer_sys::fuzz_target;
use sfjrm::fmi::Model;
use sfjrm::fmi::description::VarType;
use sfjrm::fmi::ffi::Component;
use sfjrm::fmi::ffi::fmi2::api::*;
use sfjrm::fmi::state_machine::{Call, Standard};

fuzz_target!(|data: &[u8]| {
    let Some((&selector, bytes)) = data.split_first() else {
        return;
    };
    let mut bytes = bytes.to_vec();
    if selector & 8 != 0 && bytes.len() >= 4 {
        let body = bytes.len() - 4;
        let crc = crc32fast::hash(&bytes[..body]);
        bytes[body..].copy_from_slice(&crc.to_le_bytes());
    }
    if selector & 0x80 != 0 {
        run::<Sensor>(selector, &bytes);
    } else if selector & 1 == 0 {
        run::<Plant>(selector, &bytes);
    } else {
        run::<Controller>(selector, &bytes);
    }
});

fn run<M: Model>(selector: u8, bytes: &[u8]) {
    let api = Api::<M>::new(false);
    let kind: c_int = if selector & 2 == 0 { CS } else { ME };
    let c = api.instantiate(c"fuzzed", kind, &api.guid, false);
    assert!(
        !c.is_null(),
        "fmi2Instantiate with valid arguments returned NULL"
    );
    if selector & 4 != 0 {
        assert!(api.start(c), "the instance did not start");
    }
    let before = api.fingerprint(c).expect("a live instance serializes");
    let errors = ERRORS_LOGGED.load(Ordering::Relaxed);
    let mut state = null_mut();
    let status = status_ok(
        "fmi2DeSerializeFMUstate",
        api.deserialize(c, bytes, &mut state),
    );
    assert!(
        status == OK || status == ERROR,
        "fmi2DeSerializeFMUstate returned {status}"
    );
    assert_eq!(
        api.fingerprint(c).as_deref(),
        Some(&before[..]),
        "fmi2DeSerializeFMUstate changed the instance"
    );
    if status == ERROR {
        assert!(state.is_null(), "a refused deserialization gave a state");
        assert!(
            ERRORS_LOGGED.load(Ordering::Relaxed) > errors,
            "a refused deserialization logged no error"
        );
    } else {
        accepted(&api, c, bytes, state);
    }
    api.free_instance(c);
}

fn accepted<M: Model>(api: &Api<M>, c: Component, bytes: &[u8], mut state: *mut std::ffi::c_void) {
    assert!(!state.is_null(), "an accepted deserialization gave NULL");
    let again = api
        .serialize(c, state)
        .expect("an accepted state serializes");
    assert_eq!(again, bytes, "accepted bytes re-serialize to other bytes");
    let st = status_ok("fmi2SetFMUstate", api.set_state(c, state));
    assert_eq!(
        st, OK,
        "fmi2SetFMUstate refused a state the deserializer accepted"
    );
    // The instance now is that state: taken again (no read first, which would refresh outputs),
    // it serializes to the same bytes.
    let mut now = null_mut();
    assert_eq!(api.get_state(c, &mut now), OK);
    assert_eq!(
        api.serialize(c, now).as_deref(),
        Some(bytes),
        "the restored instance serializes to other bytes"
    );
    assert_eq!(api.free_state(c, &mut now), OK);
    assert_eq!(api.free_state(c, &mut state), OK);
    assert!(state.is_null(), "fmi2FreeFMUstate did not clear the slot");
    exercise(api, c);
}

/// Reads, a time and mode changes on the restored instance, whatever its state: nothing may
/// panic. (No `fmi2DoStep`: a restored step size limit may ask for up to 1e7 substeps, slow
/// but bounded, which the call-sequence target covers.)
fn exercise<M: Model>(api: &Api<M>, c: Component) {
    for v in M::INFO.variables {
        let mut x = 0.0;
        let mut i = 0;
        // SAFETY: one value reference and one value each.
        let st = unsafe {
            match v.ty {
                VarType::Real => fmi2GetReal::<M>(c, &v.vr, 1, &mut x),
                VarType::Integer => fmi2GetInteger::<M>(c, &v.vr, 1, &mut i),
                _ => fmi2GetBoolean::<M>(c, &v.vr, 1, &mut i),
            }
        };
        status_ok("fmi2Get*", st);
    }
    let (nx, ni) = (api.nx(), api.ni());
    let mut buf = vec![0.0; nx.max(ni).max(1)];
    for call in [
        Call::GetContinuousStates,
        Call::GetContinuousStateDerivatives,
        Call::GetEventIndicators,
    ] {
        let (n, get): (usize, GetVector) = match call {
            Call::GetContinuousStates => (nx, fmi2GetContinuousStates::<M>),
            Call::GetContinuousStateDerivatives => (nx, fmi2GetDerivatives::<M>),
            _ => (ni, fmi2GetEventIndicators::<M>),
        };
        // SAFETY: `n` writable values.
        status_ok(call.name_in(Standard::Fmi2), unsafe {
            get(c, buf.as_mut_ptr(), n)
        });
    }
    // SAFETY: an instance of this model; the runtime checks the state.
    unsafe {
        let (mut x, order, vr) = (0.0, 1, M::INFO.variables[0].vr);
        status_ok(
            "fmi2GetRealOutputDerivatives",
            fmi2GetRealOutputDerivatives::<M>(c, &vr, 1, &order, &mut x),
        );
        status_ok("fmi2SetTime", fmi2SetTime::<M>(c, 1e-3));
        status_ok("fmi2EnterEventMode", fmi2EnterEventMode::<M>(c));
        status_ok("fmi2Terminate", fmi2Terminate::<M>(c));
    }
}
