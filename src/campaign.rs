//! `despin run` and `despin merge`: campaigns of many runs, in parallel,
//! streamed to disk in chunks, resumable and shardable.
//!
//! Layout of a campaign directory:
//! - `manifest.toml`: what the campaign is (scenario hash, seed, runs,
//!   shard, chunk size); a resume must match it;
//! - `scenario.toml`: the exact scenario text;
//! - `chunks/chunk-NNNNNN.arrow`: the finished rows of run ids
//!   `[c * chunk, (c + 1) * chunk)` that belong to this shard, each written
//!   to a temporary name and renamed, so a chunk on disk is complete;
//! - `runs.arrow`: every row in run-index order, in batches of
//!   [`RUNS_BATCH_ROWS`] rows (the same bytes whatever the threads, shards,
//!   chunk size or interruptions);
//! - `timings.csv`: wall time of each run (kept out of runs.arrow).

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use analysis::io::{Provenance, write_arrow_file};
use analysis::regimes::{Regime, RunClassification, Settings, classify_run};
use analysis::runs::{RunRow, read_runs, runs_batch};
use sampling::{RunSpec, Scenario};

use crate::schedule::Schedule;
use crate::{Failure, LoadedScenario, load_scenario};

/// Runs per chunk unless told otherwise.
pub const DEFAULT_CHUNK: u64 = 64;

/// Rows per record batch of runs.arrow: fixed, so that its bytes depend on
/// neither the chunk size, nor threads, shards or resumes.
pub const RUNS_BATCH_ROWS: u64 = 1024;

/// A shard `K/N`: the runs whose index i has i mod N = K - 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, 1-based.
    pub k: u64,
    /// N.
    pub n: u64,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n) = s.split_once('/').ok_or_else(|| format!("`{s}`: a shard is K/N, e.g. 2/8"))?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| format!("`{s}`: K is not a number"))?,
            n.trim().parse().map_err(|_| format!("`{s}`: N is not a number"))?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(format!("`{s}`: need 1 <= K <= N"));
        }
        Ok(Shard { k, n })
    }
}

/// What `despin run` was asked.
pub struct RunArgs {
    /// Scenario path or embedded name.
    pub scenario: String,
    /// Output directory.
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Continue what is on disk.
    pub resume: bool,
    /// Run one shard only.
    pub shard: Option<Shard>,
    /// Runs per chunk.
    pub chunk: u64,
    /// Runs integrated side by side per thread (a matter of speed only:
    /// every width gives the same bytes).
    pub lanes: engine::LaneWidth,
}

/// The manifest: what a campaign directory holds.
#[derive(Clone, Debug, PartialEq)]
struct Manifest {
    scenario_hash: String,
    seed: u64,
    runs: u64,
    shard: Shard,
    chunk: u64,
}

impl Manifest {
    fn text(&self) -> String {
        format!(
            "# despin campaign manifest: a resume must match it\nscenario_hash = \"{}\"\nseed = {}\nruns = {}\nshard = \"{}/{}\"\nchunk = {}\n",
            self.scenario_hash, self.seed, self.runs, self.shard.k, self.shard.n, self.chunk
        )
    }

    fn parse(text: &str) -> Option<Manifest> {
        let t: toml::Table = toml::from_str(text).ok()?;
        let shard: Shard = t.get("shard")?.as_str()?.parse().ok()?;
        Some(Manifest {
            scenario_hash: t.get("scenario_hash")?.as_str()?.to_string(),
            seed: t.get("seed")?.as_integer()? as u64,
            runs: t.get("runs")?.as_integer()? as u64,
            shard,
            chunk: t.get("chunk")?.as_integer()? as u64,
        })
    }
}

/// FNV-1a, 64 bits: enough to tell two scenario texts apart.
fn text_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn input(msg: String) -> Failure {
    Failure::Input(msg)
}

fn run_err(msg: String) -> Failure {
    Failure::Run(msg)
}

