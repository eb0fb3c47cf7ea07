//! `runs.arrow`: one row per run, README's columns, and reading it back.

use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use arrow::array::{
    Array, ArrayRef, Float64Array, ListArray, ListBuilder, RecordBatch, StringArray, StringBuilder,
    UInt32Array, UInt64Array,
};
use arrow::datatypes::{DataType, Field, Schema};
use arrow::error::ArrowError;
use arrow::ipc::reader::FileReader;

use crate::io::Provenance;
use crate::regimes::Regime;

/// The major version of runs.arrow's format, in its metadata as
/// `despin.runs_format`. A reader refuses another major version, and a file
/// without it (format 1, despin 0.3 and earlier: no factor columns, no
/// design position), rather than guess what its rows mean.
pub const RUNS_FORMAT: u32 = 2;

/// Whether a run finished.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RunStatus {
    /// Integrated to the horizon and classified.
    #[default]
    Ok,
    /// Stopped early or not integrated; `error` says why.
    Failed,
}

impl RunStatus {
    /// Its name in the files: `ok` or `failed`.
    pub fn name(self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::Failed => "failed",
        }
    }

    fn from_name(name: &str) -> Option<RunStatus> {
        [RunStatus::Ok, RunStatus::Failed].into_iter().find(|s| s.name() == name)
    }
}

/// A run's row of Saltelli's cross-design.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DesignRow {
    /// Matrix A.
    A,
    /// Matrix B.
    B,
    /// A with the input named here (a factor's dotted key) taken from B.
    AB(String),
}

/// Where a run sits in its scenario's design.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Position {
    /// The scenario cell, 0-based (`cell`).
    pub cell: u32,
    /// The design point within the cell (`design_point`).
    pub point: u64,
    /// Saltelli designs: the base point and the row (`saltelli_base`,
    /// `saltelli_row`: A, B or AB, `saltelli_input`: the input of an AB row).
    pub saltelli: Option<(u64, DesignRow)>,
}

/// What the readers of a campaign need besides its rows, kept in the
/// metadata of runs.arrow so that no reader parses the scenario again.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignInfo {
    /// The scenario's name (`despin.name`).
    pub name: String,
    /// Classification window, days (`despin.window_days`).
    pub window_days: f64,
    /// Report times, years, the horizon excluded (`despin.report_years`).
    pub report_years: Vec<f64>,
    /// omega/omega_0 at which the deceleration stage ends
    /// (`despin.deceleration_end_omega`).
    pub deceleration_end_omega: f64,
    /// A population's objects, in row order (`despin.objects`: a line of
    /// `id TAB name TAB class` each); empty for other campaigns.
    pub objects: Vec<ObjectName>,
}

/// One object of a population, as the tables name it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ObjectName {
    /// Its id (its runs' group).
    pub id: String,
    /// Its name.
    pub name: String,
    /// Its class, or empty.
    pub class: String,
}

impl CampaignInfo {
    /// Its metadata entries, keys without the `despin.` prefix (runs.arrow
    /// adds `despin.runs_format` itself, in [`runs_schema`]).
    pub fn entries(&self) -> Vec<(String, String)> {
        let years: Vec<String> = self.report_years.iter().map(|y| format!("{y:?}")).collect();
        vec![
            ("name".into(), self.name.clone()),
            ("window_days".into(), format!("{:?}", self.window_days)),
            ("report_years".into(), years.join(",")),
            ("deceleration_end_omega".into(), format!("{:?}", self.deceleration_end_omega)),
        ]
        .into_iter()
        .chain((!self.objects.is_empty()).then(|| {
            let lines: Vec<String> =
                self.objects.iter().map(|o| format!("{}\t{}\t{}", o.id, o.name, o.class)).collect();
            ("objects".to_string(), lines.join("\n"))
        }))
        .collect()
    }
}

