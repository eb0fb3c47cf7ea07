//! Populations: a table of objects, each made a cell of the scenario.
//!
//! `[population]` gives the objects (inline rows here; despin's loader
//! reads a CSV or Arrow table into this form) and `draws_per_object`. Each
//! row is one object: an `id` (its group), a `name`, and any of
//! [`COLUMNS`]; what a row leaves out, the scenario's sections give. A
//! number of the scenario may be relative to the row's value
//! (`{ relative_normal = 0.1 }`: normal about it, sd 10% of it), which is
//! how a population says what is uncertain about every object at once.
//!
//! Runs are numbered draw by draw: run `k * objects + j` is draw `k` of
//! object `j`, so growing `draws_per_object` appends runs and keeps every
//! existing run as it was (its seed is a function of its index).

use super::format::*;
use super::toml_errors::line_of_key;

/// The columns a row may have besides `id` and `name`, each with what it
/// sets (the text of `docs/scenario-format.md`'s table).
pub const COLUMNS: &[(&str, &str)] = &[
    ("class", "a label of the object's kind (text; kept in the outputs)"),
    ("epoch", "orbit.epoch (text, UTC)"),
    ("altitude_km", "orbit.altitude_km"),
    ("inclination_deg", "orbit.inclination_deg"),
    ("raan_deg", "orbit.raan_deg"),
    ("u0_deg", "orbit.u0_deg"),
    ("inertia_x_kg_m2", "body.inertia_kg_m2[0] (all three, or none)"),
    ("inertia_y_kg_m2", "body.inertia_kg_m2[1]"),
    ("inertia_z_kg_m2", "body.inertia_kg_m2[2]"),
    (
        "mass_kg",
        "the inertia, with size_x_m, size_y_m, size_z_m (a solid box) or length_m, diameter_m (a thin-walled cylinder along x)",
    ),
    ("size_x_m", "the box's edge along body x"),
    ("size_y_m", "the box's edge along body y"),
    ("size_z_m", "the box's edge along body z"),
    ("length_m", "the cylinder's length (along body x)"),
    ("diameter_m", "the cylinder's diameter"),
    ("tensor_scale_s_m4", "a spherical tensor's body.magnetic_tensor.scale_s_m4"),
    ("tensor_x_s_m4", "a diagonal tensor's body.magnetic_tensor.diagonal_s_m4[0] (all three, or none)"),
    ("tensor_y_s_m4", "body.magnetic_tensor.diagonal_s_m4[1]"),
    ("tensor_z_s_m4", "body.magnetic_tensor.diagonal_s_m4[2]"),
    (
        "moment_a_m2",
        "body.residual_moment.magnitude_a_m2 (isotropic in direction if the scenario gives none)",
    ),
    ("omega_deg_s", "initial.omega_deg_s"),
];

/// The text columns (the rest are numbers).
pub const TEXT_COLUMNS: &[&str] = &["id", "name", "class", "epoch"];

/// One object of a population, as the outputs name it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObjectInfo {
    /// Its id: the group of its runs.
    pub id: String,
    /// Its name.
    pub name: String,
    /// Its class (empty if the table has none).
    pub class: String,
}

/// A row's problem: the row (0-based), its column (empty: the row as a
/// whole) and why.
#[derive(Debug)]
pub(super) struct RowError {
    pub(super) row: usize,
    pub(super) column: String,
    pub(super) message: String,
}

impl RowError {
    fn new(row: usize, column: &str, message: impl Into<String>) -> Self {
        RowError { row, column: column.into(), message: message.into() }
    }

    /// As a [`ScenarioError`] with the key `population.objects[ROW].COLUMN`
    /// (the loader puts the table file's name, line and column in its
    /// place).
    pub(super) fn into_error(self, text: &str, file: &str, id: Option<&str>) -> ScenarioError {
        let who =
            id.map_or_else(|| format!("row {}", self.row + 1), |id| format!("row {} ({id})", self.row + 1));
        ScenarioError {
            file: file.into(),
            line: line_of_key(text, "population.objects"),
            key: if self.column.is_empty() {
                format!("population.objects[{}]", self.row)
            } else {
                format!("population.objects[{}].{}", self.row, self.column)
            },
            message: format!("{who}: {}", self.message),
        }
    }
}

