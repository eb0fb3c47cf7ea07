//! The plan: a checked scenario, its cells resolved against the base, and
//! its runs numbered. [`Plan::parse`] is the only way to one, so a plan in
//! hand has passed every check; its runs are built one at a time, when asked
//! for ([`Plan::run`]), from the run's index alone.

use crate::factor::Factor;
use crate::seeds::run_stream;
use crate::spec::{DesignPosition, MorrisPosition, RunSpec, SaltelliPosition, SaltelliRow};

use super::error::{ScenarioError, at_key, from_toml_error};
use super::expand::{Cell, Source};
use super::file::*;
use super::population::{self, ObjectInfo};

/// The most re-draws of a run whose random values are impossible.
pub(super) const MAX_REDRAWS: u32 = 1000;

/// The most runs one scenario expands to: ten million (a population of
/// 10,000 objects at 1,000 draws each). A scenario asking for more is
/// refused at its size key; a larger study is several scenarios with their
/// own seeds, merged by the reader.
pub const MAX_RUNS: u64 = 10_000_000;

/// The design points of a random design checked when a scenario is read
/// (every point of a factorial is).
const CHECKED_POINTS: u64 = 64;

/// One input of a Saltelli design: a factor, whose every coordinate an
/// `A_B` row takes from B (both of an isotropic direction).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SaltelliInput {
    /// The factor.
    pub factor: Factor,
    /// Its unit coordinates in the design (two for an isotropic direction).
    pub coordinates: std::ops::Range<usize>,
}

/// A checked scenario: the file as written, its cells (or a population's
/// objects) resolved against it, and the numbering of their runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    file: ScenarioFile,
    cells: Vec<Cell>,
    /// A population's objects, in row order (empty for other scenarios).
    objects: Vec<ObjectInfo>,
}

/// A scenario file's toml error as a [`ScenarioError`]. A key of named
/// values given another type (`dipole = 3`) gets from toml only "wanted
/// string or table": the names it takes are found by reading the text
/// again with a string there that names none, whose error lists them.
fn file_error(e: &toml::de::Error, text: &str, file: &str) -> ScenarioError {
    let mut error = from_toml_error(e, text, file);
    let Some(span) = e.span().filter(|_| error.message.contains("wanted string or table")) else {
        return error;
    };
    let probe = format!("{}\"?\"{}", &text[..span.start], &text[span.end..]);
    if let Err(p) = toml::from_str::<ScenarioFile>(&probe) {
        let message = p.message().trim();
        if let Some(names) = message.strip_prefix("unknown variant `?`, expected ") {
            error.message = format!("expected {names}, got {}", text[span].trim());
        }
    }
    error
}

/// A missing field's key is its table's (`path`, where serde stood) and
/// the field: the text cannot say which of the tables written at a line an
/// absent key belongs to (`[body.magnetic_tensor]` without `[body]` lacks
/// `body.inertia_kg_m2`, not `body.magnetic_tensor.inertia_kg_m2`). Its
/// line is that table's, or the nearest written above it.
fn missing_at_its_table(error: &mut ScenarioError, path: &str, text: &str) {
    let Some(field) = error.message.strip_prefix("missing field `").and_then(|m| m.split('`').next()) else {
        return;
    };
    if path == "." {
        error.key = field.into();
        return;
    }
    let key = format!("{path}.{field}");
    let placed = at_key(text, &error.file, &key, "");
    error.line = placed.line.or(error.line);
    error.key = placed.key;
}

