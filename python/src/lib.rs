//! `despin._despin`: the native half of the Python package, a thin layer
//! over the runner library (the same code as the command line). Tables
//! cross to pyarrow through the Arrow C data interface, without a copy;
//! long calls run with the GIL released, on a thread of their own, while
//! the caller's thread watches for KeyboardInterrupt and shows progress.
//! The Python half (`despin/__init__.py`) gives the API its shape.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use analysis::io::TableFormat;
use arrow::array::{Float64Array, RecordBatch};
use arrow::datatypes::SchemaRef;
use arrow_pyarrow::IntoPyArrow;
use despin::campaign::{ProgressMode, RunArgs, Shard, Snapshot};
use despin::notes::{Note, Notes};
use despin::{Failure, LoadedScenario};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// How often the waiting thread looks for KeyboardInterrupt and progress.
const POLL: Duration = Duration::from_millis(100);

/// An exception of `despin._errors`, made from Python (where the classes
/// and their fields are defined).
fn error<'py, A>(py: Python<'py>, class: &str, args: A) -> PyErr
where
    A: pyo3::call::PyCallArgs<'py>,
{
    let made = py
        .import("despin._errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call1(args).map(PyErr::from_value));
    made.unwrap_or_else(|e| e)
}

/// A runner failure as its Python exception: bad input is a
/// CampaignError (a ValueError), a failure while running a RunFailure, an
/// interruption a KeyboardInterrupt.
fn failure(py: Python<'_>, f: Failure) -> PyErr {
    match f {
        Failure::Input(m) => error(py, "CampaignError", (m,)),
        Failure::Run(m) => error(py, "RunFailure", (m,)),
        Failure::Interrupted(m) => PyKeyboardInterrupt::new_err(m),
    }
}

/// A scenario's error as a ScenarioError with its path, line and key.
fn scenario_error(py: Python<'_>, e: &sampling::ScenarioError) -> PyErr {
    let key = (!e.key.is_empty()).then(|| e.key.clone());
    error(py, "ScenarioError", (e.to_string(), e.file.clone(), e.line, key, e.message.clone()))
}

/// A table (batches of one schema) as a pyarrow.Table, without a copy.
fn table(py: Python<'_>, schema: SchemaRef, batches: Vec<RecordBatch>) -> PyResult<Py<PyAny>> {
    // Every batch under the one schema (and its metadata): Arcs, not data.
    let batches = batches
        .into_iter()
        .map(|b| RecordBatch::try_new(schema.clone(), b.columns().to_vec()))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let t =
        arrow_pyarrow::Table::try_new(batches, schema).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(t.into_pyarrow(py)?.unbind())
}

fn batch_table(py: Python<'_>, batch: RecordBatch) -> PyResult<Py<PyAny>> {
    table(py, batch.schema(), vec![batch])
}

/// Runs `work` on a thread of its own with the GIL released; every
/// [`POLL`] the calling thread takes the GIL back to look for a
/// KeyboardInterrupt (on which it calls `cancel` and, if `join`, waits for
/// `work` to end, so that a campaign's files are consistent) and to call
/// `on_progress` with the shared snapshot when it changed.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce() -> Result<T, Failure> + Send + 'static,
    cancel: Option<Arc<AtomicBool>>,
    progress: Option<(Arc<Mutex<Snapshot>>, Py<PyAny>)>,
) -> PyResult<T> {
    let (tx, mut rx) = channel();
    let handle = std::thread::spawn(move || {
        let _ = tx.send(work());
    });
    let mut shown = Snapshot::default();
    loop {
        // A receiver is not Sync: it goes into the released section and back.
        let (received, back) = py.detach(move || (rx.recv_timeout(POLL), rx));
        rx = back;
        if let Some((snapshot, callback)) = &progress {
            let now = snapshot.lock().expect("the progress snapshot").clone();
            if now != shown {
                callback.call1(py, (now.done, now.total, now.failed, now.summary.clone()))?;
                shown = now;
            }
        }
        match received {
            Ok(result) => {
                let _ = handle.join();
                return result.map_err(|f| failure(py, f));
            }
            Err(RecvTimeoutError::Disconnected) => {
                // The worker panicked (a defect): its message, not a guess.
                let why = match handle.join() {
                    Err(panic) => despin::campaign::pipeline::internal_error(panic),
                    Ok(()) => analysis::runs::RunFailure::Internal(
                        "the worker thread ended without a result".into(),
                    ),
                }
                .to_string();
                return Err(error(py, "RunFailure", (why,)));
            }
            Err(RecvTimeoutError::Timeout) => {}
        }
        if let Err(interrupt) = py.check_signals() {
            if let Some(c) = &cancel {
                c.store(true, Ordering::SeqCst);
                // The campaign stops within a step: wait for its files,
                // and say what is on disk.
                let ended = py.detach(move || rx.recv());
                let _ = handle.join();
                if let Ok(Err(Failure::Interrupted(message))) = ended {
                    return Err(PyKeyboardInterrupt::new_err(message));
                }
            }
            return Err(interrupt);
        }
    }
}