/// The objects of a population: their ids, names and classes, and each
/// one's scenario (the base with the row's values), or the first bad row.
pub(super) fn object_cells(
    base: &toml::Table,
    rows: &[toml::Table],
    draws: u64,
) -> Result<Vec<(ObjectInfo, toml::Table)>, RowError> {
    let mut out: Vec<(ObjectInfo, toml::Table)> = Vec::with_capacity(rows.len());
    let mut seen: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for (i, row) in rows.iter().enumerate() {
        let info = info_of(i, row)?;
        if let Some(j) = seen.insert(info.id.clone(), i) {
            return Err(RowError::new(i, "id", format!("`{}` is also the id of row {}", info.id, j + 1)));
        }
        if info.id == super::AGGREGATE_GROUP {
            return Err(RowError::new(i, "id", super::reserved_group_message()));
        }
        let mut cell = base.clone();
        apply(i, row, &mut cell)?;
        let sampling = table_at(&mut cell, &["sampling"]);
        sampling.insert("runs".into(), toml::Value::Integer(draws as i64));
        sampling.remove("target_halfwidth");
        sampling.remove("max_runs");
        cell.insert("name".into(), toml::Value::String(info.id.clone()));
        out.push((info, cell));
    }
    Ok(out)
}

fn info_of(i: usize, row: &toml::Table) -> Result<ObjectInfo, RowError> {
    for (column, value) in row {
        let known = TEXT_COLUMNS.contains(&column.as_str()) || COLUMNS.iter().any(|(c, _)| c == column);
        if !known {
            let names: Vec<&str> =
                ["id", "name"].into_iter().chain(COLUMNS.iter().map(|(c, _)| *c)).collect();
            return Err(RowError::new(
                i,
                column,
                format!("unknown column; the columns are {}", names.join(", ")),
            ));
        }
        let text = TEXT_COLUMNS.contains(&column.as_str());
        match value {
            toml::Value::String(_) if text => {}
            toml::Value::Integer(_) | toml::Value::Float(_) if !text => {}
            _ if text => return Err(RowError::new(i, column, format!("must be text, got {value}"))),
            _ => return Err(RowError::new(i, column, format!("must be a number, got {value}"))),
        }
    }
    let text = |c: &str| row.get(c).and_then(toml::Value::as_str).map(str::trim).unwrap_or("").to_string();
    for c in ["id", "name", "class"] {
        if text(c).contains(['\t', '\n', '\r']) {
            return Err(RowError::new(i, c, "must not hold tabs or line breaks"));
        }
    }
    let id = text("id");
    if id.is_empty() {
        return Err(RowError::new(i, "id", "every object needs an id (its group in the outputs)"));
    }
    let name = match text("name") {
        n if n.is_empty() => id.clone(),
        n => n,
    };
    Ok(ObjectInfo { id, name, class: text("class") })
}

/// The row's number in `column`, if it gives one: finite, or refused.
fn number(i: usize, row: &toml::Table, column: &str) -> Result<Option<f64>, RowError> {
    let v = match row.get(column) {
        None => return Ok(None),
        Some(toml::Value::Integer(n)) => *n as f64,
        Some(toml::Value::Float(x)) => *x,
        Some(_) => unreachable!("checked by info_of"),
    };
    if !v.is_finite() {
        return Err(RowError::new(i, column, format!("must be a finite number, got {v}")));
    }
    Ok(Some(v))
}

/// The three numbers of `columns`: all given, or none.
fn triple(i: usize, row: &toml::Table, columns: [&str; 3]) -> Result<Option<[f64; 3]>, RowError> {
    let v = [number(i, row, columns[0])?, number(i, row, columns[1])?, number(i, row, columns[2])?];
    match v {
        [Some(a), Some(b), Some(c)] => Ok(Some([a, b, c])),
        [None, None, None] => Ok(None),
        _ => {
            let missing = columns.iter().zip(v).find(|(_, x)| x.is_none()).map(|(c, _)| *c).unwrap_or("");
            Err(RowError::new(i, missing, format!("is needed with {}", columns.join(", "))))
        }
    }
}

