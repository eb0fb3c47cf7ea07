//! Table files: the trajectory table, schema metadata, Arrow IPC and
//! Parquet files ([`TableFormat`]), atomic writes.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow::array::{ArrayRef, Float32Array, Float64Array, RecordBatch, UInt64Array};
use arrow::datatypes::{DataType, Field, Schema};
use arrow::error::ArrowError;
use arrow::ipc::writer::FileWriter;
use engine::observables::Observables;
use engine::stats::{OrbitStats, PerOrbitSeries, Summary};
use thiserror::Error;

/// Why a file could not be written.
#[derive(Debug, Error)]
pub enum IoError {
    /// The file system refused.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Arrow refused.
    #[error("{path}: {source}")]
    Arrow {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: ArrowError,
    },
    /// The Parquet writer refused.
    #[error("{path}: {source}")]
    Parquet {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: parquet::errors::ParquetError,
    },
}

/// The file formats despin writes a table in: `arrow` (Arrow IPC, the
/// default), `parquet`, or `both`. The same columns either way, and the
/// same provenance: the schema metadata of an Arrow file is, in a Parquet
/// file, its key-value metadata (plus the Arrow schema that Parquet
/// readers of Arrow use to restore the exact types).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TableFormat {
    /// `NAME.arrow` only.
    #[default]
    Arrow,
    /// `NAME.parquet` only.
    Parquet,
    /// Both.
    Both,
}

impl TableFormat {
    /// The extensions of the files written, in order.
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            TableFormat::Arrow => &["arrow"],
            TableFormat::Parquet => &["parquet"],
            TableFormat::Both => &["arrow", "parquet"],
        }
    }
}

impl std::str::FromStr for TableFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "arrow" => Ok(TableFormat::Arrow),
            "parquet" => Ok(TableFormat::Parquet),
            "both" => Ok(TableFormat::Both),
            other => Err(format!("unknown table format '{other}': expected arrow, parquet or both")),
        }
    }
}

impl std::fmt::Display for TableFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TableFormat::Arrow => "arrow",
            TableFormat::Parquet => "parquet",
            TableFormat::Both => "both",
        })
    }
}

/// What makes a file citable: the version that wrote it, the scenario text
/// and the seed (README), plus any further `despin.*` entries.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// `despin.version`.
    pub version: String,
    /// `despin.scenario`: the scenario's full text.
    pub scenario: String,
    /// `despin.seed`.
    pub seed: u64,
    /// Further entries, keys without the `despin.` prefix.
    pub extra: Vec<(String, String)>,
}

impl Provenance {
    /// The schema metadata entries.
    pub fn metadata(&self) -> HashMap<String, String> {
        let mut m = HashMap::new();
        m.insert("despin.version".into(), self.version.clone());
        m.insert("despin.scenario".into(), self.scenario.clone());
        m.insert("despin.seed".into(), self.seed.to_string());
        for (k, v) in &self.extra {
            m.insert(format!("despin.{k}"), v.clone());
        }
        m
    }
}

/// The columns of `trajectory.arrow`, in order.
pub const TRAJECTORY_COLUMNS: [&str; 9] = [
    "t_days",
    "omega_ratio",
    "rho_deg",
    "sigma_deg",
    "theta_deg",
    "delta_deg",
    "delta_m_deg",
    "kinetic_energy_j",
    "angular_momentum_nms",
];

/// The trajectory of one run as a record batch (README's columns, plus
/// the two diagnostics); `delta_m_deg` is null when there is no moment.
pub fn trajectory_batch(samples: &[Observables], provenance: &Provenance) -> Result<RecordBatch, ArrowError> {
    let col = |f: fn(&Observables) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(samples.iter().map(f)))
    };
    let columns: Vec<ArrayRef> = vec![
        col(|o| o.t_days),
        col(|o| o.omega_ratio),
        col(|o| o.rho_deg),
        col(|o| o.sigma_deg),
        col(|o| o.theta_deg),
        col(|o| o.delta_deg),
        Arc::new(Float64Array::from_iter(samples.iter().map(|o| o.delta_m_deg))),
        col(|o| o.kinetic_energy_j),
        col(|o| o.angular_momentum_nms),
    ];
    let fields: Vec<Field> =
        TRAJECTORY_COLUMNS.iter().map(|n| Field::new(*n, DataType::Float64, *n == "delta_m_deg")).collect();
    let schema = Schema::new(fields).with_metadata(provenance.metadata());
    RecordBatch::try_new(Arc::new(schema), columns)
}

