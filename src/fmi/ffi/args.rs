//! The C arguments as checked Rust values. Each pointer a master passes is converted once, where
//! the layer's generic function receives it ([`fmi2::api`](super::fmi2::api),
//! [`fmi3::api`](super::fmi3::api)), by an `unsafe fn` whose contract is the standard's contract
//! for that argument (NULL, or valid for its length). The values it makes are checked by safe
//! methods where the adapter needs them, so that a refused argument is logged through the
//! instance, in the adapter's order, and the adapters are safe code.

use std::ffi::{CStr, c_char};
use std::marker::PhantomData;

use crate::fmi::instance::Instance;
use crate::fmi::logging::Status;
use crate::fmi::model::Model;
use crate::fmi::state_machine::Call;

/// Whether `n` values of `T` at `p` can be a slice: non-NULL, aligned, not impossibly long.
fn is_array<T>(p: *const T, n: usize) -> bool {
    !p.is_null() && p.is_aligned() && n <= isize::MAX as usize / size_of::<T>().max(1)
}

fn refuse<M: Model>(inst: &Instance<M>, call: Call, what: &str, n: usize) -> Status {
    inst.error(
        call,
        format_args!("argument {what} is NULL, misaligned or too long (n = {n})"),
    )
}

/// A C array of `n` values the master passes for reading (`const T*` and its length).
pub struct CArray<'a, T> {
    p: *const T,
    n: usize,
    _values: PhantomData<&'a [T]>,
}

/// The array `p[0..n]`.
///
/// # Safety
/// `p` is NULL or points at `n` values of `T` that stay readable and unchanged for `'a`.
pub unsafe fn array<'a, T>(p: *const T, n: usize) -> CArray<'a, T> {
    CArray {
        p,
        n,
        _values: PhantomData,
    }
}

impl<'a, T> CArray<'a, T> {
    /// The values; a logged `Error` when `n > 0` and the pointer is NULL, misaligned or the
    /// length impossible.
    pub fn slice<M: Model>(
        self,
        inst: &Instance<M>,
        call: Call,
        what: &str,
    ) -> Result<&'a [T], Status> {
        if self.n == 0 {
            return Ok(&[]);
        }
        if !is_array(self.p, self.n) {
            return Err(refuse(inst, call, what, self.n));
        }
        // SAFETY: non-NULL, aligned and of a possible length (checked above); `n` readable
        // values for `'a` by the contract of `array`.
        Ok(unsafe { std::slice::from_raw_parts(self.p, self.n) })
    }
}

/// The number of values the master says an array has, or has room for (its `n`).
pub trait Counted {
    fn count(&self) -> usize;
}

impl<T> Counted for CArray<'_, T> {
    fn count(&self) -> usize {
        self.n
    }
}

impl<T> Counted for CArrayMut<'_, T> {
    fn count(&self) -> usize {
        self.n
    }
}

/// A C array of `n` values the master passes for writing (`T*` and its length).
pub struct CArrayMut<'a, T> {
    p: *mut T,
    n: usize,
    _values: PhantomData<&'a mut [T]>,
}

/// The writable array `p[0..n]`.
///
/// # Safety
/// `p` is NULL or points at `n` values of `T` that only the callee reads or writes for `'a`.
pub unsafe fn array_mut<'a, T>(p: *mut T, n: usize) -> CArrayMut<'a, T> {
    CArrayMut {
        p,
        n,
        _values: PhantomData,
    }
}

impl<'a, T> CArrayMut<'a, T> {
    /// The values to write, checked as [`CArray::slice`].
    pub fn slice<M: Model>(
        self,
        inst: &Instance<M>,
        call: Call,
        what: &str,
    ) -> Result<&'a mut [T], Status> {
        if self.n == 0 {
            return Ok(&mut []);
        }
        if !is_array(self.p.cast_const(), self.n) {
            return Err(refuse(inst, call, what, self.n));
        }
        // SAFETY: non-NULL, aligned and of a possible length (checked above); `n` values only
        // this call uses for `'a` by the contract of `array_mut`.
        Ok(unsafe { std::slice::from_raw_parts_mut(self.p, self.n) })
    }
}

