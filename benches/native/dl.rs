//! An FMU's shared library for the benchmark: opened with `dlopen` (and kept open for the
//! process), its functions looked up by name.

use std::ffi::{CString, c_void};
use std::path::Path;

/// The lookup of the functions of the library at `path`: a function's address, or an error that
/// names the library and the function.
pub fn open(path: &Path) -> Result<impl Fn(&str) -> Result<*mut c_void, String>, String> {
    let c_path = CString::new(path.as_os_str().as_encoded_bytes())
        .map_err(|_| format!("{}: NUL in the path", path.display()))?;
    // SAFETY: a valid C string; RTLD_LOCAL keeps the libraries' identical symbol names apart.
    let handle = unsafe { libc::dlopen(c_path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    if handle.is_null() {
        return Err(format!("dlopen {} failed", path.display()));
    }
    let path = path.display().to_string();
    Ok(move |name: &str| -> Result<*mut c_void, String> {
        let c_name = CString::new(name).expect("no NUL in FMI names");
        // SAFETY: a live handle (never closed) and a valid C string.
        let p = unsafe { libc::dlsym(handle, c_name.as_ptr()) };
        if p.is_null() {
            Err(format!("{path}: no symbol {name}"))
        } else {
            Ok(p)
        }
    })
}
