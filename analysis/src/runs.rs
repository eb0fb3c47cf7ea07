//! `runs.arrow`: one row per run, DESIGN.md's columns, and reading it back.

use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use arrow::array::{Array, ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow::datatypes::{DataType, Field, Schema};
use arrow::error::ArrowError;
use arrow::ipc::reader::FileReader;

use crate::io::Provenance;

/// One run's row.
#[derive(Clone, Debug, PartialEq)]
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
    /// Final regime (null until classified, and for failed runs).
    pub regime: Option<String>,
    /// End of the deceleration stage, days.
    pub deceleration_days: Option<f64>,
    /// omega/omega_0 over the final window: mean.
    pub final_omega_mean: Option<f64>,
    /// omega/omega_0 over the final window: standard deviation.
    pub final_omega_std: Option<f64>,
    /// When the final regime set in, days.
    pub final_regime_days: Option<f64>,
    /// Accepted steps.
    pub steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
}

const F64: [&str; 21] = [
    "altitude_km",
    "inclination_deg",
    "inertia_x",
    "inertia_y",
    "inertia_z",
    "f_xx",
    "f_yy",
    "f_zz",
    "f_xy",
    "f_xz",
    "f_yz",
    "moment_x",
    "moment_y",
    "moment_z",
    "omega_initial_deg_s",
    "rho0_deg",
    "sigma0_deg",
    "horizon_days",
    "deceleration_days",
    "final_omega_mean",
    "final_omega_std",
];

fn f64_values(r: &RunRow) -> [Option<f64>; 21] {
    let mut v = [None; 21];
    let fixed = [
        r.altitude_km,
        r.inclination_deg,
        r.inertia[0],
        r.inertia[1],
        r.inertia[2],
        r.tensor[0],
        r.tensor[1],
        r.tensor[2],
        r.tensor[3],
        r.tensor[4],
        r.tensor[5],
        r.moment[0],
        r.moment[1],
        r.moment[2],
        r.omega_initial_deg_s,
        r.rho0_deg,
        r.sigma0_deg,
        r.horizon_days,
    ];
    for (i, x) in fixed.into_iter().enumerate() {
        v[i] = Some(x);
    }
    v[18] = r.deceleration_days;
    v[19] = r.final_omega_mean;
    v[20] = r.final_omega_std;
    v
}

/// The schema of runs.arrow, in column order.
pub fn runs_schema(provenance: &Provenance) -> Schema {
    let mut fields = vec![
        Field::new("run_id", DataType::UInt64, false),
        Field::new("seed", DataType::UInt64, false),
        Field::new("group", DataType::Utf8, false),
    ];
    fields.extend(F64[..18].iter().map(|n| Field::new(*n, DataType::Float64, false)));
    fields.extend([
        Field::new("status", DataType::Utf8, false),
        Field::new("error", DataType::Utf8, true),
        Field::new("regime", DataType::Utf8, true),
    ]);
    fields.extend(F64[18..].iter().map(|n| Field::new(*n, DataType::Float64, true)));
    fields.extend([
        Field::new("final_regime_days", DataType::Float64, true),
        Field::new("steps", DataType::UInt64, false),
        Field::new("rhs_evaluations", DataType::UInt64, false),
    ]);
    Schema::new(fields).with_metadata(provenance.metadata())
}

