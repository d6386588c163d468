//! The plumbing every C call shares: the instance handle behind an `fmi2Component` and its
//! check, C arrays and strings as checked slices and `&str`, the safe instance run inside
//! `catch_unwind`, and the master's logger callback as a [`Sink`].

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::Component;
use super::fmi2::LoggerFn;
use super::fmi3::LogMessage3;
use crate::fmi::instance::{Instance, ToStatus};
use crate::fmi::logging::{Sink, Status};
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Standard};

const ERROR: c_int = Status::Error as c_int;
/// Marks a live instance; cleared when it is freed.
const MAGIC: u64 = 0x5346_4a52_4d2d_4649;

/// The master's logger callback, with the environment and instance name it is called with.
pub(super) struct CLogger {
    logger: LoggerFn,
    environment: *mut c_void,
    instance_name: CString,
}

// SAFETY: FMI 2.0 lets an instance be used from any one thread at a time; the master's
// environment pointer travels with the instance it was given for.
unsafe impl Send for CLogger {}

/// `s` as a C string (NUL bytes, which C cannot hold, are dropped).
fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', "")).unwrap_or_default()
}

impl CLogger {
    pub(super) fn new(logger: LoggerFn, environment: *mut c_void, instance_name: &str) -> Self {
        CLogger {
            logger,
            environment,
            instance_name: c_text(instance_name),
        }
    }
}

