//! [`export_fmu!`](crate::export_fmu): the complete FMI 2.0 and FMI 3.0 C APIs (Co-Simulation and
//! Model Exchange) of one model type, the two layers' exports side by side. One binary serves
//! both archives: the names of the two standards' functions do not overlap.
//!
//! Each layer has one table of its C functions (`fmi2/table.rs`, `fmi3/table.rs`): the C
//! signature, and the adapter call with each pointer argument converted into a checked value
//! ([`args`](super::args)). Two generators read it: [`__generic_functions!`](crate::__generic_functions)
//! makes the layer's generic functions (`fmi2::api::fmi2DoStep::<M>`, ...), where the conversions
//! happen, and [`__exported_functions!`](crate::__exported_functions) makes the exported
//! `extern "C"` functions of one model, each a one-line call of its generic function.

/// Exports the complete FMI 2.0 and FMI 3.0 C APIs, both interfaces, for one model type (every
/// function of `fmi2Functions.h` and `fmi3Functions.h`; those for what the FMU does not have log
/// why and return an error). Use it once, in the FMU's `cdylib` crate:
/// `sfjrm::export_fmu!(sfjrm::models::plant::FlexibleJointPlant);`
///
/// Each exported function carries `#[allow(unsafe_code)]` (it is `#[unsafe(no_mangle)]` and
/// `unsafe extern "C"`), so the crate that invokes the macro may deny `unsafe_code` itself.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        $crate::__layer_module!(fmi2_api, fmi2, __fmi2_table, $model, {
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                fmi2::TYPES_PLATFORM.as_ptr()
            }

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                fmi2::VERSION.as_ptr()
            }
        });
        $crate::__layer_module!(fmi3_api, fmi3, __fmi3_table, $model, {
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                fmi3::VERSION.as_ptr()
            }
        });
    };
}

/// One layer's C API of one FMU (`fmi2_api` or `fmi3_api`, re-exported), in a module of its own so
/// that its names do not meet the other layer's: the layer's C types in scope, the functions
/// without an instance that `items` writes out, and the exported functions of the layer's `table`.
#[doc(hidden)]
#[macro_export]
macro_rules! __layer_module {
    ($module:ident, $layer:ident, $table:ident, $model:ty, { $($items:item)* }) => {
        #[doc(hidden)]
        pub mod $module {
            #[allow(unused_imports)]
            use super::*;
            #[allow(unused_imports)]
            use ::std::ffi::{c_char, c_int, c_void};
            #[allow(unused_imports)]
            use $crate::fmi::description::ValueRef;
            #[allow(unused_imports)]
            use $crate::fmi::ffi::$layer::{self, *};
            use $crate::fmi::ffi::{Component, FmuState};

            $($items)*

            $crate::$table!(__exported_functions { $layer, $model });
        }
        pub use $module::*;
    };
}

/// The generic functions of one layer, from its table: for each C function with an instance
/// argument `c`, `pub unsafe fn name<M: Model>(C arguments) -> c_int`, which converts `c` into a
/// [`Handle`](crate::fmi::ffi::handle::Handle) that knows the function's standard and name and
/// runs the (safe) adapter on the instance through `Handle::with`, with the table's conversions
/// of the other arguments; the same without the handle for the functions without one (the
/// instantiate functions); and the function that frees an instance.
#[doc(hidden)]
#[macro_export]
macro_rules! __generic_functions {
    ($standard:ident;
        free { $free:ident }
        instance { $($name:ident($c:ident: Component $(, $arg:ident: $ty:ty)*) -> $ret:ty = $call:expr => $adapter:ident($($pass:expr),*);)* }
        other { $($oname:ident($($oarg:ident: $oty:ty),*) -> $oret:ty = $oadapter:ident($($opass:expr),*);)* }
    ) => {
        #[doc = concat!("`", stringify!($free), "`: NULL, foreign and freed pointers are ignored.")]
        ///
        /// # Safety
        /// The instance NULL or one this library made for `M`.
        #[allow(non_snake_case)]
        pub unsafe fn $free<M: $crate::fmi::model::Model>(c: Component) {
            // SAFETY: the handle as this function's contract describes it.
            unsafe { $crate::fmi::ffi::handle::Handle::<M>::from_raw(c, $crate::fmi::state_machine::Standard::$standard, stringify!($free)) }.free()
        }
        $(
            #[doc = concat!("`", stringify!($name), "`.")]
            ///
            /// # Safety
            /// The arguments as the standard describes them: the instance NULL or one this
            /// library made for `M`, each pointer NULL or valid for its length.
            #[allow(non_snake_case, clippy::too_many_arguments, clippy::multiple_unsafe_ops_per_block)]
            pub unsafe fn $name<M: $crate::fmi::model::Model>($c: Component $(, $arg: $ty)*) -> $ret {
                let call = $call;
                // SAFETY: the handle as this function's contract describes it.
                let handle = unsafe { $crate::fmi::ffi::handle::Handle::<M>::from_raw($c, $crate::fmi::state_machine::Standard::$standard, stringify!($name)) };
                handle.with(call, |inst| {
                    // SAFETY: each conversion of the table (`array`, `array_mut`, `text`,
                    // `texts`, `out`, `fmu_state`, `fmu_state_slot`) takes the standard's
                    // contract for its one argument, which this function's contract passes on;
                    // the adapter is safe.
                    #[allow(unused_unsafe)]
                    unsafe { $adapter(inst, call, $($pass),*) }
                })
            }
        )*
        $(
            #[doc = concat!("`", stringify!($oname), "`.")]
            ///
            /// # Safety
            /// The arguments as the standard describes them: each pointer NULL or valid.
            #[allow(non_snake_case, clippy::too_many_arguments, clippy::multiple_unsafe_ops_per_block)]
            pub unsafe fn $oname<M: $crate::fmi::model::Model>($($oarg: $oty),*) -> $oret {
                // SAFETY: as above: each conversion takes the standard's contract for its argument.
                unsafe { $oadapter::<M>($($opass),*) }
            }
        )*
    };
}

/// The exported functions of one layer for one model, from its table: each
/// `#[no_mangle] unsafe extern "C" fn name(C arguments)` calls `ffi::<layer>::api::name::<Model>`.
#[doc(hidden)]
#[macro_export]
macro_rules! __exported_functions {
    ($layer:ident, $model:ty;
        free { $free:ident }
        instance { $($name:ident($c:ident: Component $(, $arg:ident: $ty:ty)*) -> $ret:ty = $call:expr => $adapter:ident($($pass:expr),*);)* }
        other { $($oname:ident($($oarg:ident: $oty:ty),*) -> $oret:ty = $ocall:expr;)* }
    ) => {
        $crate::__exported_functions!(@export $layer, $model; $free(c: Component) -> ());
        $($crate::__exported_functions!(@export $layer, $model; $name($c: Component $(, $arg: $ty)*) -> $ret);)*
        $($crate::__exported_functions!(@export $layer, $model; $oname($($oarg: $oty),*) -> $oret);)*
    };
    (@export $layer:ident, $model:ty; $name:ident($($arg:ident: $ty:ty),*) -> $ret:ty) => {
        /// # Safety
        /// The arguments as the standard describes them.
        #[allow(unsafe_code, clippy::too_many_arguments)]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
            // SAFETY: the master keeps the standard's contract, the generic function's.
            unsafe { $crate::fmi::ffi::$layer::api::$name::<$model>($($arg),*) }
        }
    };
}
