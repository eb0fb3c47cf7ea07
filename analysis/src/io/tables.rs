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

/// `sensitivity.arrow`: `output`, `factor`, `s1`, `s1_low`, `s1_high`, `st`,
/// `st_low`, `st_high`, `n`, then `s1_given`, `s1_given_low`,
/// `s1_given_high`.
pub fn sensitivity_batch(
    rows: &[SensitivityRow],
    provenance: &Provenance,
) -> Result<RecordBatch, ArrowError> {
    let f = |g: fn(&SensitivityRow) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(rows.iter().map(g)))
    };
    let columns: Vec<ArrayRef> = vec![
        Arc::new(arrow::array::StringArray::from_iter_values(rows.iter().map(|r| r.output.as_str()))),
        Arc::new(arrow::array::StringArray::from_iter_values(rows.iter().map(|r| r.factor.as_str()))),
        f(|r| r.index.s1),
        f(|r| r.index.s1_low),
        f(|r| r.index.s1_high),
        f(|r| r.index.st),
        f(|r| r.index.st_low),
        f(|r| r.index.st_high),
        Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.n))),
        f(|r| r.given.0),
        f(|r| r.given.1),
        f(|r| r.given.2),
    ];
    let mut fields =
        vec![Field::new("output", DataType::Utf8, false), Field::new("factor", DataType::Utf8, false)];
    for name in ["s1", "s1_low", "s1_high", "st", "st_low", "st_high"] {
        fields.push(Field::new(name, DataType::Float64, false));
    }
    fields.push(Field::new("n", DataType::UInt64, false));
    for name in ["s1_given", "s1_given_low", "s1_given_high"] {
        fields.push(Field::new(name, DataType::Float64, false));
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields).with_metadata(provenance.metadata())), columns)
}
