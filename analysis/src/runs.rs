//! `runs.arrow`: one row per run, DESIGN.md's columns, and reading it back.

use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use arrow::array::{
    Array, ArrayRef, Float64Array, ListArray, ListBuilder, RecordBatch, StringArray, StringBuilder,
    UInt64Array,
};
use arrow::datatypes::{DataType, Field, Schema};
use arrow::error::ArrowError;
use arrow::ipc::reader::FileReader;

use crate::io::Provenance;

/// One run's row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunRow {
    /// Index in the design.
    pub run_id: u64,
    /// The run's seed.
    pub seed: u64,
    /// Its group.
    pub group: String,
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
    /// `ok` or `failed`.
    pub status: String,
    /// Why a run failed.
    pub error: Option<String>,
    /// Final regime (null for failed runs).
    pub regime: Option<String>,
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
    pub regime_windows: Vec<String>,
}

type Get = fn(&RunRow) -> f64;
type Set = fn(&mut RunRow, f64);
type GetOpt = fn(&RunRow) -> Option<f64>;
type SetOpt = fn(&mut RunRow, Option<f64>);

/// The required Float64 columns, after `group`.
const INPUTS: [(&str, Get, Set); 18] = [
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

/// The nullable Float64 columns after `regime` (DESIGN.md's order).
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

/// The schema of runs.arrow, in column order.
pub fn runs_schema(provenance: &Provenance) -> Schema {
    let f64_field = |n: &&str, nullable| Field::new(*n, DataType::Float64, nullable);
    let mut fields = vec![
        Field::new("run_id", DataType::UInt64, false),
        Field::new("seed", DataType::UInt64, false),
        Field::new("group", DataType::Utf8, false),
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
    Schema::new(fields).with_metadata(provenance.metadata())
}

/// Rows as one record batch.
pub fn runs_batch(rows: &[RunRow], provenance: &Provenance) -> Result<RecordBatch, ArrowError> {
    let u64s =
        |f: fn(&RunRow) -> u64| -> ArrayRef { Arc::new(UInt64Array::from_iter_values(rows.iter().map(f))) };
    let opt = |f: GetOpt| -> ArrayRef { Arc::new(Float64Array::from_iter(rows.iter().map(f))) };
    let strings =
        |f: fn(&RunRow) -> Option<&str>| -> ArrayRef { Arc::new(StringArray::from_iter(rows.iter().map(f))) };
    let mut columns: Vec<ArrayRef> = vec![u64s(|r| r.run_id), u64s(|r| r.seed), strings(|r| Some(&r.group))];
    columns.extend(
        INPUTS.iter().map(|(_, get, _)| -> ArrayRef {
            Arc::new(Float64Array::from_iter_values(rows.iter().map(get)))
        }),
    );
    columns.push(strings(|r| Some(&r.status)));
    columns.push(strings(|r| r.error.as_deref()));
    columns.push(strings(|r| r.regime.as_deref()));
    columns.extend(RESULTS.iter().map(|(_, get, _)| opt(*get)));
    columns.push(u64s(|r| r.steps));
    columns.push(u64s(|r| r.rhs_evaluations));
    columns.extend(FEATURES.iter().map(|(_, get, _)| opt(*get)));
    let mut windows = ListBuilder::new(StringBuilder::new()).with_field(window_item());
    for r in rows {
        for w in &r.regime_windows {
            windows.values().append_value(w);
        }
        windows.append(true);
    }
    columns.push(Arc::new(windows.finish()));
    RecordBatch::try_new(Arc::new(runs_schema(provenance)), columns)
}

/// Reads the rows of a runs file (or a chunk of one), with its metadata.
pub fn read_runs(path: &Path) -> Result<(Vec<RunRow>, std::collections::HashMap<String, String>), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = File::open(path).map_err(|e| err(&e))?;
    let reader = FileReader::try_new(file, None).map_err(|e| err(&e))?;
    let metadata = reader.schema().metadata().clone();
    let mut rows = Vec::new();
    for batch in reader {
        let b = batch.map_err(|e| err(&e))?;
        let col = |name: &str| b.column_by_name(name).ok_or_else(|| err(&format!("no column {name}")));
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
        let (steps, rhs) = (u("steps")?, u("rhs_evaluations")?);
        let inputs: Vec<Float64Array> = INPUTS.iter().map(|(n, ..)| f(n)).collect::<Result<_, _>>()?;
        let results: Vec<Float64Array> = RESULTS.iter().map(|(n, ..)| f(n)).collect::<Result<_, _>>()?;
        let features: Vec<Float64Array> = FEATURES.iter().map(|(n, ..)| f(n)).collect::<Result<_, _>>()?;
        let windows: ListArray = cast(col("regime_windows")?, "regime_windows", path, "List<Utf8>")?;
        let opt = |a: &Float64Array, i: usize| (!a.is_null(i)).then(|| a.value(i));
        let opt_s = |a: &StringArray, i: usize| (!a.is_null(i)).then(|| a.value(i).to_string());
        for i in 0..b.num_rows() {
            let mut row = RunRow {
                run_id: ids.value(i),
                seed: seeds.value(i),
                group: groups.value(i).to_string(),
                status: status.value(i).to_string(),
                error: opt_s(&error, i),
                regime: opt_s(&regime, i),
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
            row.regime_windows = names.iter().map(|n| n.unwrap_or_default().to_string()).collect();
            rows.push(row);
        }
    }
    Ok((rows, metadata.into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::write_arrow_file;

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
            status: "ok".into(),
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
            regime_windows: vec!["decelerating".into(), "chaos".into()],
            ..RunRow::default()
        };
        let failed = RunRow {
            run_id: 4,
            status: "failed".into(),
            error: Some("why".into()),
            final_omega_mean: None,
            regime_windows: vec![],
            ..row.clone()
        };
        let prov = Provenance { version: "v".into(), scenario: "s".into(), seed: 1, extra: vec![] };
        let dir = std::env::temp_dir().join(format!("despin-runs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("runs.arrow");
        write_arrow_file(&path, &[runs_batch(&[row.clone(), failed.clone()], &prov).unwrap()]).unwrap();
        let (back, meta) = read_runs(&path).unwrap();
        assert_eq!(back, vec![row, failed]);
        assert_eq!(meta["despin.seed"], "1");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
