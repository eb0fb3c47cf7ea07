//! The result tables' record batches: the aggregates and sensitivity.arrow.

use std::sync::Arc;

use super::*;
use arrow::array::{ArrayRef, Float64Array, RecordBatch, UInt64Array};
use arrow::datatypes::{DataType, Field, Schema};
use arrow::error::ArrowError;

/// A column of a small result table.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// Utf8, not null.
    Text(&'static str, Vec<String>),
    /// UInt64, not null.
    Count(&'static str, Vec<u64>),
    /// Float64, nullable.
    Real(&'static str, Vec<Option<f64>>),
    /// Float64, nullable, under a name made at run time (a factor's key).
    Named(String, Vec<Option<f64>>),
}

/// A result table (regimes, deceleration, ...) as one record batch with the
/// provenance metadata.
pub fn table_batch(columns: Vec<Column>, provenance: &Provenance) -> Result<RecordBatch, ArrowError> {
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    for c in columns {
        match c {
            Column::Text(n, v) => {
                fields.push(Field::new(n, DataType::Utf8, false));
                arrays.push(Arc::new(arrow::array::StringArray::from_iter_values(v)));
            }
            Column::Count(n, v) => {
                fields.push(Field::new(n, DataType::UInt64, false));
                arrays.push(Arc::new(UInt64Array::from(v)));
            }
            Column::Real(n, v) => {
                fields.push(Field::new(n, DataType::Float64, true));
                arrays.push(Arc::new(Float64Array::from(v)));
            }
            Column::Named(n, v) => {
                fields.push(Field::new(n, DataType::Float64, true));
                arrays.push(Arc::new(Float64Array::from(v)));
            }
        }
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields).with_metadata(provenance.metadata())), arrays)
}

/// One row of `sensitivity.arrow`.
#[derive(Clone, Debug, PartialEq)]
pub struct SensitivityRow {
    /// The output (e.g. `final_omega_mean`, or a regime indicator).
    pub output: String,
    /// The factor.
    pub factor: String,
    /// The indices and their intervals.
    pub index: crate::sensitivity::SobolIndex,
    /// The first-order index from given data and its interval
    /// ([`crate::sensitivity::first_order_given_data`]).
    pub given: (f64, f64, f64),
    /// Base points used.
    pub n: u64,
}

/// One row of Borgonovo's delta in sensitivity.arrow
/// ([`crate::sensitivity::delta_given_data`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DeltaRow {
    /// `regime` (the final regime's distribution at `report_years`) or
    /// `deceleration_days` (its classes, at the horizon).
    pub output: String,
    /// The factor, or `dummy`.
    pub factor: String,
    /// The time of the regime, years.
    pub report_years: f64,
    /// delta and its interval.
    pub delta: (f64, f64, f64),
    /// Points used.
    pub n: u64,
    /// Whether the input is a direction (whose noise floor is the dummy
    /// direction's, not the dummy number's); not a column.
    pub direction: bool,
}

/// `sensitivity.arrow`: `output`, `factor`, `s1`, `s1_low`, `s1_high`, `st`,
/// `st_low`, `st_high`, `n`, `s1_given`, `s1_given_low`, `s1_given_high`
/// (the Sobol' rows; null in the delta rows), then `report_years`,
/// `delta`, `delta_low`, `delta_high` (the delta rows; null in the Sobol'
/// rows). The Sobol' rows first.
pub fn sensitivity_batch(
    rows: &[SensitivityRow],
    deltas: &[DeltaRow],
    provenance: &Provenance,
) -> Result<RecordBatch, ArrowError> {
    let none = || std::iter::repeat_n(None, deltas.len());
    let sobol = |g: fn(&SensitivityRow) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter(rows.iter().map(|r| Some(g(r))).chain(none())))
    };
    let delta = |g: fn(&DeltaRow) -> f64| -> ArrayRef {
        let before = std::iter::repeat_n(None, rows.len());
        Arc::new(Float64Array::from_iter(before.chain(deltas.iter().map(|r| Some(g(r))))))
    };
    let text = |a: Vec<&str>| -> ArrayRef { Arc::new(arrow::array::StringArray::from_iter_values(a)) };
    let columns: Vec<ArrayRef> = vec![
        text(
            rows.iter().map(|r| r.output.as_str()).chain(deltas.iter().map(|r| r.output.as_str())).collect(),
        ),
        text(
            rows.iter().map(|r| r.factor.as_str()).chain(deltas.iter().map(|r| r.factor.as_str())).collect(),
        ),
        sobol(|r| r.index.s1),
        sobol(|r| r.index.s1_low),
        sobol(|r| r.index.s1_high),
        sobol(|r| r.index.st),
        sobol(|r| r.index.st_low),
        sobol(|r| r.index.st_high),
        Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.n).chain(deltas.iter().map(|r| r.n)))),
        sobol(|r| r.given.0),
        sobol(|r| r.given.1),
        sobol(|r| r.given.2),
        delta(|r| r.report_years),
        delta(|r| r.delta.0),
        delta(|r| r.delta.1),
        delta(|r| r.delta.2),
    ];
    let mut fields =
        vec![Field::new("output", DataType::Utf8, false), Field::new("factor", DataType::Utf8, false)];
    for name in ["s1", "s1_low", "s1_high", "st", "st_low", "st_high"] {
        fields.push(Field::new(name, DataType::Float64, true));
    }
    fields.push(Field::new("n", DataType::UInt64, false));
    for name in
        ["s1_given", "s1_given_low", "s1_given_high", "report_years", "delta", "delta_low", "delta_high"]
    {
        fields.push(Field::new(name, DataType::Float64, true));
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields).with_metadata(provenance.metadata())), columns)
}
