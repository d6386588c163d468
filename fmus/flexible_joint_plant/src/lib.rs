//! The FlexibleJointPlant FMU: the FMI 2.0 co-simulation C API for the plant model.

sfjrm::export_fmu!(sfjrm::models::plant::FlexibleJointPlant);
