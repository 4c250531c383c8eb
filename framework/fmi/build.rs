//! Compiles the FMI 2.0 logger (`src/logger2.c`): the standard's logger is a C
//! variadic function, which stable Rust cannot define.

fn main() {
    println!("cargo:rerun-if-changed=src/logger2.c");
    cc::Build::new()
        .file("src/logger2.c")
        .warnings(true)
        .compile("shipland_fmi_logger2");
}
