//! [`export_fmu!`](crate::export_fmu): the complete FMI 2.0 and FMI 3.0 C APIs (Co-Simulation and
//! Model Exchange) of one model type, the two layers' exports side by side
//! ([`fmi2`](super::fmi2), [`fmi3`](super::fmi3)). One binary serves both archives: the names of
//! the two standards' functions do not overlap.

/// Exports the complete FMI 2.0 and FMI 3.0 C APIs, both interfaces, for one model type (every
/// function of `fmi3Functions.h`; those for what the FMU does not have log why and return
/// `fmi3Error`). Use it once, in the
/// FMU's `cdylib` crate: `sfjrm::export_fmu!(sfjrm::models::plant::FlexibleJointPlant);`
///
/// Each exported function carries `#[allow(unsafe_code)]` (it is `#[unsafe(no_mangle)]` and
/// `unsafe extern "C"`), so the crate that invokes the macro may deny `unsafe_code` itself.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        $crate::__fmi2_exports!($model);
        $crate::__fmi3_exports!($model);
    };
}

/// The exported functions of one layer (`fmi2` or `fmi3`, its [`Standard`] variant): for each
/// `name(arguments) -> type = adapter::<more generics>(arguments of the adapter);` an
/// `unsafe extern "C" fn name` that refuses an instance of the other standard, then calls
/// `ffi::<layer>::calls::adapter::<Model, more generics>(...)`.
///
/// [`Standard`]: crate::fmi::state_machine::Standard
#[doc(hidden)]
#[macro_export]
macro_rules! __layer_functions {
    ($layer:ident, $standard:ident, $model:ty; $(
        $name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty
            = $adapter:ident $(::<$($generic:ty),+>)? ($($pass:expr),* $(,)?);
    )*) => {$(
        /// # Safety
        /// Pointers as the standard of the function's name describes; the runtime checks them
        /// where it can.
        #[allow(unsafe_code)]
        #[allow(clippy::too_many_arguments)]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
            $crate::__refuse_other_standard!($model, $standard, $name, $ret; $($arg)*);
            // SAFETY: the master keeps the standard's contract for these arguments, which is the
            // adapter's contract.
            unsafe { $crate::fmi::ffi::$layer::calls::$adapter::<$model $($(, $generic)+)?>($($pass),*) }
        }
    )*};
}

/// Returns the exported function's refusal when its first argument is an instance of the other
/// standard ([`refuses_standard`]); functions without an instance (the instantiate functions)
/// pass.
///
/// [`refuses_standard`]: crate::fmi::ffi::refuses_standard
#[doc(hidden)]
#[macro_export]
macro_rules! __refuse_other_standard {
    ($model:ty, $standard:ident, $name:ident, $ret:ty; $first:ident $($rest:ident)*) => {
        if let Some(c) = $crate::fmi::ffi::FirstArgument::instance($first) {
            // SAFETY: `c` is the handle the master passes, as the adapter's contract says.
            let refused = unsafe {
                $crate::fmi::ffi::refuses_standard::<$model>(
                    c,
                    $crate::fmi::state_machine::Standard::$standard,
                    stringify!($name),
                )
            };
            if refused {
                return <$ret as $crate::fmi::ffi::Refused>::refused();
            }
        }
    };
}
