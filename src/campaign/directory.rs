//! The campaign directory ([`CampaignDir`]): what it holds, its manifest,
//! its lock, and the recovery of its finished runs.
//!
//! - `manifest.toml`: what the campaign is (scenario hash, seed, runs,
//!   shard, chunk size); a resume must match it;
//! - `scenario.toml`: the exact scenario text;
//! - `lock`: held (an advisory `flock`) by the `despin run` writing the
//!   directory, so a second one is refused; the system releases it when
//!   the process ends, however it ends;
//! - `journal.bin`: every run finished since the last compaction, appended
//!   and flushed to disk the moment it finishes ([`super::journal`]);
//! - `chunks/chunk-NNNNNN.arrow`: the rows of run ids
//!   `[c * chunk, (c + 1) * chunk)` that belong to the shard, written
//!   whole once all of them are in;
//! - `runs.arrow`, the aggregate tables, `timings.csv`, `trajectories/`.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use analysis::io::{Provenance, TableFormat};
use analysis::runs::{RunRow, read_runs};

use super::journal::Journal;
pub use super::journal::text_hash;
use super::shard::Shard;
use crate::Failure;

/// The manifest: what a campaign directory holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Manifest {
    /// FNV-1a hash of the scenario text.
    pub scenario_hash: String,
    /// The scenario seed.
    pub seed: u64,
    /// Runs of the whole campaign.
    pub runs: u64,
    /// The shard this directory holds.
    pub shard: Shard,
    /// Runs per chunk.
    pub chunk: u64,
    /// The format of its tables, kept by every later command that writes
    /// them until an explicit `--format` changes it. Not part of what the
    /// campaign is: a resume in another format continues it.
    pub format: TableFormat,
    /// The scenario hashes the campaign had before `despin extend` grew it
    /// (oldest first): its chunks and journal records written then name
    /// one of them, and hold the same runs (growing checks that).
    pub earlier: Vec<String>,
}

impl Manifest {
    /// Its text.
    pub fn text(&self) -> String {
        format!(
            "# despin campaign manifest: a resume must match it\nscenario_hash = \"{}\"\nseed = {}\nruns = {}\nshard = \"{}\"\nchunk = {}\nformat = \"{}\"\n{}",
            self.scenario_hash,
            self.seed,
            self.runs,
            self.shard,
            self.chunk,
            self.format,
            if self.earlier.is_empty() {
                String::new()
            } else {
                let quoted: Vec<String> = self.earlier.iter().map(|h| format!("\"{h}\"")).collect();
                format!("earlier = [{}]\n", quoted.join(", "))
            }
        )
    }