/// The principal moments of the row's body, from its inertia columns or
/// from its mass and dimensions.
fn inertia(i: usize, row: &toml::Table) -> Result<Option<[f64; 3]>, RowError> {
    let given = triple(i, row, ["inertia_x_kg_m2", "inertia_y_kg_m2", "inertia_z_kg_m2"])?;
    let mass = number(i, row, "mass_kg")?;
    let bx = triple(i, row, ["size_x_m", "size_y_m", "size_z_m"])?;
    let (length, diameter) = (number(i, row, "length_m")?, number(i, row, "diameter_m")?);
    let cylinder = length.is_some() || diameter.is_some();
    let shape = bx.is_some() || cylinder;
    match (given, mass, shape) {
        (Some(_), Some(_), _) | (Some(_), _, true) => {
            Err(RowError::new(i, "mass_kg", "give the inertia columns or the mass and dimensions, not both"))
        }
        (Some(j), None, false) => Ok(Some(j)),
        (None, None, false) => Ok(None),
        (None, None, true) => Err(RowError::new(i, "mass_kg", "is needed with the dimensions")),
        (None, Some(_), false) => Err(RowError::new(
            i,
            "mass_kg",
            "needs size_x_m, size_y_m, size_z_m (a box) or length_m, diameter_m (a cylinder)",
        )),
        (None, Some(m), true) => {
            let positive = |c: &str, x: f64| {
                if x > 0.0 { Ok(x) } else { Err(RowError::new(i, c, format!("must be > 0, got {x}"))) }
            };
            let m = positive("mass_kg", m)?;
            if let (Some(_), true) = (bx, cylinder) {
                return Err(RowError::new(i, "length_m", "give a box (size_*) or a cylinder, not both"));
            }
            if let Some([x, y, z]) = bx {
                let (x, y, z) =
                    (positive("size_x_m", x)?, positive("size_y_m", y)?, positive("size_z_m", z)?);
                // A solid box of uniform density.
                return Ok(Some([
                    m * (y * y + z * z) / 12.0,
                    m * (x * x + z * z) / 12.0,
                    m * (x * x + y * y) / 12.0,
                ]));
            }
            let (Some(l), Some(d)) = (length, diameter) else {
                let missing = if length.is_none() { "length_m" } else { "diameter_m" };
                return Err(RowError::new(i, missing, "a cylinder needs length_m and diameter_m"));
            };
            let (l, r) = (positive("length_m", l)?, positive("diameter_m", d)? / 2.0);
            // A thin-walled cylinder (an upper stage's empty shell) along x.
            let transverse = m * (r * r / 2.0 + l * l / 12.0);
            Ok(Some([m * r * r, transverse, transverse]))
        }
    }
}

