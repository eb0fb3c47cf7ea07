//! `despin status`: what a campaign directory (a campaign, a shard, or a
//! Slurm campaign's shards) holds, read from its manifest, chunks and
//! journal; nothing is computed, nothing written.

use std::path::{Path, PathBuf};

use analysis::runs::read_runs;

use super::Shard;
use super::directory::{Finished, Manifest};
use crate::Failure;

/// What one campaign directory (a whole campaign or one shard) holds.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignStatus {
    /// The directory.
    pub dir: PathBuf,
    /// Its shard.
    pub shard: Shard,
    /// Runs of the shard.
    pub runs: u64,
    /// Runs finished (in complete chunks on disk, or in the journal).
    pub finished: u64,
    /// Of those, failed.
    pub failed: u64,
    /// Whether runs.arrow holds every run of the shard.
    pub complete: bool,
    /// The scenario hash and seed (shards of one campaign share them).
    pub campaign: (String, u64),
    /// Whether a despin process is writing it now (it holds the lock).
    pub live: bool,
}

impl CampaignStatus {
    /// Where it stands: complete, running, or stopped (and how to go on).
    pub fn state(&self) -> String {
        if self.complete {
            "complete".into()
        } else if self.live {
            "running (a despin process holds its lock)".into()
        } else {
            format!(
                "stopped: no despin is running it; `despin run {} -o {} --resume{}` continues it",
                self.dir.join("scenario.toml").display(),
                self.dir.display(),
                if self.shard.n > 1 { format!(" --shard {}", self.shard) } else { String::new() }
            )
        }
    }
}

/// Reads the state of the campaign directory `dir` from its manifest,
/// chunks and journal (nothing is computed, nothing written).
pub fn campaign_status(dir: &Path) -> Result<CampaignStatus, Failure> {
    let m = Manifest::read(dir)?;
    let mine = m.shard.count(m.runs);
    // A record torn by a crash does not count: its run will be redone.
    let on_disk = Finished::read(dir, &m)?;
    let finished = on_disk.rows().count() as u64;
    let failed = on_disk.rows().filter(|r| !r.is_ok()).count() as u64;
    let complete = read_runs(&dir.join("runs.arrow")).is_ok_and(|(rows, _)| rows.len() as u64 == mine);
    Ok(CampaignStatus {
        dir: dir.to_path_buf(),
        shard: m.shard,
        runs: mine,
        finished,
        failed,
        complete,
        campaign: (m.scenario_hash, m.seed),
        live: super::directory::is_live(dir),
    })
}

/// `despin status DIR`: a campaign, a shard, or a Slurm campaign's
/// directory (its shards under DIR/shards).
pub fn status_command(dir: &Path) -> Result<(), Failure> {
    let shards_dir = dir.join("shards");
    let shard_dirs: Vec<PathBuf> = std::fs::read_dir(&shards_dir)
        .map(|entries| {
            entries.flatten().map(|e| e.path()).filter(|p| p.join("manifest.toml").is_file()).collect()
        })
        .unwrap_or_default();
    // A directory `despin slurm` wrote whose tasks have not started yet.
    let tasks = std::fs::read_to_string(dir.join("array.sbatch")).ok().and_then(|script| {
        script
            .lines()
            .find_map(|l| l.strip_prefix("#SBATCH --array=1-").and_then(|n| n.trim().parse::<u64>().ok()))
    });
    if shard_dirs.is_empty()
        && let Some(n) = tasks
        && !dir.join("manifest.toml").is_file()
    {
        crate::outln!("{}: 0 of {n} shards started (not submitted yet, or still queued)", dir.display());
        return Ok(());
    }
    if shard_dirs.is_empty() {
        let s = campaign_status(dir)?;
        crate::outln!(
            "{}: shard {}/{}: {}/{} runs finished, {} failed, {}",
            dir.display(),
            s.shard.k,
            s.shard.n,
            s.finished,
            s.runs,
            s.failed,
            s.state()
        );
        return Ok(());
    }
    let mut statuses = Vec::new();
    for d in &shard_dirs {
        statuses.push(campaign_status(d)?);
    }
    statuses.sort_by_key(|s| s.shard.k);
    let n = statuses[0].shard.n;
    let (mut runs, mut finished, mut failed) = (0, 0, 0);
    for s in &statuses {
        crate::outln!(
            "  shard {}/{}: {}/{} runs finished, {} failed, {}",
            s.shard.k,
            s.shard.n,
            s.finished,
            s.runs,
            s.failed,
            if s.complete { "complete".into() } else { format!("not complete, {}", s.state()) }
        );
        runs += s.runs;
        finished += s.finished;
        failed += s.failed;
    }
    let present: Vec<u64> = statuses.iter().map(|s| s.shard.k).collect();
    let missing: Vec<u64> = (1..=n).filter(|k| !present.contains(k)).collect();
    let same = statuses.iter().all(|s| s.campaign == statuses[0].campaign && s.shard.n == n);
    let ready = missing.is_empty() && same && statuses.iter().all(|s| s.complete);
    let merged = dir.join("runs.arrow").is_file();
    crate::outln!(
        "{}: {finished}/{runs} runs finished in {} of {n} shards, {failed} failed{}; {}",
        dir.display(),
        statuses.len(),
        if missing.is_empty() { String::new() } else { format!(" (shards {missing:?} not started)") },
        if merged {
            "merged into runs.arrow".to_string()
        } else if ready {
            "every shard is complete: ready to merge".to_string()
        } else if !same {
            "the shards belong to different campaigns".to_string()
        } else {
            "not ready to merge".to_string()
        }
    );
    Ok(())
}
