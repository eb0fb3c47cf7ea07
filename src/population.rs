//! A population's objects table: read from CSV or Arrow IPC and written
//! into the scenario's text, so that the text a campaign keeps (in
//! scenario.toml and in every file's metadata) stands alone.
//!
//! `[population] objects = "objects.csv"` names the table relative to the
//! scenario file (for an embedded scenario, an embedded table; for a text
//! with no file, the working directory). Its value is replaced in the text
//! by the inline rows, one per line, each with the table's own column
//! names, so the campaign's scenario says exactly which objects it ran;
//! a row's error is reported at the table's file, line and column.

use std::path::{Path, PathBuf};

use arrow::array::{Array, AsArray};
use arrow::datatypes::{DataType, Float64Type};
use sampling::ScenarioError;

/// Where a table's rows came from: its name in messages and each row's
/// line (None for an Arrow table).
#[derive(Clone, Debug)]
pub struct TableOrigin {
    /// The scenario key the table was written into (`population.objects`).
    pub key: String,
    /// The file as messages name it.
    pub file: String,
    /// The 1-based line of each row, when the format has lines.
    pub lines: Vec<Option<usize>>,
    /// Where the rows went in the scenario's text: the line of the key's
    /// value and how many lines the rows added there.
    pub written_at: (usize, usize),
}

impl TableOrigin {
    /// The origin of rows that replaced `span` of `before`, giving `after`.
    pub(crate) fn new(
        key: String,
        file: String,
        lines: Vec<Option<usize>>,
        before: &str,
        span: &std::ops::Range<usize>,
        after: &str,
    ) -> Self {
        let at = before[..span.start].matches('\n').count() + 1;
        let added = after.matches('\n').count() - before.matches('\n').count();
        TableOrigin { key, file, lines, written_at: (at, added) }
    }

    /// The line in the text before the rows went in of `line` in the text
    /// after (a line among the rows is the key's).
    pub fn line_before(&self, line: usize) -> usize {
        let (at, added) = self.written_at;
        if line > at + added { line - added } else { line.min(at) }
    }
}

/// A table that the loader writes into a scenario: the key that names it,
/// what messages call it, and whether its rows have an id column (a
/// population's objects do; their text columns stay text).
struct TableKey {
    table: &'static str,
    key: &'static str,
    what: &'static str,
    with_id: bool,
    /// The columns every row gives, and those it may add, checked here at
    /// the table's lines (empty: the scenario checks the rows' keys, as a
    /// population's are, with the object's id in the message).
    columns: (&'static [&'static str], &'static [&'static str]),
}

const OBJECTS: TableKey = TableKey {
    table: "population",
    key: "objects",
    what: "objects table",
    with_id: true,
    columns: (&[], &[]),
};
const FACETS: TableKey = TableKey {
    table: "body.shape",
    key: "facets",
    what: "facet table",
    with_id: false,
    columns: (shape::FACET_COLUMNS, shape::FACET_OPTIONAL_COLUMNS),
};

/// `text` with a table-file `[population] objects` replaced by the rows
/// of the table, and where they came from; `text` itself when it names no
/// table (or is not valid TOML, which the parse then reports).
pub fn inline_objects(text: &str, source: &str) -> Result<(String, Option<TableOrigin>), ScenarioError> {
    inline_table(text, source, &OBJECTS)
}

/// `text` with a table-file `[body.shape] facets` replaced by the rows of
/// the CSV table (the columns of docs/scenario-format.md), as
/// [`inline_objects`] does for a population.
pub fn inline_facets(text: &str, source: &str) -> Result<(String, Option<TableOrigin>), ScenarioError> {
    inline_table(text, source, &FACETS)
}