/// A C string the master passes (`const char*`).
#[derive(Clone, Copy)]
pub struct CText<'a> {
    p: *const c_char,
    _text: PhantomData<&'a CStr>,
}

/// The string at `p`.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string that stays unchanged for `'a`.
pub unsafe fn text<'a>(p: *const c_char) -> CText<'a> {
    CText {
        p,
        _text: PhantomData,
    }
}

impl<'a> CText<'a> {
    /// The string; `None` when it is NULL or not UTF-8.
    pub fn get(self) -> Option<&'a str> {
        if self.p.is_null() {
            return None;
        }
        // SAFETY: non-NULL, and NUL-terminated for `'a` by the contract of `text`.
        unsafe { CStr::from_ptr(self.p) }.to_str().ok()
    }
}

/// An array of `n` C strings (`const char* const[]` and its length).
pub struct CTexts<'a> {
    strings: CArray<'a, *const c_char>,
}

/// The strings `p[0..n]`.
///
/// # Safety
/// `p` is NULL or points at `n` pointers, each NULL or as [`text`] takes it, unchanged for `'a`.
pub unsafe fn texts<'a>(p: *const *const c_char, n: usize) -> CTexts<'a> {
    // SAFETY: the contract of `array`, which this function's contract includes.
    let strings = unsafe { array(p, n) };
    CTexts { strings }
}

impl<'a> CTexts<'a> {
    /// The strings (the `categories` of `fmi2SetDebugLogging`); a logged `Error` for the array as
    /// [`CArray::slice`], or for the first string that is NULL or not UTF-8.
    pub fn get<M: Model>(self, inst: &Instance<M>, call: Call) -> Result<Vec<&'a str>, Status> {
        let raw = self.strings.slice(inst, call, "categories[]")?;
        let mut names = Vec::with_capacity(raw.len());
        for (i, &p) in raw.iter().enumerate() {
            // SAFETY: each element is NULL or a string for `'a`, by the contract of `texts`.
            let name = unsafe { text(p) }.get();
            let Some(name) = name else {
                return Err(inst.error(call, format_args!("categories[{i}] is NULL or not UTF-8")));
            };
            names.push(name);
        }
        Ok(names)
    }
}

/// One value the master receives through a pointer (`T*` of an output argument).
pub struct Out<'a, T> {
    p: *mut T,
    _value: PhantomData<&'a mut T>,
}

/// The output `*p`.
///
/// # Safety
/// `p` is NULL or points at a `T` that only the callee writes for `'a`.
pub unsafe fn out<'a, T>(p: *mut T) -> Out<'a, T> {
    Out {
        p,
        _value: PhantomData,
    }
}

impl<T> Out<'_, T> {
    /// The pointer, for the trace.
    pub fn as_ptr(&self) -> *mut T {
        self.p
    }

    /// Whether the pointer can be written: non-NULL and aligned.
    pub fn is_writable(&self) -> bool {
        !self.p.is_null() && self.p.is_aligned()
    }

    /// Writes `value` when the pointer [`is_writable`](Self::is_writable); `false` otherwise.
    pub fn write(self, value: T) -> bool {
        if !self.is_writable() {
            return false;
        }
        // SAFETY: non-NULL and aligned (checked above); writable for `'a` by the contract of
        // `out`.
        unsafe { self.p.write(value) };
        true
    }
}

/// A pointer argument the FMU never reads (the value array of a String call, whose every value
/// reference is refused): only whether it is NULL matters.
#[derive(Clone, Copy)]
pub struct Unread {
    is_null: bool,
}

/// What is known of `p` without reading it.
pub fn unread<T>(p: *const T) -> Unread {
    Unread {
        is_null: p.is_null(),
    }
}

impl Unread {
    pub fn is_null(self) -> bool {
        self.is_null
    }
}