impl Sink for CLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        // The message is the format string: escape '%' so that formatting loggers print it as is.
        let message = c_text(&message.replace('%', "%%"));
        let category = c_text(category);
        // SAFETY: the logger is the master's callback, the strings live until it returns.
        unsafe {
            (self.logger)(
                self.environment,
                self.instance_name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// The FMI 3.0 master's `logMessage` callback and its instance environment. The message is
/// passed as it is (FMI 3.0's logger takes no format string).
pub(super) struct CLogger3 {
    logger: LogMessage3,
    environment: *mut c_void,
}

// SAFETY: as for `CLogger`: an instance is used from one thread at a time, its environment with it.
unsafe impl Send for CLogger3 {}

impl CLogger3 {
    pub(super) fn new(logger: LogMessage3, environment: *mut c_void) -> Self {
        CLogger3 {
            logger,
            environment,
        }
    }
}

impl Sink for CLogger3 {
    fn log(&self, status: Status, category: &str, message: &str) {
        let message = c_text(message);
        let category = c_text(category);
        // SAFETY: the logger is the master's callback, the strings live until it returns.
        unsafe {
            (self.logger)(
                self.environment,
                status as c_int,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// Where the messages of an FMI 3.0 instance go whose master passed no `logMessage`: nowhere.
pub(super) struct NullSink;

impl Sink for NullSink {
    fn log(&self, _status: Status, _category: &str, _message: &str) {}
}

/// What an `fmi2Component` points at: an instance behind a tag that tells a live instance from
/// a freed one.
#[repr(C)]
struct Handle<M: Model> {
    magic: u64,
    instance: Instance<M>,
}

/// A new `fmi2Component` that owns `instance` (freed by [`free_component`]).
pub(super) fn new_component<M: Model>(instance: Instance<M>) -> Component {
    let handle = Box::new(Handle {
        magic: MAGIC,
        instance,
    });
    Box::into_raw(handle).cast::<c_void>()
}

/// The instance behind `c`, if `c` is a live instance of this model.
///
/// # Safety
/// `c` is NULL or a pointer the master got from `fmi2Instantiate` of this library.
unsafe fn instance<'a, M: Model>(c: Component) -> Option<&'a mut Instance<M>> {
    let handle = c.cast::<Handle<M>>();
    if handle.is_null() || !handle.is_aligned() {
        return None;
    }
    // SAFETY: non-null and aligned; by the contract above it points at a `Handle<M>`, whose
    // magic tells a freed instance from a live one.
    let handle = unsafe { &mut *handle };
    (handle.magic == MAGIC).then_some(&mut handle.instance)
}

/// Refuses, logged through the instance's own logger, a live instance of the other standard: an
/// instance made by `fmi2Instantiate` given to an `fmi3*` function, or one made by
/// `fmi3Instantiate...` given to an `fmi2*` function. `true` when refused; NULL and foreign
/// pointers are left to the function (which refuses them as before).
///
/// # Safety
/// `c` is NULL or a pointer the master got from an instantiate function of this library.
pub unsafe fn refuses_standard<M: Model>(c: Component, standard: Standard, function: &str) -> bool {
    // SAFETY: forwarded contract.
    let Some(inst) = (unsafe { instance::<M>(c) }) else {
        return false;
    };
    let made = inst.standard();
    if made == standard {
        return false;
    }
    let (made_by, prefix) = match made {
        Standard::Fmi2 => ("fmi2Instantiate (an FMI 2.0 instance)", "fmi2"),
        Standard::Fmi3 => ("fmi3Instantiate... (an FMI 3.0 instance)", "fmi3"),
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let text = format!(
            "{function}: refused: this instance was made by {made_by}, which takes the {prefix}* functions only"
        );
        inst.log(Status::Error, &text);
    }));
    true
}

/// `fmi2FreeInstance`: frees the instance behind `c`; NULL and foreign pointers are ignored.
///
/// # Safety
/// As [`instance`].
pub(super) unsafe fn free_component<M: Model>(c: Component) {
    // SAFETY: forwarded contract.
    if unsafe { instance::<M>(c) }.is_none() {
        return;
    }
    let handle = c.cast::<Handle<M>>();
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a live handle (checked above); `magic` is its first field (`repr(C)`), so
        // `handle` cast to `u64` points at it, aligned. The magic is cleared first, so that a
        // second free of the same pointer is recognised (as long as the memory is not reused),
        // and with a volatile write, which the compiler cannot drop as a store to memory about
        // to be freed.
        unsafe { handle.cast::<u64>().write_volatile(0) };
        // SAFETY: a live handle made by `Box::into_raw` in `new_component`, not used after this.
        drop(unsafe { Box::from_raw(handle) });
    }));
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("unknown panic")
}

/// Runs `f` on the instance behind `c`, catching panics; returns the status `f` gives. NULL or
/// a foreign pointer: `Error`. A panic: the instance becomes fatal, the panic is logged, `Fatal`.
///
/// # Safety
/// As [`instance`].
pub(super) unsafe fn with<M: Model, R: ToStatus>(
    c: Component,
    call: Call,
    f: impl FnOnce(&mut Instance<M>) -> R,
) -> c_int {
    // SAFETY: forwarded contract.
    let Some(inst) = (unsafe { instance::<M>(c) }) else {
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

/// Refuses (logged) a C array of `n > 0` values that is NULL, misaligned or impossibly long.
fn check_array<T, M: Model>(
    inst: &Instance<M>,
    call: Call,
    what: &str,
    p: *const T,
    n: usize,
) -> Result<(), Status> {
    if p.is_null() || !p.is_aligned() || n > isize::MAX as usize / size_of::<T>().max(1) {
        return Err(inst.error(
            call,
            format_args!("argument {what} is NULL, misaligned or too long (n = {n})"),
        ));
    }
    Ok(())
}

/// A C array as a slice; `Err` (logged) when it is NULL with `n > 0` or impossibly long.
///
/// # Safety
/// `p` is NULL or points at `n` readable values of `T`.
pub(super) unsafe fn slice<'a, T, M: Model>(
    inst: &Instance<M>,
    call: Call,
    what: &str,
    p: *const T,
    n: usize,
) -> Result<&'a [T], Status> {
    if n == 0 {
        return Ok(&[]);
    }
    check_array(inst, call, what, p, n)?;
    // SAFETY: checked non-null and aligned; the master guarantees `n` values.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A writable C array as a slice, checked as [`slice`].
///
/// # Safety
/// `p` is NULL or points at `n` writable values of `T`.
pub(super) unsafe fn slice_mut<'a, T, M: Model>(
    inst: &Instance<M>,
    call: Call,
    what: &str,
    p: *mut T,
    n: usize,
) -> Result<&'a mut [T], Status> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(inst, call, what, p.cast_const(), n)?;
    // SAFETY: checked non-null and aligned; the master guarantees `n` writable values.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A C string as `&str`; `None` when it is NULL or not UTF-8.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub(super) unsafe fn text<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-null, and NUL-terminated by the contract.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}
