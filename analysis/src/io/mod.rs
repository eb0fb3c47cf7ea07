//! Table files: the trajectory table, schema metadata, Arrow IPC and
//! Parquet files ([`TableFormat`]), atomic writes.

mod atomic;
mod formats;
mod provenance;
mod read_error;
mod tables;
mod trajectory;

pub use atomic::*;
pub use formats::*;
pub use provenance::*;
pub use read_error::{ReadError, ReadErrorKind};
pub use tables::*;
pub use trajectory::*;

thread_local! {
    static GUARDED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `read`, a reader of a file that may be malformed, turning a panic
/// inside it (the Arrow reader panics on some damaged buffers) into None:
/// a file that cannot be read, not a defect of despin. While it runs,
/// [`reading_untrusted`] is true on this thread, so that a panic hook can
/// stay quiet about such panics.
pub fn guarded<T>(read: impl FnOnce() -> T) -> Option<T> {
    let before = GUARDED.with(|g| g.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(read));
    GUARDED.with(|g| g.set(before));
    result.ok()
}

/// Whether this thread is inside [`guarded`].
pub fn reading_untrusted() -> bool {
    GUARDED.with(|g| g.get())
}

#[cfg(test)]
mod tests {
    use std::fs::File;
    use std::path::Path;

    use arrow::array::{Float64Array, RecordBatch};
    use engine::observables::Observables;

    use super::*;
    use arrow::array::Array;
    use arrow::ipc::reader::FileReader;

    fn sample(t: f64, delta_m: Option<f64>) -> Observables {
        Observables {
            t_days: t,
            omega_ratio: 33.4 - t,
            rho_deg: 10.0,
            sigma_deg: 20.0,
            theta_deg: 90.0,
            delta_deg: 45.0,
            delta_m_deg: delta_m,
            kinetic_energy_j: 1.0,
            angular_momentum_nms: 2.0,
            shadow: None,
        }
    }

    #[test]
    fn trajectory_round_trips_with_metadata_and_nulls() {
        let dir = std::env::temp_dir().join(format!("despin-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trajectory.arrow");
        let prov =
            Provenance { version: "0.1.0".into(), scenario: "name = \"x\"".into(), seed: 7, extra: vec![] };
        let batch = trajectory_batch(&[sample(0.0, Some(90.0)), sample(1.0, None)], &prov).unwrap();
        write_arrow_file(&path, &[batch]).unwrap();
        let reader = FileReader::try_new(File::open(&path).unwrap(), None).unwrap();
        let schema = reader.schema();
        assert_eq!(schema.metadata()["despin.seed"], "7");
        assert_eq!(schema.metadata()["despin.scenario"], "name = \"x\"");
        let names: Vec<_> = schema.fields().iter().map(|f| f.name().clone()).collect();
        assert_eq!(names, TRAJECTORY_COLUMNS);
        let batches: Vec<_> = reader.map(|b| b.unwrap()).collect();
        let dm = batches[0].column(6).as_any().downcast_ref::<Float64Array>().unwrap();
        assert_eq!((dm.value(0), dm.is_null(1)), (90.0, true));
        let w = batches[0].column(1).as_any().downcast_ref::<Float64Array>().unwrap();
        assert_eq!(w.value(1), 32.4);
        // No temporary file is left behind.
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left.len(), 1, "{left:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unwritable_path_is_an_error_naming_it_and_leaves_nothing() {
        let prov = Provenance { version: "0".into(), scenario: String::new(), seed: 0, extra: vec![] };
        let batch = trajectory_batch(&[sample(0.0, None)], &prov).unwrap();
        let path = Path::new("/nonexistent-despin-dir/trajectory.arrow");
        let err = write_arrow_file(path, &[batch]).unwrap_err().to_string();
        assert!(err.contains("/nonexistent-despin-dir/trajectory.arrow"), "{err}");
    }

    #[test]
    fn no_batch_to_write_is_an_error_not_a_panic() {
        let path = std::env::temp_dir().join(format!("despin-empty-{}.arrow", std::process::id()));
        let err = write_arrow_file(&path, &[]).unwrap_err().to_string();
        assert!(err.contains("no record batch to write") && err.contains("despin-empty-"), "{err}");
        assert!(!path.exists(), "nothing is written");
    }

    #[test]
    fn a_table_as_parquet_has_the_same_columns_values_and_provenance() {
        use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
        let dir = std::env::temp_dir().join(format!("despin-parquet-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let prov = Provenance {
            version: "0.5.0".into(),
            scenario: "name = \"x\"".into(),
            seed: 42,
            extra: vec![("name".into(), "x".into())],
        };
        let batch = trajectory_batch(&[sample(0.0, Some(90.0)), sample(1.0, None)], &prov).unwrap();
        let path = dir.join("trajectory.arrow");
        let written = write_table(&path, std::slice::from_ref(&batch), TableFormat::Both).unwrap();
        assert_eq!(written, [path.clone(), dir.join("trajectory.parquet")]);
        let file = File::open(dir.join("trajectory.parquet")).unwrap();
        let builder = ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
        // The provenance as plain key-value metadata, for readers that know
        // nothing of Arrow (DuckDB's parquet_kv_metadata, say), sorted.
        let kv = builder.metadata().file_metadata().key_value_metadata().unwrap().clone();
        let keys: Vec<&str> = kv.iter().map(|e| e.key.as_str()).collect();
        assert_eq!(keys, ["despin.name", "despin.scenario", "despin.seed", "despin.version", "ARROW:schema"]);
        assert_eq!(kv[2].value.as_deref(), Some("42"));
        // And the schema with its metadata, as in the Arrow file.
        assert_eq!(builder.schema().as_ref(), batch.schema().as_ref());
        let back: Vec<RecordBatch> = builder.build().unwrap().map(|b| b.unwrap()).collect();
        assert_eq!(back.len(), 1);
        assert_eq!(back[0].columns(), batch.columns());
        // Asking for Arrow alone removes the Parquet file (no stale twin).
        let written = write_table(&path, &[batch], TableFormat::Arrow).unwrap();
        assert_eq!(written, std::slice::from_ref(&path));
        assert!(!dir.join("trajectory.parquet").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn table_formats_parse_and_a_wrong_one_is_named() {
        assert_eq!("both".parse::<TableFormat>().unwrap().extensions(), ["arrow", "parquet"]);
        assert_eq!("parquet".parse::<TableFormat>().unwrap().to_string(), "parquet");
        let err = "csv".parse::<TableFormat>().unwrap_err();
        assert_eq!(err, "unknown table format 'csv': expected arrow, parquet or both");
    }
}
