//! The EncoderSensor FMU: the FMI 2.0 and FMI 3.0 C APIs (co-simulation and model exchange) for the encoder model.

#![deny(unsafe_code)]

sfjrm::export_fmu!(sfjrm::models::sensor::EncoderSensor);
