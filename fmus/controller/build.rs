//! The in-process closed-loop test and example link the structure and plant crates beside this
//! one; each FMU crate exports the same fmi2* C symbols (`marths_fmi2::export_fmu!`), which the
//! test never calls. Let the linker keep the first definition for those binaries only; the FMU
//! library itself (cdylib) is linked without this flag.
fn main() {
    println!("cargo:rustc-link-arg-tests=-Wl,--allow-multiple-definition");
    println!("cargo:rustc-link-arg-examples=-Wl,--allow-multiple-definition");
}
