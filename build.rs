//! Nothing to build: this script exists so that `[build-dependencies]` can
//! give syn the features the Python package's pyo3 macros turn on, and
//! every build shares one compiled syn (see Cargo.toml).
fn main() {
    println!("cargo::rerun-if-changed=build.rs");
}
