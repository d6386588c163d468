//! FMU states at the boundary: an `fmi2FMUstate` points at a boxed [`Snapshot`] behind a tag
//! derived from the model's GUID, so that a freed state, an instance, or another FMU's state
//! passed as one is refused with a logged error.

use std::ffi::c_void;

use super::FmuState;
use crate::fmi::fmu_state::Snapshot;
use crate::fmi::instance::Instance;
use crate::fmi::logging::Status;
use crate::fmi::model::Model;
use crate::fmi::state_machine::Call;

/// What an `FmuState` points at: a snapshot behind a tag that tells a live state of this model
/// from a freed one, an instance, or another FMU's state.
#[repr(C)]
pub(super) struct StateBox<M: Model> {
    magic: u64,
    snapshot: Snapshot<M>,
}

/// The tag of a live FMU state of model `M`: derived from its GUID (FNV-1a), so that another
/// model's state (another FMU in the same process) is refused. Even, so never the instances'
/// tag (odd), and never 0 (a freed state).
fn state_magic<M: Model>() -> u64 {
    let hash = M::INFO.guid.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    (hash << 1) | 2
}

/// The live state behind `s`, if `s` is one of this model.
///
/// # Safety
/// `s` is NULL or a pointer the master got from `fmi2GetFMUstate` or `fmi2DeSerializeFMUstate`
/// of this library, freed or not.
unsafe fn state_box<'a, M: Model>(s: FmuState) -> Option<&'a mut StateBox<M>> {
    let b = s.cast::<StateBox<M>>();
    if b.is_null() || !b.is_aligned() {
        return None;
    }
    // SAFETY: non-null and aligned; by the contract it points at a `StateBox<M>`, whose magic
    // tells a live state from a freed one.
    let b = unsafe { &mut *b };
    (b.magic == state_magic::<M>()).then_some(b)
}

fn not_a_state<M: Model>(s: FmuState) -> String {
    format!(
        "FMUstate {s:p} is not a live FMU state of {} (freed, misaligned, or not from this FMU)",
        M::INFO.model_identifier
    )
}

/// The snapshot behind the argument `s`, or a logged `Error`.
///
/// # Safety
/// As [`state_box`].
pub(super) unsafe fn snapshot_arg<'a, M: Model>(
    inst: &Instance<M>,
    call: Call,
    s: FmuState,
) -> Result<&'a mut Snapshot<M>, Status> {
    if s.is_null() {
        return Err(inst.error(call, "argument FMUstate is NULL"));
    }
    // SAFETY: forwarded contract.
    match unsafe { state_box::<M>(s) } {
        Some(b) => Ok(&mut b.snapshot),
        None => Err(inst.error(call, not_a_state::<M>(s))),
    }
}

/// The argument `FMUstate*` of get, free and deserialize: the slot, and the live state `*slot`
/// points at unless it is NULL; a logged `Error` for a NULL slot or a `*slot` that is not a live
/// state of this model.
///
/// # Safety
/// `slot` is NULL or writable; `*slot` as [`state_box`].
pub(super) unsafe fn state_slot<'a, M: Model>(
    inst: &Instance<M>,
    call: Call,
    slot: *mut FmuState,
) -> Result<(&'a mut FmuState, Option<&'a mut StateBox<M>>), Status> {
    if slot.is_null() || !slot.is_aligned() {
        return Err(inst.error(call, "argument FMUstate* is NULL or misaligned"));
    }
    // SAFETY: non-null, aligned and writable by the contract.
    let slot = unsafe { &mut *slot };
    if slot.is_null() {
        return Ok((slot, None));
    }
    // SAFETY: forwarded contract.
    match unsafe { state_box::<M>(*slot) } {
        Some(b) => Ok((slot, Some(b))),
        None => Err(inst.error(call, format_args!("*{}", not_a_state::<M>(*slot)))),
    }
}

/// Puts `snapshot` in the live state `existing` if there is one, else in a new one at `*slot`.
pub(super) fn store<M: Model>(
    slot: &mut FmuState,
    existing: Option<&mut StateBox<M>>,
    snapshot: Snapshot<M>,
) {
    match existing {
        Some(b) => b.snapshot = snapshot,
        None => {
            let b = Box::new(StateBox {
                magic: state_magic::<M>(),
                snapshot,
            });
            *slot = Box::into_raw(b).cast::<c_void>();
        }
    }
}

/// Frees the live state `*slot` points at and sets `*slot` to NULL. The tag is cleared first, so
/// that a second free of the same pointer is recognised (as long as the memory is not reused);
/// the write is volatile, so that the compiler cannot drop it as a store to memory about to be
/// freed.
///
/// # Safety
/// `*slot` is a live state of model `M`, as [`state_slot`] found it, and not used after this.
pub(super) unsafe fn free<M: Model>(slot: &mut FmuState) {
    let b = slot.cast::<StateBox<M>>();
    // SAFETY: a live state by the contract; `magic` is its first field (`repr(C)`), so `b` cast
    // to `u64` points at it, aligned.
    unsafe { b.cast::<u64>().write_volatile(0) };
    // SAFETY: a live state made by `Box::into_raw` in `store`, not used after this.
    drop(unsafe { Box::from_raw(b) });
    *slot = std::ptr::null_mut();
}