/// One run's row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunRow {
    /// Index in the design.
    pub run_id: u64,
    /// The run's seed.
    pub seed: u64,
    /// Its group.
    pub group: String,
    /// Its place in the design.
    pub position: Position,
    /// Orbit altitude, km.
    pub altitude_km: f64,
    /// Orbit inclination, deg.
    pub inclination_deg: f64,
    /// Principal moments, kg m^2.
    pub inertia: [f64; 3],
    /// Magnetic tensor xx, yy, zz, xy, xz, yz, S m^4.
    pub tensor: [f64; 6],
    /// Residual moment, A m^2.
    pub moment: [f64; 3],
    /// Initial spin rate, deg/s.
    pub omega_initial_deg_s: f64,
    /// Initial direction of K, deg.
    pub rho0_deg: f64,
    /// Initial direction of K, deg.
    pub sigma0_deg: f64,
    /// Simulated span, days.
    pub horizon_days: f64,
    /// Whether it finished.
    pub status: RunStatus,
    /// Why a run failed.
    pub error: Option<String>,
    /// Final regime (None for failed runs).
    pub regime: Option<Regime>,
    /// End of the deceleration stage, days.
    pub deceleration_days: Option<f64>,
    /// omega/omega_0 over the final window: mean of the per-orbit means.
    pub final_omega_mean: Option<f64>,
    /// omega/omega_0 over the final window: standard deviation of the
    /// per-orbit means.
    pub final_omega_std: Option<f64>,
    /// When the final regime set in, days.
    pub final_regime_days: Option<f64>,
    /// Accepted steps.
    pub steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// The fitted e-folding time of the deceleration stage, days.
    pub deceleration_efold_days: Option<f64>,
    /// The other features of the final window that the classification used
    /// (see `analysis::regimes::WindowFeatures`).
    pub final_omega_swing: Option<f64>,
    /// See `final_omega_swing`.
    pub final_rho_cone_deg: Option<f64>,
    /// See `final_omega_swing`.
    pub final_vertical_deg: Option<f64>,
    /// See `final_omega_swing`.
    pub final_theta_range_deg: Option<f64>,
    /// See `final_omega_swing` (null without a residual moment).
    pub final_delta_m_mean_deg: Option<f64>,
    /// See `final_omega_swing` (null without a residual moment).
    pub final_delta_m_range_deg: Option<f64>,
    /// The regime of every classification window, in time order (empty
    /// for a failed run).
    pub regime_windows: Vec<Regime>,
    /// The values of the factors the run's design varied, by column name:
    /// the dotted scenario key of a number, `KEY.x` etc. for a direction's
    /// unit vector. A factor column of the file is null in a run whose
    /// design did not vary it.
    pub factors: Vec<(String, f64)>,
}

impl RunRow {
    /// Whether the run finished.
    pub fn is_ok(&self) -> bool {
        self.status == RunStatus::Ok
    }

    /// The value of factor column `column`, if the run's design varied it.
    pub fn factor(&self, column: &str) -> Option<f64> {
        self.factors.iter().find(|(c, _)| c == column).map(|(_, v)| *v)
    }
}

type Get = fn(&RunRow) -> f64;
type Set = fn(&mut RunRow, f64);
type GetOpt = fn(&RunRow) -> Option<f64>;
type SetOpt = fn(&mut RunRow, Option<f64>);

