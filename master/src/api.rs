//! The table of an FMI standard's functions that the master calls, loaded from a binary by name.

/// `api! { "FMI 2.0"; field = "fmi2Name": fn(args) -> ret; ... }` defines `Api`, one function pointer
/// per field, and `Api::load`, which reads each symbol as the type its standard's header gives it.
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
    };
}

pub(crate) use api;