/// A named accessor: a column's name suffix and how to read it.
type Named<T, V> = (&'static str, fn(&T) -> V);

/// The per-orbit statistics of one run as a record batch: `orbit`,
/// `t_mid_days`, and `mean`/`min`/`max` of each observable
/// (`omega_ratio_mean`, ..., `delta_m_deg_max`; NaN when there is no moment).
pub fn per_orbit_batch(series: &PerOrbitSeries, provenance: &Provenance) -> Result<RecordBatch, ArrowError> {
    let n = series.orbits.len();
    let mut fields = vec![
        Field::new("orbit", DataType::UInt64, false),
        Field::new("t_mid_days", DataType::Float64, false),
    ];
    let mut columns: Vec<ArrayRef> = vec![
        Arc::new(UInt64Array::from_iter_values(0..n as u64)),
        Arc::new(Float64Array::from_iter_values((0..n).map(|i| series.mid_time_days(i)))),
    ];
    let pick: [Named<OrbitStats, Summary>; 5] = [
        ("omega_ratio", |o| o.omega_ratio),
        ("rho_deg", |o| o.rho_deg),
        ("theta_deg", |o| o.theta_deg),
        ("delta_deg", |o| o.delta_deg),
        ("delta_m_deg", |o| o.delta_m_deg),
    ];
    for (name, get) in pick {
        let stat: [Named<Summary, f32>; 3] = [("mean", |s| s.mean), ("min", |s| s.min), ("max", |s| s.max)];
        for (which, value) in stat {
            fields.push(Field::new(format!("{name}_{which}"), DataType::Float32, false));
            columns
                .push(Arc::new(Float32Array::from_iter_values(series.orbits.iter().map(|o| value(&get(o))))));
        }
    }
    let schema = Schema::new(fields).with_metadata(provenance.metadata());
    RecordBatch::try_new(Arc::new(schema), columns)
}

/// Reads a per-orbit file written by [`per_orbit_batch`] back into a
/// series (the period from the orbits' middle times).
pub fn read_per_orbit(path: &Path) -> Result<PerOrbitSeries, String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let reader = arrow::ipc::reader::FileReader::try_new(File::open(path).map_err(|e| err(&e))?, None)
        .map_err(|e| err(&e))?;
    let mut series = PerOrbitSeries::default();
    for batch in reader {
        let b = batch.map_err(|e| err(&e))?;
        let f32s = |name: &str| -> Result<Float32Array, String> {
            b.column_by_name(name)
                .and_then(|c| c.as_any().downcast_ref::<Float32Array>().cloned())
                .ok_or_else(|| err(&format!("no Float32 column {name}")))
        };
        if series.period_s == 0.0 {
            let t = b
                .column_by_name("t_mid_days")
                .and_then(|c| c.as_any().downcast_ref::<Float64Array>().cloned())
                .ok_or_else(|| err(&"no Float64 column t_mid_days"))?;
            if !t.is_empty() {
                series.period_s = 2.0 * t.value(0) * engine::constants::SECONDS_PER_DAY;
            }
        }
        let mut cols = Vec::new();
        for name in ["omega_ratio", "rho_deg", "theta_deg", "delta_deg", "delta_m_deg"] {
            cols.push([
                f32s(&format!("{name}_mean"))?,
                f32s(&format!("{name}_min"))?,
                f32s(&format!("{name}_max"))?,
            ]);
        }
        for i in 0..b.num_rows() {
            let s = |k: usize| Summary {
                mean: cols[k][0].value(i),
                min: cols[k][1].value(i),
                max: cols[k][2].value(i),
            };
            series.orbits.push(OrbitStats {
                omega_ratio: s(0),
                rho_deg: s(1),
                theta_deg: s(2),
                delta_deg: s(3),
                delta_m_deg: s(4),
            });
        }
    }
    Ok(series)
}

/// A column of a small result table.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// Utf8, not null.
    Text(&'static str, Vec<String>),
    /// UInt64, not null.
    Count(&'static str, Vec<u64>),
    /// Float64, nullable.
    Real(&'static str, Vec<Option<f64>>),
    /// Float64, nullable, under a name made at run time (a factor's key).
    Named(String, Vec<Option<f64>>),
}

/// A result table (regimes, deceleration, ...) as one record batch with the
/// provenance metadata.
pub fn table_batch(columns: Vec<Column>, provenance: &Provenance) -> Result<RecordBatch, ArrowError> {
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    for c in columns {
        match c {
            Column::Text(n, v) => {
                fields.push(Field::new(n, DataType::Utf8, false));
                arrays.push(Arc::new(arrow::array::StringArray::from_iter_values(v)));
            }
            Column::Count(n, v) => {
                fields.push(Field::new(n, DataType::UInt64, false));
                arrays.push(Arc::new(UInt64Array::from(v)));
            }
            Column::Real(n, v) => {
                fields.push(Field::new(n, DataType::Float64, true));
                arrays.push(Arc::new(Float64Array::from(v)));
            }
            Column::Named(n, v) => {
                fields.push(Field::new(n, DataType::Float64, true));
                arrays.push(Arc::new(Float64Array::from(v)));
            }
        }
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields).with_metadata(provenance.metadata())), arrays)
}

