//! `despin simulate`: one run of a scenario, its full trajectory to a file.

use std::path::{Path, PathBuf};
use std::time::Instant;

use analysis::io::{TableFormat, per_orbit_batch, trajectory_batch, write_table_files};

use crate::campaign::pipeline;
use crate::{Failure, load_scenario};

/// The format a file named `path` asks for when none is given: Parquet for
/// a name ending in `.parquet`, else Arrow.
pub fn format_of(path: &Path) -> TableFormat {
    if path.extension().is_some_and(|e| e == "parquet") { TableFormat::Parquet } else { TableFormat::Arrow }
}

/// Runs `run` of `scenario_arg` and writes its trajectory to `output` (and
/// its per-orbit statistics to `orbits`), in `format` (by default the one
/// `output`'s extension names). Returns the trajectory files written.
pub fn simulate_command(
    scenario_arg: &str,
    run: u64,
    output: &Path,
    orbits: Option<&Path>,
    format: Option<TableFormat>,
) -> Result<Vec<PathBuf>, Failure> {
    let format = format.unwrap_or_else(|| format_of(output));
    let loaded = load_scenario(scenario_arg)?;
    let scenario = &loaded.scenario;
    let count = scenario.run_count();
    let spec = scenario.run(run).ok_or_else(|| {
        Failure::Input(format!("--run {run}: {} has runs 0..{} ({count} in all)", loaded.source, count - 1))
    })?;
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
    eprintln!(
        "despin: simulating run {run} of {} ({count} runs): rho0 {:.2} deg, sigma0 {:.2} deg, {:.1} years",
        loaded.source,
        spec.rho0_deg,
        spec.sigma0_deg,
        spec.config.horizon_days / engine::constants::DAYS_PER_YEAR
    );
    let start = Instant::now();
    let params = spec.params().map_err(|e| Failure::Input(format!("run {run}: {e}")))?;
    let result = engine::simulate(&params, &spec.initial_state, &spec.config);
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
        &pipeline::provenance(&loaded),
        &spec,
        c.as_ref().map(|c| c.regime),
        c.as_ref().and_then(|c| c.deceleration.end_days),
    );
    provenance.extra.push(("outcome".into(), status.clone()));
    let batch = trajectory_batch(&result.samples, &provenance).map_err(|e| Failure::Run(e.to_string()))?;
    let written = write_table_files(output, &[batch], format).map_err(|e| Failure::Run(e.to_string()))?;
    if let Some(path) = orbits {
        let batch =
            per_orbit_batch(&result.per_orbit, &provenance).map_err(|e| Failure::Run(e.to_string()))?;
        write_table_files(path, &[batch], format).map_err(|e| Failure::Run(e.to_string()))?;
    }
    let last = result.samples.last();
    eprintln!(
        "despin: {status} in {wall:.2} s: {} steps ({} rejected), {} rhs evaluations; final omega/omega_0 {:.3}{classified}",
        result.stats.steps,
        result.stats.rejected,
        result.stats.rhs_evaluations,
        last.map_or(f64::NAN, |s| s.omega_ratio),
    );
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    eprintln!("despin: wrote {} ({} samples)", names.join(" and "), result.samples.len());
    if let Some(reason) = result.outcome.reason() {
        return Err(Failure::Run(format!(
            "run {run} failed: {reason} (the trajectory up to then is in the file)"
        )));
    }
    Ok(written)
}
