//! An FMU's shared library for the benchmark: opened with `dlopen` (and kept open for the
//! process), its functions looked up by name into a table of function pointers ([`functions!`]).

use std::ffi::{CString, c_int, c_void};
use std::path::Path;

/// `dlopen` of the library at `path` with `flags`, never closed: its handle.
pub fn dlopen(path: &Path, flags: c_int) -> Result<*mut c_void, String> {
    let c_path = CString::new(path.as_os_str().as_encoded_bytes())
        .map_err(|_| format!("{}: NUL in the path", path.display()))?;
    // SAFETY: a valid C string.
    let handle = unsafe { libc::dlopen(c_path.as_ptr(), flags) };
    if handle.is_null() {
        return Err(format!("dlopen {} failed", path.display()));
    }
    Ok(handle)
}

/// An opened library, whose functions are looked up by name.
pub struct Symbols {
    handle: *mut c_void,
    path: String,
}

impl Symbols {
    /// The function `name` as the pointer type `F`, or an error that names the library and the
    /// function.
    ///
    /// # Safety
    /// `F` is the C signature of the library's function `name`, as a function pointer.
    pub unsafe fn function<F: Copy>(&self, name: &str) -> Result<F, String> {
        const { assert!(size_of::<F>() == size_of::<*mut c_void>()) };
        let c_name = CString::new(name).expect("no NUL in FMI names");
        // SAFETY: a live handle (never closed) and a valid C string.
        let p = unsafe { libc::dlsym(self.handle, c_name.as_ptr()) };
        if p.is_null() {
            return Err(format!("{}: no symbol {name}", self.path));
        }
        // SAFETY: the caller's contract: `F` is the pointer type of this function.
        Ok(unsafe { std::mem::transmute_copy::<*mut c_void, F>(&p) })
    }
}

/// A table of a library's functions, looked up by their names.
pub trait Load: Sized {
    /// # Safety
    /// Each function the table names is, in `lib`, the C function of the table's pointer type.
    unsafe fn load(lib: &Symbols) -> Result<Self, String>;
}

/// A table the library may lack (then `None`).
impl<T: Load> Load for Option<T> {
    unsafe fn load(lib: &Symbols) -> Result<Self, String> {
        // SAFETY: the caller's contract.
        Ok(unsafe { T::load(lib) }.ok())
    }
}

/// The table `T` of the library at `path`, opened with `RTLD_LOCAL`, which keeps the libraries'
/// identical symbol names apart.
///
/// # Safety
/// As [`Load::load`]: the library's functions have the signatures of `T`'s pointer types.
pub unsafe fn open<T: Load>(path: &Path) -> Result<T, String> {
    let handle = dlopen(path, libc::RTLD_NOW | libc::RTLD_LOCAL)?;
    let symbols = Symbols {
        handle,
        path: path.display().to_string(),
    };
    // SAFETY: the caller's contract.
    unsafe { T::load(&symbols) }
}

/// `functions! { /// doc; pub struct Name { field: Type = "symbol", table: Other, ... } }` declares
/// the table `Name` of function pointers and its [`Load`]: each `field` the function `symbol` as
/// its pointer type `Type`, each field without a symbol a table of its own (`Other: Load`).
macro_rules! functions {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $($(#[$field_meta:meta])* $field:ident: $ty:ty $(= $symbol:literal)?,)*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy)]
        $vis struct $name {
            $($(#[$field_meta])* $field: $ty,)*
        }

        impl $crate::dl::Load for $name {
            unsafe fn load(lib: &$crate::dl::Symbols) -> Result<Self, String> {
                // SAFETY: the caller's contract (`Load::load`), for each field.
                unsafe { Ok($name { $($field: $crate::dl::functions!(@get lib $($symbol)?),)* }) }
            }
        }
    };
    (@get $lib:ident $symbol:literal) => {
        $lib.function($symbol)?
    };
    (@get $lib:ident) => {
        $crate::dl::Load::load($lib)?
    };
}

pub(crate) use functions;