/// One row of `sensitivity.arrow`.
#[derive(Clone, Debug, PartialEq)]
pub struct SensitivityRow {
    /// The output (e.g. `final_omega_mean`, or a regime indicator).
    pub output: String,
    /// The factor.
    pub factor: String,
    /// The indices and their intervals.
    pub index: crate::sensitivity::SobolIndex,
    /// The first-order index from given data and its interval
    /// ([`crate::sensitivity::first_order_given_data`]).
    pub given: (f64, f64, f64),
    /// Base points used.
    pub n: u64,
}

/// `sensitivity.arrow`: `output`, `factor`, `s1`, `s1_low`, `s1_high`, `st`,
/// `st_low`, `st_high`, `n`, then `s1_given`, `s1_given_low`,
/// `s1_given_high`.
pub fn sensitivity_batch(
    rows: &[SensitivityRow],
    provenance: &Provenance,
) -> Result<RecordBatch, ArrowError> {
    let f = |g: fn(&SensitivityRow) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(rows.iter().map(g)))
    };
    let columns: Vec<ArrayRef> = vec![
        Arc::new(arrow::array::StringArray::from_iter_values(rows.iter().map(|r| r.output.as_str()))),
        Arc::new(arrow::array::StringArray::from_iter_values(rows.iter().map(|r| r.factor.as_str()))),
        f(|r| r.index.s1),
        f(|r| r.index.s1_low),
        f(|r| r.index.s1_high),
        f(|r| r.index.st),
        f(|r| r.index.st_low),
        f(|r| r.index.st_high),
        Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.n))),
        f(|r| r.given.0),
        f(|r| r.given.1),
        f(|r| r.given.2),
    ];
    let mut fields =
        vec![Field::new("output", DataType::Utf8, false), Field::new("factor", DataType::Utf8, false)];
    for name in ["s1", "s1_low", "s1_high", "st", "st_low", "st_high"] {
        fields.push(Field::new(name, DataType::Float64, false));
    }
    fields.push(Field::new("n", DataType::UInt64, false));
    for name in ["s1_given", "s1_given_low", "s1_given_high"] {
        fields.push(Field::new(name, DataType::Float64, false));
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields).with_metadata(provenance.metadata())), columns)
}

/// `batches` (all of one schema) as the bytes of an Arrow IPC file. No
/// batch is an error (a file needs a schema).
pub fn arrow_file_bytes(batches: &[RecordBatch]) -> Result<Vec<u8>, ArrowError> {
    let schema = batches
        .first()
        .map(|b| b.schema())
        .ok_or_else(|| ArrowError::InvalidArgumentError("no record batch to write".into()))?;
    let mut writer = FileWriter::try_new(Vec::new(), &schema)?;
    for b in batches {
        writer.write(b)?;
    }
    writer.finish()?;
    writer.into_inner()
}

/// `batches` (all of one schema) as the bytes of a Parquet file: Snappy
/// pages, the schema metadata as key-value metadata (sorted by key, so the
/// bytes are a function of the table), and the Arrow schema. No batch is
/// an error, as for [`arrow_file_bytes`].
pub fn parquet_file_bytes(batches: &[RecordBatch]) -> Result<Vec<u8>, parquet::errors::ParquetError> {
    use parquet::arrow::ArrowWriter;
    use parquet::basic::Compression;
    use parquet::file::metadata::KeyValue;
    use parquet::file::properties::WriterProperties;
    let schema = batches
        .first()
        .map(|b| b.schema())
        .ok_or_else(|| parquet::errors::ParquetError::General("no record batch to write".into()))?;
    let mut entries: Vec<(&String, &String)> = schema.metadata().iter().collect();
    entries.sort();
    let key_values = entries.into_iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
    let properties = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_key_value_metadata(Some(key_values))
        .build();
    let mut bytes = Vec::new();
    let mut writer = ArrowWriter::try_new(&mut bytes, schema, Some(properties))?;
    for b in batches {
        writer.write(b)?;
    }
    writer.close()?;
    Ok(bytes)
}