/// The required Float64 columns, after `group`.
pub(crate) const INPUTS: [(&str, Get, Set); 18] = [
    ("altitude_km", |r| r.altitude_km, |r, v| r.altitude_km = v),
    ("inclination_deg", |r| r.inclination_deg, |r, v| r.inclination_deg = v),
    ("inertia_x", |r| r.inertia[0], |r, v| r.inertia[0] = v),
    ("inertia_y", |r| r.inertia[1], |r, v| r.inertia[1] = v),
    ("inertia_z", |r| r.inertia[2], |r, v| r.inertia[2] = v),
    ("f_xx", |r| r.tensor[0], |r, v| r.tensor[0] = v),
    ("f_yy", |r| r.tensor[1], |r, v| r.tensor[1] = v),
    ("f_zz", |r| r.tensor[2], |r, v| r.tensor[2] = v),
    ("f_xy", |r| r.tensor[3], |r, v| r.tensor[3] = v),
    ("f_xz", |r| r.tensor[4], |r, v| r.tensor[4] = v),
    ("f_yz", |r| r.tensor[5], |r, v| r.tensor[5] = v),
    ("moment_x", |r| r.moment[0], |r, v| r.moment[0] = v),
    ("moment_y", |r| r.moment[1], |r, v| r.moment[1] = v),
    ("moment_z", |r| r.moment[2], |r, v| r.moment[2] = v),
    ("omega_initial_deg_s", |r| r.omega_initial_deg_s, |r, v| r.omega_initial_deg_s = v),
    ("rho0_deg", |r| r.rho0_deg, |r, v| r.rho0_deg = v),
    ("sigma0_deg", |r| r.sigma0_deg, |r, v| r.sigma0_deg = v),
    ("horizon_days", |r| r.horizon_days, |r, v| r.horizon_days = v),
];

/// The nullable Float64 columns after `regime` (README's order).
const RESULTS: [(&str, GetOpt, SetOpt); 4] = [
    ("deceleration_days", |r| r.deceleration_days, |r, v| r.deceleration_days = v),
    ("final_omega_mean", |r| r.final_omega_mean, |r, v| r.final_omega_mean = v),
    ("final_omega_std", |r| r.final_omega_std, |r, v| r.final_omega_std = v),
    ("final_regime_days", |r| r.final_regime_days, |r, v| r.final_regime_days = v),
];

/// The nullable Float64 columns after `rhs_evaluations`: despin's additions.
const FEATURES: [(&str, GetOpt, SetOpt); 7] = [
    ("deceleration_efold_days", |r| r.deceleration_efold_days, |r, v| r.deceleration_efold_days = v),
    ("final_omega_swing", |r| r.final_omega_swing, |r, v| r.final_omega_swing = v),
    ("final_rho_cone_deg", |r| r.final_rho_cone_deg, |r, v| r.final_rho_cone_deg = v),
    ("final_vertical_deg", |r| r.final_vertical_deg, |r, v| r.final_vertical_deg = v),
    ("final_theta_range_deg", |r| r.final_theta_range_deg, |r, v| r.final_theta_range_deg = v),
    ("final_delta_m_mean_deg", |r| r.final_delta_m_mean_deg, |r, v| r.final_delta_m_mean_deg = v),
    ("final_delta_m_range_deg", |r| r.final_delta_m_range_deg, |r, v| r.final_delta_m_range_deg = v),
];

fn window_item() -> Arc<Field> {
    Arc::new(Field::new("item", DataType::Utf8, true))
}

/// The factor columns of `rows`: every column some row has, in the order
/// they first appear (run order, then each run's factor order).
pub fn factor_columns(rows: &[RunRow]) -> Vec<String> {
    let mut columns: Vec<String> = Vec::new();
    for (c, _) in rows.iter().flat_map(|r| &r.factors) {
        if !columns.contains(c) {
            columns.push(c.clone());
        }
    }
    columns
}

