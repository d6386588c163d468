//! The instance handle behind an `fmi2Component` or `fmi3Instance`: made by the instantiate
//! functions, converted once per call into a [`Handle`] that knows which standard's function
//! received it, and the safe instance run inside `catch_unwind` (a panic never crosses the
//! boundary: it is logged and the instance becomes fatal).

use std::ffi::{c_int, c_void};
use std::marker::PhantomData;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr::NonNull;

use super::Component;
use crate::fmi::instance::{Instance, ToStatus};
use crate::fmi::logging::Status;
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Standard};

const ERROR: c_int = Status::Error as c_int;
/// Marks a live instance; cleared when it is freed.
const MAGIC: u64 = 0x5346_4a52_4d2d_4649;

/// What a `Component` points at: an instance behind a tag that tells a live instance from a
/// freed one.
#[repr(C)]
struct Boxed<M: Model> {
    magic: u64,
    instance: Instance<M>,
}

/// A new `Component` that owns `instance` (freed by [`Handle::free`]).
pub(super) fn new_component<M: Model>(instance: Instance<M>) -> Component {
    let boxed = Box::new(Boxed {
        magic: MAGIC,
        instance,
    });
    Box::into_raw(boxed).cast::<c_void>()
}

/// The instance argument of one call: the live instance of this model it points at, if any, and
/// the standard and name of the function that received it.
pub struct Handle<'a, M: Model> {
    live: Option<NonNull<Boxed<M>>>,
    standard: Standard,
    function: &'static str,
    _instance: PhantomData<&'a mut Instance<M>>,
}

impl<'a, M: Model> Handle<'a, M> {
    /// The instance behind `c`, as the function `function` of `standard` received it.
    ///
    /// # Safety
    /// `c` is NULL or a pointer the master got from an instantiate function of this library
    /// for model `M`, freed or not, which nothing else uses during `'a`.
    pub unsafe fn from_raw(c: Component, standard: Standard, function: &'static str) -> Self {
        let boxed = c.cast::<Boxed<M>>();
        let live = if boxed.is_null() || !boxed.is_aligned() {
            None
        } else {
            // SAFETY: non-NULL and aligned; by the contract it points at a `Boxed<M>` (live or
            // freed but not reused), whose first field tells which.
            let magic = unsafe { boxed.cast::<u64>().read_volatile() };
            NonNull::new(boxed).filter(|_| magic == MAGIC)
        };
        Handle {
            live,
            standard,
            function,
            _instance: PhantomData,
        }
    }

    /// The live instance, if the handle is one and of this function's standard. An instance of
    /// the other standard (made by `fmi2Instantiate` given to an `fmi3*` function, or the
    /// reverse) is refused, logged through its own logger.
    fn instance(self) -> Option<(&'a mut Instance<M>, NonNull<Boxed<M>>)> {
        let mut boxed = self.live?;
        // SAFETY: a live `Boxed<M>` (its tag checked in `from_raw`) that only this call uses for
        // `'a`, by the contract of `from_raw`; `self` is consumed, so this is the one reference.
        let inst = unsafe { &mut boxed.as_mut().instance };
        let made = inst.standard();
        if made == self.standard {
            return Some((inst, boxed));
        }
        let (made_by, prefix) = match made {
            Standard::Fmi2 => ("fmi2Instantiate (an FMI 2.0 instance)", "fmi2"),
            Standard::Fmi3 => ("fmi3Instantiate... (an FMI 3.0 instance)", "fmi3"),
        };
        let function = self.function;
        let _ = catch_unwind(AssertUnwindSafe(|| {
            let text = format!(
                "{function}: refused: this instance was made by {made_by}, which takes the {prefix}* functions only"
            );
            inst.log(Status::Error, &text);
        }));
        None
    }

    /// Runs `f` on the instance, catching panics; returns the status `f` gives. NULL, a foreign
    /// or freed pointer, or an instance of the other standard: `Error`. A panic: the instance
    /// becomes fatal, the panic is logged, `Fatal`.
    pub fn with<R: ToStatus>(self, call: Call, f: impl FnOnce(&mut Instance<M>) -> R) -> c_int {
        let Some((inst, _)) = self.instance() else {
            return ERROR;
        };
        match catch_unwind(AssertUnwindSafe(|| f(&mut *inst).to_status())) {
            Ok(status) => status as c_int,
            Err(payload) => {
                inst.set_fatal();
                let text = format!(
                    "{}: internal error ({}); the instance is unusable",
                    call.name_in(inst.standard()),
                    panic_text(&*payload)
                );
                let _ = catch_unwind(AssertUnwindSafe(|| inst.log(Status::Fatal, &text)));
                Status::Fatal as c_int
            }
        }
    }

    /// `fmi2FreeInstance`, `fmi3FreeInstance`: frees the instance; NULL, foreign and freed
    /// pointers are ignored, an instance of the other standard is refused (logged) and kept.
    pub fn free(self) {
        let Some((_, boxed)) = self.instance() else {
            return;
        };
        let boxed = boxed.as_ptr();
        let _ = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: a live `Boxed<M>` (found by `instance`); `magic` is its first field
            // (`repr(C)`), so the pointer cast to `u64` points at it, aligned. The tag is cleared
            // first, so that a second free of the same pointer is recognised (as long as the
            // memory is not reused), and with a volatile write, which the compiler cannot drop as
            // a store to memory about to be freed.
            unsafe { boxed.cast::<u64>().write_volatile(0) };
            // SAFETY: made by `Box::into_raw` in `new_component`; the master gives it up with
            // this call, and the reference `instance` made is not used after this.
            drop(unsafe { Box::from_raw(boxed) });
        }));
    }
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("unknown panic")
}