/// Sets the row's values into the base scenario `cell`.
fn apply(i: usize, row: &toml::Table, cell: &mut toml::Table) -> Result<(), RowError> {
    let set = |cell: &mut toml::Table, path: &[&str], column: &str, v: f64| -> Result<(), RowError> {
        let (last, parents) = path.split_last().expect("a path");
        let t = table_at(cell, parents);
        let value = resolve(t.get(*last), v).map_err(|m| RowError::new(i, column, m))?;
        t.insert((*last).into(), value);
        Ok(())
    };
    let set_three = |cell: &mut toml::Table, path: &[&str], columns: [&str; 3], v: [f64; 3]| {
        let (last, parents) = path.split_last().expect("a path");
        let t = table_at(cell, parents);
        let base = t.get(*last).and_then(toml::Value::as_array).cloned().unwrap_or_default();
        let mut out = Vec::with_capacity(3);
        for k in 0..3 {
            out.push(resolve(base.get(k), v[k]).map_err(|m| RowError::new(i, columns[k], m))?);
        }
        t.insert((*last).into(), toml::Value::Array(out));
        Ok::<(), RowError>(())
    };
    if let Some(epoch) = row.get("epoch").and_then(toml::Value::as_str) {
        table_at(cell, &["orbit"]).insert("epoch".into(), toml::Value::String(epoch.trim().into()));
    }
    for (column, key) in [
        ("altitude_km", "altitude_km"),
        ("inclination_deg", "inclination_deg"),
        ("raan_deg", "raan_deg"),
        ("u0_deg", "u0_deg"),
    ] {
        if let Some(v) = number(i, row, column)? {
            set(cell, &["orbit", key], column, v)?;
        }
    }
    if let Some(j) = inertia(i, row)? {
        let columns = if row.contains_key("mass_kg") {
            ["mass_kg"; 3]
        } else {
            ["inertia_x_kg_m2", "inertia_y_kg_m2", "inertia_z_kg_m2"]
        };
        // The row's own body must be possible (draws about it are re-drawn).
        let body = engine::Body { inertia: nalgebra::Vector3::from(j), ..engine::Body::default() };
        if let Err(e) = body.validate() {
            return Err(RowError::new(i, columns[0], format!("the row's body: {e}")));
        }
        set_three(cell, &["body", "inertia_kg_m2"], columns, j)?;
    }
    let scale = number(i, row, "tensor_scale_s_m4")?;
    let diagonal = triple(i, row, ["tensor_x_s_m4", "tensor_y_s_m4", "tensor_z_s_m4"])?;
    match (scale, diagonal) {
        (Some(_), Some(_)) => {
            return Err(RowError::new(
                i,
                "tensor_scale_s_m4",
                "give a spherical tensor's scale or a diagonal, not both",
            ));
        }
        (Some(v), None) => {
            let t = table_at(cell, &["body", "magnetic_tensor"]);
            t.insert("kind".into(), "spherical".into());
            for other in ["diagonal_s_m4", "full_s_m4", "orientation"] {
                t.remove(other);
            }
            set(cell, &["body", "magnetic_tensor", "scale_s_m4"], "tensor_scale_s_m4", v)?;
        }
        (None, Some(d)) => {
            let t = table_at(cell, &["body", "magnetic_tensor"]);
            t.insert("kind".into(), "diagonal".into());
            for other in ["scale_s_m4", "full_s_m4"] {
                t.remove(other);
            }
            let columns = ["tensor_x_s_m4", "tensor_y_s_m4", "tensor_z_s_m4"];
            set_three(cell, &["body", "magnetic_tensor", "diagonal_s_m4"], columns, d)?;
        }
        (None, None) => {}
    }
    if let Some(v) = number(i, row, "moment_a_m2")? {
        let m = table_at(cell, &["body", "residual_moment"]);
        m.entry("direction").or_insert_with(|| "isotropic".into());
        set(cell, &["body", "residual_moment", "magnitude_a_m2"], "moment_a_m2", v)?;
    }
    if let Some(v) = number(i, row, "omega_deg_s")? {
        set(cell, &["initial", "omega_deg_s"], "omega_deg_s", v)?;
    }
    Ok(())
}

/// The value a key takes for an object whose row gives `v`: `v` itself,
/// or the scenario's relative distribution made absolute about it.
fn resolve(base: Option<&toml::Value>, v: f64) -> Result<toml::Value, String> {
    let Some(t) = base.and_then(toml::Value::as_table).filter(|t| t.len() == 1) else {
        return Ok(toml::Value::Float(v));
    };
    let (kind, spread) = t.iter().next().expect("one entry");
    let spread = match spread {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(n) => *n as f64,
        _ => return Ok(toml::Value::Float(v)),
    };
    let table = |entries: Vec<(&str, toml::Value)>| {
        toml::Value::Table(entries.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
    };
    let positive = |what: &str| {
        if spread.is_finite() && spread > 0.0 {
            Ok(())
        } else {
            Err(format!("the scenario's {what} must be a positive number, got {spread}"))
        }
    };
    Ok(match kind.as_str() {
        // A spread relative to 0 is no spread.
        "relative_normal" => {
            positive("relative_normal")?;
            if v == 0.0 {
                return Ok(toml::Value::Float(0.0));
            }
            table(vec![("normal", table(vec![("mean", v.into()), ("sd", (spread * v.abs()).into())]))])
        }
        "relative_uniform" => {
            positive("relative_uniform")?;
            if spread >= 1.0 {
                return Err(format!("the scenario's relative_uniform must be below 1, got {spread}"));
            }
            if v == 0.0 {
                return Ok(toml::Value::Float(0.0));
            }
            let (a, b) = (v * (1.0 - spread), v * (1.0 + spread));
            table(vec![("uniform", toml::Value::Array(vec![a.min(b).into(), a.max(b).into()]))])
        }
        "relative_lognormal" => {
            positive("relative_lognormal")?;
            if v <= 0.0 {
                return Err(format!("relative_lognormal needs a positive value, got {v}"));
            }
            table(vec![("lognormal", table(vec![("median", v.into()), ("sigma", spread.into())]))])
        }
        _ => toml::Value::Float(v),
    })
}

/// The table at `path` under `t`, made if missing (a non-table in the way
/// is replaced: the parse that follows refuses what does not fit).
fn table_at<'a>(t: &'a mut toml::Table, path: &[&str]) -> &'a mut toml::Table {
    let mut t = t;
    for key in path {
        let entry = t.entry(*key).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if !entry.is_table() {
            *entry = toml::Value::Table(toml::Table::new());
        }
        t = entry.as_table_mut().expect("a table");
    }
    t
}

