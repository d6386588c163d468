//! The FlexibleJointPlant FMU: the FMI 2.0 co-simulation C API for the plant model.

#![deny(unsafe_code)]

sfjrm::export_fmu!(sfjrm::models::plant::FlexibleJointPlant);