/// The schema of runs.arrow, in column order, with these factor columns.
pub fn runs_schema(factors: &[String], provenance: &Provenance) -> Schema {
    let f64_field = |n: &str, nullable| Field::new(n, DataType::Float64, nullable);
    let mut fields = vec![
        Field::new("run_id", DataType::UInt64, false),
        Field::new("seed", DataType::UInt64, false),
        Field::new("group", DataType::Utf8, false),
        Field::new("cell", DataType::UInt32, false),
        Field::new("design_point", DataType::UInt64, false),
        Field::new("saltelli_base", DataType::UInt64, true),
        Field::new("saltelli_row", DataType::Utf8, true),
        Field::new("saltelli_input", DataType::Utf8, true),
    ];
    fields.extend(INPUTS.iter().map(|(n, ..)| f64_field(n, false)));
    fields.extend([
        Field::new("status", DataType::Utf8, false),
        Field::new("error", DataType::Utf8, true),
        Field::new("regime", DataType::Utf8, true),
    ]);
    fields.extend(RESULTS.iter().map(|(n, ..)| f64_field(n, true)));
    fields.extend([
        Field::new("steps", DataType::UInt64, false),
        Field::new("rhs_evaluations", DataType::UInt64, false),
    ]);
    fields.extend(FEATURES.iter().map(|(n, ..)| f64_field(n, true)));
    fields.push(Field::new("regime_windows", DataType::List(window_item()), false));
    fields.extend(factors.iter().map(|n| f64_field(n, true)));
    let mut metadata = provenance.metadata();
    metadata.insert("despin.runs_format".into(), RUNS_FORMAT.to_string());
    Schema::new(fields).with_metadata(metadata)
}

/// Rows as one record batch with the given factor columns.
pub fn runs_batch(
    rows: &[RunRow],
    factors: &[String],
    provenance: &Provenance,
) -> Result<RecordBatch, ArrowError> {
    let u64s =
        |f: fn(&RunRow) -> u64| -> ArrayRef { Arc::new(UInt64Array::from_iter_values(rows.iter().map(f))) };
    let opt = |f: GetOpt| -> ArrayRef { Arc::new(Float64Array::from_iter(rows.iter().map(f))) };
    let strings =
        |f: fn(&RunRow) -> Option<&str>| -> ArrayRef { Arc::new(StringArray::from_iter(rows.iter().map(f))) };
    let saltelli_row = |r: &RunRow| {
        r.position.saltelli.as_ref().map(|(_, row)| match row {
            DesignRow::A => "A",
            DesignRow::B => "B",
            DesignRow::AB(_) => "AB",
        })
    };
    fn saltelli_input(r: &RunRow) -> Option<&str> {
        match &r.position.saltelli {
            Some((_, DesignRow::AB(input))) => Some(input.as_str()),
            _ => None,
        }
    }
    let mut columns: Vec<ArrayRef> = vec![
        u64s(|r| r.run_id),
        u64s(|r| r.seed),
        strings(|r| Some(&r.group)),
        Arc::new(UInt32Array::from_iter_values(rows.iter().map(|r| r.position.cell))),
        u64s(|r| r.position.point),
        Arc::new(UInt64Array::from_iter(rows.iter().map(|r| r.position.saltelli.as_ref().map(|s| s.0)))),
        Arc::new(StringArray::from_iter(rows.iter().map(saltelli_row))),
        Arc::new(StringArray::from_iter(rows.iter().map(saltelli_input))),
    ];
    columns.extend(
        INPUTS.iter().map(|(_, get, _)| -> ArrayRef {
            Arc::new(Float64Array::from_iter_values(rows.iter().map(get)))
        }),
    );
    columns.push(strings(|r| Some(r.status.name())));
    columns.push(strings(|r| r.error.as_deref()));
    columns.push(strings(|r| r.regime.map(Regime::name)));
    columns.extend(RESULTS.iter().map(|(_, get, _)| opt(*get)));
    columns.push(u64s(|r| r.steps));
    columns.push(u64s(|r| r.rhs_evaluations));
    columns.extend(FEATURES.iter().map(|(_, get, _)| opt(*get)));
    let mut windows = ListBuilder::new(StringBuilder::new()).with_field(window_item());
    for r in rows {
        for w in &r.regime_windows {
            windows.values().append_value(w.name());
        }
        windows.append(true);
    }
    columns.push(Arc::new(windows.finish()));
    for name in factors {
        columns.push(Arc::new(Float64Array::from_iter(rows.iter().map(|r| r.factor(name)))));
    }
    RecordBatch::try_new(Arc::new(runs_schema(factors, provenance)), columns)
}

