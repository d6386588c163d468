//! The table of an FMI standard's functions that the master calls, loaded from a binary by name,
//! and the handle of an instance of either standard.

use std::ffi::{CString, c_char, c_int, c_void};

use crate::error::{Error, checked};
use crate::log::Sink;

/// `api! { "FMI 2.0"; field = "fmi2Name": fn(args) -> ret; ... }` defines `Api`, one function pointer
/// per field, and `Api::load`, which reads each symbol as the type its standard's header gives it;
/// its instances end with its `terminate` and `free_instance` ([`Ending`]).
macro_rules! api {
    ($standard:literal; $($field:ident = $symbol:literal : fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The loaded functions (valid while the library that they came from is loaded).
        pub(crate) struct Api { $($field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)* }

        impl Api {
            pub(crate) fn load(library: &libloading::Library) -> Result<Self, String> {
                Ok(Api { $($field: {
                    // SAFETY: the symbol is read as the type the standard's header gives it; a binary
                    // exporting it with another signature breaks the standard, as every importer assumes.
                    let symbol = unsafe {
                        library.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(concat!($symbol, "\0").as_bytes())
                    };
                    *symbol.map_err(|e| format!("lacks {} ({}): {e}", $symbol, $standard))?
                },)* })
            }
        }

        impl $crate::api::Ending for Api {
            unsafe fn terminate_and_free(&self, instance: *mut std::ffi::c_void) {
                // SAFETY: the caller's contract: a live instance, not used after.
                unsafe {
                    (self.terminate)(instance);
                    (self.free_instance)(instance);
                }
            }
        }
    };
}

pub(crate) use api;

/// A table whose instances end with its standard's terminate and free calls (`api!` makes it).
pub(crate) trait Ending {
    /// Terminate (its status ignored, as after an error it is refused), then free.
    ///
    /// # Safety
    /// `instance` is a live instance of these functions; it is not used after.
    unsafe fn terminate_and_free(&self, instance: *mut c_void);
}

/// What an instance of either standard holds: the loaded functions, the instance and its log (the
/// sink, whose address is the instance's environment). Dropping it terminates and frees the
/// instance.
pub(crate) struct Handle<'a, A: Ending> {
    pub(crate) api: &'a A,
    instance: *mut c_void,
    pub(crate) sink: Box<Sink>,
}

impl<'a, A: Ending> Handle<'a, A> {
    /// The instance that `instantiate` (the C function `function`) makes from the C strings of
    /// the instance's name (the sink's), its `token` (FMI 2.0's guid) and its `resources`
    /// location, logging to `sink`; a text with a NUL character is an error of the case, no
    /// instance the error of `function`.
    pub(crate) fn new(
        api: &'a A,
        sink: Box<Sink>,
        function: &'static str,
        [token, resources]: [&str; 2],
        instantiate: impl FnOnce([*const c_char; 3]) -> *mut c_void,
    ) -> Result<Self, Error> {
        let mut strings = Vec::with_capacity(3);
        for s in [sink.instance.as_str(), token, resources] {
            strings.push(
                CString::new(s)
                    .map_err(|_| Error::case(format!("{s:?} contains a NUL character")))?,
            );
        }
        let instance = instantiate(std::array::from_fn(|i| strings[i].as_ptr()));
        if instance.is_null() {
            return Err(Error::Call {
                instance: sink.instance.clone(),
                function,
                status: None,
                logged: sink.records(),
            });
        }
        Ok(Handle {
            api,
            instance,
            sink,
        })
    }

    /// `call` on the functions and the live instance, its status checked as `function`'s.
    #[inline(always)]
    pub(crate) fn call(
        &self,
        function: &'static str,
        call: impl FnOnce(&A, *mut c_void) -> c_int,
    ) -> Result<(), Error> {
        checked(&self.sink, function, call(self.api, self.instance))
    }

    /// `call` on the functions, the live instance and the value references `vr` (their pointer
    /// and number), the values' number `n` checked to be the same.
    #[inline(always)]
    pub(crate) fn call_on(
        &self,
        function: &'static str,
        vr: &[u32],
        n: usize,
        call: impl FnOnce(&A, *mut c_void, *const u32, usize) -> c_int,
    ) -> Result<(), Error> {
        assert_eq!(vr.len(), n);
        let status = call(self.api, self.instance, vr.as_ptr(), vr.len());
        checked(&self.sink, function, status)
    }
}

impl<A: Ending> Drop for Handle<'_, A> {
    fn drop(&mut self) {
        // SAFETY: a live instance (made by `new`), freed once, here.
        unsafe { self.api.terminate_and_free(self.instance) }
    }
}
