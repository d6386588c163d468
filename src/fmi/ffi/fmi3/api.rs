//! The FMI 3.0 C API generic over the model, as [`fmi2::api`](crate::fmi::ffi::fmi2::api) is for
//! FMI 2.0: one function per C function of the layer's table (every function of
//! `fmi3Functions.h`), each converting its C arguments once and calling its safe adapter
//! ([`calls`](super::calls)).

use std::ffi::{c_char, c_int, c_void};

use super::calls::*;
use super::{Boolean3, LogMessage3};
use crate::fmi::description::ValueRef;
use crate::fmi::ffi::args::{array, array_mut, out, text, texts, unread};
use crate::fmi::ffi::fmu_state_box::{fmu_state, fmu_state_slot};
use crate::fmi::ffi::logger::fmi3_logger;
use crate::fmi::ffi::{Component, FmuState};
use crate::fmi::state_machine::{Call, Interface, Unsupported};

crate::__fmi3_table!(__generic_functions { Fmi3 });