/// Rows as the record batches of a file, `batch_rows` rows each (one
/// empty batch for no rows), all with the factor columns of every row.
pub fn runs_batches(
    rows: &[RunRow],
    batch_rows: usize,
    provenance: &Provenance,
) -> Result<Vec<RecordBatch>, ArrowError> {
    let factors = factor_columns(rows);
    if rows.is_empty() {
        return Ok(vec![runs_batch(&[], &factors, provenance)?]);
    }
    rows.chunks(batch_rows.max(1)).map(|c| runs_batch(c, &factors, provenance)).collect()
}

/// The design of `rows` alone, as a record batch: runs.arrow's columns up
/// to `horizon_days` (the run, its seed, group and design position, and
/// its inputs) and its factor columns, without the results.
pub fn design_batch(rows: &[RunRow], provenance: &Provenance) -> Result<RecordBatch, ArrowError> {
    let factors = factor_columns(rows);
    let batch = runs_batch(rows, &factors, provenance)?;
    let inputs_end = 8 + INPUTS.len();
    let n = batch.num_columns();
    let keep: Vec<usize> = (0..inputs_end).chain(n - factors.len()..n).collect();
    let mut metadata = provenance.metadata();
    metadata.insert("despin.design".into(), "expanded, not run".into());
    let schema = batch.schema().project(&keep)?.with_metadata(metadata);
    RecordBatch::try_new(Arc::new(schema), keep.iter().map(|&i| batch.column(i).clone()).collect())
}

/// A runs file read back: its rows and its schema metadata.
pub type RunsFile = (Vec<RunRow>, std::collections::HashMap<String, String>);

/// The despin that wrote a file, for messages: `despin 0.3.0`.
fn writer(metadata: &std::collections::HashMap<String, String>) -> String {
    metadata
        .get("despin.version")
        .map_or("an unknown program (no despin.version)".into(), |v| format!("despin {v}"))
}

/// Checks the format of a runs file from its metadata: refuses a file of
/// another major format, or of format 1 (no factors, no design position),
/// naming the version that wrote it and what is missing.
pub fn check_format(path: &Path, metadata: &std::collections::HashMap<String, String>) -> Result<(), String> {
    let ours = env!("CARGO_PKG_VERSION");
    match metadata.get("despin.runs_format").map(|f| f.parse::<u32>()) {
        Some(Ok(RUNS_FORMAT)) => Ok(()),
        None => Err(format!(
            "{}: written by {} in runs format 1, which lacks what despin {ours} reads (despin.runs_format, the design position columns cell, design_point and saltelli_*, and the factor columns); analyse it with the despin that wrote it, or run the campaign again with this one",
            path.display(),
            writer(metadata)
        )),
        Some(Ok(other)) => Err(format!(
            "{}: written by {} in runs format {other}; despin {ours} reads runs format {RUNS_FORMAT} only",
            path.display(),
            writer(metadata)
        )),
        Some(Err(_)) => Err(format!(
            "{}: written by {}: despin.runs_format is `{}`, not a number",
            path.display(),
            writer(metadata),
            metadata["despin.runs_format"]
        )),
    }
}

/// Reads the rows of a runs file (or a chunk of one), with its metadata.
/// A file of another format, with a missing or mistyped column, an
/// unknown status or regime, or that is not an Arrow IPC file at all is
/// refused with a message naming the file (and the version that wrote it).
pub fn read_runs(path: &Path) -> Result<RunsFile, String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = File::open(path).map_err(|e| err(&e))?;
    // arrow validates the file's structure; a malformed file must still end
    // in an error, never a panic, whatever its bytes.
    read_runs_from(path, std::io::BufReader::new(file))
}

/// Reads the rows of a runs file held in memory (`path` names it in
/// messages), as [`read_runs`] does.
pub fn read_runs_bytes(path: &Path, bytes: &[u8]) -> Result<RunsFile, String> {
    read_runs_from(path, std::io::Cursor::new(bytes))
}