    /// Parses a manifest's text, or says why it is not one: where its TOML
    /// breaks, or the first key that is missing or not what a manifest
    /// holds.
    pub fn parse(text: &str) -> Result<Manifest, String> {
        let t: toml::Table = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start.min(text.len())].lines().count().max(1));
            let at = line.map_or(String::new(), |l| format!(" at line {l}"));
            format!("not TOML{at}: {}", e.message().trim())
        })?;
        let get = |key: &str| t.get(key).ok_or_else(|| format!("it has no {key}"));
        let bad = |key: &str| format!("{key} = {} is not what a manifest holds", t[key]);
        let count = |key: &str, least: u64| -> Result<u64, String> {
            let value = get(key)?.as_integer().and_then(|x| u64::try_from(x).ok());
            value.filter(|&x| x >= least).ok_or_else(|| bad(key))
        };
        let shard = get("shard")?.as_str().and_then(|s| s.parse::<Shard>().ok()).filter(|s| s.n > 0);
        let shard = shard.ok_or_else(|| bad("shard"))?;
        let scenario_hash = get("scenario_hash")?.as_str().ok_or_else(|| bad("scenario_hash"))?.to_string();
        Ok(Manifest {
            scenario_hash,
            seed: count("seed", 0)?,
            runs: count("runs", 0)?,
            shard,
            chunk: count("chunk", 1)?,
            // A manifest of 0.6.0 or earlier has none: its tables were arrow
            // unless asked otherwise each time.
            format: match t.get("format") {
                None => TableFormat::Arrow,
                Some(f) => f.as_str().and_then(|f| f.parse().ok()).ok_or_else(|| bad("format"))?,
            },
            earlier: match t.get("earlier") {
                None => Vec::new(),
                Some(a) => a
                    .as_array()
                    .and_then(|a| a.iter().map(|h| h.as_str().map(str::to_string)).collect::<Option<_>>())
                    .ok_or_else(|| bad("earlier"))?,
            },
        })
    }

    /// Reads `DIR/manifest.toml`.
    pub fn read(dir: &Path) -> Result<Manifest, Failure> {
        let path = dir.join("manifest.toml");
        let text = std::fs::read_to_string(&path).map_err(|e| unreadable_campaign_file(dir, &path, &e))?;
        Manifest::parse(&text)
            .map_err(|why| Failure::Input(format!("{}: not a despin manifest ({why})", path.display())))
    }

    /// Whether `other` is the same campaign (everything but the format).
    pub fn same_campaign(&self, other: &Manifest) -> bool {
        Manifest { format: other.format, earlier: other.earlier.clone(), ..self.clone() } == *other
    }

    /// Whether a file naming the scenario hash `hash` is this campaign's
    /// (now, or before it grew).
    pub fn owns_hash(&self, hash: &str) -> bool {
        self.scenario_hash == hash || self.earlier.iter().any(|h| h == hash)
    }

    /// The run ids of chunk `c`, of this shard.
    pub fn chunk_ids(&self, c: u64) -> Vec<u64> {
        self.shard.runs(c * self.chunk..((c + 1) * self.chunk).min(self.runs)).collect()
    }

    /// The number of chunks.
    pub fn chunks(&self) -> u64 {
        self.runs.div_ceil(self.chunk)
    }

    /// The chunk of run `id`.
    pub fn chunk_of(&self, id: u64) -> u64 {
        id / self.chunk
    }
}

/// The finished runs a campaign directory holds, read without changing it.
#[derive(Debug, Default)]
pub struct Finished {
    /// The complete chunk files, by chunk: their rows.
    pub chunks: BTreeMap<u64, Vec<RunRow>>,
    /// The journal's runs of this shard that no complete chunk holds, by id.
    pub journaled: BTreeMap<u64, RunRow>,
    /// Chunk files that are incomplete or corrupt, with why (their runs
    /// count as not finished).
    pub damaged: Vec<(PathBuf, String)>,
    /// Whether the journal ended in a torn record (a crash mid-write).
    pub torn: bool,
}

impl Finished {
    /// Reads the chunks and the journal of the campaign `manifest` in `dir`.
    fn read(dir: &CampaignDir, manifest: &Manifest) -> Result<Finished, Failure> {
        let mut finished = Finished::default();
        for c in 0..manifest.chunks() {
            let ids = manifest.chunk_ids(c);
            let path = dir.chunk(c);
            if ids.is_empty() || !path.exists() {
                continue;
            }
            match read_runs(&path) {
                Ok((rows, meta)) => {
                    let hash = meta.get("despin.scenario").map(|text| text_hash(text));
                    if !hash.as_deref().is_some_and(|h| manifest.owns_hash(h)) {
                        return Err(not_this_campaign(&path, hash.as_deref(), manifest));
                    }
                    if rows.iter().map(|r| r.run_id).eq(ids.iter().copied()) {
                        finished.chunks.insert(c, rows);
                    } else {
                        let found: Vec<u64> = rows.iter().map(|r| r.run_id).collect();
                        let why = format!("it holds runs {found:?} of the chunk's {} runs", ids.len());
                        finished.damaged.push((path, why));
                    }
                }
                Err(e) => finished.damaged.push((path, format!("unreadable: {e}"))),
            }
        }
        let journal = dir.journal();
        let (journaled, torn) = Journal::recover(&journal).map_err(Failure::Run)?;
        finished.torn = torn;
        for (row, campaign) in journaled {
            // Records of 0.6.0 and earlier name no campaign.
            if let Some(hash) = campaign.filter(|h| !manifest.owns_hash(h)) {
                return Err(not_this_campaign(&journal, Some(&hash), manifest));
            }
            let id = row.run_id;
            if id < manifest.runs
                && manifest.shard.owns(id)
                && !finished.chunks.contains_key(&manifest.chunk_of(id))
            {
                finished.journaled.insert(id, row);
            }
        }
        Ok(finished)
    }

