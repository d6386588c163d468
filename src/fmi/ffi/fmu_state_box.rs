//! FMU states at the boundary: an `fmi2FMUstate` points at a boxed [`Snapshot`] behind a tag
//! derived from the model's GUID, so that a freed state, an instance, or another FMU's state
//! passed as one is refused with a logged error.

use std::ffi::c_void;
use std::marker::PhantomData;
use std::ptr::NonNull;

use super::FmuState;
use crate::fmi::fmu_state::Snapshot;
use crate::fmi::instance::Instance;
use crate::fmi::logging::Status;
use crate::fmi::model::Model;
use crate::fmi::state_machine::Call;

/// What an `FmuState` points at: a snapshot behind a tag that tells a live state of this model
/// from a freed one, an instance, or another FMU's state.
#[repr(C)]
pub struct StateBox<M: Model> {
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
/// `s` is NULL or a pointer the master got from a get or deserialize function of this
/// library, freed or not (and then not reused).
unsafe fn live<M: Model>(s: FmuState) -> Option<NonNull<StateBox<M>>> {
    let b = s.cast::<StateBox<M>>();
    if b.is_null() || !b.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned; by the contract it points at a `StateBox<M>`, whose first
    // field (`repr(C)`) tells a live state from a freed one.
    let magic = unsafe { b.cast::<u64>().read_volatile() };
    NonNull::new(b).filter(|_| magic == state_magic::<M>())
}

fn not_a_state<M: Model>(s: FmuState) -> String {
    format!(
        "FMUstate {s:p} is not a live FMU state of {} (freed, misaligned, or not from this FMU)",
        M::INFO.model_identifier
    )
}

/// The argument `FMUstate` of set, size and serialize.
pub struct StateArg<'a, M: Model> {
    s: FmuState,
    live: Option<NonNull<StateBox<M>>>,
    _state: PhantomData<&'a mut StateBox<M>>,
}

/// The state `s`.
///
/// # Safety
/// `s` is NULL or a pointer the master got from a get or deserialize function of this library,
/// freed or not (and then not reused), which nothing else uses during `'a`.
pub unsafe fn fmu_state<'a, M: Model>(s: FmuState) -> StateArg<'a, M> {
    StateArg {
        s,
        // SAFETY: the contract of `live`, which this function's contract includes.
        live: unsafe { live::<M>(s) },
        _state: PhantomData,
    }
}

impl<'a, M: Model> StateArg<'a, M> {
    /// The pointer, for the trace.
    pub fn as_ptr(&self) -> FmuState {
        self.s
    }

    /// The snapshot, or a logged `Error` when the argument is NULL or not a live state of this
    /// model.
    pub fn snapshot(self, inst: &Instance<M>, call: Call) -> Result<&'a mut Snapshot<M>, Status> {
        if self.s.is_null() {
            return Err(inst.error(call, "argument FMUstate is NULL"));
        }
        match self.live {
            // SAFETY: a live state (its tag checked by `live`) that only this call uses for
            // `'a`, by the contract of `fmu_state`; `self` is consumed, so this is the one reference.
            Some(mut b) => Ok(unsafe { &mut b.as_mut().snapshot }),
            None => Err(inst.error(call, not_a_state::<M>(self.s))),
        }
    }
}

/// The argument `FMUstate*` of get, free and deserialize.
pub struct StateSlot<'a, M: Model> {
    slot: *mut FmuState,
    _state: PhantomData<&'a mut StateBox<M>>,
}

/// The slot `slot`.
///
/// # Safety
/// `slot` is NULL or points at an `FmuState` that only the callee reads or writes for `'a`;
/// `*slot` is NULL or as [`fmu_state`] takes it.
pub unsafe fn fmu_state_slot<'a, M: Model>(slot: *mut FmuState) -> StateSlot<'a, M> {
    StateSlot {
        slot,
        _state: PhantomData,
    }
}

/// A checked `FMUstate*`: the slot, and the live state `*slot` points at unless it is NULL.
pub struct OpenSlot<'a, M: Model> {
    slot: &'a mut FmuState,
    existing: Option<NonNull<StateBox<M>>>,
}

impl<'a, M: Model> StateSlot<'a, M> {
    /// The pointer, for the trace.
    pub fn as_ptr(&self) -> *mut FmuState {
        self.slot
    }

    /// The slot and its state; a logged `Error` for a NULL or misaligned slot or a `*slot` that
    /// is neither NULL nor a live state of this model.
    pub fn open(self, inst: &Instance<M>, call: Call) -> Result<OpenSlot<'a, M>, Status> {
        if self.slot.is_null() || !self.slot.is_aligned() {
            return Err(inst.error(call, "argument FMUstate* is NULL or misaligned"));
        }
        // SAFETY: non-NULL and aligned (checked above); only this call uses it for `'a`, by the
        // contract of `state_slot`.
        let slot = unsafe { &mut *self.slot };
        if slot.is_null() {
            return Ok(OpenSlot {
                slot,
                existing: None,
            });
        }
        // SAFETY: `*slot` is as `fmu_state` takes it, by the contract of `fmu_state_slot`.
        match unsafe { live::<M>(*slot) } {
            Some(b) => Ok(OpenSlot {
                slot,
                existing: Some(b),
            }),
            None => Err(inst.error(call, format_args!("*{}", not_a_state::<M>(*slot)))),
        }
    }
}

impl<M: Model> OpenSlot<'_, M> {
    /// Whether `*slot` is a live state (not NULL).
    pub fn has_state(&self) -> bool {
        self.existing.is_some()
    }

    /// Puts `snapshot` in the live state if there is one, else in a new one at `*slot`.
    pub fn store(self, snapshot: Snapshot<M>) {
        match self.existing {
            // SAFETY: a live state (checked by `open`), which only this call uses.
            Some(mut b) => unsafe { b.as_mut() }.snapshot = snapshot,
            None => {
                let b = Box::new(StateBox {
                    magic: state_magic::<M>(),
                    snapshot,
                });
                *self.slot = Box::into_raw(b).cast::<c_void>();
            }
        }
    }

    /// Frees the live state, if there is one, and sets `*slot` to NULL. The tag is cleared
    /// first, so that a second free of the same pointer is recognised (as long as the memory is
    /// not reused); the write is volatile, so that the compiler cannot drop it as a store to
    /// memory about to be freed.
    pub fn free(self) {
        let Some(b) = self.existing else {
            return;
        };
        let b = b.as_ptr();
        // SAFETY: a live state (checked by `open`); `magic` is its first field (`repr(C)`), so
        // `b` cast to `u64` points at it, aligned.
        unsafe { b.cast::<u64>().write_volatile(0) };
        // SAFETY: made by `Box::into_raw` in `store`; the master gives it up with the free
        // function, the one caller of this, and it is not used after this.
        drop(unsafe { Box::from_raw(b) });
        *self.slot = std::ptr::null_mut();
    }
}