fn read_runs_from<R: std::io::Read + std::io::Seek>(path: &Path, file: R) -> Result<RunsFile, String> {
    let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| read_runs_unguarded(path, file)));
    read.unwrap_or_else(|_| {
        Err(format!("{}: not a readable Arrow IPC file (malformed contents)", path.display()))
    })
}

fn read_runs_unguarded<R: std::io::Read + std::io::Seek>(path: &Path, file: R) -> Result<RunsFile, String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let reader = FileReader::try_new(file, None)
        .map_err(|e| err(&format_args!("not an Arrow IPC file of despin runs ({e})")))?;
    let metadata: std::collections::HashMap<String, String> =
        reader.schema().metadata().clone().into_iter().collect();
    check_format(path, &metadata)?;
    let by = writer(&metadata);
    let factors: Vec<String> =
        reader.schema().fields().iter().map(|f| f.name().clone()).filter(|n| n.contains('.')).collect();
    let mut rows = Vec::new();
    for batch in reader {
        let b = batch.map_err(|e| err(&e))?;
        let col = |name: &str| {
            b.column_by_name(name).ok_or_else(|| err(&format_args!("no column {name} (written by {by})")))
        };
        fn cast<T: Clone + 'static>(c: &ArrayRef, name: &str, path: &Path, kind: &str) -> Result<T, String> {
            c.as_any()
                .downcast_ref::<T>()
                .cloned()
                .ok_or_else(|| format!("{}: {name}: not {kind}", path.display()))
        }
        let u = |name: &str| -> Result<UInt64Array, String> { cast(col(name)?, name, path, "UInt64") };
        let f = |name: &str| -> Result<Float64Array, String> { cast(col(name)?, name, path, "Float64") };
        let s = |name: &str| -> Result<StringArray, String> { cast(col(name)?, name, path, "Utf8") };
        let (ids, seeds, groups, status, error, regime) =
            (u("run_id")?, u("seed")?, s("group")?, s("status")?, s("error")?, s("regime")?);
        let cells: UInt32Array = cast(col("cell")?, "cell", path, "UInt32")?;
        let (points, bases, salt_rows, salt_inputs) =
            (u("design_point")?, u("saltelli_base")?, s("saltelli_row")?, s("saltelli_input")?);
        let (steps, rhs) = (u("steps")?, u("rhs_evaluations")?);
        let inputs: Vec<Float64Array> = INPUTS.iter().map(|(n, ..)| f(n)).collect::<Result<_, _>>()?;
        let results: Vec<Float64Array> = RESULTS.iter().map(|(n, ..)| f(n)).collect::<Result<_, _>>()?;
        let features: Vec<Float64Array> = FEATURES.iter().map(|(n, ..)| f(n)).collect::<Result<_, _>>()?;
        let factor_arrays: Vec<Float64Array> = factors.iter().map(|n| f(n)).collect::<Result<_, _>>()?;
        let windows: ListArray = cast(col("regime_windows")?, "regime_windows", path, "List<Utf8>")?;
        let opt = |a: &Float64Array, i: usize| (!a.is_null(i)).then(|| a.value(i));
        let opt_s = |a: &StringArray, i: usize| (!a.is_null(i)).then(|| a.value(i).to_string());
        let regime_of = |name: &str, i: usize| {
            Regime::from_name(name).ok_or_else(|| err(&format_args!("row {i}: unknown regime `{name}`")))
        };
        for i in 0..b.num_rows() {
            let status_name = status.value(i);
            let saltelli = if bases.is_null(i) {
                None
            } else {
                let row = match (salt_rows.is_null(i), salt_rows.value(i)) {
                    (false, "A") => DesignRow::A,
                    (false, "B") => DesignRow::B,
                    (false, "AB") if !salt_inputs.is_null(i) => {
                        DesignRow::AB(salt_inputs.value(i).to_string())
                    }
                    (_, other) => {
                        return Err(err(&format_args!(
                            "row {i}: saltelli_row `{other}` is not A, B, or AB with its input"
                        )));
                    }
                };
                Some((bases.value(i), row))
            };
            let mut row = RunRow {
                run_id: ids.value(i),
                seed: seeds.value(i),
                group: groups.value(i).to_string(),
                position: Position { cell: cells.value(i), point: points.value(i), saltelli },
                status: RunStatus::from_name(status_name)
                    .ok_or_else(|| err(&format_args!("row {i}: unknown status `{status_name}`")))?,
                error: opt_s(&error, i),
                regime: (!regime.is_null(i)).then(|| regime_of(regime.value(i), i)).transpose()?,
                steps: steps.value(i),
                rhs_evaluations: rhs.value(i),
                ..RunRow::default()
            };
            for ((_, _, set), a) in INPUTS.iter().zip(&inputs) {
                set(&mut row, a.value(i));
            }
            for ((_, _, set), a) in RESULTS.iter().chain(&FEATURES).zip(results.iter().chain(&features)) {
                set(&mut row, opt(a, i));
            }
            let list = windows.value(i);
            let names = list
                .as_any()
                .downcast_ref::<StringArray>()
                .ok_or_else(|| err(&"regime_windows: not a list of Utf8"))?;
            row.regime_windows =
                names.iter().map(|n| regime_of(n.unwrap_or_default(), i)).collect::<Result<_, _>>()?;
            row.factors = factors
                .iter()
                .zip(&factor_arrays)
                .filter_map(|(name, a)| opt(a, i).map(|v| (name.clone(), v)))
                .collect();
            check_directions(&row.factors).map_err(|m| err(&format_args!("row {i}: {m}")))?;
            rows.push(row);
        }
    }
    Ok((rows, metadata))
}