/// Writes the table `batches` (all of one schema) at `path` (its `.arrow`
/// name) in `format`: `path`, and/or `path` with the extension `.parquet`,
/// each atomically ([`write_file`]). The file of the format not asked for
/// is removed, so that a directory never holds two versions of a table
/// that disagree. Returns the files written.
pub fn write_table(
    path: &Path,
    batches: &[RecordBatch],
    format: TableFormat,
) -> Result<Vec<PathBuf>, IoError> {
    for (ext, file) in TableFormat::Both.extensions().iter().zip(table_files(path)) {
        if !format.extensions().contains(ext) {
            remove_if_present(&file)?;
        }
    }
    write_table_files(path, batches, format)
}

/// Removes `path` if it is there; its absence is no error.
pub fn remove_if_present(path: &Path) -> Result<(), IoError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(IoError::Io { path: path.to_path_buf(), source: e })
        }
        _ => Ok(()),
    }
}

/// The files a table named `path` (its `.arrow` name) may be held in, in
/// every format: `NAME.arrow`, `NAME.parquet`.
pub fn table_files(path: &Path) -> Vec<PathBuf> {
    TableFormat::Both.extensions().iter().map(|ext| path.with_extension(ext)).collect()
}

/// Writes the table `batches` at `path` in `format` as [`write_table`]
/// does, but leaves any other file alone (for a file the user named).
pub fn write_table_files(
    path: &Path,
    batches: &[RecordBatch],
    format: TableFormat,
) -> Result<Vec<PathBuf>, IoError> {
    let mut written = Vec::new();
    for ext in format.extensions() {
        let file = path.with_extension(ext);
        let bytes = if *ext == "arrow" {
            arrow_file_bytes(batches).map_err(|source| IoError::Arrow { path: file.clone(), source })?
        } else {
            parquet_file_bytes(batches).map_err(|source| IoError::Parquet { path: file.clone(), source })?
        };
        write_file(&file, &bytes, false)?;
        written.push(file);
    }
    Ok(written)
}

/// Reads a table file back: Parquet if its name ends in `.parquet`, else
/// Arrow IPC. Returns its schema (with the provenance as its metadata)
/// and its batches; an error names the file.
pub fn read_table(path: &Path) -> Result<(arrow::datatypes::SchemaRef, Vec<RecordBatch>), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = File::open(path).map_err(|e| fail(&e))?;
    if path.extension().is_some_and(|e| e == "parquet") {
        let builder = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
            .map_err(|e| fail(&e))?;
        let schema = builder.schema().clone();
        let batches = builder.build().map_err(|e| fail(&e))?.collect::<Result<Vec<_>, _>>();
        Ok((schema, batches.map_err(|e| fail(&e))?))
    } else {
        let reader = arrow::ipc::reader::FileReader::try_new(file, None).map_err(|e| fail(&e))?;
        let schema = reader.schema();
        Ok((schema, reader.collect::<Result<Vec<_>, _>>().map_err(|e| fail(&e))?))
    }
}

/// Writes `batches` (all of one schema) as an Arrow IPC file at `path`,
/// atomically ([`write_file`]).
pub fn write_arrow_file(path: &Path, batches: &[RecordBatch]) -> Result<(), IoError> {
    let bytes =
        arrow_file_bytes(batches).map_err(|source| IoError::Arrow { path: path.to_path_buf(), source })?;
    write_file(path, &bytes, false)
}

/// The one atomic writer of despin: writes `bytes` to a temporary file in
/// the same directory, flushes it to disk, makes it executable if asked
/// (job scripts), and renames it into place; so a file at `path` is always
/// complete, and a failure (a full disk, say) leaves what was there before
/// and no temporary behind.
pub fn write_file(path: &Path, bytes: &[u8], executable: bool) -> Result<(), IoError> {
    use std::io::Write;
    let tmp = temporary_path(path);
    let io_err = |source| IoError::Io { path: path.to_path_buf(), source };
    let result = (|| {
        let mut file = File::create(&tmp).map_err(io_err)?;
        file.write_all(bytes).map_err(io_err)?;
        if executable {
            use std::os::unix::fs::PermissionsExt;
            file.set_permissions(std::fs::Permissions::from_mode(0o755)).map_err(io_err)?;
        }
        file.sync_all().map_err(io_err)?;
        std::fs::rename(&tmp, path).map_err(io_err)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// `DIR/.NAME.tmp-PID`: hidden, in the same directory (so the rename is atomic).
fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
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