/// Rows as one record batch.
pub fn runs_batch(rows: &[RunRow], provenance: &Provenance) -> Result<RecordBatch, ArrowError> {
    let u64s =
        |f: fn(&RunRow) -> u64| -> ArrayRef { Arc::new(UInt64Array::from_iter_values(rows.iter().map(f))) };
    let f64_col =
        |i: usize| -> ArrayRef { Arc::new(Float64Array::from_iter(rows.iter().map(|r| f64_values(r)[i]))) };
    let mut columns: Vec<ArrayRef> = vec![
        u64s(|r| r.run_id),
        u64s(|r| r.seed),
        Arc::new(StringArray::from_iter_values(rows.iter().map(|r| r.group.as_str()))),
    ];
    columns.extend((0..18).map(f64_col));
    columns.push(Arc::new(StringArray::from_iter_values(rows.iter().map(|r| r.status.as_str()))));
    columns.push(Arc::new(StringArray::from_iter(rows.iter().map(|r| r.error.as_deref()))));
    columns.push(Arc::new(StringArray::from_iter(rows.iter().map(|r| r.regime.as_deref()))));
    columns.extend((18..21).map(f64_col));
    columns.push(Arc::new(Float64Array::from_iter(rows.iter().map(|r| r.final_regime_days))));
    columns.push(u64s(|r| r.steps));
    columns.push(u64s(|r| r.rhs_evaluations));
    RecordBatch::try_new(Arc::new(runs_schema(provenance)), columns)
}

/// Reads the rows of a runs file (or a chunk of one), with its metadata.
pub fn read_runs(path: &Path) -> Result<(Vec<RunRow>, std::collections::HashMap<String, String>), String> {
    let file = File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let reader = FileReader::try_new(file, None).map_err(|e| format!("{}: {e}", path.display()))?;
    let metadata = reader.schema().metadata().clone();
    let mut rows = Vec::new();
    for batch in reader {
        let b = batch.map_err(|e| format!("{}: {e}", path.display()))?;
        let col = |name: &str| {
            b.column_by_name(name).ok_or_else(|| format!("{}: no column {name}", path.display()))
        };
        let u = |name: &str| -> Result<UInt64Array, String> {
            col(name)?
                .as_any()
                .downcast_ref::<UInt64Array>()
                .cloned()
                .ok_or_else(|| format!("{name}: not UInt64"))
        };
        let f = |name: &str| -> Result<Float64Array, String> {
            col(name)?
                .as_any()
                .downcast_ref::<Float64Array>()
                .cloned()
                .ok_or_else(|| format!("{name}: not Float64"))
        };
        let s = |name: &str| -> Result<StringArray, String> {
            col(name)?
                .as_any()
                .downcast_ref::<StringArray>()
                .cloned()
                .ok_or_else(|| format!("{name}: not Utf8"))
        };
        let (ids, seeds, groups, status, error, regime) =
            (u("run_id")?, u("seed")?, s("group")?, s("status")?, s("error")?, s("regime")?);
        let (steps, rhs) = (u("steps")?, u("rhs_evaluations")?);
        let floats: Vec<Float64Array> = F64.iter().map(|n| f(n)).collect::<Result<_, _>>()?;
        let frd = f("final_regime_days")?;
        let opt = |a: &Float64Array, i: usize| (!a.is_null(i)).then(|| a.value(i));
        let opt_s = |a: &StringArray, i: usize| (!a.is_null(i)).then(|| a.value(i).to_string());
        for i in 0..b.num_rows() {
            let v = |k: usize| floats[k].value(i);
            rows.push(RunRow {
                run_id: ids.value(i),
                seed: seeds.value(i),
                group: groups.value(i).to_string(),
                altitude_km: v(0),
                inclination_deg: v(1),
                inertia: [v(2), v(3), v(4)],
                tensor: [v(5), v(6), v(7), v(8), v(9), v(10)],
                moment: [v(11), v(12), v(13)],
                omega_initial_deg_s: v(14),
                rho0_deg: v(15),
                sigma0_deg: v(16),
                horizon_days: v(17),
                status: status.value(i).to_string(),
                error: opt_s(&error, i),
                regime: opt_s(&regime, i),
                deceleration_days: opt(&floats[18], i),
                final_omega_mean: opt(&floats[19], i),
                final_omega_std: opt(&floats[20], i),
                final_regime_days: opt(&frd, i),
                steps: steps.value(i),
                rhs_evaluations: rhs.value(i),
            });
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
        };
        let failed = RunRow {
            run_id: 4,
            status: "failed".into(),
            error: Some("why".into()),
            final_omega_mean: None,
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
