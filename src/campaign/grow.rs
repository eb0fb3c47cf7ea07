//! Campaigns that grow: `despin extend DIR --runs N` (or
//! `--draws-per-object N`), and precision on demand (`[sampling]
//! target_halfwidth`), which grows a Monte Carlo campaign in rounds until
//! every group's regime probabilities are as precise as asked.
//!
//! Growing keeps every finished run: the scenario's size is set in its
//! text (the rest of the text as it was), every existing run is checked
//! to expand as before, the runs of a chunk that the larger size leaves
//! incomplete go back to the journal, and the campaign resumes. So a grown
//! campaign is, byte for byte, the campaign run at its size from the start.

use std::path::Path;

use analysis::runs::RunRow;
use analysis::tables;
use sampling::Size;

use super::directory::{CampaignDir, Manifest, text_hash, write_text};
use super::journal::Journal;
use super::{RunArgs, Shard, finish, input, pipeline, run_err, run_rows};
use crate::{Failure, LoadedScenario};

/// Sets the campaign in `out` (run from `old`) to `count` of its size's
/// key, keeping every finished run; returns the grown scenario. The
/// caller resumes it. A campaign of precision rounds grown beyond its
/// `max_runs` (by `despin extend`) has its cap raised to the new size, so
/// that its scenario, run from the start, is this campaign: a first round
/// of the new size, and no more.
pub fn grow(out: &Path, old: &LoadedScenario, count: u64) -> Result<LoadedScenario, Failure> {
    let size = old.scenario.size().map_err(|why| input(format!("{} cannot grow: {why}", out.display())))?;
    old.scenario.check_growth(count).map_err(|why| input(format!("{}: {why}", out.display())))?;
    let mut text = sampling::with_count(&old.text, size.key, count).map_err(input)?;
    if let Some(raised) = raised_cap(old, count) {
        text = sampling::with_count(&text, "sampling.max_runs", raised).map_err(input)?;
    }
    let new = crate::load::from_text(&text, &old.source).map_err(|e| input(e.to_string()))?;
    // What makes growing sound, checked rather than assumed: every run
    // the campaign has expands as before.
    for id in 0..old.scenario.run_count() {
        if old.scenario.run(id) != new.scenario.run(id) {
            return Err(run_err(format!(
                "growing {} would change run {id}; nothing was changed",
                out.display()
            )));
        }
    }
    let dir = CampaignDir::at(out);
    let _lock = dir.lock()?;
    let old_manifest = dir.read_manifest()?;
    if old_manifest.shard.n != 1 {
        return Err(input(format!(
            "{} is shard {} of a campaign: grow the merged campaign (`despin merge` first)",
            out.display(),
            old_manifest.shard
        )));
    }
    if old_manifest.scenario_hash != text_hash(&old.text) {
        return Err(input(format!(
            "{}: its scenario.toml is not the scenario of its manifest",
            out.display()
        )));
    }
    let mut earlier = old_manifest.earlier.clone();
    earlier.push(old_manifest.scenario_hash.clone());
    let manifest = Manifest {
        scenario_hash: text_hash(&text),
        runs: new.scenario.run_count(),
        earlier,
        ..old_manifest.clone()
    };
    // The chunks the larger size leaves incomplete (the last one): their
    // runs join the journal's, so that none is redone.
    let on_disk = dir.finished(&old_manifest)?;
    let mut journal: Vec<RunRow> = on_disk.journaled.values().cloned().collect();
    let mut stale = Vec::new();
    for (c, rows) in &on_disk.chunks {
        if manifest.chunk_ids(*c).len() != rows.len() {
            journal.extend(rows.iter().cloned());
            stale.push(dir.chunk(*c));
        }
    }
    journal.sort_by_key(|r| r.run_id);
    Journal::start(&dir.journal(), &journal, &pipeline::provenance(&new)).map_err(run_err)?;
    for path in stale {
        std::fs::remove_file(&path).map_err(|e| run_err(format!("{}: {e}", path.display())))?;
    }
    write_text(&dir.scenario_path(), &text, false)?;
    write_text(&dir.manifest_path(), &manifest.text(), false)?;
    Ok(new)
}

/// The `max_runs` a campaign of precision rounds grown to `count` needs,
/// where its own is below the runs that makes; None where it has none or
/// it suffices.
fn raised_cap(old: &LoadedScenario, count: u64) -> Option<u64> {
    let cap = old.scenario.file().sampling.max_runs?;
    let runs = count.saturating_mul(old.scenario.size().ok()?.runs_per_count);
    (runs > cap).then_some(runs)
}

/// Which size `despin extend` was given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Extent {
    /// `--runs N`: a Monte Carlo or Sobol' campaign's runs.
    Runs(u64),
    /// `--draws-per-object N`: a population's draws per object.
    DrawsPerObject(u64),
}

