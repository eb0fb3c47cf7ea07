//! Campaigns: many runs of a scenario, in parallel, each durable the moment
//! it finishes, resumable after any interruption, and shardable.
//!
//! The parts: [`directory`] (the [`directory::CampaignDir`]: what a
//! campaign directory holds, its manifest, lock and recovery), [`journal`] (finished runs, durable at once),
//! [`pipeline`] (one run: integrate, classify, make its row), [`schedule`]
//! (the runs over threads and SIMD lanes), [`progress`], [`shard`] (which
//! runs a shard owns), [`merge`] and [`status`]. [`crate::commands::run::run_command`] puts them
//! together for `despin run`.
//!
//! runs.arrow holds every row in run-index order, in batches of
//! [`RUNS_BATCH_ROWS`] rows: the same bytes whatever the threads, shards,
//! lanes, chunk size or interruptions. Wall times go to `timings.csv`.

pub mod directory;
pub mod grow;
pub mod journal;
pub mod merge;
pub mod pipeline;
pub mod progress;
pub mod schedule;
pub mod shard;
pub mod status;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use analysis::io::{Provenance, TableFormat};
use analysis::runs::{RunRow, runs_batches};

use crate::notes::{Note, Notes};
use crate::{Failure, LoadedScenario};
use directory::{CampaignDir, Finished, Manifest, text_hash, write_text};
use journal::Journal;
use progress::Progress;
pub use progress::{ProgressMode, Snapshot};
use schedule::Schedule;
pub use shard::Shard;

/// Runs per chunk unless told otherwise.
pub const DEFAULT_CHUNK: u64 = 64;

/// Rows per record batch of runs.arrow: fixed, so that its bytes depend on
/// neither the chunk size, nor threads, shards or resumes.
pub const RUNS_BATCH_ROWS: usize = 1024;

/// What `despin run` was asked.
#[derive(Clone)]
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
    /// The format of the tables written (runs.arrow is always written).
    /// None: the format the campaign's manifest remembers (arrow for a new
    /// campaign); a format given is remembered from then on.
    pub format: Option<TableFormat>,
    /// How the progress is shown.
    pub progress: ProgressMode,
    /// Where the report, the closing lines and the warnings go (the
    /// command line prints them; Python keeps them).
    pub notes: Notes,
    /// Set by the caller to stop: no run is started after it, the runs in
    /// flight are dropped within a step, every finished run stays on disk,
    /// and the call returns [`Failure::Interrupted`]; `--resume` continues.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl RunArgs {
    /// `despin run SCENARIO -o OUT` with every option at its default.
    pub fn new(scenario: &str, out: &Path) -> Self {
        RunArgs {
            scenario: scenario.to_string(),
            out: out.to_path_buf(),
            threads: None,
            resume: false,
            shard: None,
            chunk: DEFAULT_CHUNK,
            lanes: engine::LaneWidth::detect(),
            format: None,
            progress: ProgressMode::Auto,
            notes: Notes::printing(),
            cancel: None,
        }
    }
}

pub(super) fn input(msg: String) -> Failure {
    Failure::Input(msg)
}

pub(super) fn run_err(msg: String) -> Failure {
    Failure::Run(msg)
}

/// Writes `rows` (sorted by run id) as the runs file `path` (`.arrow`), in
/// batches of `batch_rows` rows; with `format` Parquet or both, also as
/// `.parquet` beside it. The Arrow file is always written: it is the
/// campaign's record, which resume, status, merge and analyze read.
pub fn write_runs(
    path: &Path,
    rows: &[RunRow],
    batch_rows: usize,
    provenance: &Provenance,
    format: TableFormat,
) -> Result<(), Failure> {
    let batches = runs_batches(rows, batch_rows, provenance).map_err(|e| run_err(e.to_string()))?;
    let format = if format == TableFormat::Arrow { format } else { TableFormat::Both };
    analysis::io::write_table(path, &batches, format).map_err(|e| run_err(e.to_string()))?;
    Ok(())
}

/// `args` with the campaign's table format settled: the one asked for, or
/// the one its manifest remembers, or arrow.
pub fn with_campaign_format(args: &RunArgs) -> RunArgs {
    RunArgs { format: Some(CampaignDir::at(&args.out).format(args.format)), ..args.clone() }
}

/// [`crate::commands::run::run_command`] on a scenario already loaded (`args.scenario` is not
/// read): how the Python package runs a scenario made from text. A
/// scenario with `target_halfwidth` grows in rounds ([`grow::rounds`]).
pub fn run_campaign(loaded: &LoadedScenario, args: &RunArgs) -> Result<(), Failure> {
    let args = &with_campaign_format(args);
    let format = args.format.unwrap_or_default();
    let dropped = crate::aggregates::dropped_files(&args.out, format);
    if loaded.scenario.file().sampling.target_halfwidth.is_some() {
        grow::rounds(loaded, args)?;
    } else {
        let rows = run_rows(loaded, args)?;
        finish(loaded, args, &rows)?;
    }
    crate::aggregates::remove_dropped(&dropped, format, &args.notes)?;
    say_written(&args.out, &args.notes);
    Ok(())
}

