//! The FMI 2.0 logger is a C variadic function, which stable Rust cannot define: a few lines of C
//! format the message (vsnprintf) and hand the text to Rust (`log::sfjrm_master_record`).
fn main() {
    println!("cargo:rerun-if-changed=src/fmi2_logger.c");
    cc::Build::new()
        .file("src/fmi2_logger.c")
        .warnings(true)
        .compile("sfjrm_master_fmi2_logger");
}