impl Plan {
    /// Parses and checks a scenario's text; `file` names it in messages.
    /// Every cell, every combination of levels and the first runs of a
    /// random design are checked here, so a scenario that parses expands
    /// without error.
    pub fn parse(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let de = toml::Deserializer::parse(text).map_err(|e| file_error(&e, text, file))?;
        let scenario: ScenarioFile = serde_path_to_error::deserialize(de).map_err(|e| {
            let mut error = file_error(e.inner(), text, file);
            missing_at_its_table(&mut error, &e.path().to_string(), text);
            error
        })?;
        scenario.check_precision(text, file)?;
        // A group named as the aggregate would be merged into it.
        let reserved =
            |v: Option<&toml::Value>| v.and_then(toml::Value::as_str) == Some(super::AGGREGATE_GROUP);
        // A cell's label, at its own line.
        let cell_label = |i: usize, why: &str| ScenarioError {
            file: file.into(),
            line: super::line_of_key(text, &format!("cells[{i}].label")),
            key: "label".into(),
            message: format!("cells[{i}]: {why}"),
        };
        if let Some(i) = scenario.cells.iter().position(|c| reserved(c.get("label"))) {
            return Err(cell_label(i, &super::reserved_group_message()));
        }
        if scenario.name == super::AGGREGATE_GROUP {
            return Err(at_key(text, file, "name", super::reserved_group_message()));
        }
        // A group's label heads a row of every printed table: one line, not
        // empty (a population's ids and names are held to the same).
        let bad_label = |label: &str| {
            if label.trim().is_empty() {
                Some("must not be empty: it labels the runs' group in every table")
            } else if label.contains(['\t', '\n', '\r']) {
                Some("must not hold tabs or line breaks: it labels a row of every table")
            } else {
                None
            }
        };
        if let Some(why) = bad_label(&scenario.name) {
            return Err(at_key(text, file, "name", why));
        }
        for (i, c) in scenario.cells.iter().enumerate() {
            if let Some(why) = c.get("label").and_then(toml::Value::as_str).and_then(bad_label) {
                return Err(cell_label(i, why));
            }
        }
        let (objects, cells) = if scenario.population.is_some() {
            population::object_cells(&scenario, text, file)?
        } else if scenario.cells.is_empty() {
            (Vec::new(), vec![scenario.clone()])
        } else {
            let cells = (0..scenario.cells.len()).map(|i| cell(&scenario, i, text, file));
            (Vec::new(), cells.collect::<Result<_, _>>()?)
        };
        let is_population = !objects.is_empty();
        // A cell's error: in a population, at the row's column when the row
        // gave the value (the loader names the table's file and line).
        let locate = |scenario: &ScenarioFile, objects: &[ObjectInfo], i: usize, e: ScenarioError| {
            if is_population {
                population::object_error(scenario, objects, i, e, text, file)
            } else if scenario.cells.is_empty() {
                e
            } else {
                // At the cell's own line when the cell sets the key (the
                // base's line otherwise: the cell took the base's value).
                let line = super::line_of_key(text, &format!("cells[{i}].{}", e.key)).or(e.line);
                ScenarioError { message: format!("cells[{i}]: {}", e.message), line, ..e }
            }
        };
        let mut offset = 0u64;
        for (i, cell) in cells.iter().enumerate() {
            cell.check_static(text, file).map_err(|e| locate(&scenario, &objects, i, e))?;
            offset = offset.saturating_add(cell.points() as u64 * cell.direction_count());
            if offset > MAX_RUNS {
                let key = if is_population { "population.draws_per_object" } else { cell.size_key() };
                let message = format!(
                    "expands to more than {MAX_RUNS} runs, the most one scenario holds; split a larger \
                     study into scenarios with their own seeds"
                );
                return Err(at_key(text, file, key, message));
            }
        }
        offset = 0;
        let mut expanded = Vec::with_capacity(cells.len());
        for (i, cell) in cells.into_iter().enumerate() {
            let units = cell.unit_points(scenario.seed, i as u64);
            let directions = cell.directions();
            let c = Cell { file: cell, index: i as u32, offset, units, directions };
            offset += c.run_count();
            expanded.push(c);
        }
        let plan = Plan { file: scenario, cells: expanded, objects };
        plan.check_trajectory_ids(text, file)?;
        // Fixed values and levels are refused with their key, at every
        // design point of a factorial and at the first points of a random
        // design (a fixed value is the same at every point; a draw is
        // re-drawn). A run is otherwise built when asked for, so parsing
        // costs the same whatever the run count; a run whose draws are all
        // impossible is refused then, as a failed run with its reason.
        for (i, c) in plan.cells.iter().enumerate() {
            let dirs = c.directions.len() as u64;
            let points = c.run_count() / dirs;
            let checked =
                if c.file.sampling.design == Design::Factorial { points } else { points.min(CHECKED_POINTS) };
            for point in 0..checked {
                if let Some((key, message)) = plan.try_run(c, point * dirs).refused {
                    let key = if is_population { key } else { c.file.written_key(&key) };
                    return Err(locate(&plan.file, &plan.objects, i, at_key(text, file, &key, message)));
                }
            }
        }
        Ok(plan)
    }

