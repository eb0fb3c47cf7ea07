//! Arrow IPC and Parquet: a table's bytes in either, written and read.

use std::fs::File;
use std::path::{Path, PathBuf};

use super::*;
use arrow::array::RecordBatch;
use arrow::error::ArrowError;
use arrow::ipc::writer::FileWriter;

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
pub fn read_table(path: &Path) -> Result<(arrow::datatypes::SchemaRef, Vec<RecordBatch>), ReadError> {
    let fail = |e: &dyn std::fmt::Display| ReadError::damaged(path, e);
    let file = File::open(path).map_err(|e| ReadError::unreadable(path, e))?;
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
