//! `despin simulate`: one run of a scenario, its full trajectory to a file.

use std::path::Path;
use std::time::Instant;

use analysis::io::{TableFormat, per_orbit_batch, per_orbit_with_torques, trajectory_batch, with_torques};
use arrow::array::RecordBatch;

use crate::campaign::pipeline;
use crate::{Failure, LoadedScenario};

/// The format a file named `path` asks for when none is given: Parquet for
/// a name ending in `.parquet`, else Arrow.
pub fn format_of(path: &Path) -> TableFormat {
    if path.extension().is_some_and(|e| e == "parquet") { TableFormat::Parquet } else { TableFormat::Arrow }
}

/// `path` with `.ext` added after its whole name (where
/// `Path::with_extension` would replace what follows its last dot:
/// `run_0.5` is `run_0.5.png`, not `run_0.png`).
pub fn added_extension(path: &Path, ext: &str) -> std::path::PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".");
    name.push(ext);
    name.into()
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

/// Integrates run `run` of `loaded` with its trajectory (and, with
/// `torques`, each torque beside it: [`with_torques`]). A run that fails
/// numerically is not an error here: see [`Simulated::failure`]. Setting
/// `cancel` stops it within a step ([`Failure::Interrupted`]).
pub fn simulate_run(
    loaded: &LoadedScenario,
    run: u64,
    torques: bool,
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
    let (y0, config) = (&spec.initial_state, &spec.config);
    let (mut result, record) = if torques {
        engine::diagnostics::simulate_with_torques(&params, y0, config, cancel).map(|(r, t)| (r, Some(t)))
    } else {
        engine::simulate_cancellable(&params, y0, config, cancel).map(|r| (r, None))
    }
    .ok_or_else(|| {
        Failure::Interrupted(format!("interrupted: run {run} of {} was stopped", loaded.source))
    })?;
    // Each orbit's eclipse fraction from the orbit and the Sun, not from
    // the steps' trapezoid, which a slow run's long steps make coarse.
    engine::set_eclipse_fractions(&params, &mut result.per_orbit, result.final_t_s);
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
    let arrow = |e: arrow::error::ArrowError| Failure::Run(e.to_string());
    let mut trajectory = trajectory_batch(&result.samples, &provenance).map_err(arrow)?;
    let mut per_orbit = per_orbit_batch(&result.per_orbit, &provenance).map_err(arrow)?;
    if let Some(record) = &record {
        trajectory = with_torques(&trajectory, &record.samples).map_err(arrow)?;
        per_orbit = per_orbit_with_torques(&per_orbit, &record.orbits).map_err(arrow)?;
    }
    // The state where the run ended (the horizon, unless it failed), not
    // the last sample's, which is the last multiple of the sample interval.
    let last = engine::observables::observe(&params, result.final_t_s, &result.final_state);
    let report = format!(
        "{status} in {wall:.2} s: {} steps ({} rejected), {} rhs evaluations; final omega/omega_0 {:.3} (at {:.3} days){classified}",
        result.stats.steps,
        result.stats.rejected,
        result.stats.rhs_evaluations,
        last.omega_ratio,
        result.final_t_s / engine::constants::SECONDS_PER_DAY,
    );
    Ok(Simulated { trajectory, per_orbit, report, failure: result.outcome.reason() })
}