pub(crate) fn provenance(loaded: &LoadedScenario) -> Provenance {
    Provenance {
        version: env!("CARGO_PKG_VERSION").into(),
        scenario: loaded.text.clone(),
        seed: loaded.scenario.seed,
        extra: vec![],
    }
}

/// The provenance of one run's trajectory (from a campaign or `simulate`):
/// the campaign's, plus the run's id and seed and, when it was classified,
/// its regime and deceleration time.
pub(crate) fn run_provenance(
    base: &Provenance,
    spec: &RunSpec,
    regime: Option<&str>,
    deceleration_days: Option<f64>,
) -> Provenance {
    let mut p = base.clone();
    p.extra.push(("run_id".into(), spec.run_id.to_string()));
    p.extra.push(("run_seed".into(), spec.seed.to_string()));
    if let Some(regime) = regime {
        p.extra.push(("regime".into(), regime.into()));
    }
    if let Some(d) = deceleration_days {
        p.extra.push(("deceleration_days".into(), format!("{d}")));
    }
    p
}

/// The classification settings of a scenario's `[analysis]` section.
pub fn settings_of(scenario: &sampling::Scenario) -> Settings {
    let a = &scenario.analysis;
    Settings {
        window_days: a.window_years * engine::constants::DAYS_PER_YEAR,
        end_omega: a.deceleration_end_omega,
        ..Settings::default()
    }
}

/// Integrates one run on the scalar path, classifies it with `settings`
/// and makes its row; a panic or a numerical failure becomes a `failed` row
/// with its reason. The same row as the run gets in a batch
/// ([`crate::schedule`]): the lanes give every run the scalar bits.
///
/// With a campaign directory and provenance, it also writes the run's
/// trajectory into `trajectories/run-NNNNNN.arrow` when the scenario's
/// `[output]` asks; a trajectory that cannot be written fails the run.
pub fn compute_row(spec: &RunSpec, settings: &Settings, dir: Option<(&Path, &Provenance)>) -> (RunRow, f64) {
    let start = Instant::now();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        // The integration always steps onto the sample times, wanted or not,
        // so that a run is the same steps (and, chaotic as it may be, the
        // same trajectory) in a campaign and in `despin simulate`.
        engine::simulate(&spec.params, &spec.initial_state, &spec.config)
    }));
    finish_row(spec, settings, result, start, dir)
}

/// The row of `spec` from its integration `result` (a caught panic is
/// recorded as a failure), classified with `settings`, and its wall time
/// since `start`; writes its trajectory when asked (see [`compute_row`]).
pub(crate) fn finish_row(
    spec: &RunSpec,
    settings: &Settings,
    result: std::thread::Result<engine::RunResult>,
    start: Instant,
    dir: Option<(&Path, &Provenance)>,
) -> (RunRow, f64) {
    let wanted = dir.filter(|_| spec.write_trajectory);
    let mut samples = Vec::new();
    let result = result.map(|mut run| {
        // The row needs only the statistics: move the samples out, not copy them.
        samples = std::mem::take(&mut run.samples);
        run
    });
    let mut row = row_of(spec, settings, result);
    if let Some((out, provenance)) = wanted {
        let provenance = run_provenance(provenance, spec, row.regime.as_deref(), row.deceleration_days);
        let path = out.join("trajectories").join(format!("run-{:06}.arrow", spec.run_id));
        let written = analysis::io::trajectory_batch(&samples, &provenance)
            .map_err(|e| e.to_string())
            .and_then(|b| write_arrow_file(&path, &[b]).map_err(|e| e.to_string()));
        if let Err(e) = written {
            row.status = "failed".into();
            row.error = Some(format!("trajectory not written: {e}"));
        }
    }
    (row, start.elapsed().as_secs_f64())
}