/// The most worker threads a campaign starts: four per core. Threads are
/// speed only (every count writes the same bytes), and beyond the cores
/// they only slow it: 1000 on two cores cost 2.5 s of a 0.02 s campaign,
/// and 100,000 ran for minutes before the first run.
const THREADS_PER_CORE: usize = 4;

/// `asked` worker threads, or at most [`THREADS_PER_CORE`] per core, with
/// a warning that says so.
fn thread_count(asked: usize, notes: &Notes) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let most = THREADS_PER_CORE * cores;
    if asked > most {
        notes.warn(format!(
            "--threads {asked}: this machine has {cores} cores, and more than {THREADS_PER_CORE} threads a core only slow a campaign; using {most}"
        ));
        return most;
    }
    asked
}

/// The aggregate tables of an unsharded campaign's `rows` and their report.
fn finish(loaded: &LoadedScenario, args: &RunArgs, rows: &[RunRow]) -> Result<(), Failure> {
    let shard = args.shard.unwrap_or(Shard::ALL);
    if shard.n == 1 {
        let info = pipeline::campaign_info(&loaded.scenario);
        let provenance = pipeline::provenance(loaded);
        let format = args.format.unwrap_or_default();
        let report = crate::aggregates::write_aggregates(&args.out, rows, &info, &provenance, format)?;
        args.notes.say(Note::Report(report));
    } else {
        args.notes.summary(format!("despin: shard {shard} done; `despin merge` writes the aggregate tables"));
    }
    Ok(())
}

/// Prepares or resumes the campaign directory, integrates every run not
/// yet finished, and writes runs.arrow: the campaign's rows.
fn run_rows(loaded: &LoadedScenario, args: &RunArgs) -> Result<Vec<RunRow>, Failure> {
    let scenario = &loaded.scenario;
    let total = scenario.run_count();
    let shard = args.shard.unwrap_or(Shard::ALL);
    if args.chunk == 0 {
        return Err(input("--chunk must be at least 1".into()));
    }
    let format = args.format.unwrap_or_default();
    let manifest = Manifest {
        scenario_hash: text_hash(&loaded.text),
        seed: scenario.file().seed,
        runs: total,
        shard,
        chunk: args.chunk,
        format,
        earlier: Vec::new(),
    };
    let out = &args.out;
    let dir = CampaignDir::at(out);
    let (manifest, _lock) = dir.open(&loaded.text, manifest, args.resume)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        pool = pool.num_threads(thread_count(n, &args.notes));
    }
    let pool = pool.build().map_err(|e| run_err(e.to_string()))?;
    let provenance = pipeline::provenance(loaded);
    let mut progress = Progress::new(shard.count(total), &args.progress);

    // What is on disk: complete chunks, and the journal's runs since.
    let on_disk = dir.finished(&manifest)?;
    for (path, why) in &on_disk.damaged {
        std::fs::remove_file(path).map_err(|e| run_err(format!("{}: {e}", path.display())))?;
        args.notes.warn(format!("removed {} ({why}); its runs are redone", path.display()));
    }
    if on_disk.torn {
        args.notes.warn("the journal ended in a torn record (a crash mid-write); that run is redone");
    }
    for row in on_disk.rows() {
        progress.add(row, false);
    }
    let resumed = progress.done;
    let Finished { mut chunks, journaled: mut finished, .. } = on_disk;
    // Compaction: the chunks the journal completes go to their files; the
    // rest starts the new journal.
    for c in 0..manifest.chunks() {
        dir.close_chunk(&manifest, c, &mut finished, &mut chunks, &provenance)?;
    }
    let mut journal =
        Journal::start(&dir.journal(), &finished.values().cloned().collect::<Vec<_>>(), &provenance)
            .map_err(run_err)?;

    // Workers on the rayon pool take run ids in order from a shared queue
    // and send their rows here; each is journaled at once, and each chunk
    // is written as soon as all its runs are in, so memory holds only the
    // runs of unfinished chunks.
    let todo: Vec<u64> = (0..manifest.chunks())
        .filter(|c| !chunks.contains_key(c))
        .flat_map(|c| manifest.chunk_ids(c))
        .filter(|id| !finished.contains_key(id))
        .collect();
    let (tx, rx) = std::sync::mpsc::channel::<(RunRow, f64)>();
    let shared = Arc::new((out.to_path_buf(), provenance.clone()));
    let settings = pipeline::settings_of(&pipeline::campaign_info(scenario));
    let threads = pool.current_num_threads();
    let cancel = args.cancel.clone().unwrap_or_default();
    let schedule =
        Arc::new(Schedule::new(Arc::new(scenario.clone()), &todo, args.lanes, threads, cancel.clone()));
    for _ in 0..threads {
        let (schedule, tx, shared) = (schedule.clone(), tx.clone(), shared.clone());
        pool.spawn(move || schedule.work(&settings, Some((&shared.0, &shared.1)), &tx));
    }
    drop(tx);
    let mut timings = String::from("run_id,wall_s\n");
    while let Ok(first) = rx.recv() {
        // The rows that finished meanwhile join it: one flush for all.
        let (arrived, walls): (Vec<RunRow>, Vec<f64>) = std::iter::once(first).chain(rx.try_iter()).unzip();
        // Durable before anything else: a crash from here on keeps them.
        journal.append_all(&arrived).map_err(run_err)?;
        for (row, wall) in arrived.into_iter().zip(walls) {
            timings.push_str(&format!("{},{wall:.3}\n", row.run_id));
            progress.add(&row, true);
            progress.show();
            let c = manifest.chunk_of(row.run_id);
            finished.insert(row.run_id, row);
            dir.close_chunk(&manifest, c, &mut finished, &mut chunks, &provenance)?;
        }
    }
    progress.finish();
    if cancel.load(Ordering::SeqCst) {
        return Err(Failure::Interrupted(format!(
            "interrupted: {} of {} runs are done and on disk in {}; resume to continue",
            progress.done,
            progress.total,
            out.display()
        )));
    }
    if (0..manifest.chunks()).any(|c| !manifest.chunk_ids(c).is_empty() && !chunks.contains_key(&c)) {
        return Err(run_err("a worker stopped before its runs were done".into()));
    }
    // Every chunk into runs.arrow, in run-index order.
    let rows: Vec<RunRow> = chunks.into_values().flatten().collect();
    write_runs(&dir.runs(), &rows, RUNS_BATCH_ROWS, &provenance, format)?;
    journal.remove().map_err(run_err)?;
    let timings_path = out.join("timings.csv");
    let previous = std::fs::read_to_string(&timings_path).unwrap_or_default();
    let merged =
        if previous.is_empty() { timings } else { previous + timings.trim_start_matches("run_id,wall_s\n") };
    write_text(&timings_path, &merged, false)?;
    let info = pipeline::campaign_info(scenario);
    let names = analysis::groups::Names::new(&info.name, &info.objects, analysis::groups::Face::Plain);
    summary(&rows, &names, (progress.elapsed(), progress.computed, resumed), &args.notes);
    Ok(rows)
}

