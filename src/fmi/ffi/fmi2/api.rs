//! The FMI 2.0 C API generic over the model: `fmi2DoStep::<M>(c, ...)` and the rest, one
//! function per C function of the layer's table, each converting its C arguments into checked
//! values once and calling its safe adapter ([`calls`](super::calls)). An FMU's exported
//! functions call these; so do the fuzz targets, for any model.

use std::ffi::{c_char, c_int};

use super::calls::*;
use super::{Boolean, CallbackFunctions, EventInfo};
use crate::fmi::description::ValueRef;
use crate::fmi::ffi::args::{array, array_mut, out, text, texts, unread};
use crate::fmi::ffi::fmu_state_box::{fmu_state, fmu_state_slot};
use crate::fmi::ffi::logger::fmi2_logger;
use crate::fmi::ffi::{Component, FmuState};
use crate::fmi::state_machine::Call;

crate::__fmi2_table!(__generic_functions { Fmi2 });
