//! The SmcHgoController FMU: the FMI 2.0 co-simulation C API for the controller model.

#![deny(unsafe_code)]

sfjrm::export_fmu!(sfjrm::models::controller::SmcHgoController);
