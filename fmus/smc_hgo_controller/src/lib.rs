//! The SmcHgoController FMU: the FMI 2.0 and FMI 3.0 C APIs for the controller model.

#![deny(unsafe_code)]

sfjrm::export_fmu!(sfjrm::models::controller::SmcHgoController);