impl Scenario {
    /// The objects' scenarios (the checks of `[population]` first), filling
    /// [`Scenario::objects`].
    pub(super) fn object_cells(&mut self, text: &str, file: &str) -> Result<Vec<Scenario>, ScenarioError> {
        let e = |key: &str, message: String| Err(Self::err(text, file, key, message));
        let p = self.population.clone().expect("a population");
        if !self.cells.is_empty() {
            return e(
                "cells",
                "a population's objects are its cells: give [[cells]] or [population], not both".into(),
            );
        }
        if self.sampling.runs.is_some() {
            return e(
                "sampling.runs",
                "a population has [population] draws_per_object runs per object instead".into(),
            );
        }
        if !matches!(self.sampling.design, Design::MonteCarlo | Design::LatinHypercube | Design::Sobol) {
            return e(
                "sampling.design",
                "a population draws within each object: monte-carlo, latin-hypercube or sobol".into(),
            );
        }
        if p.draws_per_object == 0 {
            return e("population.draws_per_object", "must be at least 1".into());
        }
        let rows = match &p.objects {
            Objects::File(name) => {
                return e(
                    "population.objects",
                    format!(
                        "the table `{name}` is read by despin's loader (`despin run`, `Scenario.from_file`), which writes its rows into the scenario"
                    ),
                );
            }
            Objects::Inline(rows) if rows.is_empty() => {
                return e("population.objects", "has no objects".into());
            }
            Objects::Inline(rows) => rows,
        };
        let mut base: toml::Table =
            toml::from_str(text).map_err(|e| super::toml_errors::from_toml_error(&e, text, file))?;
        base.remove("population");
        let cells = object_cells(&base, rows, p.draws_per_object).map_err(|err| {
            let id =
                rows.get(err.row).and_then(|r| r.get("id")).and_then(toml::Value::as_str).map(str::to_string);
            err.into_error(text, file, id.as_deref())
        })?;
        let mut out = Vec::with_capacity(cells.len());
        for (i, (info, table)) in cells.into_iter().enumerate() {
            let cell: Scenario = toml::Value::Table(table).try_into().map_err(|err: toml::de::Error| {
                RowError::new(i, "", err.message().trim()).into_error(text, file, Some(&info.id))
            })?;
            self.objects.push(info);
            out.push(cell);
        }
        Ok(out)
    }

    /// Error `e` of object `i`'s cell: at the row's column when the row
    /// gave the key's value, else the scenario's, naming the object.
    pub(super) fn object_error(&self, i: usize, e: ScenarioError, text: &str, file: &str) -> ScenarioError {
        let Some(Objects::Inline(rows)) = self.population.as_ref().map(|p| &p.objects) else { return e };
        let row = &rows[i];
        let column = column_of_key(&e.key, row);
        let id = self.objects.get(i).map(|o| o.id.as_str());
        match column {
            Some(column) => RowError::new(i, column, e.message).into_error(text, file, id),
            None => ScenarioError {
                message: format!("object {} (row {}): {}", id.unwrap_or("?"), i + 1, e.message),
                ..e
            },
        }
    }

    /// A population's objects in row order (empty for other scenarios).
    pub fn objects(&self) -> &[ObjectInfo] {
        &self.objects
    }

    /// Whether the scenario is a population.
    pub fn is_population(&self) -> bool {
        !self.objects.is_empty()
    }
}

