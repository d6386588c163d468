//! A co-simulation master for FMI 2.0 and FMI 3.0 Co-Simulation archives of any vendor, and the
//! closed loop of the flexible-joint robot on it.
//!
//! - [`Archive`]: an `.fmu` unpacked, its model description read and its platform's binary loaded.
//! - [`Unit`]: one instance of an archive, with its variables set and read by name (FMI 2.0 or 3.0,
//!   as the description says).
//! - [`Case`] and [`cosimulate`]: the loop plant -> (sensor ->) controller -> plant, call for call the
//!   one of the Python package's fmpy master (`sfjrm_cosim.masters.cosim.run_units`), so that both give the
//!   same numbers bit for bit.
//!
//! The `unsafe` code is where C meets Rust: the loaded functions (`api.rs`) and their calls
//! (`fmi2.rs`, `fmi3.rs`), the logger callbacks (`log.rs`) and the loading of a binary (`archive.rs`).

mod api;
mod archive;
mod case;
mod cosim;
mod description;
mod error;
mod fmi2;
mod fmi3;
mod log;
mod reference;
mod unit;

pub use archive::{Archive, platform_folder};
pub use case::{Case, Start, Steps};
pub use cosim::{COLUMNS, Loop, Trace, complete, cosimulate};
pub use description::{Description, Standard, VarType, Variable};
pub use error::Error;
pub use log::{Log, Record};
pub use reference::RestToRest;
pub use unit::Unit;