/// The table that `table.key` names, written into `text`.
fn inline_table(
    text: &str,
    source: &str,
    table_key: &TableKey,
) -> Result<(String, Option<TableOrigin>), ScenarioError> {
    let &TableKey { table, key, what, .. } = table_key;
    let Some((span, Some(name))) = sampling::scenario::value_span(text, table, key) else {
        return Ok((text.to_string(), None));
    };
    let dotted = format!("{table}.{key}");
    let scenario_error = |message: String| ScenarioError {
        file: source.into(),
        line: Some(text[..span.start].matches('\n').count() + 1),
        key: dotted.clone(),
        message,
    };
    let (label, bytes) = table_bytes(&name, source, what).map_err(scenario_error)?;
    let table_error =
        |row: Option<usize>, line: Option<usize>, column: &str, message: String| ScenarioError {
            file: label.clone(),
            line,
            key: column.into(),
            message: match row {
                Some(r) => format!("row {}: {message}", r + 1),
                None => message,
            },
        };
    let rows = if is_parquet(&name, &bytes) {
        parquet_rows(bytes, table_key)
    } else if is_arrow(&name, &bytes) {
        arrow_rows(&bytes, table_key)
    } else {
        csv_rows(&bytes, table_key)
    }
    .map_err(|e| table_error(e.row, e.line, &e.column, e.message))?;
    for (i, (line, row)) in rows.iter().enumerate() {
        if let Some(c) = table_key.columns.0.iter().find(|c| !row.iter().any(|(k, _)| k == *c)) {
            let message =
                format!("is empty; every row of the {what} gives {}", table_key.columns.0.join(", "));
            return Err(table_error(Some(i), *line, c, message));
        }
    }
    if rows.is_empty() {
        return Err(table_error(None, None, "", "has no rows".into()));
    }
    let mut inline = format!("[  # the {} rows of {name}, written in by despin\n", rows.len());
    for (_, row) in &rows {
        let cells: Vec<String> = row.iter().map(|(k, v)| format!("{} = {}", toml_key(k), v)).collect();
        inline.push_str(&format!("    {{ {} }},\n", cells.join(", ")));
    }
    inline.push(']');
    let out = format!("{}{inline}{}", &text[..span.start], &text[span.end..]);
    let lines = rows.iter().map(|(l, _)| *l).collect();
    Ok((out.clone(), Some(TableOrigin::new(dotted, label, lines, text, &span, &out))))
}

/// A column name as a TOML key (bare when it can be).
fn toml_key(k: &str) -> String {
    if !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
        k.to_string()
    } else {
        toml::Value::String(k.to_string()).to_string()
    }
}

/// The error of a scenario whose objects came from `origin`, moved to the
/// table's file, line and column when it is about a row; an error
/// elsewhere in the scenario `source` gets its line in the text as
/// written, before the rows went in.
pub fn at_table(e: ScenarioError, origin: &TableOrigin, source: &str) -> ScenarioError {
    let e =
        if e.file == source { ScenarioError { line: e.line.map(|l| origin.line_before(l)), ..e } } else { e };
    let Some(rest) = e.key.strip_prefix(origin.key.as_str()).and_then(|r| r.strip_prefix('[')) else {
        return e;
    };
    let Some((row, column)) = rest.split_once(']') else { return e };
    let Ok(row) = row.parse::<usize>() else { return e };
    ScenarioError {
        file: origin.file.clone(),
        line: origin.lines.get(row).copied().flatten(),
        key: column.trim_start_matches('.').to_string(),
        message: e.message,
    }
}

/// The table's name in messages and its bytes: a file beside the scenario
/// (or in the working directory), or an embedded table.
pub(crate) fn table_bytes(name: &str, source: &str, what: &str) -> Result<(String, Vec<u8>), String> {
    if let Some(embedded) = source.strip_prefix("embedded:") {
        return sampling::embedded::table(name)
            .map(|t| (format!("embedded:{name}"), t.as_bytes().to_vec()))
            .ok_or_else(|| {
                format!("the embedded scenario {embedded} names `{name}`, which is no embedded table")
            });
    }
    let path = Path::new(name);
    let path: PathBuf = if path.is_absolute() {
        path.to_path_buf()
    } else {
        Path::new(source).parent().map_or_else(|| path.to_path_buf(), |dir| dir.join(path))
    };
    let bytes = std::fs::read(&path).map_err(|e| format!("the {what} {}: {e}", path.display()))?;
    Ok((path.display().to_string(), bytes))
}

