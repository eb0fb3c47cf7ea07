//! Helpers shared by the end-to-end tests of the binary.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use arrow::array::{Array, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow::ipc::reader::FileReader;

/// Runs the `despin` binary with `args` in `dir`.
pub fn despin(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_despin")).args(args).current_dir(dir).output().expect("despin runs")
}

/// A fresh, empty temporary directory for one test, removed when it goes
/// out of scope: at the test's end, and also when the test fails (the
/// guard is dropped as the panic unwinds), so the suite leaves nothing in
/// the temporary folder.
pub struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// See [`TempDir`]: `despin-test-NAME-PID` under the temporary folder.
pub fn temp_dir(name: &str) -> TempDir {
    let dir = std::env::temp_dir().join(format!("despin-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    TempDir(dir)
}

/// The typical satellite's orbit and body.
#[allow(dead_code)] // not every test file uses it
pub const TYPICAL: &str = include_str!("../fixtures/typical_satellite.toml");

/// A table's rows as name -> column, and its metadata.
#[allow(dead_code)]
pub fn read_table(path: &Path) -> (RecordBatch, HashMap<String, String>) {
    let reader = FileReader::try_new(File::open(path).unwrap(), None).unwrap();
    let meta = reader.schema().metadata().clone();
    let batches: Vec<RecordBatch> = reader.map(|b| b.unwrap()).collect();
    let batch = arrow::compute::concat_batches(&batches[0].schema(), &batches).unwrap();
    (batch, meta.into_iter().collect())
}

#[allow(dead_code)]
pub fn strings(b: &RecordBatch, name: &str) -> Vec<String> {
    let a = b.column_by_name(name).unwrap().as_any().downcast_ref::<StringArray>().unwrap();
    (0..a.len()).map(|i| a.value(i).to_string()).collect()
}

#[allow(dead_code)]
pub fn counts(b: &RecordBatch, name: &str) -> Vec<u64> {
    b.column_by_name(name).unwrap().as_any().downcast_ref::<UInt64Array>().unwrap().values().to_vec()
}

#[allow(dead_code)]
pub fn reals(b: &RecordBatch, name: &str) -> Vec<Option<f64>> {
    let a = b.column_by_name(name).unwrap().as_any().downcast_ref::<Float64Array>().unwrap();
    (0..a.len()).map(|i| (!a.is_null(i)).then(|| a.value(i))).collect()
}