    /// Every finished row: the chunks', then the journal's.
    pub fn rows(&self) -> impl Iterator<Item = &RunRow> {
        self.chunks.values().flatten().chain(self.journaled.values())
    }
}

/// A file of another campaign found in a campaign directory.
fn not_this_campaign(path: &Path, hash: Option<&str>, manifest: &Manifest) -> Failure {
    Failure::Input(format!(
        "{}: belongs to another campaign (scenario hash {}, this one's {}): move it away, or give this \
         campaign its own directory",
        path.display(),
        hash.unwrap_or("none"),
        manifest.scenario_hash
    ))
}

/// Why `path`, a file of the campaign directory `dir`, could not be read:
/// `dir` itself missing or a file is said so; else the file's error.
pub fn unreadable_campaign_file(dir: &Path, path: &Path, e: &std::io::Error) -> Failure {
    if !dir.exists() {
        return Failure::Input(format!("{}: no such directory", dir.display()));
    }
    if !dir.is_dir() {
        return Failure::Input(format!("{}: is a file, not a campaign directory", dir.display()));
    }
    Failure::Input(format!("{}: {e} (not a campaign directory?)", path.display()))
}

/// The files a campaign directory holds besides its manifest: a directory
/// with any of them and no readable manifest is a damaged campaign, never
/// a new one.
const CAMPAIGN_FILES: [&str; 3] = ["journal.bin", "runs.arrow", "scenario.toml"];

/// A campaign directory: where its files are, and what may be done with
/// them (open it for a run, recover its finished runs, close a chunk,
/// take its lock).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CampaignDir {
    path: PathBuf,
}