/// The row of `spec` from its integration `result`; a caught panic (in the
/// integration or in the classification) is recorded as a failure, never
/// propagated.
fn row_of(spec: &RunSpec, settings: &Settings, result: std::thread::Result<engine::RunResult>) -> RunRow {
    let f = spec.params.body.magnetic_tensor;
    let m = spec.params.body.residual_moment;
    let j = spec.params.body.inertia;
    let mut row = RunRow {
        run_id: spec.run_id,
        seed: spec.seed,
        group: spec.group.clone(),
        altitude_km: spec.elements.altitude_km,
        inclination_deg: spec.elements.inclination_deg,
        inertia: [j.x, j.y, j.z],
        tensor: [f[(0, 0)], f[(1, 1)], f[(2, 2)], f[(0, 1)], f[(0, 2)], f[(1, 2)]],
        moment: [m.x, m.y, m.z],
        omega_initial_deg_s: spec.omega_initial_deg_s,
        rho0_deg: spec.rho0_deg,
        sigma0_deg: spec.sigma0_deg,
        horizon_days: spec.config.horizon_days,
        status: "ok".into(),
        ..RunRow::default()
    };
    let why = |panic: Box<dyn std::any::Any + Send>| {
        panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into())
    };
    match result {
        Err(panic) => {
            row.status = "failed".into();
            row.error = Some(format!("internal error: {}", why(panic)));
        }
        Ok(run) => {
            row.steps = run.stats.steps;
            row.rhs_evaluations = run.stats.rhs_evaluations;
            if let Some(reason) = run.outcome.reason() {
                row.status = "failed".into();
                row.error = Some(reason);
            } else {
                let horizon = spec.config.horizon_days;
                match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    classify_run(&run.per_orbit, horizon, settings)
                })) {
                    Ok(c) => fill_classification(&mut row, &c),
                    Err(panic) => {
                        row.status = "failed".into();
                        row.error = Some(format!("internal error: {}", why(panic)));
                    }
                }
            }
        }
    }
    row
}

/// Copies a run's classification into its row (NaN features become nulls).
fn fill_classification(row: &mut RunRow, c: &RunClassification) {
    let finite = |x: f64| x.is_finite().then_some(x);
    let f = &c.features;
    row.regime = Some(c.regime.name().into());
    row.deceleration_days = c.deceleration.end_days;
    row.deceleration_efold_days = c.deceleration.efold_days;
    row.final_omega_mean = finite(f.omega_mean);
    row.final_omega_std = finite(f.omega_std);
    row.final_regime_days = c.final_regime_days;
    row.final_omega_swing = finite(f.omega_swing);
    row.final_rho_cone_deg = finite(f.rho_cone);
    row.final_vertical_deg = finite(f.vertical_max);
    row.final_theta_range_deg = finite(f.theta_range);
    row.final_delta_m_mean_deg = finite(f.delta_m_mean);
    row.final_delta_m_range_deg = finite(f.delta_m_range);
    row.regime_windows = c.windows.iter().map(|r| r.name().to_string()).collect();
}

fn chunk_path(out: &Path, c: u64) -> PathBuf {
    out.join("chunks").join(format!("chunk-{c:06}.arrow"))
}

/// The run ids of chunk `c` in `shard`.
fn chunk_ids(c: u64, chunk: u64, total: u64, shard: Shard) -> Vec<u64> {
    (c * chunk..((c + 1) * chunk).min(total)).filter(|i| i % shard.n == shard.k - 1).collect()
}

/// Writes `rows` (sorted by run id) as `path`, in batches of `chunk` rows.
fn write_runs(path: &Path, rows: &[RunRow], chunk: u64, provenance: &Provenance) -> Result<(), Failure> {
    let batches: Vec<_> = if rows.is_empty() {
        vec![runs_batch(&[], provenance).map_err(|e| run_err(e.to_string()))?]
    } else {
        rows.chunks(chunk as usize)
            .map(|c| runs_batch(c, provenance))
            .collect::<Result<_, _>>()
            .map_err(|e| run_err(e.to_string()))?
    };
    write_arrow_file(path, &batches).map_err(|e| run_err(e.to_string()))
}

