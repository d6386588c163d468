//! Shared by the FMU crates' allocation tests: a global allocator that counts the allocations
//! made on the current thread while counting is on, and the callbacks an importer passes.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{c_char, c_int, c_void};

use sfjrm::fmi::ffi::{CallbackFunctions, LoggerFn};

pub struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the allocator may run while thread-locals are being torn down.
    if ON.try_with(Cell::get).unwrap_or(false) {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
    }
}

// SAFETY: forwards to the system allocator; the bookkeeping allocates nothing.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// The number of heap allocations `f` makes on this thread.
pub fn allocations(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    ON.with(|on| on.set(true));
    f();
    ON.with(|on| on.set(false));
    COUNT.with(Cell::get)
}

thread_local! {
    static MESSAGES: Cell<usize> = const { Cell::new(0) };
}

/// Counts the messages (the standard's logger is variadic; this one reads only the fixed
/// arguments and is called through the variadic pointer type, the same call on x86-64 System V).
unsafe extern "C" fn counting_logger(
    _env: *mut c_void,
    _name: *const c_char,
    _status: c_int,
    _category: *const c_char,
    _message: *const c_char,
) {
    MESSAGES.with(|m| m.set(m.get() + 1));
}

/// The messages logged so far on this thread.
pub fn messages() -> usize {
    MESSAGES.with(Cell::get)
}

type FixedLogger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

pub fn callbacks() -> CallbackFunctions {
    CallbackFunctions {
        // SAFETY: see `counting_logger`.
        logger: Some(unsafe { std::mem::transmute::<FixedLogger, LoggerFn>(counting_logger) }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}