    /// `[output] trajectories` names runs that the scenario has (up to
    /// `max_runs` where precision rounds may grow it): a run id beyond
    /// them would write no trajectory, and say nothing.
    fn check_trajectory_ids(&self, text: &str, file: &str) -> Result<(), ScenarioError> {
        let runs = self.run_count();
        let sampling = &self.file.sampling;
        let bound = match (sampling.target_halfwidth, sampling.max_runs) {
            (Some(_), Some(max)) => runs.max(max),
            _ => runs,
        };
        let asked = self.cells.iter().flat_map(|c| match &c.file.output.trajectories {
            TrajectorySelection::Runs(ids) => ids.as_slice(),
            _ => &[],
        });
        if let Some(id) = asked.copied().find(|id| *id >= bound) {
            let grows =
                if bound > runs { format!(", up to {bound} as its rounds grow it") } else { String::new() };
            let message = format!(
                "run {id} is not one of this scenario's runs, 0..{} ({runs} in all{grows})",
                bound.saturating_sub(1)
            );
            return Err(at_key(text, file, "output.trajectories", message));
        }
        Ok(())
    }

    /// The scenario as written (the base of every cell).
    pub fn file(&self) -> &ScenarioFile {
        &self.file
    }

    /// A population's objects in row order (empty for other scenarios).
    pub fn objects(&self) -> &[ObjectInfo] {
        &self.objects
    }

    /// Whether the scenario is a population.
    pub fn is_population(&self) -> bool {
        !self.objects.is_empty()
    }

    /// The initial directions crossed with each design point (those of the
    /// first cell; every cell of a growing design has the same).
    pub(super) fn directions_per_point(&self) -> u64 {
        self.cells.first().map_or(1, |c| c.directions.len()) as u64
    }

    /// The inputs of a Saltelli design (of its first cell), in the order of
    /// [`SaltelliRow::AB`]: the dotted key of each uncertain number, and
    /// `body.residual_moment.direction` and `initial.direction` for
    /// directions (an isotropic direction is one input of two coordinates).
    pub fn saltelli_inputs(&self) -> Vec<SaltelliInput> {
        self.cells.first().map_or_else(Vec::new, |c| {
            c.file
                .inputs()
                .into_iter()
                .map(|(factor, coordinates)| SaltelliInput { factor, coordinates })
                .collect()
        })
    }

    /// How many runs the scenario expands to.
    pub fn run_count(&self) -> u64 {
        self.cells.iter().map(Cell::run_count).sum()
    }

    /// The number of groups: cells times combinations of levels in
    /// factorial designs, cells otherwise.
    pub fn group_count(&self) -> usize {
        self.cells
            .iter()
            .map(|c| if c.file.sampling.design == Design::Factorial { c.file.combinations() } else { 1 })
            .sum()
    }

    /// Run `run_id` alone (equal to row `run_id` of [`Plan::runs`]).
    /// Runs are ordered by cell (file order), then by design point
    /// (factorial: the first factor of [`Factor::ALL`] slowest), then by
    /// initial direction (fastest).
    ///
    /// A run whose values are impossible (its draws re-drawn
    /// `MAX_REDRAWS` times in vain; never one that the checks at parse
    /// time could see) comes with [`RunSpec::refused`] set, and a campaign
    /// records it as failed with that reason.
    pub fn run(&self, run_id: u64) -> Option<RunSpec> {
        let (cell, k) = self.locate(run_id)?;
        Some(self.try_run(cell, k))
    }

    /// The cell of run `run_id` and the run's index within it: cell by
    /// cell, except in a population, where runs go draw by draw (run
    /// `k * objects + j` is run `k` of object `j`), so that more draws
    /// append runs.
    fn locate(&self, run_id: u64) -> Option<(&Cell, u64)> {
        if self.objects.is_empty() {
            // The last cell that starts at or before the run (cells with no
            // runs share their successor's offset).
            let after = self.cells.partition_point(|c| c.offset <= run_id);
            let cell = &self.cells[after.checked_sub(1)?];
            (run_id < cell.offset + cell.run_count()).then(|| (cell, run_id - cell.offset))
        } else {
            let m = self.cells.len() as u64;
            let (cell, k) = (&self.cells[(run_id % m) as usize], run_id / m);
            (k < cell.run_count()).then_some((cell, k))
        }
    }

    /// The run index of run `k` of `cell` (see [`ScenarioFile::locate`]).
    fn run_id_of(&self, cell: &Cell, k: u64) -> u64 {
        if self.objects.is_empty() {
            cell.offset + k
        } else {
            k * self.cells.len() as u64 + cell.index as u64
        }
    }

