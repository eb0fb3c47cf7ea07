//! Populations: a table of objects, each made a cell of the scenario, its
//! row's values set straight into the cell's [`ScenarioFile`] (the table's
//! text stays in the scenario for provenance only).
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

use crate::distribution::{LognormalSpec, NormalSpec};

use super::error::{ScenarioError, at_key, line_of_key};
use super::file::*;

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
    ("length_m", "the cylinder's length (along body x); with a cylinder [body.shape], its length too"),
    ("diameter_m", "the cylinder's diameter; with a cylinder [body.shape], its radius is half of it"),
    ("tensor_scale_s_m4", "a spherical tensor's body.magnetic_tensor.scale_s_m4"),
    ("tensor_x_s_m4", "a diagonal tensor's body.magnetic_tensor.diagonal_s_m4[0] (all three, or none)"),
    ("tensor_y_s_m4", "body.magnetic_tensor.diagonal_s_m4[1]"),
    ("tensor_z_s_m4", "body.magnetic_tensor.diagonal_s_m4[2]"),
    (
        "moment_a_m2",
        "body.residual_moment.magnitude_a_m2 (isotropic in direction if the scenario gives none)",
    ),
    ("omega_deg_s", "initial.omega_deg_s"),
    (
        "spin_ra_deg",
        "initial.direction = { ra_dec_deg = [ra, dec] }: a measured spin axis's right ascension, with spin_dec_deg",
    ),
    ("spin_dec_deg", "the spin axis's declination (-90..90)"),
    ("nutation_deg", "initial.nutation_deg (a tumbling start: body z's angle from K)"),
    ("nutation_azimuth_deg", "initial.nutation_azimuth_deg"),
    ("panel_tilt_deg", "body.shape.panel_tilt_deg (a box_panel shape)"),
    ("com_offset_m", "body.shape.com_offset_m (a cylinder shape)"),
    ("specular", "body.shape.specular (the body surface's)"),
    ("diffuse", "body.shape.diffuse"),
    ("panel_specular", "body.shape.panel_specular (a box_panel's front)"),
    ("panel_diffuse", "body.shape.panel_diffuse"),
];

