//! The EncoderSensor FMU: the FMI 2.0 co-simulation and model-exchange C API for the encoder model.

#![deny(unsafe_code)]

sfjrm::export_fmu!(sfjrm::models::sensor::EncoderSensor);