/// Writes a small text file whole: to `path` with the extension `.tmp`,
/// made executable if asked (job scripts), then renamed into place.
pub(crate) fn write_text(path: &Path, text: &str, executable: bool) -> Result<(), Failure> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(|e| run_err(format!("{}: {e}", tmp.display())))?;
    if executable {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&tmp, std::fs::Permissions::from_mode(0o755))
            .map_err(|e| run_err(format!("{}: {e}", tmp.display())))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| run_err(format!("{}: {e}", path.display())))
}

/// `despin run`.
pub fn run_command(args: &RunArgs) -> Result<(), Failure> {
    let loaded = load_scenario(&args.scenario)?;
    let scenario: &Scenario = &loaded.scenario;
    let total = scenario.run_count();
    let shard = args.shard.unwrap_or(Shard { k: 1, n: 1 });
    if args.chunk == 0 {
        return Err(input("--chunk must be at least 1".into()));
    }
    let manifest = Manifest {
        scenario_hash: text_hash(&loaded.text),
        seed: scenario.seed,
        runs: total,
        shard,
        chunk: args.chunk,
    };
    let out = &args.out;
    std::fs::create_dir_all(out.join("chunks")).map_err(|e| input(format!("{}: {e}", out.display())))?;
    std::fs::create_dir_all(out.join("trajectories"))
        .map_err(|e| input(format!("{}: {e}", out.display())))?;
    let manifest_path = out.join("manifest.toml");
    match std::fs::read_to_string(&manifest_path) {
        Ok(text) => {
            if !args.resume {
                return Err(input(format!(
                    "{} already holds a campaign: add --resume to continue it, or choose another -o",
                    out.display()
                )));
            }
            let Some(found) = Manifest::parse(&text) else {
                return Err(input(format!("{}: not a despin manifest", manifest_path.display())));
            };
            if found != manifest {
                let what = if found.scenario_hash != manifest.scenario_hash {
                    "a different scenario".to_string()
                } else if found.seed != manifest.seed {
                    format!("seed {} (this scenario has seed {})", found.seed, manifest.seed)
                } else if found.shard != manifest.shard {
                    format!("shard {}/{}", found.shard.k, found.shard.n)
                } else if found.runs != manifest.runs {
                    // The same text expanding to another design: a scenario
                    // from an earlier despin (a saltelli design before a
                    // direction became one input, say).
                    format!(
                        "{} runs (this despin expands the scenario into {}: a campaign of another version)",
                        found.runs, manifest.runs
                    )
                } else {
                    format!("chunk size {}", found.chunk)
                };
                return Err(input(format!(
                    "refusing to resume: {} was started with {what}; resume it with the same scenario and options",
                    out.display()
                )));
            }
        }
        Err(_) => {
            write_text(&out.join("scenario.toml"), &loaded.text, false)?;
            write_text(&manifest_path, &manifest.text(), false)?;
        }
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        pool = pool.num_threads(n);
    }
    let pool = pool.build().map_err(|e| run_err(e.to_string()))?;
    let provenance = provenance(&loaded);
    let chunks = total.div_ceil(args.chunk);
    let mine: u64 = (0..total).filter(|i| i % shard.n == shard.k - 1).count() as u64;
    let terminal = std::io::stderr().is_terminal();
    let start = Instant::now();
    let (mut done, mut computed, mut failed, mut skipped) = (0u64, 0u64, 0u64, 0u64);
    let mut timings = String::from("run_id,wall_s\n");
    // Final regimes so far, for the progress line.
    let mut tally = [0u64; 7];
    let count = |tally: &mut [u64; 7], row: &RunRow| {
        if let Some(r) = row.regime.as_deref().and_then(Regime::from_name) {
            tally[r.index()] += 1;
        }
    };

    // The chunks still to compute (finished ones on disk are checked and kept).
    let mut pending: Vec<(u64, Vec<u64>)> = Vec::new();
    for c in 0..chunks {
        let ids = chunk_ids(c, args.chunk, total, shard);
        if ids.is_empty() {
            continue;
        }
        let path = chunk_path(out, c);
        if path.exists() {
            // A chunk on disk was renamed into place whole; check it anyway.
            match read_runs(&path) {
                Ok((rows, _)) if rows.iter().map(|r| r.run_id).eq(ids.iter().copied()) => {
                    failed += rows.iter().filter(|r| r.status != "ok").count() as u64;
                    rows.iter().for_each(|r| count(&mut tally, r));
                    done += ids.len() as u64;
                    skipped += ids.len() as u64;
                    continue;
                }
                _ => {
                    eprintln!("despin: {} is incomplete or corrupt; redoing it", path.display());
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
        pending.push((c, ids));
    }

    // Workers on the rayon pool take run ids in order from a shared counter
    // and send their rows here; each chunk is written as soon as all its
    // runs are in, so memory holds only the runs in flight and a few
    // finished out of order, and no thread waits at a chunk's end.
    let todo: std::sync::Arc<Vec<u64>> =
        std::sync::Arc::new(pending.iter().flat_map(|(_, ids)| ids.clone()).collect());
    let shared = std::sync::Arc::new(scenario.clone());
    let (tx, rx) = std::sync::mpsc::channel::<(RunRow, f64)>();
    let dir = std::sync::Arc::new((out.to_path_buf(), provenance.clone()));
    let settings = settings_of(scenario);
    // Each worker integrates its runs in SIMD lanes, refilling a lane with
    // the next run as soon as its run ends, and sharing the last runs out
    // (crate::schedule).
    let threads = pool.current_num_threads();
    let schedule = std::sync::Arc::new(Schedule::new(shared, todo, args.lanes, threads));
    for _ in 0..threads {
        let (schedule, tx, dir) = (schedule.clone(), tx.clone(), dir.clone());
        pool.spawn(move || schedule.work(&settings, Some((&dir.0, &dir.1)), &tx));
    }
    drop(tx);
    let mut finished: BTreeMap<u64, RunRow> = BTreeMap::new();
    let mut chunk_queue = pending.into_iter().peekable();
    for (row, wall) in rx {
        timings.push_str(&format!("{},{wall:.3}\n", row.run_id));
        failed += (row.status != "ok") as u64;
        count(&mut tally, &row);
        finished.insert(row.run_id, row);
        while let Some((c, ids)) = chunk_queue.peek() {
            if !ids.iter().all(|id| finished.contains_key(id)) {
                break;
            }
            let rows: Vec<RunRow> = ids.iter().map(|id| finished.remove(id).expect("present")).collect();
            write_runs(&chunk_path(out, *c), &rows, args.chunk, &provenance)?;
            done += ids.len() as u64;
            computed += ids.len() as u64;
            chunk_queue.next();
            if terminal {
                let minutes = start.elapsed().as_secs_f64() / 60.0;
                let rate = computed as f64 / minutes.max(1e-9);
                let eta = (mine - done) as f64 / rate.max(1e-9);
                let regimes: Vec<String> = Regime::ALL
                    .iter()
                    .zip(tally)
                    .filter(|(_, n)| *n > 0)
                    .map(|(r, n)| format!("{} {n}", r.short()))
                    .collect();
                eprint!(
                    "\rdespin: {done}/{mine} runs, {rate:.1} runs/min, ETA {eta:.1} min, {failed} failed | {}   ",
                    regimes.join(", ")
                );
            }
        }
    }
    if chunk_queue.peek().is_some() {
        return Err(run_err("a worker stopped before its runs were done".into()));
    }
    if terminal {
        eprintln!();
    }
    // Gather every chunk into runs.arrow, in run-index order.
    let mut rows = Vec::with_capacity(mine as usize);
    for c in 0..chunks {
        if !chunk_ids(c, args.chunk, total, shard).is_empty() {
            rows.extend(read_runs(&chunk_path(out, c)).map_err(run_err)?.0);
        }
    }
    write_runs(&out.join("runs.arrow"), &rows, RUNS_BATCH_ROWS, &provenance)?;
    let timings_path = out.join("timings.csv");
    let previous = std::fs::read_to_string(&timings_path).unwrap_or_default();
    let merged =
        if previous.is_empty() { timings } else { previous + timings.trim_start_matches("run_id,wall_s\n") };
    write_text(&timings_path, &merged, false)?;
    summary(&rows, start.elapsed().as_secs_f64(), computed, skipped, out);
    if shard.n == 1 {
        print!("{}", crate::analyze::write_aggregates(out, &rows, scenario, &provenance)?);
    } else {
        eprintln!("despin: shard {}/{} done; `despin merge` writes the aggregate tables", shard.k, shard.n);
    }
    Ok(())
}

fn summary(rows: &[RunRow], wall: f64, computed: u64, skipped: u64, out: &Path) {
    let failed: Vec<&RunRow> = rows.iter().filter(|r| r.status != "ok").collect();
    let mut by_group: BTreeMap<&str, (usize, f64)> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.status == "ok") {
        let e = by_group.entry(r.group.as_str()).or_default();
        e.0 += 1;
        e.1 += r.final_omega_mean.unwrap_or(f64::NAN);
    }
    eprintln!(
        "despin: {} runs ({computed} computed, {skipped} resumed from disk), {} failed, in {wall:.1} s",
        rows.len(),
        failed.len()
    );
    for (group, (n, sum)) in &by_group {
        eprintln!("  {group}: {n} ok, mean final omega/omega_0 {:.3}", sum / *n as f64);
    }
    for r in failed.iter().take(10) {
        eprintln!("  run {} failed: {}", r.run_id, r.error.as_deref().unwrap_or("?"));
    }
    if failed.len() > 10 {
        eprintln!("  ... and {} more failures (see the status and error columns)", failed.len() - 10);
    }
    eprintln!("despin: wrote {}", out.join("runs.arrow").display());
}

/// `despin merge -o DIR SHARD_DIR...`.
pub fn merge_command(out: &Path, shards: &[PathBuf]) -> Result<(), Failure> {
    if shards.is_empty() {
        return Err(input("merge needs the shard directories".into()));
    }
    let mut manifests = Vec::new();
    for dir in shards {
        let path = dir.join("manifest.toml");
        let text = std::fs::read_to_string(&path).map_err(|e| input(format!("{}: {e}", path.display())))?;
        let m = Manifest::parse(&text)
            .ok_or_else(|| input(format!("{}: not a despin manifest", path.display())))?;
        manifests.push(m);
    }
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
    let text = std::fs::read_to_string(shards[0].join("scenario.toml"))
        .map_err(|e| input(format!("{}: {e}", shards[0].join("scenario.toml").display())))?;
    let mut rows = Vec::new();
    for (m, dir) in manifests.iter().zip(shards) {
        let path = dir.join("runs.arrow");
        let (shard_rows, _) = read_runs(&path).map_err(|e| input(format!("{e} (is the shard finished?)")))?;
        let expected: Vec<u64> = (0..m.runs).filter(|i| i % m.shard.n == m.shard.k - 1).collect();
        if !shard_rows.iter().map(|r| r.run_id).eq(expected.iter().copied()) {
            return Err(input(format!("{}: shard {}/{} is incomplete", dir.display(), m.shard.k, m.shard.n)));
        }
        rows.extend(shard_rows);
    }
    rows.sort_by_key(|r| r.run_id);
    std::fs::create_dir_all(out).map_err(|e| input(format!("{}: {e}", out.display())))?;
    let loaded = LoadedScenario {
        scenario: Scenario::parse(&text, "scenario.toml").map_err(|e| input(e.to_string()))?,
        source: "merge".into(),
        text: text.clone(),
    };
    write_text(&out.join("scenario.toml"), &text, false)?;
    let manifest = Manifest { shard: Shard { k: 1, n: 1 }, ..first.clone() };
    write_text(&out.join("manifest.toml"), &manifest.text(), false)?;
    write_runs(&out.join("runs.arrow"), &rows, RUNS_BATCH_ROWS, &provenance(&loaded))?;
    // The shards' trajectories (their names hold the run id, so they cannot clash).
    for dir in shards {
        let Ok(entries) = std::fs::read_dir(dir.join("trajectories")) else { continue };
        std::fs::create_dir_all(out.join("trajectories")).map_err(|e| run_err(e.to_string()))?;
        for entry in entries.flatten() {
            let name = entry.file_name();
            if name.to_string_lossy().starts_with("run-") {
                std::fs::copy(entry.path(), out.join("trajectories").join(&name))
                    .map_err(|e| run_err(format!("{}: {e}", entry.path().display())))?;
            }
        }
    }
    summary(&rows, 0.0, 0, rows.len() as u64, out);
    print!("{}", crate::analyze::write_aggregates(out, &rows, &loaded.scenario, &provenance(&loaded))?);
    Ok(())
}

/// What one campaign directory (a whole campaign or one shard) holds.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignStatus {
    /// The directory.
    pub dir: PathBuf,
    /// Its shard.
    pub shard: Shard,
    /// Runs of the shard.
    pub runs: u64,
    /// Runs finished (in complete chunks on disk).
    pub finished: u64,
    /// Of those, failed.
    pub failed: u64,
    /// Whether runs.arrow holds every run of the shard.
    pub complete: bool,
    /// The scenario hash and seed (shards of one campaign share them).
    pub campaign: (String, u64),
}

/// Reads the state of the campaign directory `dir` from its manifest and
/// chunks (nothing is computed, nothing written).
pub fn campaign_status(dir: &Path) -> Result<CampaignStatus, Failure> {
    let manifest_path = dir.join("manifest.toml");
    let text = std::fs::read_to_string(&manifest_path)
        .map_err(|e| input(format!("{}: {e} (not a campaign directory?)", manifest_path.display())))?;
    let m = Manifest::parse(&text)
        .ok_or_else(|| input(format!("{}: not a despin manifest", manifest_path.display())))?;
    let mine: u64 = (0..m.runs).filter(|i| i % m.shard.n == m.shard.k - 1).count() as u64;
    let (mut finished, mut failed) = (0, 0);
    for c in 0..m.runs.div_ceil(m.chunk.max(1)) {
        let ids = chunk_ids(c, m.chunk, m.runs, m.shard);
        if ids.is_empty() {
            continue;
        }
        if let Ok((rows, _)) = read_runs(&chunk_path(dir, c))
            && rows.iter().map(|r| r.run_id).eq(ids.iter().copied())
        {
            finished += rows.len() as u64;
            failed += rows.iter().filter(|r| r.status != "ok").count() as u64;
        }
    }
    let complete = read_runs(&dir.join("runs.arrow")).is_ok_and(|(rows, _)| rows.len() as u64 == mine);
    Ok(CampaignStatus {
        dir: dir.to_path_buf(),
        shard: m.shard,
        runs: mine,
        finished,
        failed,
        complete,
        campaign: (m.scenario_hash, m.seed),
    })
}

/// `despin status DIR`: a campaign, a shard, or a Slurm campaign's
/// directory (its shards under DIR/shards).
pub fn status_command(dir: &Path) -> Result<(), Failure> {
    let shards_dir = dir.join("shards");
    let shard_dirs: Vec<PathBuf> = std::fs::read_dir(&shards_dir)
        .map(|entries| {
            entries.flatten().map(|e| e.path()).filter(|p| p.join("manifest.toml").is_file()).collect()
        })
        .unwrap_or_default();
    // A directory `despin slurm` wrote whose tasks have not started yet.
    let tasks = std::fs::read_to_string(dir.join("array.sbatch")).ok().and_then(|script| {
        script
            .lines()
            .find_map(|l| l.strip_prefix("#SBATCH --array=1-").and_then(|n| n.trim().parse::<u64>().ok()))
    });
    if shard_dirs.is_empty()
        && let Some(n) = tasks
        && !dir.join("manifest.toml").is_file()
    {
        println!("{}: 0 of {n} shards started (not submitted yet, or still queued)", dir.display());
        return Ok(());
    }
    if shard_dirs.is_empty() {
        let s = campaign_status(dir)?;
        println!(
            "{}: shard {}/{}: {}/{} runs finished, {} failed{}",
            dir.display(),
            s.shard.k,
            s.shard.n,
            s.finished,
            s.runs,
            s.failed,
            if s.complete { ", complete" } else { "" }
        );
        return Ok(());
    }
    let mut statuses = Vec::new();
    for d in &shard_dirs {
        statuses.push(campaign_status(d)?);
    }
    statuses.sort_by_key(|s| s.shard.k);
    let n = statuses[0].shard.n;
    let (mut runs, mut finished, mut failed) = (0, 0, 0);
    for s in &statuses {
        println!(
            "  shard {}/{}: {}/{} runs finished, {} failed, {}",
            s.shard.k,
            s.shard.n,
            s.finished,
            s.runs,
            s.failed,
            if s.complete { "complete" } else { "not complete" }
        );
        runs += s.runs;
        finished += s.finished;
        failed += s.failed;
    }
    let present: Vec<u64> = statuses.iter().map(|s| s.shard.k).collect();
    let missing: Vec<u64> = (1..=n).filter(|k| !present.contains(k)).collect();
    let same = statuses.iter().all(|s| s.campaign == statuses[0].campaign && s.shard.n == n);
    let ready = missing.is_empty() && same && statuses.iter().all(|s| s.complete);
    let merged = dir.join("runs.arrow").is_file();
    println!(
        "{}: {finished}/{runs} runs finished in {} of {n} shards, {failed} failed{}; {}",
        dir.display(),
        statuses.len(),
        if missing.is_empty() { String::new() } else { format!(" (shards {missing:?} not started)") },
        if merged {
            "merged into runs.arrow".to_string()
        } else if ready {
            "every shard is complete: ready to merge".to_string()
        } else if !same {
            "the shards belong to different campaigns".to_string()
        } else {
            "not ready to merge".to_string()
        }
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> RunSpec {
        let text = sampling::embedded::embedded("quick").unwrap();
        Scenario::parse(text, "quick").unwrap().run(3).unwrap()
    }

    #[test]
    fn a_panicking_run_becomes_a_failed_row_with_its_reason() {
        let spec = spec();
        let caught = std::panic::catch_unwind(|| -> engine::RunResult { panic!("the integrator fell over") });
        let row = row_of(&spec, &Settings::default(), caught);
        assert_eq!(row.status, "failed");
        assert_eq!(row.error.as_deref(), Some("internal error: the integrator fell over"));
        assert_eq!((row.run_id, row.regime.as_deref(), row.final_omega_mean), (3, None, None));
        // The row still says which run it was.
        assert_eq!(row.group, spec.group);
        assert_eq!(row.inertia, [2750.0, 2570.0, 4070.0]);
    }

    #[test]
    fn shards_parse_and_bad_ones_are_refused() {
        assert_eq!("2/8".parse::<Shard>(), Ok(Shard { k: 2, n: 8 }));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        let ids = chunk_ids(1, 10, 25, Shard { k: 2, n: 3 });
        assert_eq!(ids, vec![10, 13, 16, 19]);
    }
}
