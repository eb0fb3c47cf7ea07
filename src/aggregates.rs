//! The campaign's aggregates: written by `despin run` (and `merge`) at the
//! end, and recomputed from DIR/runs.arrow alone by `despin analyze DIR`
//! (with the Sobol' indices of a Saltelli campaign).
//! Both go through [`write_aggregates`], so the files are the same bytes;
//! neither parses nor expands the scenario: runs.arrow carries what they need.

use std::path::Path;

use analysis::groups::{Face, Names};
use analysis::io::ReadErrorKind;
use analysis::io::{Column, Provenance, TableFormat, table_batch, write_table};
use analysis::runs::{CampaignInfo, RunRow, campaign_info, factor_columns, read_runs};
use analysis::{report, tables};

use crate::Failure;
use crate::notes::Notes;

/// The aggregate files (by their Arrow names: with `--format parquet`
/// each is NAME.parquet), in the order they are written.
pub const FILES: [&str; 7] = [
    "regimes.arrow",
    "regimes_over_time.arrow",
    "deceleration.arrow",
    "final_regime_times.arrow",
    "cross_table.arrow",
    "rank_correlations.arrow",
    "population.arrow",
];

/// Most (|m|, F, direction) cells per orbit for a cross table.
const MAX_CROSS_CELLS: usize = 64;

/// The tables written at once, with the provenance and format of them all.
struct Writer<'a> {
    out: &'a Path,
    provenance: &'a Provenance,
    format: TableFormat,
}

impl Writer<'_> {
    fn write(&self, name: &str, columns: Vec<Column>) -> Result<(), Failure> {
        let batch =
            table_batch(columns, self.provenance).map_err(|e| Failure::Run(format!("{name}: {e}")))?;
        write_table(&self.out.join(name), &[batch], self.format).map_err(|e| Failure::Run(e.to_string()))?;
        Ok(())
    }

    /// Removes a table that this campaign no longer has, in every format
    /// (so that no stale table is left).
    fn remove(&self, name: &str) -> Result<(), Failure> {
        for file in analysis::io::table_files(&self.out.join(name)) {
            analysis::io::remove_if_present(&file).map_err(|e| Failure::Run(e.to_string()))?;
        }
        Ok(())
    }
}

/// Every table a campaign directory may hold, by its Arrow name.
pub fn campaign_tables() -> impl Iterator<Item = &'static str> {
    ["runs.arrow"].into_iter().chain(FILES).chain(["sensitivity.arrow", "morris.arrow"])
}

/// The table files in `dir` that writing its tables in `format` removes:
/// those of the other formats (runs.arrow, the campaign's record, stays).
pub fn dropped_files(dir: &Path, format: TableFormat) -> Vec<std::path::PathBuf> {
    let mut dropped = Vec::new();
    for name in campaign_tables() {
        for file in analysis::io::table_files(&dir.join(name)) {
            let ext = file.extension().and_then(|e| e.to_str()).unwrap_or_default();
            let kept = format.extensions().contains(&ext) || (name == "runs.arrow" && ext == "arrow");
            if !kept && file.is_file() {
                dropped.push(file);
            }
        }
    }
    dropped
}

/// Removes what is left of `dropped` ([`dropped_files`], found before the
/// tables were written in `format`) and says which files went: the
/// campaign's tables are then in its format only.
pub fn remove_dropped(
    dropped: &[std::path::PathBuf],
    format: TableFormat,
    notes: &Notes,
) -> Result<(), Failure> {
    for f in dropped {
        analysis::io::remove_if_present(f).map_err(|e| Failure::Run(e.to_string()))?;
    }
    let gone: Vec<String> =
        dropped.iter().map(|f| f.file_name().unwrap_or_default().to_string_lossy().into_owned()).collect();
    if !gone.is_empty() {
        notes.warn(format!(
            "removed {} (the campaign's tables are now {format}, as --format asked)",
            gone.join(", ")
        ));
    }
    Ok(())
}

/// The table files of `names` that `dir` holds (in either format).
pub fn written<'a>(dir: &Path, names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut found = Vec::new();
    for name in names {
        for file in analysis::io::table_files(Path::new(name)) {
            if dir.join(&file).is_file() {
                found.push(file.display().to_string());
            }
        }
    }
    found
}