/// The components of a direction factor's unit vector: `.x .y .z` in body
/// axes, `.n .p .h` in the orbit's basis.
const DIRECTION_AXES: [[&str; 3]; 2] = [["x", "y", "z"], ["n", "p", "h"]];

/// Checks that every direction among a row's factor values (a key ending
/// in `.direction`) has its three components and is a unit vector.
fn check_directions(factors: &[(String, f64)]) -> Result<(), String> {
    for (name, _) in factors {
        let Some((key, axis)) = name.rsplit_once('.') else { continue };
        if !key.ends_with(".direction") {
            continue;
        }
        let Some(axes) = DIRECTION_AXES.iter().find(|a| a.contains(&axis)) else { continue };
        let columns = axes.map(|a| format!("{key}.{a}"));
        let v: Vec<f64> =
            columns.iter().filter_map(|c| factors.iter().find(|(n, _)| n == c).map(|(_, x)| *x)).collect();
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let unit = (norm - 1.0).abs() < 1e-9;
        if v.len() != 3 || !unit {
            return Err(format!(
                "{key}: not a unit vector (a direction has the columns {})",
                columns.join(", ")
            ));
        }
    }
    Ok(())
}

/// The campaign information in a runs file's metadata (see [`CampaignInfo`]).
pub fn campaign_info(
    path: &Path,
    metadata: &std::collections::HashMap<String, String>,
) -> Result<CampaignInfo, String> {
    let get = |key: &str| {
        metadata.get(&format!("despin.{key}")).ok_or_else(|| {
            format!("{}: no despin.{key} in its metadata (written by {})", path.display(), writer(metadata))
        })
    };
    let number = |key: &str| -> Result<f64, String> {
        let text = get(key)?;
        text.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite() && *x > 0.0)
            .ok_or_else(|| format!("{}: despin.{key} is `{text}`, not a positive number", path.display()))
    };
    let years = get("report_years")?;
    let report_years = years
        .split(',')
        .filter(|y| !y.is_empty())
        .map(|y| y.trim().parse::<f64>().ok().filter(|x| x.is_finite() && *x > 0.0))
        .collect::<Option<Vec<f64>>>()
        .ok_or_else(|| {
            format!("{}: despin.report_years is `{years}`, not positive numbers", path.display())
        })?;
    Ok(CampaignInfo {
        name: get("name")?.clone(),
        window_days: number("window_days")?,
        report_years,
        deceleration_end_omega: number("deceleration_end_omega")?,
        objects: metadata
            .get("despin.objects")
            .map(|text| {
                text.lines()
                    .map(|line| {
                        let mut parts = line.split('\t').map(str::to_string);
                        ObjectName {
                            id: parts.next().unwrap_or_default(),
                            name: parts.next().unwrap_or_default(),
                            class: parts.next().unwrap_or_default(),
                        }
                    })
                    .collect()
            })
            .unwrap_or_default(),
    })
}