/// `despin extend DIR`: grows the campaign in `args.out` to `extent` and
/// runs what it adds (also how an interrupted extension is finished:
/// asked again for the size it already has, it resumes).
pub fn extend_command(extent: Extent, args: &RunArgs) -> Result<(), Failure> {
    let out = &args.out;
    let path = out.join("scenario.toml");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| super::directory::unreadable_campaign_file(out, &path, &e))?;
    let loaded =
        crate::load::from_text(&text, &path.display().to_string()).map_err(|e| input(e.to_string()))?;
    let size: Size =
        loaded.scenario.size().map_err(|why| input(format!("{} cannot grow: {why}", out.display())))?;
    let count = match (extent, size.key) {
        (Extent::Runs(n), "sampling.runs") | (Extent::DrawsPerObject(n), "population.draws_per_object") => n,
        (Extent::Runs(_), _) => {
            return Err(input(format!(
                "{} is a population: give --draws-per-object N (it has {})",
                out.display(),
                size.count
            )));
        }
        (Extent::DrawsPerObject(_), _) => {
            return Err(input(format!(
                "{} is not a population: give --runs N (it has {})",
                out.display(),
                size.count
            )));
        }
    };
    if let Some(raised) = raised_cap(&loaded, count) {
        args.notes.warn(format!(
            "{}: its precision rounds' max_runs is raised to {raised}, the runs it grows to",
            out.display()
        ));
    }
    let grown = if count == size.count { loaded } else { grow(out, &loaded, count)? };
    let args = RunArgs { resume: true, chunk: Manifest::read(out)?.chunk, ..args.clone() };
    super::run_campaign(&grown, &args)
}

/// The widest 95% Wilson half-width ((high - low) / 2) of any regime's
/// probability at the horizon in any group, with that group and regime.
pub fn widest_halfwidth(rows: &[RunRow]) -> (f64, String, &'static str) {
    tables::final_regimes(rows)
        .into_iter()
        .filter(|r| r.group != tables::ALL)
        .map(|r| ((r.ci_high - r.ci_low) / 2.0, r.group, r.regime.name()))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap_or((0.5, String::new(), ""))
}

/// The size of the next round: what the widest interval asks for (a
/// Wilson half-width shrinks as 1/sqrt(n)), at least a quarter more, at
/// most the cap.
fn next_count(count: u64, widest: f64, target: f64, cap: u64) -> u64 {
    let wanted = (count as f64 * (widest / target).powi(2)).ceil() as u64;
    wanted.max(count + count.div_ceil(4)).min(cap)
}

/// Precision on demand: runs the scenario, then grows it while some
/// group's widest interval is above `target_halfwidth` and `max_runs`
/// allows, printing each round's widest interval.
pub fn rounds(loaded: &LoadedScenario, args: &RunArgs) -> Result<(), Failure> {
    let s = &loaded.scenario.file().sampling;
    let (target, max_runs) = (s.target_halfwidth.expect("a target"), s.max_runs.expect("checked at parse"));
    if args.shard.unwrap_or(Shard::ALL).n != 1 {
        return Err(input(
            "precision rounds need every run: run unsharded, or run a fixed size and `despin extend` it"
                .into(),
        ));
    }
    let mut loaded = loaded.clone();
    let size = loaded.scenario.size().map_err(input)?;
    // A resumed campaign may have grown already: continue from its size.
    if args.resume
        && let Ok(kept) = std::fs::read_to_string(args.out.join("scenario.toml"))
        && let Ok(found) = crate::load::from_text(&kept, &loaded.source)
        && let Ok(found_size) = found.scenario.size()
        && sampling::with_count(&loaded.text, size.key, found_size.count).as_deref() == Ok(kept.as_str())
    {
        loaded = found;
    }
    let mut args = args.clone();
    for round in 1.. {
        let rows = run_rows(&loaded, &args)?;
        let size = loaded.scenario.size().map_err(input)?;
        let cap = max_runs / size.runs_per_count;
        let (widest, group, regime) = widest_halfwidth(&rows);
        let what = if loaded.scenario.is_population() {
            format!("{} draws per object ({} runs)", size.count, rows.len())
        } else {
            format!("{} runs", rows.len())
        };
        args.notes.say(crate::notes::Note::Progress(format!(
            "round {round}: {what}, widest 95% half-width {widest:.4} ({group}, {regime}), target {target}"
        )));
        if widest <= target || size.count >= cap {
            if widest > target {
                args.notes.warn(format!(
                    "stopped at max_runs = {max_runs}: the target {target} is not reached ({widest:.4} in {group}, {regime})"
                ));
            }
            return finish(&loaded, &args, &rows);
        }
        loaded = grow(&args.out, &loaded, next_count(size.count, widest, target, cap))?;
        args.resume = true;
    }
    unreachable!("the rounds end at the cap")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_round_asks_what_the_widest_interval_needs_within_the_cap() {
        // Twice too wide: four times the runs.
        assert_eq!(next_count(100, 0.04, 0.02, 10_000), 400);
        // Barely too wide: at least a quarter more.
        assert_eq!(next_count(100, 0.0201, 0.02, 10_000), 125);
        assert_eq!(next_count(100, 0.1, 0.02, 1000), 1000);
    }
}
