//! `despin status`: what a campaign directory (a campaign, a shard, or a
//! Slurm campaign's shards) holds, read from its manifest, chunks and
//! journal; nothing is computed, nothing written.

use std::path::{Path, PathBuf};

use analysis::runs::read_runs;

use super::Shard;
use super::directory::CampaignDir;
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
    /// Whether a runs.arrow is there that cannot be read (a damaged file,
    /// which a resume writes again from the chunks).
    pub damaged: bool,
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
            let command = format!(
                "`despin run {} -o {} --resume{}`",
                self.dir.join("scenario.toml").display(),
                self.dir.display(),
                if self.shard.n > 1 { format!(" --shard {}", self.shard) } else { String::new() }
            );
            if self.damaged {
                format!("its runs.arrow cannot be read (damaged); {command} writes it again from chunks/")
            } else {
                format!("stopped: no despin is running it; {command} continues it")
            }
        }
    }
}

/// Reads the state of the campaign directory `dir` from its manifest,
/// chunks and journal (nothing is computed, nothing written).
pub fn campaign_status(dir: &Path) -> Result<CampaignStatus, Failure> {
    let campaign = CampaignDir::at(dir);
    let m = campaign.read_manifest()?;
    let mine = m.shard.count(m.runs);
    // A record torn by a crash does not count: its run will be redone.
    let on_disk = campaign.finished(&m)?;
    let finished = on_disk.rows().count() as u64;
    let failed = on_disk.rows().filter(|r| !r.is_ok()).count() as u64;
    let read = campaign.runs().is_file().then(|| read_runs(&campaign.runs()));
    let complete = matches!(&read, Some(Ok((rows, _))) if rows.len() as u64 == mine);
    let damaged = matches!(read, Some(Err(_)));
    Ok(CampaignStatus {
        dir: dir.to_path_buf(),
        shard: m.shard,
        runs: mine,
        finished,
        failed,
        complete,
        damaged,
        campaign: (m.scenario_hash, m.seed),
        live: campaign.is_live(),
    })
}
