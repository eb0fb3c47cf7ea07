//! The one atomic writer: a temporary name, flushed, renamed.

use std::fs::File;
use std::path::{Path, PathBuf};

use super::*;
use arrow::array::RecordBatch;
use arrow::error::ArrowError;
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

/// Removes `path` if it is there; its absence is no error.
pub fn remove_if_present(path: &Path) -> Result<(), IoError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(IoError::Io { path: path.to_path_buf(), source: e })
        }
        _ => Ok(()),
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
pub(super) fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}