/// For the tests: a worker that panics with `message` inside
/// [`interruptible`], as a defect in the library would; Python sees a
/// RunFailure with the panic's message.
#[pyfunction]
fn _worker_panic_for_tests(py: Python<'_>, message: String) -> PyResult<()> {
    interruptible(py, move || -> Result<(), Failure> { panic!("{message}") }, None, None)
}

/// A scenario, loaded and checked: what `despin.Scenario` wraps.
#[pyclass(frozen, module = "despin._despin")]
struct Scenario {
    loaded: LoadedScenario,
}

#[pymethods]
impl Scenario {
    /// The embedded scenario `name`.
    #[staticmethod]
    fn embedded(py: Python<'_>, name: &str) -> PyResult<Self> {
        let text = despin::load::embedded_text(name)
            .map_err(|f| error(py, "ScenarioError", (f.to_string(), name, None::<usize>, None::<String>)))?;
        Self::from_text(py, text, &format!("embedded:{name}"))
    }

    /// The scenario file at `path`.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let shown = path.display().to_string();
        if !path.is_file() {
            let message = format!("{shown}: no such file");
            return Err(error(py, "ScenarioError", (message, shown, None::<usize>, None::<String>)));
        }
        let (text, source) = despin::load::scenario_text(&shown).map_err(|f| {
            error(py, "ScenarioError", (f.to_string(), shown.clone(), None::<usize>, None::<String>))
        })?;
        Self::from_text(py, &text, &source)
    }

    /// A scenario from its TOML text; `source` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, source = "<text>"))]
    fn from_text(py: Python<'_>, text: &str, source: &str) -> PyResult<Self> {
        despin::load::from_text(text, source)
            .map(|loaded| Scenario { loaded })
            .map_err(|e| scenario_error(py, &e))
    }

    #[getter]
    fn name(&self) -> String {
        self.loaded.scenario.file().name.clone()
    }

    #[getter]
    fn description(&self) -> String {
        self.loaded.scenario.file().description.clone()
    }

    #[getter]
    fn runs(&self) -> u64 {
        self.loaded.scenario.run_count()
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.loaded.scenario.file().seed
    }

    #[getter]
    fn text(&self) -> String {
        self.loaded.text.clone()
    }

    #[getter]
    fn source(&self) -> String {
        self.loaded.source.clone()
    }

    /// Every run's parameters (runs.arrow's design and factor columns).
    fn expand(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let batch = despin::campaign::pipeline::design_table(&self.loaded).map_err(|f| failure(py, f))?;
        batch_table(py, batch)
    }
}

/// The embedded scenarios: (name, description, runs) of each.
#[pyfunction]
fn scenarios(py: Python<'_>) -> PyResult<Py<PyList>> {
    let list = PyList::empty(py);
    for (name, text) in sampling::embedded::EMBEDDED {
        let s = despin::load::from_text(text, &format!("embedded:{name}"))
            .map_err(|e| scenario_error(py, &e))?
            .scenario;
        let d = PyDict::new(py);
        d.set_item("name", *name)?;
        d.set_item("description", s.file().description.clone())?;
        d.set_item("runs", s.run_count())?;
        list.append(d)?;
    }
    Ok(list.unbind())
}

