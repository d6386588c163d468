//! The FlexibleJointPlant FMU: the FMI 2.0 and FMI 3.0 C APIs for the plant model.

#![deny(unsafe_code)]

sfjrm::export_fmu!(sfjrm::models::plant::FlexibleJointPlant);