impl CampaignDir {
    /// The campaign directory at `path` (which need not exist yet).
    pub fn at(path: &Path) -> CampaignDir {
        CampaignDir { path: path.to_path_buf() }
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The path of its manifest.
    pub fn manifest_path(&self) -> PathBuf {
        self.path.join("manifest.toml")
    }

    /// The path of its scenario text.
    pub fn scenario_path(&self) -> PathBuf {
        self.path.join("scenario.toml")
    }

    /// The path of chunk `c`.
    pub fn chunk(&self, c: u64) -> PathBuf {
        self.path.join("chunks").join(format!("chunk-{c:06}.arrow"))
    }

    /// The path of its journal.
    pub fn journal(&self) -> PathBuf {
        self.path.join("journal.bin")
    }

    /// The path of its runs.arrow.
    pub fn runs(&self) -> PathBuf {
        self.path.join("runs.arrow")
    }

    /// Its manifest, which must be there.
    pub fn read_manifest(&self) -> Result<Manifest, Failure> {
        Manifest::read(&self.path)
    }

    /// The manifest of the campaign here, or None where the directory holds
    /// no campaign; an error where it holds one whose manifest cannot be
    /// read (never a reason to start a new campaign over its files).
    pub fn existing_manifest(&self) -> Result<Option<Manifest>, Failure> {
        let dir = &self.path;
        if !dir.is_dir() {
            // Not there yet (or a file: making it says so).
            return Ok(None);
        }
        let path = self.manifest_path();
        match std::fs::read_to_string(&path) {
            Ok(text) => Manifest::parse(&text).map(Some).map_err(|why| {
                Failure::Input(format!(
                    "{}: not a despin manifest ({why}), so the campaign in {} cannot be resumed or replaced; \
                     restore it, or choose another -o",
                    path.display(),
                    dir.display()
                ))
            }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                let chunks = std::fs::read_dir(dir.join("chunks")).map(|d| d.count() > 0).unwrap_or(false);
                let files: Vec<&str> = CAMPAIGN_FILES.into_iter().filter(|f| dir.join(f).exists()).collect();
                if chunks || !files.is_empty() {
                    let what = if chunks { vec!["chunks/"] } else { files }.join(", ");
                    return Err(Failure::Input(format!(
                        "{}: holds a campaign's {what} but no manifest.toml: restore it, or choose another -o",
                        dir.display()
                    )));
                }
                Ok(None)
            }
            Err(e) => Err(Failure::Input(format!("{}: {e}", path.display()))),
        }
    }

    /// Checks that the directory can take a new campaign: it does not exist
    /// yet, or holds nothing but what an unstarted campaign leaves (its lock
    /// and empty folders). A campaign never writes beside a user's files.
    pub fn check_empty(&self) -> Result<(), Failure> {
        let Ok(entries) = std::fs::read_dir(&self.path) else { return Ok(()) };
        let mut others: Vec<String> = entries
            .flatten()
            .filter(|e| {
                let name = e.file_name();
                let empty_dir =
                    || std::fs::read_dir(e.path()).map(|mut d| d.next().is_none()).unwrap_or(false);
                !(name == "lock" || ((name == "chunks" || name == "trajectories") && empty_dir()))
            })
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        if others.is_empty() {
            return Ok(());
        }
        others.sort();
        let shown = others.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
        let more = if others.len() > 5 { format!(" and {} more", others.len() - 5) } else { String::new() };
        Err(Failure::Input(format!(
            "{}: not empty and not a campaign (it holds {shown}{more}): choose a new or empty directory for -o",
            self.path.display()
        )))
    }

    /// Takes its lock, or says that a live despin holds it.
    pub fn lock(&self) -> Result<Lock, Failure> {
        Lock::take(&self.path)
    }

    /// Whether a live despin process holds its lock (is writing the
    /// campaign now). Reads only: the lock file is not created, and the
    /// lock is let go at once where it could be taken.
    pub fn is_live(&self) -> bool {
        let Ok(file) = std::fs::OpenOptions::new().write(true).open(self.path.join("lock")) else {
            return false;
        };
        matches!(file.try_lock(), Err(std::fs::TryLockError::WouldBlock))
    }

    /// Its finished runs (complete chunks, and the journal's since), read
    /// without changing anything.
    pub fn finished(&self, manifest: &Manifest) -> Result<Finished, Failure> {
        Finished::read(self, manifest)
    }

    /// Its table format: `asked`, else what its manifest remembers, else
    /// (a new campaign) arrow.
    pub fn format(&self, asked: Option<TableFormat>) -> TableFormat {
        asked.or_else(|| self.read_manifest().ok().map(|m| m.format)).unwrap_or_default()
    }

    /// Its table format (as [`CampaignDir::format`] gives it), kept in its
    /// manifest from now on where `asked` changes it.
    pub fn settle_format(&self, asked: Option<TableFormat>) -> Result<TableFormat, Failure> {
        let found = self.read_manifest().ok();
        let format = asked.or(found.as_ref().map(|m| m.format)).unwrap_or_default();
        if let Some(m) = found
            && m.format != format
        {
            write_text(&self.manifest_path(), &Manifest { format, ..m }.text(), false)?;
        }
        Ok(format)
    }

    /// Opens the directory for a run of the campaign `wanted` (scenario
    /// `text`): a new campaign goes into a new or empty directory, where
    /// its scenario and manifest are written; an existing one is continued
    /// only when `resume` is asked and it is the same campaign. Returns the
    /// manifest in force (remembering the campaign's earlier sizes) and the
    /// lock, held for as long as the run lives.
    pub fn open(&self, text: &str, wanted: Manifest, resume: bool) -> Result<(Manifest, Lock), Failure> {
        let input = |m: String| Failure::Input(m);
        let found = self.existing_manifest()?;
        if found.is_none() {
            self.check_empty()?;
        }
        for sub in ["chunks", "trajectories"] {
            let path = self.path.join(sub);
            crate::failure::make_dir(&path)?;
        }
        let lock = self.lock()?;
        let mut manifest = wanted;
        match found {
            Some(found) => {
                if !resume {
                    return Err(input(format!(
                        "{} already holds a campaign: add --resume to continue it, or choose another -o",
                        self.path.display()
                    )));
                }
                self.check_resume(&found, &manifest)?;
                manifest.earlier = found.earlier.clone();
                if found.format != manifest.format {
                    write_text(&self.manifest_path(), &manifest.text(), false)?;
                }
            }
            None => {
                write_text(&self.scenario_path(), text, false)?;
                write_text(&self.manifest_path(), &manifest.text(), false)?;
            }
        }
        Ok((manifest, lock))
    }

    /// Checks `found` (on disk) against the campaign `wanted` before a resume.
    fn check_resume(&self, found: &Manifest, wanted: &Manifest) -> Result<(), Failure> {
        if found.same_campaign(wanted) {
            return Ok(());
        }
        let what = if found.scenario_hash != wanted.scenario_hash {
            "a different scenario".to_string()
        } else if found.seed != wanted.seed {
            format!("seed {} (this scenario has seed {})", found.seed, wanted.seed)
        } else if found.shard != wanted.shard {
            format!("shard {}", found.shard)
        } else if found.runs != wanted.runs {
            // The same text expanding to another design: a scenario from an
            // earlier despin (a saltelli design before a direction became one
            // input, say).
            format!(
                "{} runs (this despin expands the scenario into {}: a campaign of another version)",
                found.runs, wanted.runs
            )
        } else {
            format!("chunk size {}", found.chunk)
        };
        Err(Failure::Input(format!(
            "refusing to resume: {} was started with {what}; resume it with the same scenario and options",
            self.path.display()
        )))
    }

    /// Moves the rows of chunk `c` from `finished` into its file and into
    /// `chunks` once all of them are in; says whether it did.
    pub fn close_chunk(
        &self,
        manifest: &Manifest,
        c: u64,
        finished: &mut BTreeMap<u64, RunRow>,
        chunks: &mut BTreeMap<u64, Vec<RunRow>>,
        provenance: &Provenance,
    ) -> Result<bool, Failure> {
        let ids = manifest.chunk_ids(c);
        if ids.is_empty() || chunks.contains_key(&c) || !ids.iter().all(|id| finished.contains_key(id)) {
            return Ok(false);
        }
        let rows: Vec<RunRow> = ids.iter().map(|id| finished.remove(id).expect("present")).collect();
        super::write_runs(&self.chunk(c), &rows, super::RUNS_BATCH_ROWS, provenance, TableFormat::Arrow)?;
        chunks.insert(c, rows);
        Ok(true)
    }
}

/// The lock on a campaign directory, held while it lives.
#[derive(Debug)]
pub struct Lock {
    _file: File,
}

impl Lock {
    /// Takes the lock of `dir`, or says that a live despin holds it.
    fn take(dir: &Path) -> Result<Lock, Failure> {
        let path = dir.join("lock");
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
        match file.try_lock() {
            Ok(()) => Ok(Lock { _file: file }),
            Err(std::fs::TryLockError::WouldBlock) => Err(Failure::Input(format!(
                "{}: another despin is writing this campaign (it holds {}); wait for it to finish, or choose another -o",
                dir.display(),
                path.display()
            ))),
            Err(std::fs::TryLockError::Error(e)) => Err(Failure::Run(format!("{}: {e}", path.display()))),
        }
    }
}

/// Writes a small text file whole, through the one atomic writer.
pub fn write_text(path: &Path, text: &str, executable: bool) -> Result<(), Failure> {
    analysis::io::write_file(path, text.as_bytes(), executable).map_err(|e| Failure::Run(e.to_string()))
}
