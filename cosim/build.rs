//! Compiles the variadic fmi2CallbackLogger shim: stable Rust cannot define a C variadic function.
fn main() {
    println!("cargo:rerun-if-changed=src/fmu/logger.c");
    cc::Build::new().file("src/fmu/logger.c").warnings(true).compile("harness_fmi2_logger");
}