/// The shape's numbers a row may set: its column, which is also the key
/// under `body.shape`.
const SHAPE_COLUMNS: [&str; 6] =
    ["panel_tilt_deg", "com_offset_m", "specular", "diffuse", "panel_specular", "panel_diffuse"];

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
/// one's scenario (the base with the row's values set), or the first bad row.
fn rows_to_cells(
    base: &ScenarioFile,
    rows: &[toml::Table],
    draws: u64,
) -> Result<Vec<(ObjectInfo, ScenarioFile)>, RowError> {
    let mut out: Vec<(ObjectInfo, ScenarioFile)> = Vec::with_capacity(rows.len());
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
        cell.population = None;
        apply(i, row, &mut cell)?;
        cell.sampling.runs = Some(draws);
        cell.sampling.target_halfwidth = None;
        cell.sampling.max_runs = None;
        cell.name = info.id.clone();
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
            // An inline row's `epoch = 2013-06-01`: TOML's own date.
            toml::Value::Datetime(_) if column == "epoch" => {}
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
fn apply(i: usize, row: &toml::Table, cell: &mut ScenarioFile) -> Result<(), RowError> {
    let set = |x: &mut Number, column: &str, v: f64| -> Result<(), RowError> {
        *x = resolve(Some(x), v).map_err(|m| RowError::new(i, column, m))?;
        Ok(())
    };
    let three = |base: Option<&[Number; 3]>, columns: [&str; 3], v: [f64; 3]| {
        let mut out = [Number::Fixed(0.0), Number::Fixed(0.0), Number::Fixed(0.0)];
        for k in 0..3 {
            out[k] = resolve(base.map(|b| &b[k]), v[k]).map_err(|m| RowError::new(i, columns[k], m))?;
        }
        Ok::<[Number; 3], RowError>(out)
    };
    match row.get("epoch") {
        Some(toml::Value::String(epoch)) => cell.orbit.epoch = Some(epoch.trim().into()),
        Some(toml::Value::Datetime(epoch)) => cell.orbit.epoch = Some(epoch.to_string()),
        _ => {}
    }
    let orbit = &mut cell.orbit;
    for (column, x) in [
        ("altitude_km", &mut orbit.altitude_km),
        ("inclination_deg", &mut orbit.inclination_deg),
        ("raan_deg", &mut orbit.raan_deg),
        ("u0_deg", &mut orbit.u0_deg),
    ] {
        if let Some(v) = number(i, row, column)? {
            set(x, column, v)?;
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
        cell.body.inertia_kg_m2 = three(Some(&cell.body.inertia_kg_m2), columns, j)?;
    }
    let scale = number(i, row, "tensor_scale_s_m4")?;
    let diagonal = triple(i, row, ["tensor_x_s_m4", "tensor_y_s_m4", "tensor_z_s_m4"])?;
    let t = &mut cell.body.magnetic_tensor;
    match (scale, diagonal) {
        (Some(_), Some(_)) => {
            return Err(RowError::new(
                i,
                "tensor_scale_s_m4",
                "give a spherical tensor's scale or a diagonal, not both",
            ));
        }
        (Some(v), None) => {
            t.kind = TensorKind::Spherical;
            (t.diagonal_s_m4, t.full_s_m4, t.orientation) = (None, None, TensorOrientation::default());
            // Absent, the key takes the row's value (as a fixed one would).
            set(t.scale_s_m4.get_or_insert(Number::Fixed(v)), "tensor_scale_s_m4", v)?;
        }
        (None, Some(d)) => {
            t.kind = TensorKind::Diagonal;
            (t.scale_s_m4, t.full_s_m4) = (None, None);
            let columns = ["tensor_x_s_m4", "tensor_y_s_m4", "tensor_z_s_m4"];
            t.diagonal_s_m4 = Some(three(t.diagonal_s_m4.as_ref(), columns, d)?);
        }
        (None, None) => {}
    }
    if let Some(v) = number(i, row, "moment_a_m2")? {
        let m = cell.body.residual_moment.get_or_insert(MomentSection {
            magnitude_a_m2: Number::Fixed(0.0),
            direction: Choice::Fixed(BodyDirection::Isotropic),
        });
        set(&mut m.magnitude_a_m2, "moment_a_m2", v)?;
    }
    if let Some(v) = number(i, row, "omega_deg_s")? {
        set(cell.initial.omega_deg_s.get_or_insert(Number::Fixed(v)), "omega_deg_s", v)?;
    }
    if let Some(v) = number(i, row, "nutation_deg")? {
        set(cell.initial.nutation_deg.get_or_insert(Number::Fixed(v)), "nutation_deg", v)?;
    }
    if let Some(v) = number(i, row, "nutation_azimuth_deg")? {
        let azimuth = cell.initial.nutation_azimuth_deg.get_or_insert(Number::Fixed(v));
        set(azimuth, "nutation_azimuth_deg", v)?;
    }
    match (number(i, row, "spin_ra_deg")?, number(i, row, "spin_dec_deg")?) {
        (Some(ra_deg), Some(dec_deg)) => {
            cell.initial.direction = Some(InitialDirection::Inertial { ra_deg, dec_deg })
        }
        (None, None) => {}
        (ra, _) => {
            let missing = if ra.is_none() { "spin_ra_deg" } else { "spin_dec_deg" };
            return Err(RowError::new(i, missing, "is needed with spin_ra_deg, spin_dec_deg"));
        }
    }
    for column in SHAPE_COLUMNS {
        let Some(v) = number(i, row, column)? else { continue };
        let Some(shape) = cell.body.shape.as_mut() else {
            return Err(RowError::new(
                i,
                column,
                "sets a number of [body.shape], which the scenario does not have",
            ));
        };
        // A key the shape's kind does not take is refused by its check,
        // at this column.
        set(shape.number_mut(column).get_or_insert(Number::Fixed(v)), column, v)?;
    }
    // A cylinder shape is the row's cylinder: its length and diameter, along
    // body x as its inertia is.
    if let (Some(l), Some(d)) = (number(i, row, "length_m")?, number(i, row, "diameter_m")?)
        && let Some(shape) = cell.body.shape.as_mut()
        && shape.kind == super::shape::ShapeKind::Cylinder
    {
        if shape.axis.is_some_and(|a| a != super::shape::BodyAxis::X) {
            return Err(RowError::new(
                i,
                "length_m",
                "the row's cylinder lies along body x (its inertia): give [body.shape] axis = \"x\", or no axis",
            ));
        }
        shape.axis = Some(super::shape::BodyAxis::X);
        (shape.radius_m, shape.length_m) = (Some(d / 2.0), Some(l));
    }
    Ok(())
}

/// The value a key takes for an object whose row gives `v`: `v` itself,
/// or the scenario's relative distribution made absolute about it.
fn resolve(base: Option<&Number>, v: f64) -> Result<Number, String> {
    let Some((kind, spread)) = base.and_then(Number::relative) else {
        return Ok(Number::Fixed(v));
    };
    let positive = || {
        if spread.is_finite() && spread > 0.0 {
            Ok(())
        } else {
            Err(format!("the scenario's {kind} must be a positive number, got {spread}"))
        }
    };
    positive()?;
    Ok(match kind {
        // A spread relative to 0 is no spread.
        "relative_normal" if v == 0.0 => Number::Fixed(0.0),
        "relative_normal" => Number::Normal { normal: NormalSpec { mean: v, sd: spread * v.abs() } },
        "relative_uniform" if spread >= 1.0 => {
            return Err(format!("the scenario's relative_uniform must be below 1, got {spread}"));
        }
        "relative_uniform" if v == 0.0 => Number::Fixed(0.0),
        "relative_uniform" => {
            let (a, b) = (v * (1.0 - spread), v * (1.0 + spread));
            Number::Uniform { uniform: [a.min(b), a.max(b)] }
        }
        _ if v <= 0.0 => return Err(format!("relative_lognormal needs a positive value, got {v}")),
        _ => Number::Lognormal { lognormal: LognormalSpec { median: v, sigma: spread } },
    })
}

/// The objects of `base`'s population (the checks of `[population]`
/// first) and each one's scenario.
pub(super) fn object_cells(
    base: &ScenarioFile,
    text: &str,
    file: &str,
) -> Result<(Vec<ObjectInfo>, Vec<ScenarioFile>), ScenarioError> {
    let e = |key: &str, message: String| Err(at_key(text, file, key, message));
    let p = base.population.as_ref().expect("a population");
    if !base.cells.is_empty() {
        return e(
            "cells",
            "a population's objects are its cells: give [[cells]] or [population], not both".into(),
        );
    }
    if base.sampling.runs.is_some() {
        return e(
            "sampling.runs",
            "a population has [population] draws_per_object runs per object instead".into(),
        );
    }
    if !matches!(base.sampling.design, Design::MonteCarlo | Design::LatinHypercube | Design::Sobol) {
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
    let cells = rows_to_cells(base, rows, p.draws_per_object).map_err(|err| {
        let id =
            rows.get(err.row).and_then(|r| r.get("id")).and_then(toml::Value::as_str).map(str::to_string);
        err.into_error(text, file, id.as_deref())
    })?;
    Ok(cells.into_iter().unzip())
}

/// Error `e` of object `i`'s cell: at the row's column when the row gave
/// the key's value, else the scenario's, naming the object.
pub(super) fn object_error(
    base: &ScenarioFile,
    objects: &[ObjectInfo],
    i: usize,
    e: ScenarioError,
    text: &str,
    file: &str,
) -> ScenarioError {
    let Some(Objects::Inline(rows)) = base.population.as_ref().map(|p| &p.objects) else { return e };
    let row = &rows[i];
    let column = column_of_key(&e.key, row);
    let id = objects.get(i).map(|o| o.id.as_str());
    match column {
        Some(column) => RowError::new(i, column, e.message).into_error(text, file, id),
        None => ScenarioError {
            message: format!("object {} (row {}): {}", id.unwrap_or("?"), i + 1, e.message),
            ..e
        },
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
        "initial.nutation_deg" => &["nutation_deg"],
        "initial.nutation_azimuth_deg" => &["nutation_azimuth_deg"],
        "initial.direction" => &["spin_ra_deg"],
        _ => match key.strip_prefix("body.shape.") {
            Some(k) => SHAPE_COLUMNS.iter().find(|c| **c == k).map(std::slice::from_ref).unwrap_or(&[]),
            None => &[],
        },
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
        let normal = Number::RelativeNormal { relative_normal: 0.1 };
        assert_eq!(
            resolve(Some(&normal), 200.0).unwrap(),
            Number::Normal { normal: NormalSpec { mean: 200.0, sd: 20.0 } }
        );
        let uniform = Number::RelativeUniform { relative_uniform: 0.25 };
        assert_eq!(resolve(Some(&uniform), 8.0).unwrap(), Number::Uniform { uniform: [6.0, 10.0] });
        assert_eq!(resolve(Some(&uniform), -8.0).unwrap(), Number::Uniform { uniform: [-10.0, -6.0] });
        let lognormal = Number::RelativeLognormal { relative_lognormal: 0.5 };
        assert_eq!(
            resolve(Some(&lognormal), 30.0).unwrap(),
            Number::Lognormal { lognormal: LognormalSpec { median: 30.0, sigma: 0.5 } }
        );
        assert_eq!(
            resolve(Some(&lognormal), -1.0).unwrap_err(),
            "relative_lognormal needs a positive value, got -1"
        );
        let wide = Number::RelativeUniform { relative_uniform: 1.5 };
        assert_eq!(
            resolve(Some(&wide), 1.0).unwrap_err(),
            "the scenario's relative_uniform must be below 1, got 1.5"
        );
        // An absolute distribution or a fixed value gives way to the row's.
        assert_eq!(resolve(Some(&Number::Uniform { uniform: [1.0, 2.0] }), 5.0).unwrap(), Number::Fixed(5.0));
        assert_eq!(resolve(None, 5.0).unwrap(), Number::Fixed(5.0));
    }

    #[test]
    fn a_bad_row_is_named_by_its_column() {
        let err = |text: &str| {
            let base: ScenarioFile = toml::from_str(
                "name = \"b\"\nhorizon_years = 1\n[orbit]\naltitude_km = 700\ninclination_deg = 98\n\
                 [body]\ninertia_kg_m2 = [1, 1, 1]\n[body.magnetic_tensor]\nkind = \"spherical\"\n\
                 scale_s_m4 = 1\n[initial]\n",
            )
            .unwrap();
            let e = rows_to_cells(&base, &[row(text)], 4).expect_err("refused");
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