pub use crate::regimes::MAX_WINDOWS;

/// Checks that every run's horizon spans its windows of `window_days`:
/// finite, positive and at most [`MAX_WINDOWS`] of them, and for a
/// classified run as many as its `regime_windows` (one per window, as the
/// classification makes them). A damaged horizon is refused here, before
/// anything counts or lists the windows over it.
pub fn check_windows(path: &Path, rows: &[RunRow], window_days: f64) -> Result<(), String> {
    for r in rows {
        let n = crate::regimes::window_count(r.horizon_days, window_days);
        let bad = if !(r.horizon_days.is_finite() && r.horizon_days > 0.0 && n <= MAX_WINDOWS) {
            Some(format!("horizon_days {:?} with windows of {window_days:?} days", r.horizon_days))
        } else if r.is_ok() && n != r.regime_windows.len() as f64 {
            Some(format!(
                "horizon_days {:?} makes {n} windows of {window_days:?} days, but regime_windows holds {}",
                r.horizon_days,
                r.regime_windows.len()
            ))
        } else {
            None
        };
        if let Some(what) = bad {
            return Err(format!("{}: run {}: {what}: not a campaign's run", path.display(), r.run_id));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::write_arrow_file;
    use crate::regimes::Regime;
    use crate::runs::RunStatus;

    #[test]
    fn rows_round_trip_through_a_file() {
        let row = RunRow {
            run_id: 3,
            seed: 99,
            group: "g".into(),
            altitude_km: 770.0,
            inclination_deg: 98.3,
            inertia: [1.0, 2.0, 3.0],
            tensor: [4.0, 5.0, 6.0, 0.1, 0.2, 0.3],
            moment: [10.0, 0.0, 0.0],
            omega_initial_deg_s: 2.0,
            rho0_deg: 30.0,
            sigma0_deg: 40.0,
            horizon_days: 5.0,
            status: RunStatus::Ok,
            error: None,
            regime: None,
            deceleration_days: None,
            final_omega_mean: Some(1.8),
            final_omega_std: Some(0.01),
            final_regime_days: None,
            steps: 1000,
            rhs_evaluations: 12001,
            deceleration_efold_days: Some(600.5),
            final_delta_m_mean_deg: None,
            final_theta_range_deg: Some(12.0),
            regime_windows: vec![Regime::Decelerating, Regime::Chaos],
            ..RunRow::default()
        };
        let failed = RunRow {
            run_id: 4,
            status: RunStatus::Failed,
            error: Some("why".into()),
            final_omega_mean: None,
            regime_windows: vec![],
            ..row.clone()
        };
        let prov = Provenance { version: "v".into(), scenario: "s".into(), seed: 1, extra: vec![] };
        let dir = std::env::temp_dir().join(format!("despin-runs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("runs.arrow");
        write_arrow_file(&path, &runs_batches(&[row.clone(), failed.clone()], 1024, &prov).unwrap()).unwrap();
        let (back, meta) = read_runs(&path).unwrap();
        assert_eq!(back, vec![row, failed]);
        assert_eq!(meta["despin.seed"], "1");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
