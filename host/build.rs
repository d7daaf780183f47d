//! Compiles the FMI 2.0 logger trampoline (src/fmu/logger.c): fmi2CallbackLogger is variadic,
//! which stable Rust cannot define, so a few lines of C format the message with vsnprintf and
//! hand the finished string to Rust.

fn main() {
    println!("cargo:rerun-if-changed=src/fmu/logger.c");
    cc::Build::new()
        .file("src/fmu/logger.c")
        .warnings(true)
        .compile("marths_fmi2_logger");
}