fn is_parquet(name: &str, bytes: &[u8]) -> bool {
    bytes.starts_with(b"PAR1") || name.ends_with(".parquet")
}

fn is_arrow(name: &str, bytes: &[u8]) -> bool {
    bytes.starts_with(b"ARROW1") || [".arrow", ".feather", ".ipc"].iter().any(|e| name.ends_with(e))
}

use sampling::scenario::population::TEXT_COLUMNS;
use sampling::scenario::shape;

/// A row: its line (CSV) and its cells, by column.
type Row = (Option<usize>, Vec<(String, toml::Value)>);

/// A table's problem: the row (0-based) and line when known, the column
/// (empty: the table as a whole) and why.
struct TableError {
    row: Option<usize>,
    line: Option<usize>,
    column: String,
    message: String,
}

impl TableError {
    fn new(row: Option<usize>, line: Option<usize>, column: &str, message: String) -> Self {
        TableError { row, line, column: column.into(), message }
    }
}

/// A table's column names (its header's, at `line` in a CSV table): each
/// given and given once, each known and every one needed there, and an
/// id column where the rows are objects.
fn check_header(names: &[String], line: Option<usize>, key: &TableKey) -> Result<(), TableError> {
    unique_names(names, line)?;
    known_names(names, line, key)?;
    if key.with_id && !names.iter().any(|h| h == "id") {
        return Err(TableError::new(None, None, "id", "the table needs an id column".into()));
    }
    Ok(())
}

/// A table's column names, each known (where the table's columns are
/// checked here) and every column it needs there.
fn known_names(names: &[String], line: Option<usize>, key: &TableKey) -> Result<(), TableError> {
    let (required, optional) = key.columns;
    if required.is_empty() {
        return Ok(());
    }
    let all = || required.iter().chain(optional).copied().collect::<Vec<_>>().join(", ");
    if let Some(c) = names.iter().find(|n| !required.contains(&n.as_str()) && !optional.contains(&n.as_str()))
    {
        return Err(TableError::new(None, line, c, format!("unknown column; the columns are {}", all())));
    }
    if let Some(c) = required.iter().find(|c| !names.iter().any(|n| n == *c)) {
        let message = format!("the {} needs this column (its columns are {})", key.what, all());
        return Err(TableError::new(None, line, c, message));
    }
    Ok(())
}

/// A table's column names, each given and given once: a second column of
/// one name would be read as the row's key twice (and refused by TOML as
/// a duplicate key of the row, at the wrong column and line).
fn unique_names(names: &[String], line: Option<usize>) -> Result<(), TableError> {
    for (k, name) in names.iter().enumerate() {
        if name.is_empty() {
            let message = format!("column {} of the header has no name", k + 1);
            return Err(TableError::new(None, line, "", message));
        }
        if names[..k].contains(name) {
            let message = format!(
                "is the name of two columns ({} and {})",
                names.iter().position(|n| n == name).unwrap() + 1,
                k + 1
            );
            return Err(TableError::new(None, line, name, message));
        }
    }
    Ok(())
}