/// One run: (trajectory, per-orbit table, failure reason or None); with
/// `torques`, each torque's columns in both tables.
#[pyfunction]
#[pyo3(signature = (scenario, run, torques = false))]
fn simulate(
    py: Python<'_>,
    scenario: &Scenario,
    run: u64,
    torques: bool,
) -> PyResult<(Py<PyAny>, Py<PyAny>, Option<String>)> {
    let loaded = scenario.loaded.clone();
    let cancel = Arc::new(AtomicBool::new(false));
    let stop = cancel.clone();
    let done = interruptible(
        py,
        move || {
            despin::simulate::simulate_run(&loaded, run, torques, &stop).map_err(|e| match e {
                // A run past the scenario's, in Python's words.
                Failure::Input(m) => Failure::Input(in_python_words(&m, &[("--run ", "run=")])),
                e => e,
            })
        },
        Some(cancel),
        None,
    )?;
    Ok((batch_table(py, done.trajectory)?, batch_table(py, done.per_orbit)?, done.failure))
}

/// A library message with the command line's option names (`cli`, in
/// order) in Python's argument names.
fn in_python_words(message: &str, names: &[(&str, &str)]) -> String {
    names.iter().fold(message.to_string(), |m, (cli, python)| m.replace(cli, python))
}

/// What a campaign call was asked, from Python.
#[allow(clippy::too_many_arguments)]
fn run_args(
    source: &str,
    out_dir: &Path,
    threads: Option<usize>,
    resume: bool,
    shard: Option<&str>,
    format: Option<&str>,
    progress: &str,
    cancel: Arc<AtomicBool>,
) -> PyResult<(RunArgs, Option<Arc<Mutex<Snapshot>>>)> {
    let format: Option<TableFormat> = format.map(str::parse).transpose().map_err(PyValueError::new_err)?;
    let shard: Option<Shard> = shard
        .map(|s| s.parse().map_err(|e: String| PyValueError::new_err(format!("shard: {e}"))))
        .transpose()?;
    let shared = (progress == "shared").then(|| Arc::new(Mutex::new(Snapshot::default())));
    let mode = match (progress, &shared) {
        (_, Some(s)) => ProgressMode::Shared(s.clone()),
        ("auto", _) => ProgressMode::Auto,
        ("silent", _) => ProgressMode::Silent,
        (other, _) => return Err(PyValueError::new_err(format!("progress: unknown mode {other:?}"))),
    };
    let args = RunArgs {
        threads,
        resume,
        shard,
        format,
        progress: mode,
        notes: Notes::kept(),
        cancel: Some(cancel),
        ..RunArgs::new(source, out_dir)
    };
    Ok((args, shared))
}

/// Runs a campaign into `out_dir` as `despin run` does. `progress` is
/// "auto" (the command line's), "silent", or "shared" (then `on_progress`
/// is called with done, total, failed and the summary as runs finish).
#[pyfunction]
#[pyo3(signature = (scenario, out_dir, threads=None, resume=false, shard=None, format=None, progress="auto", on_progress=None, sensitivity=false))]
#[allow(clippy::too_many_arguments)]
fn run_campaign(
    py: Python<'_>,
    scenario: &Scenario,
    out_dir: PathBuf,
    threads: Option<usize>,
    resume: bool,
    shard: Option<&str>,
    format: Option<&str>,
    progress: &str,
    on_progress: Option<Py<PyAny>>,
    sensitivity: bool,
) -> PyResult<Option<String>> {
    let cancel = Arc::new(AtomicBool::new(false));
    let (args, shared) = run_args(
        &scenario.loaded.source,
        &out_dir,
        threads,
        resume,
        shard,
        format,
        progress,
        cancel.clone(),
    )?;
    let loaded = scenario.loaded.clone();
    let watch = shared.zip(on_progress);
    let notes = args.notes.clone();
    let done = interruptible(
        py,
        move || {
            if sensitivity {
                despin::commands::sensitivity::run_sensitivity_of(&loaded, &args).map(Some)
            } else {
                despin::campaign::run_campaign(&loaded, &args).map(|_| None)
            }
        },
        Some(cancel),
        watch,
    );
    warn(py, &notes)?;
    done
}

/// The library's warnings (a damaged file removed, a dropped format's
/// files, censored runs, an output without indices) as Python warnings
/// (`UserWarning`); its report and closing lines are dropped (Python has
/// the tables).
fn warn(py: Python<'_>, notes: &Notes) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for note in notes.taken() {
        if let Note::Warning(line) = note {
            let message = std::ffi::CString::new(line).map_err(|e| PyValueError::new_err(e.to_string()))?;
            PyErr::warn(py, &category, &message, 1)?;
        }
    }
    Ok(())
}