/// The closing lines on stderr: runs, failures, the mean final omega of
/// every group (by its `names`).
pub fn summary(
    rows: &[RunRow],
    names: &analysis::groups::Names,
    (wall, computed, resumed): (f64, u64, u64),
    notes: &Notes,
) {
    let failed: Vec<&RunRow> = rows.iter().filter(|r| !r.is_ok()).collect();
    // The groups in the order the tables on stdout give them (run order).
    let mut by_group: Vec<(&str, (usize, f64))> = Vec::new();
    let mut index: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    for r in rows.iter().filter(|r| r.is_ok()) {
        let at = *index.entry(r.group.as_str()).or_insert_with(|| {
            by_group.push((r.group.as_str(), (0, 0.0)));
            by_group.len() - 1
        });
        let e = &mut by_group[at].1;
        e.0 += 1;
        e.1 += r.final_omega_mean.unwrap_or(f64::NAN);
    }
    notes.summary(format!(
        "despin: {} runs ({computed} computed, {resumed} resumed from disk), {} failed, in {wall:.1} s",
        rows.len(),
        failed.len()
    ));
    for (group, (n, sum)) in by_group {
        notes.summary(format!(
            "  {}: {n} ok, mean final omega/omega_0 {:.3}",
            names.of(group),
            sum / n as f64
        ));
    }
    for r in failed.iter().take(10) {
        let why = r.error.as_ref().map_or("?".to_string(), |e| e.to_string());
        notes.summary(format!("  run {} failed: {why}", r.run_id));
    }
    if failed.len() > 10 {
        notes.summary(format!(
            "  ... and {} more failures (see the status and error columns)",
            failed.len() - 10
        ));
    }
}

/// The closing line: every table file the campaign directory `out` holds.
pub fn say_written(out: &Path, notes: &Notes) {
    let files = crate::aggregates::written(out, crate::aggregates::campaign_tables());
    notes.summary(format!("despin: wrote {} in {}", files.join(", "), out.display()));
}