/// The rows of a CSV table: a header of column names, `#` comment lines,
/// empty cells for "not given".
fn csv_rows(bytes: &[u8], key: &TableKey) -> Result<Vec<Row>, TableError> {
    let with_id = key.with_id;
    let mut reader = csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(bytes);
    let header =
        reader.headers().map_err(|e| TableError::new(None, Some(1), "", format!("not a CSV table: {e}")))?;
    // The header's line: the first that is not a comment nor empty (the
    // reader gives no position to its header).
    let header_line = bytes
        .split(|b| *b == b'\n')
        .position(|l| !l.starts_with(b"#") && !l.trim_ascii().is_empty())
        .map_or(1, |i| i + 1);
    let header: Vec<String> = header.iter().map(str::to_string).collect();
    check_header(&header, Some(header_line), key)?;
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            TableError::new(Some(i), line, "", format!("not a CSV row: {e}"))
        })?;
        let line = record.position().map(|p| p.line() as usize);
        let mut row = Vec::new();
        for (column, cell) in header.iter().zip(record.iter()) {
            if cell.is_empty() {
                continue;
            }
            let value = if with_id && TEXT_COLUMNS.contains(&column.as_str()) {
                toml::Value::String(cell.to_string())
            } else {
                let x: f64 = cell.parse().map_err(|_| {
                    TableError::new(Some(i), line, column, format!("`{cell}` is not a number"))
                })?;
                if !x.is_finite() {
                    let message = format!("must be a finite number, got {cell}");
                    return Err(TableError::new(Some(i), line, column, message));
                }
                toml::Value::Float(x)
            };
            row.push((column.clone(), value));
        }
        rows.push((line, row));
    }
    Ok(rows)
}

/// The rows of an Arrow IPC file: text columns as strings, numeric
/// columns as numbers, nulls for "not given". A malformed file that the
/// Arrow reader panics on (it does on some damaged buffers) is refused as
/// not an Arrow IPC file, like any other it cannot read.
fn arrow_rows(bytes: &[u8], key: &TableKey) -> Result<Vec<Row>, TableError> {
    analysis::io::guarded(|| arrow_rows_unguarded(bytes, key)).unwrap_or_else(|| {
        Err(TableError::new(None, None, "", "not an Arrow IPC file: malformed contents".into()))
    })
}

fn arrow_rows_unguarded(bytes: &[u8], key: &TableKey) -> Result<Vec<Row>, TableError> {
    let not =
        |e: arrow::error::ArrowError| TableError::new(None, None, "", format!("not an Arrow IPC file: {e}"));
    let reader =
        arrow::ipc::reader::FileReader::try_new(std::io::Cursor::new(bytes.to_vec()), None).map_err(not)?;
    let schema = reader.schema();
    batch_rows(&schema, reader.map(|b| b.map_err(not)), key)
}

/// The rows of a Parquet file, as [`arrow_rows`] reads an Arrow file's
/// (the columns' Arrow types, which the file keeps).
fn parquet_rows(bytes: Vec<u8>, key: &TableKey) -> Result<Vec<Row>, TableError> {
    analysis::io::guarded(|| {
        let not = |e: &dyn std::fmt::Display| {
            let e = e.to_string();
            let message = match e.split("Disabled feature at compile time: ").nth(1) {
                // despin's Parquet is Snappy only (the other codecs are C
                // builds); polars writes zstd by default.
                Some(codec) => format!(
                    "compressed with {codec}, which despin does not read: write it uncompressed or with Snappy (pyarrow's default; polars: compression=\"snappy\"), or as CSV or Arrow IPC"
                ),
                None => format!("not a Parquet file despin reads: {e}"),
            };
            TableError::new(None, None, "", message)
        };
        let builder = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(bytes::Bytes::from(bytes))
            .map_err(|e| not(&e))?;
        let schema = builder.schema().clone();
        let reader = builder.build().map_err(|e| not(&e))?;
        batch_rows(&schema, reader.map(|b| b.map_err(|e| not(&e))), key)
    })
    .unwrap_or_else(|| Err(TableError::new(None, None, "", "not a Parquet file: malformed contents".into())))
}