/// The column of `row` that gave the value behind the key `key`, if any.
fn column_of_key(key: &str, row: &toml::Table) -> Option<&'static str> {
    let candidates: &[&'static str] = match key {
        "orbit.altitude_km" => &["altitude_km"],
        "orbit.inclination_deg" => &["inclination_deg"],
        "orbit.raan_deg" => &["raan_deg"],
        "orbit.u0_deg" => &["u0_deg"],
        "orbit.epoch" => &["epoch"],
        "body.inertia_kg_m2" => &["mass_kg", "inertia_x_kg_m2"],
        "body.magnetic_tensor" | "body.magnetic_tensor.scale_s_m4" | "body.magnetic_tensor.diagonal_s_m4" => {
            &["tensor_scale_s_m4", "tensor_x_s_m4"]
        }
        "body.residual_moment" | "body.residual_moment.magnitude_a_m2" => &["moment_a_m2"],
        "initial.omega_deg_s" => &["omega_deg_s"],
        _ => &[],
    };
    candidates.iter().copied().find(|c| row.contains_key(*c))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(text: &str) -> toml::Table {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn a_box_and_a_thin_cylinder_have_their_textbook_moments() {
        let j =
            inertia(0, &row("mass_kg = 1200\nsize_x_m = 1\nsize_y_m = 2\nsize_z_m = 3")).unwrap().unwrap();
        assert_eq!(j, [1200.0 * 13.0 / 12.0, 1200.0 * 10.0 / 12.0, 1200.0 * 5.0 / 12.0]);
        // A thin shell: m r^2 about its axis, m (r^2/2 + L^2/12) across.
        let j = inertia(0, &row("mass_kg = 8300\nlength_m = 11\ndiameter_m = 3.9")).unwrap().unwrap();
        let r = 1.95;
        assert!((j[0] - 8300.0 * r * r).abs() < 1e-9);
        assert!((j[1] - 8300.0 * (r * r / 2.0 + 121.0 / 12.0)).abs() < 1e-9);
        assert_eq!(j[1], j[2]);
    }

    #[test]
    fn relative_spreads_are_made_absolute_about_the_rows_value() {
        let base: toml::Value =
            toml::from_str::<toml::Table>("x = { relative_normal = 0.1 }").unwrap()["x"].clone();
        assert_eq!(
            resolve(Some(&base), 200.0).unwrap().to_string(),
            "{ normal = { mean = 200.0, sd = 20.0 } }"
        );
        let base: toml::Value =
            toml::from_str::<toml::Table>("x = { relative_uniform = 0.25 }").unwrap()["x"].clone();
        assert_eq!(resolve(Some(&base), 8.0).unwrap().to_string(), "{ uniform = [6.0, 10.0] }");
        let base: toml::Value =
            toml::from_str::<toml::Table>("x = { relative_lognormal = 0.5 }").unwrap()["x"].clone();
        assert_eq!(
            resolve(Some(&base), 30.0).unwrap().to_string(),
            "{ lognormal = { median = 30.0, sigma = 0.5 } }"
        );
        assert_eq!(
            resolve(Some(&base), -1.0).unwrap_err(),
            "relative_lognormal needs a positive value, got -1"
        );
        // An absolute distribution or a fixed value gives way to the row's.
        let base: toml::Value =
            toml::from_str::<toml::Table>("x = { uniform = [1, 2] }").unwrap()["x"].clone();
        assert_eq!(resolve(Some(&base), 5.0).unwrap(), toml::Value::Float(5.0));
        assert_eq!(resolve(None, 5.0).unwrap(), toml::Value::Float(5.0));
    }

    #[test]
    fn a_bad_row_is_named_by_its_column() {
        let err = |text: &str| {
            let e = object_cells(&toml::Table::new(), &[row(text)], 4).expect_err("refused");
            (e.column, e.message)
        };
        assert_eq!(err("name = \"a\"").0, "id");
        assert_eq!(err("id = \"a\"\nmass_kg = 100\nlength_m = 3").0, "diameter_m");
        assert_eq!(err("id = \"a\"\nmass_kg = 100\nlength_m = 3\ndiameter_m = -1").1, "must be > 0, got -1");
        assert_eq!(err("id = \"a\"\ninertia_x_kg_m2 = 1\ninertia_y_kg_m2 = 2").0, "inertia_z_kg_m2");
        assert_eq!(err("id = \"a\"\naltitude_km = \"high\"").1, "must be a number, got \"high\"");
        assert!(
            err("id = \"a\"\naltitud_km = 700").1.starts_with("unknown column; the columns are id, name")
        );
        assert_eq!(err("id = \"a\"\naltitude_km = nan").1, "must be a finite number, got NaN");
    }
}
