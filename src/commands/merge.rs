//! `despin merge`: finished shards into one campaign.

use crate::Failure;
use crate::campaign::merge::merge;
use crate::notes::Notes;
use analysis::io::TableFormat;
use std::path::{Path, PathBuf};

/// `despin merge -o DIR SHARD_DIR...`, writing the tables in `format`.
/// None: the format the shards remember.
pub fn merge_command(out: &Path, shards: &[PathBuf], format: Option<TableFormat>) -> Result<(), Failure> {
    merge(out, shards, format, &Notes::printing())
}