/// Computes every aggregate of `rows`, writes the files into `out` in
/// `format` and returns the report to print.
pub fn write_aggregates(
    out: &Path,
    rows: &[RunRow],
    info: &CampaignInfo,
    provenance: &Provenance,
    format: TableFormat,
) -> Result<String, Failure> {
    let w = Writer { out, provenance, format };
    let finals = tables::final_regimes(rows);
    let over_time = tables::regimes_over_time(rows, info.window_days, &info.report_years);
    let decel = tables::time_summaries(rows, |r| r.deceleration_days, |r| r.deceleration_efold_days);
    let settled = tables::time_summaries(rows, |r| r.final_regime_days, |_| None);
    let cross = tables::cross_table(rows, MAX_CROSS_CELLS);
    // Beside `group`, the quantities that define the groups, so that a
    // table can be plotted against them without parsing labels.
    let defining = tables::group_factors(rows);
    let grouped =
        |columns| tables::with_object_columns(tables::with_group_columns(columns, &defining), &info.objects);
    w.write(FILES[0], grouped(tables::regime_columns(&finals, false)))?;
    w.write(FILES[1], grouped(tables::regime_columns(&over_time, true)))?;
    w.write(FILES[2], grouped(tables::deceleration_columns(&decel)))?;
    w.write(FILES[3], grouped(tables::settling_columns(&settled)))?;
    let names = Names::new(&info.name, &info.objects, Face::Plain);
    let mut text = [
        report::final_regimes(&finals, &names),
        report::regimes_over_time(&over_time, &names),
        report::deceleration(&decel, &names),
        report::settling(&settled, &names),
    ]
    .join("\n");
    if info.objects.is_empty() {
        w.remove(FILES[6])?;
    } else {
        let population = tables::population_summary(&over_time);
        w.write(FILES[6], tables::population_columns(&population))?;
        text.push('\n');
        text.push_str(&report::population(&population, info.objects.len()));
    }
    match cross {
        Some(cells) => {
            w.write(FILES[4], tables::cross_columns(&cells))?;
            text.push('\n');
            text.push_str(&report::cross_tables(&cells));
        }
        None => {
            // Not a factorial design: no cross table, and no stale one left.
            w.remove(FILES[4])?;
            text.push_str(
                "\n(no cross table: it needs named moment directions, and the orbit, |m| and F as levels or fixed, not drawn)\n",
            );
        }
    }
    // Rank correlations with the factors the runs' designs varied: the
    // factor columns every run has (a factor varied in some cells only has
    // no value in the others' runs, and is left out). In a population the
    // factors mix objects of other scales (a tonne and eight), so
    // correlations over all runs would say more about the table than about
    // the uncertainty: none.
    let ranks = if info.objects.is_empty() { rank_correlations(rows) } else { vec![] };
    if ranks.is_empty() {
        w.remove(FILES[5])?;
    } else {
        w.write(FILES[5], tables::rank_columns(&ranks))?;
        text.push('\n');
        text.push_str(&report::rank_correlations(&ranks));
    }
    // What decides the regime, for any design but Saltelli's (whose
    // sensitivity.arrow, written with its Sobol' indices, has these rows
    // too) and Morris's (whose points are trajectories on a grid of a few
    // levels, not a sample of the inputs: it has its screening instead).
    let morris = crate::morris::is_morris(rows, info);
    if !crate::sensitivity::is_saltelli(rows) && !morris {
        let deltas = crate::sensitivity::deltas(rows, info, provenance.seed)?;
        if deltas.is_empty() {
            w.remove("sensitivity.arrow")?;
        } else {
            let batch = analysis::io::sensitivity_batch(&[], &deltas, provenance)
                .map_err(|e| Failure::Run(format!("sensitivity.arrow: {e}")))?;
            write_table(&out.join("sensitivity.arrow"), &[batch], format)
                .map_err(|e| Failure::Run(e.to_string()))?;
            text.push_str(&crate::sensitivity::delta_report(&deltas));
        }
    }
    // A Morris campaign's screening.
    if crate::morris::is_morris(rows, info) {
        let screening = crate::morris::morris_rows(rows, info, provenance.seed);
        w.write("morris.arrow", crate::morris::morris_columns(&screening))?;
        text.push_str(&crate::morris::morris_report(&screening, info.morris_levels.unwrap_or(4)));
    } else {
        w.remove("morris.arrow")?;
    }
    Ok(text)
}

