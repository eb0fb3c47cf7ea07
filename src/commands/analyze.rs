//! `despin analyze DIR`: every aggregate table (and a Saltelli campaign's
//! Sobol' indices) again from runs.arrow alone.

use std::path::Path;

use analysis::io::TableFormat;

use crate::Failure;
use crate::aggregates::{FILES, ReadCampaign, dropped_files, remove_dropped, write_aggregates, written};
use crate::campaign::directory::CampaignDir;
use crate::notes::{Note, Notes};

/// Recomputes the tables of the finished campaign in `dir` from its
/// runs.arrow alone (`campaign`, as read), in `format`: the aggregates and,
/// for a Saltelli campaign, the Sobol' indices. Returns the report to print.
fn analyze(
    dir: &Path,
    (rows, info, provenance): ReadCampaign,
    format: TableFormat,
    notes: &Notes,
) -> Result<String, Failure> {
    let mut report = write_aggregates(dir, &rows, &info, &provenance, format)?;
    if crate::sensitivity::is_saltelli(&rows) {
        // A Saltelli campaign's indices, from the same rows alone.
        report.push('\n');
        report += &crate::sensitivity::write_sensitivity(
            dir,
            &rows,
            &info,
            &provenance.scenario,
            provenance.seed,
            format,
            notes,
        )?;
    }
    Ok(report)
}

/// `despin analyze DIR`, writing the tables in `format` (None: the
/// format the campaign remembers).
pub fn analyze_command(dir: &Path, format: Option<TableFormat>) -> Result<(), Failure> {
    let notes = Notes::printing();
    notes.say(Note::Report(analyze_campaign(dir, format, &notes)?));
    let written = written(dir, FILES.iter().chain(&["sensitivity.arrow", "morris.arrow"]).copied());
    notes.summary(format!("despin: wrote {} in {}", written.join(", "), dir.display()));
    Ok(())
}

/// [`analyze`] as `despin analyze DIR` and Python's `analyze` do it: in
/// the format asked for or the one the campaign remembers, which is kept in
/// its manifest; the files of a dropped format are removed and named.
/// Returns the report.
pub fn analyze_campaign(dir: &Path, format: Option<TableFormat>, notes: &Notes) -> Result<String, Failure> {
    // Read before anything is written: a directory that is no campaign is
    // refused as it is.
    let campaign = crate::aggregates::read_whole_campaign(dir)?;
    let format = CampaignDir::at(dir).settle_format(format)?;
    let dropped = dropped_files(dir, format);
    let report = analyze(dir, campaign, format, notes)?;
    remove_dropped(&dropped, format, notes)?;
    Ok(report)
}
