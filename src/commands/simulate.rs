//! `despin simulate`: one run with its trajectory, written to a file.

use analysis::io::{TableFormat, write_table_files};
use arrow::array::RecordBatch;
use std::path::{Path, PathBuf};

use crate::simulate::*;
use crate::{Failure, load_scenario};

/// The table file a name given on the command line means: itself where it
/// ends in `.arrow` or `.parquet`, else the name with `.arrow` added (so
/// `-o run_0.5` writes `run_0.5.arrow`, not `run_0.arrow`, which a second
/// name such as `run_0.25` would have overwritten).
pub fn table_name(path: &Path) -> PathBuf {
    match path.extension().and_then(|e| e.to_str()) {
        Some("arrow" | "parquet") => path.to_path_buf(),
        _ => added_extension(path, "arrow"),
    }
}

/// Runs `run` of `scenario_arg` and writes its trajectory to `output` (and
/// its per-orbit statistics to `orbits`), in `format` (by default the one
/// `output`'s extension names); with `torques`, each torque beside the
/// run in both tables. Returns the trajectory files written and
/// the per-orbit statistics (for the figure).
pub fn simulate_command(
    scenario_arg: &str,
    run: u64,
    output: &Path,
    orbits: Option<&Path>,
    format: Option<TableFormat>,
    torques: bool,
) -> Result<(Vec<PathBuf>, RecordBatch), Failure> {
    let (output, orbits) = (table_name(output), orbits.map(table_name));
    let (output, orbits) = (output.as_path(), orbits.as_deref());
    let format = format.unwrap_or_else(|| format_of(output));
    let loaded = load_scenario(scenario_arg)?;
    let scenario = &loaded.scenario;
    for path in std::iter::once(output).chain(orbits) {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty())
            && !parent.is_dir()
        {
            return Err(Failure::Input(format!(
                "{}: the directory {} does not exist",
                path.display(),
                parent.display()
            )));
        }
    }
    if let Some(spec) = scenario.run(run) {
        crate::errln!(
            "despin: simulating run {run} of {} ({} runs): rho0 {:.2} deg, sigma0 {:.2} deg, {:.1} years",
            loaded.source,
            scenario.run_count(),
            spec.rho0_deg,
            spec.sigma0_deg,
            spec.config.horizon_days / engine::constants::DAYS_PER_YEAR
        );
    }
    let done = simulate_run(&loaded, run, torques, &std::sync::atomic::AtomicBool::new(false))?;
    let written = write_table_files(output, std::slice::from_ref(&done.trajectory), format)
        .map_err(|e| Failure::Run(e.to_string()))?;
    if let Some(path) = orbits {
        write_table_files(path, std::slice::from_ref(&done.per_orbit), format)
            .map_err(|e| Failure::Run(e.to_string()))?;
    }
    crate::errln!("despin: {}", done.report);
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    crate::errln!("despin: wrote {} ({} samples)", names.join(" and "), done.trajectory.num_rows());
    if let Some(reason) = done.failure {
        return Err(Failure::Run(format!(
            "run {run} failed: {reason} (the trajectory up to then is in the file)"
        )));
    }
    Ok((written, done.per_orbit))
}