    /// Every run, in run-index order.
    pub fn runs(&self) -> Vec<RunSpec> {
        (0..self.run_count()).filter_map(|k| self.run(k)).collect()
    }

    /// Run `k` (within the cell) of `cell`; where its values are
    /// impossible, with the key and reason in `refused`.
    pub(super) fn try_run(&self, cell: &Cell, k: u64) -> RunSpec {
        let s = &cell.file;
        let dirs = &cell.directions;
        let (point, dir) = ((k as usize) / dirs.len(), dirs[(k as usize) % dirs.len()]);
        let run_id = self.run_id_of(cell, k);
        let (seed, rng) = run_stream(self.file.seed, run_id);
        let levels = (s.sampling.design == Design::Factorial).then(|| s.level_indices(point));
        let unit = cell.units.get(point).map(Vec::as_slice);
        let mut source = Source { levels, unit, next_unit: 0, rng };
        let mut redraws = 0;
        let (r, refused) = loop {
            let r = s.resolve(&mut source);
            match s.validate(&r) {
                Ok(()) => break (r, None),
                // Only random values can be re-drawn; a fixed value or a level is refused.
                Err(err) if !s.key_is_random(&err.0) => break (r, Some(err)),
                Err(err) if redraws >= MAX_REDRAWS => {
                    break (r, Some((err.0, format!("{} ({MAX_REDRAWS} re-draws all impossible)", err.1))));
                }
                Err(_) => {
                    redraws += 1;
                    // Later attempts draw from the run's stream only.
                    source.unit = None;
                }
            }
        };
        // The design's inputs, which only Saltelli and Morris positions name.
        let inputs = if matches!(s.sampling.design, Design::Saltelli | Design::Morris) {
            s.inputs()
        } else {
            Vec::new()
        };
        let saltelli = (s.sampling.design == Design::Saltelli).then(|| {
            let d = inputs.len();
            let (base, row) = (point / (d + 2), point % (d + 2));
            SaltelliPosition {
                base: base as u64,
                row: match row {
                    0 => SaltelliRow::A,
                    1 => SaltelliRow::B,
                    i => SaltelliRow::AB(inputs[i - 2].0),
                },
            }
        });
        // A re-drawn point has left the Morris grid: it has no position in
        // the design, and its trajectory's effects through it are dropped.
        let morris = (s.sampling.design == Design::Morris && redraws == 0).then(|| {
            let steps = inputs.len() + 1;
            let step = point % steps;
            MorrisPosition {
                trajectory: (point / steps) as u64,
                step: step as u64,
                input: if step == 0 { None } else { ScenarioFile::morris_move(&cell.units, &inputs, point) },
            }
        });
        let position = DesignPosition { cell: cell.index, point: point as u64, saltelli, morris };
        let dir = r.direction.unwrap_or(dir);
        RunSpec { refused, ..s.build(run_id, seed, dir, r, position, redraws) }
    }

    /// The model kind of run `run_id` (what runs must share to share SIMD
    /// lanes), without building the run: that of its cell.
    pub fn batch_kind(&self, run_id: u64) -> Option<engine::BatchKind> {
        let (cell, _) = self.locate(run_id)?;
        let (field, switches) = cell.file.model_of_cell();
        Some(engine::BatchKind::of(&field, &switches, cell.file.facet_count()))
    }
}

/// Cell `i` of `base`: the base scenario with the cell's keys set.
fn cell(base: &ScenarioFile, i: usize, text: &str, file: &str) -> Result<ScenarioFile, ScenarioError> {
    let mut table: toml::Table = toml::from_str(text).map_err(|e| from_toml_error(&e, text, file))?;
    table.remove("cells");
    let mut overrides = base.cells[i].clone();
    let label = overrides.remove("label");
    merge(&mut table, overrides);
    let mut cell: ScenarioFile =
        toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| ScenarioError {
            file: file.into(),
            line: None,
            key: format!("cells[{i}]"),
            message: e.message().trim().into(),
        })?;
    cell.cells.clear();
    if let Some(label) = label {
        cell.name = label.as_str().map(str::to_string).unwrap_or_else(|| label.to_string());
    }
    Ok(cell)
}

/// Sets every key of `overrides` in `base`, descending into tables.
fn merge(base: &mut toml::Table, overrides: toml::Table) {
    for (key, value) in overrides {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}