/// Grows the campaign in `out_dir` to `runs` (or a population's
/// `draws_per_object`), as `despin extend` does.
#[pyfunction]
#[pyo3(signature = (out_dir, runs=None, draws_per_object=None, threads=None, format=None, progress="auto", on_progress=None))]
#[allow(clippy::too_many_arguments)]
fn extend_campaign(
    py: Python<'_>,
    out_dir: PathBuf,
    runs: Option<u64>,
    draws_per_object: Option<u64>,
    threads: Option<usize>,
    format: Option<&str>,
    progress: &str,
    on_progress: Option<Py<PyAny>>,
) -> PyResult<()> {
    let extent = match (runs, draws_per_object) {
        (Some(n), None) => despin::campaign::grow::Extent::Runs(n),
        (None, Some(n)) => despin::campaign::grow::Extent::DrawsPerObject(n),
        _ => return Err(PyValueError::new_err("give runs or draws_per_object (one of them)")),
    };
    let cancel = Arc::new(AtomicBool::new(false));
    let (args, shared) = run_args("", &out_dir, threads, true, None, format, progress, cancel.clone())?;
    let watch = shared.zip(on_progress);
    let notes = args.notes.clone();
    let done =
        interruptible(py, move || despin::campaign::grow::extend_command(extent, &args), Some(cancel), watch);
    warn(py, &notes)?;
    done
}

/// Recomputes a finished campaign's aggregate tables (and Sobol' indices)
/// from DIR/runs.arrow alone, as `despin analyze` does.
#[pyfunction]
#[pyo3(signature = (dir, format=None))]
fn analyze(py: Python<'_>, dir: PathBuf, format: Option<&str>) -> PyResult<()> {
    let format: Option<TableFormat> = format.map(str::parse).transpose().map_err(PyValueError::new_err)?;
    let notes = Notes::kept();
    let done = py.detach(|| despin::commands::analyze::analyze_campaign(&dir, format, &notes).map(|_| ()));
    warn(py, &notes)?;
    done.map_err(|f| failure(py, f))
}

/// A table file (Arrow IPC, or Parquet by its name) as a pyarrow.Table.
#[pyfunction]
fn read_table(py: Python<'_>, path: PathBuf) -> PyResult<Py<PyAny>> {
    let (schema, batches) =
        py.detach(|| analysis::io::read_table(&path)).map_err(|m| failure(py, Failure::from(m)))?;
    table(py, schema, batches)
}

/// A campaign directory's runs, checked as the command line checks them
/// (its format, its columns): the path of runs.arrow, or a CampaignError.
#[pyfunction]
fn check_campaign(py: Python<'_>, dir: PathBuf) -> PyResult<PathBuf> {
    py.detach(|| despin::aggregates::read_campaign(&dir).map(|_| dir.join("runs.arrow")))
        .map_err(|f| failure(py, f))
}

/// Draws the figures of a campaign directory or a trajectory file (with its
/// per-orbit statistics `orbits`), as `despin plot` does: the paths written.
#[pyfunction]
#[pyo3(signature = (input, orbits=None, out_dir=None, format="png"))]
fn plot(
    py: Python<'_>,
    input: PathBuf,
    orbits: Option<PathBuf>,
    out_dir: Option<PathBuf>,
    format: &str,
) -> PyResult<Vec<PathBuf>> {
    let format = figure_format(format)?;
    py.detach(|| {
        if input.is_dir() {
            if orbits.is_some() {
                return Err(Failure::Input(format!(
                    "orbits=: {} is a campaign; orbits= goes with a trajectory file",
                    input.display()
                )));
            }
            despin::figures::plot_campaign(&input, out_dir.as_deref(), format)
        } else if input.is_file() {
            let per_orbit = match &orbits {
                Some(path) => Some(analysis::io::read_table(path)?.1),
                None => None,
            };
            despin::figures::plot_run(&input, per_orbit.as_deref(), out_dir.as_deref(), format)
        } else {
            Err(Failure::Input(format!("{}: no such file or directory", input.display())))
        }
    })
    .map_err(|f| failure(py, f))
}

