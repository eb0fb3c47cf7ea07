//! Helpers shared by the end-to-end tests of the binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `despin` binary with `args` in `dir`.
pub fn despin(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_despin")).args(args).current_dir(dir).output().expect("despin runs")
}

/// A fresh, empty temporary directory for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("despin-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The typical satellite's orbit and body.
#[allow(dead_code)] // not every test file uses it
pub const TYPICAL: &str = include_str!("../fixtures/typical_satellite.toml");
