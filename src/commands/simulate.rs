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

/// Whether two names are one file: the same name in the same directory
/// (`t.arrow` and `./t.arrow`); the directories exist (checked before).
fn same_file(a: &Path, b: &Path) -> bool {
    let place = |p: &Path| {
        let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        (dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf()), p.file_name().map(|n| n.to_owned()))
    };
    place(a) == place(b)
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
    let (given, given_orbits) = (output, orbits);
    let (output, orbits) = (table_name(output), orbits.map(table_name));
    let (output, orbits) = (output.as_path(), orbits.as_deref());
    let format = format.unwrap_or_else(|| format_of(output));
    let files = |path: &Path| -> Vec<PathBuf> {
        format.extensions().iter().map(|ext| path.with_extension(ext)).collect()
    };
    // Every file this run will write, checked before it runs: a name that
    // is a directory, a directory that is not there, and the per-orbit
    // statistics named as the trajectory (the one file would overwrite the
    // other) are refused.
    let trajectory_files = files(output);
    let orbit_files = orbits.map(files).unwrap_or_default();
    for (option, name, path) in std::iter::once(("-o", given, output))
        .chain(given_orbits.zip(orbits).map(|(name, path)| ("--orbits", name, path)))
    {
        if name.is_dir() || name.as_os_str().to_string_lossy().ends_with(std::path::MAIN_SEPARATOR) {
            let example = name.join(if option == "-o" { "trajectory.arrow" } else { "orbits.arrow" });
            return Err(Failure::Input(format!(
                "{option} {}: is a directory; {option} names a file (e.g. {})",
                name.display(),
                example.display()
            )));
        }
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
    for file in trajectory_files.iter().chain(&orbit_files) {
        if file.is_dir() {
            return Err(Failure::Input(format!(
                "{}: is a directory, where a table is to go",
                file.display()
            )));
        }
    }
    if let Some(clash) = orbit_files.iter().find(|o| trajectory_files.iter().any(|t| same_file(o, t))) {
        return Err(Failure::Input(format!(
            "--orbits {}: the trajectory's file too ({}); give the per-orbit statistics another name",
            given_orbits.unwrap_or(Path::new("")).display(),
            clash.display()
        )));
    }
    let loaded = load_scenario(scenario_arg)?;
    let scenario = &loaded.scenario;
    if let Some(spec) = scenario.run(run) {
        crate::errln!(
            "despin: simulating run {run} of {} ({} runs): rho0 {:.2} deg, sigma0 {:.2} deg, {}",
            loaded.source,
            scenario.run_count(),
            spec.rho0_deg,
            spec.sigma0_deg,
            span(spec.config.horizon_days)
        );
    }
    let done = simulate_run(&loaded, run, torques, &std::sync::atomic::AtomicBool::new(false))?;
    let written = write_table_files(output, std::slice::from_ref(&done.trajectory), format)
        .map_err(|e| Failure::Run(e.to_string()))?;
    let orbit_files = match orbits {
        Some(path) => write_table_files(path, std::slice::from_ref(&done.per_orbit), format)
            .map_err(|e| Failure::Run(e.to_string()))?,
        None => Vec::new(),
    };
    crate::errln!("despin: {}", done.report);
    let names =
        |files: &[PathBuf]| files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(" and ");
    crate::errln!("despin: wrote {} ({} samples)", names(&written), done.trajectory.num_rows());
    if !orbit_files.is_empty() {
        crate::errln!("despin: wrote {} ({} orbits)", names(&orbit_files), done.per_orbit.num_rows());
    }
    if let Some(reason) = done.failure {
        return Err(Failure::Run(format!(
            "run {run} failed: {reason} (the trajectory up to then is in the file)"
        )));
    }
    Ok((written, done.per_orbit))
}

/// A horizon as a person reads it: in years from a tenth of one, else in
/// days (a horizon of 0.01 years is not "0.0 years").
fn span(days: f64) -> String {
    let years = days / engine::constants::DAYS_PER_YEAR;
    if years >= 0.1 { format!("{years:.1} years") } else { format!("{days:.3} days") }
}