/// The figures' format from its name, as `--format` takes it.
fn figure_format(format: &str) -> PyResult<despin::figures::Format> {
    use clap::ValueEnum;
    despin::figures::Format::from_str(format, true).map_err(|_| {
        PyValueError::new_err(format!("format={format:?}: expected \"png\", \"svg\" or \"both\""))
    })
}

/// A campaign's regime map over two factor columns, as `despin plot DIR
/// --map X,Y` draws it: writes DIR/regime_map.arrow and the figure, and
/// returns the paths written (the table first).
#[pyfunction]
#[pyo3(signature = (dir, x, y, out_dir=None, format="png"))]
fn plot_map(
    py: Python<'_>,
    dir: PathBuf,
    x: &str,
    y: &str,
    out_dir: Option<PathBuf>,
    format: &str,
) -> PyResult<Vec<PathBuf>> {
    let format = figure_format(format)?;
    let factors = format!("{x},{y}");
    py.detach(|| despin::figures::plot_map(&dir, &factors, out_dir.as_deref(), format))
        .map_err(|f| failure(py, f))
}

/// The geomagnetic field at a point, as `despin field` gives it: a dict of
/// the north, east and down components and the total (nT), and the
/// gradient in those axes (nT/km).
#[pyfunction]
#[pyo3(signature = (epoch, lat_deg, lon_deg, alt_km, model="igrf", degree=13))]
fn field(
    py: Python<'_>,
    epoch: &str,
    lat_deg: f64,
    lon_deg: f64,
    alt_km: f64,
    model: &str,
    degree: usize,
) -> PyResult<Py<PyDict>> {
    use clap::ValueEnum;
    let model = despin::field::FieldModel::from_str(model, true)
        .map_err(|_| PyValueError::new_err(format!("model={model:?}: expected \"igrf\" or \"dipole\"")))?;
    let args = despin::field::FieldArgs {
        model,
        degree,
        epoch: epoch.to_string(),
        lat: lat_deg,
        lon: lon_deg,
        alt_km,
        json: false,
    };
    let f = despin::field::evaluate(&args).map_err(|e| {
        PyValueError::new_err(in_python_words(
            e.message(),
            &[
                ("--epoch/--degree", "epoch/degree"),
                ("--epoch", "epoch"),
                ("--lat", "lat_deg"),
                ("--lon", "lon_deg"),
                ("--alt-km", "alt_km"),
            ],
        ))
    })?;
    let [n, e, d] = f.ned;
    let out = PyDict::new(py);
    out.set_item("model", if model == despin::field::FieldModel::Igrf { "igrf" } else { "dipole" })?;
    out.set_item("north_nt", n)?;
    out.set_item("east_nt", e)?;
    out.set_item("down_nt", d)?;
    out.set_item("total_nt", (n * n + e * e + d * d).sqrt())?;
    out.set_item("gradient_nt_per_km", f.gradient.map(|row| row.to_vec()).to_vec())?;
    out.set_item("held_at_model_end", f.held)?;
    Ok(out.unbind())
}

/// For the tests of the zero-copy route: a table of one Float64 column of
/// `n` values made here, exported as every result is, and the address of
/// its values' buffer on the Rust side.
#[pyfunction]
fn zero_copy_probe(py: Python<'_>, n: usize) -> PyResult<(Py<PyAny>, usize)> {
    let values = Float64Array::from_iter_values((0..n).map(|i| i as f64));
    let address = values.values().inner().as_ptr() as usize;
    let schema = Arc::new(arrow::datatypes::Schema::new(vec![arrow::datatypes::Field::new(
        "x",
        arrow::datatypes::DataType::Float64,
        false,
    )]));
    let batch = RecordBatch::try_new(schema, vec![Arc::new(values)])
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok((batch_table(py, batch)?, address))
}

#[pymodule]
fn _despin(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Scenario>()?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(extend_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(read_table, m)?)?;
    m.add_function(wrap_pyfunction!(check_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(plot, m)?)?;
    m.add_function(wrap_pyfunction!(plot_map, m)?)?;
    m.add_function(wrap_pyfunction!(field, m)?)?;
    m.add_function(wrap_pyfunction!(zero_copy_probe, m)?)?;
    m.add_function(wrap_pyfunction!(_worker_panic_for_tests, m)?)?;
    Ok(())
}