/// The rows of a table's record batches: text columns as strings, numeric
/// columns as numbers, nulls for "not given".
fn batch_rows(
    schema: &arrow::datatypes::SchemaRef,
    batches: impl Iterator<Item = Result<arrow::array::RecordBatch, TableError>>,
    key: &TableKey,
) -> Result<Vec<Row>, TableError> {
    let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    check_header(&names, None, key)?;
    let mut rows = Vec::new();
    for batch in batches {
        let batch = batch?;
        let first = rows.len();
        rows.extend((0..batch.num_rows()).map(|_| (None, Vec::new())));
        for (field, column) in schema.fields().iter().zip(batch.columns()) {
            let name = field.name().clone();
            let text = TEXT_COLUMNS.contains(&name.as_str());
            let values: Vec<Option<toml::Value>> = match column.data_type() {
                DataType::Utf8 | DataType::LargeUtf8 | DataType::Utf8View if text => {
                    let c = arrow::compute::cast(column, &DataType::Utf8).expect("text to text");
                    let c = c.as_string::<i32>();
                    (0..c.len())
                        .map(|k| c.is_valid(k).then(|| toml::Value::String(c.value(k).into())))
                        .collect()
                }
                // An epoch as a date or timestamp (as pandas or polars
                // write one): its text, RFC 3339, which the epoch takes.
                DataType::Timestamp(..) | DataType::Date32 | DataType::Date64 if name == "epoch" => {
                    epoch_texts(column).into_iter().map(|t| t.map(toml::Value::String)).collect()
                }
                t if t.is_numeric() && !text => {
                    let c = arrow::compute::cast(column, &DataType::Float64).expect("a number to f64");
                    let c = c.as_primitive::<Float64Type>();
                    let mut v = Vec::with_capacity(c.len());
                    for k in 0..c.len() {
                        if c.is_valid(k) && !c.value(k).is_finite() {
                            let message = format!("must be a finite number, got {}", c.value(k));
                            return Err(TableError::new(Some(first + k), None, &name, message));
                        }
                        v.push(c.is_valid(k).then(|| toml::Value::Float(c.value(k))));
                    }
                    v
                }
                t => {
                    let want = if text { "text" } else { "numbers" };
                    let message = format!("the column holds {t}, and this column takes {want}");
                    return Err(TableError::new(None, None, &name, message));
                }
            };
            for (k, v) in values.into_iter().enumerate() {
                if let Some(v) = v {
                    rows[first + k].1.push((name.clone(), v));
                }
            }
        }
    }
    Ok(rows)
}

