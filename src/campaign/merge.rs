//! `despin merge`: finished shard directories into one campaign, the same
//! bytes as an unsharded run would have written.

use std::path::{Path, PathBuf};

use analysis::io::TableFormat;
use analysis::runs::read_runs;

use super::directory::{CampaignDir, Manifest, write_text};
use super::{RUNS_BATCH_ROWS, Shard, input, run_err, summary, write_runs};
use crate::Failure;
use crate::notes::{Note, Notes};

/// Merges the finished `shards` into `out`, from their runs.arrow files
/// alone (the scenario is copied, never parsed again): runs.arrow and the
/// tables, as an unsharded run of the campaign writes them; its report and
/// closing lines to `notes`.
pub fn merge(
    out: &Path,
    shards: &[PathBuf],
    format: Option<TableFormat>,
    notes: &Notes,
) -> Result<(), Failure> {
    if shards.is_empty() {
        return Err(input("merge needs the shard directories".into()));
    }
    let manifests: Vec<Manifest> = shards.iter().map(|d| Manifest::read(d)).collect::<Result<_, _>>()?;
    let first = manifests[0].clone();
    for (m, dir) in manifests.iter().zip(shards) {
        if (m.scenario_hash.as_str(), m.seed, m.runs, m.chunk, m.shard.n)
            != (first.scenario_hash.as_str(), first.seed, first.runs, first.chunk, first.shard.n)
        {
            return Err(input(format!(
                "{}: this shard belongs to another campaign than {}",
                dir.display(),
                shards[0].display()
            )));
        }
    }
    let mut ks: Vec<u64> = manifests.iter().map(|m| m.shard.k).collect();
    ks.sort();
    if ks != (1..=first.shard.n).collect::<Vec<_>>() {
        return Err(input(format!(
            "the shards given are {ks:?} of {}: every shard 1..{} is needed once",
            first.shard.n, first.shard.n
        )));
    }
    let format = format.unwrap_or(first.format);
    let scenario_path = shards[0].join("scenario.toml");
    let text = std::fs::read_to_string(&scenario_path)
        .map_err(|e| input(format!("{}: {e}", scenario_path.display())))?;
    let mut rows = Vec::new();
    let mut described = None;
    for (m, dir) in manifests.iter().zip(shards) {
        let path = dir.join("runs.arrow");
        let (shard_rows, metadata) =
            read_runs(&path).map_err(|e| input(format!("{e} (is the shard finished?)")))?;
        if described.is_none() {
            described = Some(crate::aggregates::described(&path, &metadata)?);
        }
        let expected: Vec<u64> = m.shard.runs(0..m.runs).collect();
        if !shard_rows.iter().map(|r| r.run_id).eq(expected.iter().copied()) {
            return Err(input(format!("{}: shard {}/{} is incomplete", dir.display(), m.shard.k, m.shard.n)));
        }
        rows.extend(shard_rows);
    }
    rows.sort_by_key(|r| r.run_id);
    // What the runs' readers need, and their provenance, as the shards'
    // runs.arrow carry them; written by this version, as a run would be.
    let (info, shard_provenance) = described.expect("at least one shard");
    if super::directory::text_hash(&text) != first.scenario_hash || shard_provenance.scenario != text {
        return Err(input(format!(
            "{}: not the scenario its shard ran (changed since, by its hash in the manifest): put the shard's own back, or run the shards again",
            scenario_path.display()
        )));
    }
    let provenance =
        analysis::io::Provenance { version: env!("CARGO_PKG_VERSION").into(), ..shard_provenance };
    // Into a new or empty directory, an earlier merge of these shards, or
    // the directory `despin slurm` wrote for them (its scenario.toml is
    // theirs); never over another campaign, whose manifest is not the
    // merge of these shards (it replaced a finished campaign of another
    // scenario, runs, manifest and all).
    let campaign = CampaignDir::at(out);
    let slurm_dir = std::fs::read_to_string(campaign.scenario_path()).is_ok_and(|t| t == text)
        && out.join("array.sbatch").is_file();
    let merged = Manifest { shard: Shard::ALL, ..first.clone() };
    // What a campaign grown to these shards' size remembers of its earlier
    // sizes (the hashes its older chunks name) stays with it.
    let mut earlier = Vec::new();
    // (The directory `despin slurm` wrote has the scenario and no manifest
    // until the first merge.)
    let existing =
        if slurm_dir && !campaign.manifest_path().exists() { None } else { campaign.existing_manifest()? };
    match existing {
        Some(m) if merged.same_campaign(&m) => earlier = m.earlier,
        Some(m) => {
            let what = if m.shard != Shard::ALL {
                "a shard"
            } else if m.owns_hash(&first.scenario_hash) {
                "the campaign these shards ran, grown since by `despin extend`"
            } else {
                "another campaign"
            };
            return Err(input(format!(
                "{}: holds {what}, which the merge would replace: merge into a new directory, or remove it",
                out.display()
            )));
        }
        None if slurm_dir => {}
        None => campaign.check_empty()?,
    }
    crate::failure::make_dir(out)?;
    let _lock = campaign.lock()?;
    write_text(&campaign.scenario_path(), &text, false)?;
    let dropped = crate::aggregates::dropped_files(out, format);
    let manifest = Manifest { shard: Shard::ALL, format, earlier, ..first.clone() };
    write_text(&campaign.manifest_path(), &manifest.text(), false)?;
    write_runs(&campaign.runs(), &rows, RUNS_BATCH_ROWS, &provenance, format)?;
    // The shards' trajectories (their names hold the run id, so they cannot clash).
    for dir in shards {
        let Ok(entries) = std::fs::read_dir(dir.join("trajectories")) else { continue };
        std::fs::create_dir_all(out.join("trajectories")).map_err(|e| run_err(e.to_string()))?;
        for entry in entries.flatten() {
            let name = entry.file_name();
            if name.to_string_lossy().starts_with("run-") {
                let bytes = std::fs::read(entry.path())
                    .map_err(|e| run_err(format!("{}: {e}", entry.path().display())))?;
                analysis::io::write_file(&out.join("trajectories").join(&name), &bytes, false)
                    .map_err(|e| run_err(e.to_string()))?;
            }
        }
    }
    let names = analysis::groups::Names::new(&info.name, &info.objects, analysis::groups::Face::Plain);
    summary(&rows, &names, (0.0, 0, rows.len() as u64), notes);
    notes.say(Note::Report(crate::aggregates::write_aggregates(out, &rows, &info, &provenance, format)?));
    crate::aggregates::remove_dropped(&dropped, format, notes)?;
    super::say_written(out, notes);
    Ok(())
}
