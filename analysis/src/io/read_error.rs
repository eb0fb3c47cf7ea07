//! Why a file could not be read as what it should be.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// What kind of problem a [`ReadError`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReadErrorKind {
    /// The file could not be opened or read (missing, no permission).
    Unreadable,
    /// Not a table file of the kind expected, or a damaged one (truncated,
    /// malformed bytes): a campaign's runs.arrow of this kind is written
    /// again from its chunks by a resume.
    Damaged,
    /// A file of another runs format, written by another despin.
    OtherFormat,
    /// A readable table whose contents are not what despin writes: a column
    /// or metadata key missing or mistyped, or an impossible value.
    Contents,
}

/// A file that could not be read: which, what kind of problem, and what
/// exactly (shown as `PATH: DETAIL`).
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error("{}: {detail}", path.display())]
pub struct ReadError {
    /// The file.
    pub path: PathBuf,
    /// The kind of problem.
    pub kind: ReadErrorKind,
    /// What exactly.
    pub detail: String,
}

impl ReadError {
    /// A problem of `kind` with `path`.
    pub fn new(path: &Path, kind: ReadErrorKind, detail: impl std::fmt::Display) -> ReadError {
        ReadError { path: path.to_path_buf(), kind, detail: detail.to_string() }
    }

    /// The file could not be opened or read.
    pub fn unreadable(path: &Path, e: impl std::fmt::Display) -> ReadError {
        ReadError::new(path, ReadErrorKind::Unreadable, e)
    }

    /// Not a table of the kind expected, or damaged.
    pub fn damaged(path: &Path, e: impl std::fmt::Display) -> ReadError {
        ReadError::new(path, ReadErrorKind::Damaged, e)
    }

    /// Contents that are not what despin writes.
    pub fn contents(path: &Path, e: impl std::fmt::Display) -> ReadError {
        ReadError::new(path, ReadErrorKind::Contents, e)
    }
}
