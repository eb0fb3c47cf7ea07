//! `despin status DIR`: runs finished per shard and in all, failures, and
//! whether the shards are ready to merge.

use crate::Failure;
use crate::campaign::status::*;
use std::path::{Path, PathBuf};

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