/// The rank correlations of the outputs with the factor columns every run
/// of `rows` has (none when there are none).
fn rank_correlations(rows: &[RunRow]) -> Vec<tables::RankCorrelation> {
    let names: Vec<String> =
        factor_columns(rows).into_iter().filter(|c| rows.iter().all(|r| r.factor(c).is_some())).collect();
    if names.is_empty() {
        return vec![];
    }
    let factors: Vec<Vec<f64>> =
        rows.iter().map(|r| names.iter().map(|c| r.factor(c).expect("every run has it")).collect()).collect();
    tables::rank_correlations(rows, &names, &factors)
}

/// Refuses a shard's directory where a whole campaign's tables or figures
/// are asked for: they would describe a part of it as if it were all
/// (`despin run --shard` writes none of its own for that reason).
pub fn whole_campaign(dir: &Path) -> Result<(), Failure> {
    let manifest = crate::campaign::directory::CampaignDir::at(dir).existing_manifest()?;
    match manifest {
        Some(m) if m.shard != crate::campaign::shard::Shard::ALL => Err(Failure::Input(format!(
            "{}: holds shard {} of its campaign, whose tables and figures would describe a part as the whole: `despin merge -o DIR SHARD_DIRS...` gathers the shards and writes the campaign's",
            dir.display(),
            m.shard
        ))),
        _ => Ok(()),
    }
}

/// A campaign as runs.arrow holds it: its rows, the campaign information
/// of its metadata, and the file's provenance.
pub type ReadCampaign = (Vec<RunRow>, CampaignInfo, Provenance);

/// [`read_campaign`] of a whole campaign, for its tables and figures: a
/// shard's directory is refused ([`whole_campaign`]).
pub fn read_whole_campaign(dir: &Path) -> Result<ReadCampaign, Failure> {
    let campaign = read_campaign(dir)?;
    whole_campaign(dir)?;
    Ok(campaign)
}

/// A finished campaign read back from DIR/runs.arrow alone (the scenario
/// is never parsed or expanded again).
pub fn read_campaign(dir: &Path) -> Result<ReadCampaign, Failure> {
    let path = dir.join("runs.arrow");
    if !path.is_file() {
        // A campaign under way, or stopped, has its manifest and no
        // runs.arrow until its last run is in.
        let campaign = crate::campaign::directory::CampaignDir::at(dir);
        let why = if !campaign.manifest_path().is_file() {
            "no runs.arrow here (is it a campaign directory written by `despin run`?)".to_string()
        } else if campaign.is_live() {
            format!(
                "the campaign is still running (a despin holds its lock), and its runs.arrow comes when its last run is in; `despin status {}` says how far it is",
                dir.display()
            )
        } else {
            format!(
                "the campaign is not finished (it has no runs.arrow yet); `despin status {}` says how far it is and how to continue it",
                dir.display()
            )
        };
        return Err(Failure::Input(format!("{}: {why}", dir.display())));
    }
    let (rows, metadata) = read_runs(&path).map_err(|e| {
        // A damaged runs.arrow of a campaign whose chunks are on disk is
        // written again by a resume (one of another format is not: its
        // chunks are of that format too).
        let damaged = matches!(e.kind, ReadErrorKind::Damaged | ReadErrorKind::Contents);
        let rebuild = damaged && dir.join("manifest.toml").is_file() && dir.join("chunks").is_dir();
        Failure::Input(if rebuild {
            format!(
                "{e}; `despin run {} -o {} --resume` writes it again from chunks/",
                dir.join("scenario.toml").display(),
                dir.display()
            )
        } else {
            e.to_string()
        })
    })?;
    let (info, provenance) = described(&path, &metadata)?;
    analysis::runs::check_windows(&path, &rows, info.window_days)?;
    Ok((rows, info, provenance))
}

/// What the metadata of the runs.arrow at `path` says of its campaign: what
/// its readers need, and its provenance (no scenario parsed).
pub fn described(
    path: &Path,
    metadata: &std::collections::HashMap<String, String>,
) -> Result<(CampaignInfo, Provenance), Failure> {
    let field = |key: &str| {
        metadata
            .get(key)
            .cloned()
            .ok_or_else(|| Failure::Input(format!("{}: no {key} in its metadata", path.display())))
    };
    let text = field("despin.scenario")?;
    let seed: u64 = field("despin.seed")?
        .parse()
        .map_err(|e| Failure::Input(format!("{}: despin.seed: {e}", path.display())))?;
    let info = campaign_info(path, metadata)?;
    let provenance =
        Provenance { version: field("despin.version")?, scenario: text, seed, extra: info.entries() };
    Ok((info, provenance))
}
