//! `despin simulate`: one run of a scenario, its full trajectory to a file.

use std::path::{Path, PathBuf};
use std::time::Instant;

use analysis::io::{TableFormat, per_orbit_batch, trajectory_batch, write_table_files};
use arrow::array::RecordBatch;

use crate::campaign::pipeline;
use crate::{Failure, LoadedScenario, load_scenario};

/// The format a file named `path` asks for when none is given: Parquet for
/// a name ending in `.parquet`, else Arrow.
pub fn format_of(path: &Path) -> TableFormat {
    if path.extension().is_some_and(|e| e == "parquet") { TableFormat::Parquet } else { TableFormat::Arrow }
}

/// One run integrated with its full trajectory.
pub struct Simulated {
    /// The trajectory table (trajectory.arrow's columns and metadata).
    pub trajectory: RecordBatch,
    /// The per-orbit statistics (`--orbits`' columns and metadata).
    pub per_orbit: RecordBatch,
    /// What the command line prints when it is done: steps, evaluations,
    /// the final omega/omega_0 and regime.
    pub report: String,
    /// Why the run failed, if it did (the tables then hold it up to then).
    pub failure: Option<String>,
}

/// Integrates run `run` of `loaded` with its trajectory. A run that fails
/// numerically is not an error here: see [`Simulated::failure`]. Setting
/// `cancel` stops it within a step ([`Failure::Interrupted`]).
pub fn simulate_run(
    loaded: &LoadedScenario,
    run: u64,
    cancel: &std::sync::atomic::AtomicBool,
) -> Result<Simulated, Failure> {
    let scenario = &loaded.scenario;
    let count = scenario.run_count();
    let spec = scenario.run(run).ok_or_else(|| {
        Failure::Input(format!("--run {run}: {} has runs 0..{} ({count} in all)", loaded.source, count - 1))
    })?;
    if let Some((key, why)) = &spec.refused {
        return Err(Failure::Input(format!("{}: run {run}: {key}: {why}", loaded.source)));
    }
    let start = Instant::now();
    let params = spec.params().map_err(|e| Failure::Input(format!("run {run}: {e}")))?;
    let result = engine::simulate_cancellable(&params, &spec.initial_state, &spec.config, cancel)
        .ok_or_else(|| {
            Failure::Interrupted(format!("interrupted: run {run} of {} was stopped", loaded.source))
        })?;
    let wall = start.elapsed().as_secs_f64();
    let status = result.outcome.reason().unwrap_or_else(|| "completed".into());
    let c = result.outcome.reason().is_none().then(|| {
        let settings = pipeline::settings_of(&pipeline::campaign_info(scenario));
        analysis::regimes::classify_run(&result.per_orbit, spec.config.horizon_days, &settings)
    });
    let classified = c.as_ref().map_or(String::new(), |c| {
        format!(
            "; final regime {}, deceleration {}",
            c.regime.name(),
            c.deceleration.end_days.map_or("not ended".into(), |d| format!("ended at {d:.0} days"))
        )
    });
    let mut provenance = pipeline::run_provenance(
        &pipeline::provenance(loaded),
        &spec,
        c.as_ref().map(|c| c.regime),
        c.as_ref().and_then(|c| c.deceleration.end_days),
    );
    provenance.extra.push(("outcome".into(), status.clone()));
    let trajectory =
        trajectory_batch(&result.samples, &provenance).map_err(|e| Failure::Run(e.to_string()))?;
    let per_orbit =
        per_orbit_batch(&result.per_orbit, &provenance).map_err(|e| Failure::Run(e.to_string()))?;
    let report = format!(
        "{status} in {wall:.2} s: {} steps ({} rejected), {} rhs evaluations; final omega/omega_0 {:.3}{classified}",
        result.stats.steps,
        result.stats.rejected,
        result.stats.rhs_evaluations,
        result.samples.last().map_or(f64::NAN, |s| s.omega_ratio),
    );
    Ok(Simulated { trajectory, per_orbit, report, failure: result.outcome.reason() })
}

/// Runs `run` of `scenario_arg` and writes its trajectory to `output` (and
/// its per-orbit statistics to `orbits`), in `format` (by default the one
/// `output`'s extension names). Returns the trajectory files written and
/// the per-orbit statistics (for the figure).
pub fn simulate_command(
    scenario_arg: &str,
    run: u64,
    output: &Path,
    orbits: Option<&Path>,
    format: Option<TableFormat>,
) -> Result<(Vec<PathBuf>, RecordBatch), Failure> {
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
    let done = simulate_run(&loaded, run, &std::sync::atomic::AtomicBool::new(false))?;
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