/// An Arrow column of dates or timestamps as the UTC times it holds, in
/// RFC 3339 (`2013-06-01T00:00:00Z`, a date as `2013-06-01`). A
/// timestamp's values are instants whatever its time zone (the zone only
/// says how to show them), and one without a zone is taken as UTC, as an
/// epoch without `Z` is.
fn epoch_texts(column: &arrow::array::ArrayRef) -> Vec<Option<String>> {
    use arrow::array::{ArrowPrimitiveType, PrimitiveArray};
    use arrow::datatypes::*;
    fn times<T: ArrowPrimitiveType<Native = i64> + ArrowTemporalType>(
        c: &PrimitiveArray<T>,
    ) -> Vec<Option<String>> {
        (0..c.len())
            .map(|k| {
                c.is_valid(k)
                    .then(|| c.value_as_datetime(k).map(|t| t.format("%Y-%m-%dT%H:%M:%S%.fZ").to_string()))
                    .flatten()
            })
            .collect()
    }
    match column.data_type() {
        DataType::Timestamp(TimeUnit::Second, _) => times(column.as_primitive::<TimestampSecondType>()),
        DataType::Timestamp(TimeUnit::Millisecond, _) => {
            times(column.as_primitive::<TimestampMillisecondType>())
        }
        DataType::Timestamp(TimeUnit::Microsecond, _) => {
            times(column.as_primitive::<TimestampMicrosecondType>())
        }
        DataType::Timestamp(TimeUnit::Nanosecond, _) => {
            times(column.as_primitive::<TimestampNanosecondType>())
        }
        DataType::Date64 => times(column.as_primitive::<Date64Type>()),
        DataType::Date32 => {
            let c = column.as_primitive::<Date32Type>();
            (0..c.len())
                .map(|k| {
                    c.is_valid(k)
                        .then(|| c.value_as_date(k).map(|d| d.format("%Y-%m-%d").to_string()))
                        .flatten()
                })
                .collect()
        }
        _ => unreachable!("called on dates and timestamps"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_epoch_column_of_dates_or_timestamps_is_the_utc_times_it_holds() {
        use arrow::array::{
            ArrayRef, Date32Array, Date64Array, TimestampMillisecondArray, TimestampNanosecondArray,
            TimestampSecondArray,
        };
        use std::sync::Arc;
        // 2013-06-01T00:00:00Z is 1370044800 s after 1970; a null is "not given".
        let s = 1_370_044_800i64;
        let columns: Vec<(ArrayRef, Vec<Option<&str>>)> = vec![
            // pandas' and polars' default, with a zone (values are UTC instants
            // whatever the zone) and without (taken as UTC).
            (
                Arc::new(
                    TimestampNanosecondArray::from(vec![Some(s * 1_000_000_000 + 500_000_000), None])
                        .with_timezone("UTC"),
                ),
                vec![Some("2013-06-01T00:00:00.500Z"), None],
            ),
            (
                Arc::new(TimestampSecondArray::from(vec![s + 3600]).with_timezone("+02:00")),
                vec![Some("2013-06-01T01:00:00Z")],
            ),
            (Arc::new(TimestampMillisecondArray::from(vec![s * 1000])), vec![Some("2013-06-01T00:00:00Z")]),
            (Arc::new(Date32Array::from(vec![(s / 86_400) as i32])), vec![Some("2013-06-01")]),
            (Arc::new(Date64Array::from(vec![s * 1000])), vec![Some("2013-06-01T00:00:00Z")]),
        ];
        for (column, expected) in columns {
            let texts = epoch_texts(&column);
            assert_eq!(
                texts.iter().map(|t| t.as_deref()).collect::<Vec<_>>(),
                expected,
                "{:?}",
                column.data_type()
            );
            for text in texts.iter().flatten() {
                assert!(engine::time::Epoch::parse(text).is_ok(), "{text}");
            }
        }
    }

    #[test]
    fn a_csv_table_is_written_into_the_text_in_place() {
        let dir = std::env::temp_dir().join(format!("despin-population-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("objects.csv"),
            "# two objects\nid,name,altitude_km,omega_deg_s\na,First one,700,\nb,\"Second, quoted\",800.5,2\n",
        )
        .unwrap();
        let text =
            "name = \"p\"\n[population]\nobjects = \"objects.csv\"  # the table\ndraws_per_object = 2\n";
        let source = dir.join("p.toml").display().to_string();
        let (inlined, origin) = inline_objects(text, &source).unwrap();
        assert_eq!(
            inlined,
            "name = \"p\"\n[population]\nobjects = [  # the 2 rows of objects.csv, written in by despin\n    { id = \"a\", name = \"First one\", altitude_km = 700.0 },\n    { id = \"b\", name = \"Second, quoted\", altitude_km = 800.5, omega_deg_s = 2.0 },\n]  # the table\ndraws_per_object = 2\n"
        );
        let origin = origin.unwrap();
        assert_eq!(origin.lines, vec![Some(3), Some(4)]);
        // Written in, the text names no table: a second pass leaves it.
        assert_eq!(inline_objects(&inlined, &source).unwrap().0, inlined);
        std::fs::write(dir.join("objects.csv"), "id,altitude_km\na,700\nb,high\n").unwrap();
        let e = inline_objects(text, &source).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("{}:3: altitude_km: row 2: `high` is not a number", dir.join("objects.csv").display())
        );
        let e = inline_objects(&text.replace("objects.csv", "missing.csv"), &source).unwrap_err();
        assert_eq!(
            (e.file.as_str(), e.line, e.key.as_str()),
            (source.as_str(), Some(3), "population.objects")
        );
        assert!(e.message.contains("missing.csv: No such file"), "{}", e.message);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
