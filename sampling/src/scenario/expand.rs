//! From a parsed scenario to runs: cells, designs, unit points, resolving a
//! run's values from its source, and building the run.

use engine::initial::{dodecahedron_directions, flat_spin, state_from_attitude};
use engine::integrator::Dop853Options;
use engine::{Body, DipoleField, ModelSwitches, Orbit, OrbitElements, RunConfig};
use nalgebra::{Matrix3, Vector3};
use rand_chacha::ChaCha20Rng;

use crate::directions::{fibonacci, isotropic_from_unit, uniform_rotation, unit_vector};
use crate::factor::{Factor, FactorValue, Value};
use crate::seeds::{DESIGN_STREAM, run_stream, stream, uniform01};
use crate::spec::{DesignPosition, RunSpec, SaltelliPosition, SaltelliRow};

use super::format::*;
use super::toml_errors::{from_toml_error, line_of_key, merge};

/// One cell of a scenario: its scenario and, for the stratified designs,
/// its unit points.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Cell {
    pub(super) scenario: Scenario,
    /// Its index in the scenario (file order).
    pub(super) index: u32,
    /// Runs before this cell.
    pub(super) offset: u64,
    /// Unit coordinates of each design point (latin-hypercube, sobol,
    /// saltelli rows), or empty.
    pub(super) units: Vec<Vec<f64>>,
    /// The initial directions crossed with every design point, built once.
    pub(super) directions: Vec<(f64, f64)>,
}

/// One run's values, resolved.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Resolved {
    pub(super) altitude_km: f64,
    pub(super) inclination_deg: f64,
    pub(super) raan_deg: f64,
    pub(super) u0_deg: f64,
    pub(super) inertia: [f64; 3],
    scale_s_m4: Option<f64>,
    diagonal_s_m4: Option<[f64; 3]>,
    pub(super) tensor_rotation: Option<Matrix3<f64>>,
    tensor_factor: Option<f64>,
    /// The moment vector, A m^2 (body axes), and its magnitude.
    pub(super) moment: Option<Vector3<f64>>,
    pub(super) moment_magnitude: Option<f64>,
    pub(super) omega_deg_s: Option<f64>,
    /// K's direction when drawn (isotropic).
    pub(super) direction: Option<(f64, f64)>,
    pub(super) label: Vec<String>,
    pub(super) factors: Vec<FactorValue>,
}

/// Where a run's uncertain values come from.
pub(super) struct Source<'a> {
    /// Factorial: the level index of each factor (by [`Factor::index`]).
    pub(super) levels: Option<Vec<usize>>,
    /// Stratified designs: the point's unit coordinates, consumed in order.
    pub(super) unit: Option<&'a [f64]>,
    pub(super) next_unit: usize,
    pub(super) rng: ChaCha20Rng,
}

impl Source<'_> {
    pub(super) fn uniform(&mut self) -> f64 {
        match self.unit {
            Some(u) if self.next_unit < u.len() => {
                self.next_unit += 1;
                u[self.next_unit - 1]
            }
            _ => uniform01(&mut self.rng),
        }
    }

    pub(super) fn number(&mut self, factor: Factor, x: &Number, r: &mut Resolved) -> f64 {
        let v = match x {
            Number::Fixed(v) => return *v,
            Number::Levels { levels } => {
                let i = match &self.levels {
                    Some(idx) => idx[factor.index()],
                    None => ((self.uniform() * levels.len() as f64) as usize).min(levels.len() - 1),
                };
                if self.levels.is_some() {
                    r.label.push(format!("{}={}", factor.short(), levels[i]));
                }
                levels[i]
            }
            _ => {
                let d = x.distribution().expect("a distribution");
                if self.unit.is_some() { d.quantile(self.uniform()) } else { d.draw(&mut self.rng) }
            }
        };
        r.factors.push(FactorValue { factor, value: Value::Number(v) });
        v
    }
}

impl BodyDirection {
    pub(super) fn label(&self) -> String {
        match self {
            BodyDirection::Axis(BodyAxis::X) => "x".into(),
            BodyDirection::Axis(BodyAxis::Y) => "y".into(),
            BodyDirection::Axis(BodyAxis::Z) => "z".into(),
            BodyDirection::Axis(BodyAxis::D) => "d".into(),
            BodyDirection::Isotropic => "isotropic".into(),
            BodyDirection::Vector(v) => format!("[{},{},{}]", v[0], v[1], v[2]),
        }
    }

    pub(super) fn is_isotropic(&self) -> bool {
        matches!(self, BodyDirection::Isotropic)
    }

    /// The unit vector (isotropic handled by the caller).
    pub(super) fn vector(&self) -> Vector3<f64> {
        match self {
            BodyDirection::Axis(BodyAxis::X) => Vector3::x(),
            BodyDirection::Axis(BodyAxis::Y) => Vector3::y(),
            BodyDirection::Axis(BodyAxis::Z) => Vector3::z(),
            BodyDirection::Axis(BodyAxis::D) | BodyDirection::Isotropic => {
                Vector3::new(1.0, 1.0, 1.0) / 3f64.sqrt()
            }
            BodyDirection::Vector(v) => Vector3::from(*v).normalize(),
        }
    }
}

pub(super) const MAX_REDRAWS: u32 = 1000;

/// The most runs one scenario expands to: ten million (a population of
/// 10,000 objects at 1,000 draws each). A scenario asking for more is
/// refused at its size key; a larger study is several scenarios with their
/// own seeds, merged by the reader.
pub const MAX_RUNS: u64 = 10_000_000;

/// The design points of a random design checked when a scenario is read
/// (every point of a factorial is).
const CHECKED_POINTS: u64 = 64;

impl Scenario {
    /// Parses a scenario's text; `file` names it in messages. Every cell,
    /// every combination of levels and every run of a random design is
    /// checked here, so a scenario that parses expands without error.
    pub fn parse(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let mut scenario: Scenario = toml::from_str(text).map_err(|e| from_toml_error(&e, text, file))?;
        scenario.check_precision(text, file)?;
        // A group named as the aggregate would be merged into it.
        let reserved =
            |v: Option<&toml::Value>| v.and_then(toml::Value::as_str) == Some(super::AGGREGATE_GROUP);
        if let Some(i) = scenario.cells.iter().position(|c| reserved(c.get("label"))) {
            let e = Self::err(text, file, "label", super::reserved_group_message());
            return Err(ScenarioError { message: format!("cells[{i}]: {}", e.message), ..e });
        }
        if scenario.name == super::AGGREGATE_GROUP {
            return Err(Self::err(text, file, "name", super::reserved_group_message()));
        }
        let cells = if scenario.population.is_some() {
            scenario.object_cells(text, file)?
        } else if scenario.cells.is_empty() {
            vec![scenario.clone()]
        } else {
            (0..scenario.cells.len()).map(|i| scenario.cell(i, text, file)).collect::<Result<_, _>>()?
        };
        let population = !scenario.objects.is_empty();
        // A cell's error: in a population, at the row's column when the row
        // gave the value (the loader names the table's file and line).
        let locate = |i: usize, e: ScenarioError, scenario: &Scenario| -> ScenarioError {
            if population {
                scenario.object_error(i, e, text, file)
            } else if scenario.cells.is_empty() {
                e
            } else {
                ScenarioError { message: format!("cells[{i}]: {}", e.message), ..e }
            }
        };
        let mut offset = 0u64;
        for (i, cell) in cells.iter().enumerate() {
            cell.check_static(text, file).map_err(|e| locate(i, e, &scenario))?;
            offset = offset.saturating_add(cell.points() as u64 * cell.direction_count());
            if offset > MAX_RUNS {
                let key = if population { "population.draws_per_object" } else { cell.size_key() };
                let message = format!(
                    "expands to more than {MAX_RUNS} runs, the most one scenario holds; split a larger \
                     study into scenarios with their own seeds"
                );
                return Err(Self::err(text, file, key, message));
            }
        }
        offset = 0;
        for (i, cell) in cells.into_iter().enumerate() {
            let units = cell.unit_points(scenario.seed, i as u64);
            let directions = cell.directions();
            let c = Cell { scenario: cell, index: i as u32, offset, units, directions };
            offset += c.run_count();
            scenario.expanded.push(c);
        }
        // Fixed values and levels are refused with their key, at every
        // design point of a factorial and at the first points of a random
        // design (a fixed value is the same at every point; a draw is
        // re-drawn). A run is otherwise built when asked for, so parsing
        // costs the same whatever the run count; a run whose draws are all
        // impossible is refused then, as a failed run with its reason.
        for (i, c) in scenario.expanded.iter().enumerate() {
            let dirs = c.directions.len() as u64;
            let points = c.run_count() / dirs;
            let checked = if c.scenario.sampling.design == Design::Factorial {
                points
            } else {
                points.min(CHECKED_POINTS)
            };
            for point in 0..checked {
                if let Some((key, message)) = scenario.try_run(c, point * dirs).refused {
                    let key = if population { key } else { c.scenario.written_key(&key) };
                    return Err(locate(i, Self::err(text, file, &key, message), &scenario));
                }
            }
        }
        Ok(scenario)
    }

    /// Cell `i`: the base scenario with the cell's keys set.
    pub(super) fn cell(&self, i: usize, text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let mut base: toml::Table = toml::from_str(text).map_err(|e| from_toml_error(&e, text, file))?;
        base.remove("cells");
        let mut overrides = self.cells[i].clone();
        let label = overrides.remove("label");
        merge(&mut base, overrides);
        let mut cell: Scenario =
            toml::Value::Table(base).try_into().map_err(|e: toml::de::Error| ScenarioError {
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

    /// The scenario's value of a numeric factor (None for a direction, or
    /// a number the scenario does not give).
    pub(super) fn number(&self, factor: Factor) -> Option<&Number> {
        let b = &self.body;
        let t = &b.magnetic_tensor;
        match factor {
            Factor::Altitude => Some(&self.orbit.altitude_km),
            Factor::Inclination => Some(&self.orbit.inclination_deg),
            Factor::Raan => Some(&self.orbit.raan_deg),
            Factor::ArgumentOfLatitude => Some(&self.orbit.u0_deg),
            Factor::Inertia(i) => b.inertia_kg_m2.get(i as usize),
            Factor::TensorScale => t.scale_s_m4.as_ref(),
            Factor::TensorDiagonal(i) => t.diagonal_s_m4.as_ref().and_then(|d| d.get(i as usize)),
            Factor::MomentMagnitude => b.residual_moment.as_ref().map(|m| &m.magnitude_a_m2),
            Factor::SpinRate => self.initial.omega_deg_s.as_ref(),
            Factor::TensorFactor => t.scale_factor.as_ref(),
            Factor::MomentDirection | Factor::InitialDirection => None,
        }
    }

    /// The numeric factors with the scenario's value of each.
    pub(super) fn numbers(&self) -> impl Iterator<Item = (Factor, Option<&Number>)> {
        Factor::NUMBERS.into_iter().map(|f| (f, self.number(f)))
    }

    pub(super) fn moment_direction_levels(&self) -> usize {
        match self.body.residual_moment.as_ref().map(|m| &m.direction) {
            Some(Choice::Levels { levels }) => levels.len(),
            _ => 1,
        }
    }

    /// The number of level combinations (factorial).
    pub(super) fn combinations(&self) -> usize {
        // Saturating: an absurd product is refused by the run cap, not wrapped.
        self.numbers()
            .map(|(_, n)| n.map_or(1, Number::levels))
            .chain([self.moment_direction_levels()])
            .fold(1usize, usize::saturating_mul)
    }

    /// Dimension of the unit points: one per uncertain number, one for a
    /// direction with levels, two per isotropic direction (the coordinates
    /// of all [`Scenario::inputs`]).
    pub(super) fn dimension(&self) -> usize {
        self.inputs().last().map_or(0, |(_, coordinates)| coordinates.end)
    }

    /// The uncertain inputs, in unit-coordinate order: each uncertain
    /// number, the moment's direction and K's direction, with the unit
    /// coordinates each takes. An isotropic direction is one input of two
    /// coordinates (in a Saltelli design its A_B row takes both from B),
    /// since what a sensitivity study asks is how much the direction
    /// matters, not its polar angle and its azimuth separately, which mean
    /// nothing apart.
    pub(super) fn inputs(&self) -> Vec<(Factor, std::ops::Range<usize>)> {
        let mut inputs: Vec<(Factor, std::ops::Range<usize>)> = Vec::new();
        let mut next = 0;
        let mut push = |factor: Factor, width: usize| {
            inputs.push((factor, next..next + width));
            next += width;
        };
        for (factor, n) in self.numbers() {
            if n.is_some_and(|n| !n.is_fixed()) {
                push(factor, 1);
            }
        }
        match self.body.residual_moment.as_ref().map(|m| &m.direction) {
            Some(Choice::Levels { .. }) => push(Factor::MomentDirection, 1),
            Some(Choice::Fixed(d)) if d.is_isotropic() => push(Factor::MomentDirection, 2),
            _ => {}
        }
        if self.drawn_initial() {
            push(Factor::InitialDirection, 2);
        }
        inputs
    }

    /// Whether K's initial direction is drawn per run (isotropic, or in a
    /// cone): a factor of two uniforms.
    pub(super) fn drawn_initial(&self) -> bool {
        matches!(&self.initial.direction, Some(InitialDirection::Isotropic | InitialDirection::Cone { .. }))
    }

    /// How many initial directions [`Scenario::directions`] gives, without
    /// building them.
    pub(super) fn direction_count(&self) -> u64 {
        match &self.initial.direction {
            Some(InitialDirection::Fibonacci { fibonacci: n }) => *n as u64,
            Some(InitialDirection::Dodecahedron) => dodecahedron_directions().len() as u64,
            _ => 1,
        }
    }

    /// The key that sets the size of this cell's design: the run count of
    /// a random design, the initial directions of a factorial (or its
    /// levels, where the directions are few).
    pub(super) fn size_key(&self) -> &'static str {
        match self.sampling.design {
            Design::Factorial if self.direction_count() > self.combinations() as u64 => "initial.direction",
            Design::Factorial => "sampling.design",
            _ => "sampling.runs",
        }
    }

    /// The initial directions crossed with every design point.
    pub(super) fn directions(&self) -> Vec<(f64, f64)> {
        match &self.initial.direction {
            Some(InitialDirection::Angles { rho_deg, sigma_deg }) => vec![(*rho_deg, *sigma_deg)],
            Some(InitialDirection::Fibonacci { fibonacci: n }) => fibonacci(*n),
            Some(InitialDirection::Vector { vector: v }) => {
                let v = Vector3::from(*v).normalize();
                let sigma = crate::directions::wrap_degrees(v.y.atan2(v.x).to_degrees());
                vec![(v.z.clamp(-1.0, 1.0).acos().to_degrees(), sigma)]
            }
            Some(InitialDirection::Dodecahedron) => dodecahedron_directions().to_vec(),
            // isotropic: drawn per run; a known state: no direction.
            _ => vec![(f64::NAN, f64::NAN)],
        }
    }

    /// Design points of this cell.
    pub(super) fn points(&self) -> usize {
        match self.sampling.design {
            Design::Factorial => self.combinations(),
            Design::Saltelli => {
                (self.sampling.runs.unwrap_or(0) as usize).saturating_mul(self.inputs().len() + 2)
            }
            _ => self.sampling.runs.unwrap_or(0) as usize,
        }
    }

    /// The unit coordinates of every design point of a stratified design.
    pub(super) fn unit_points(&self, seed: u64, cell: u64) -> Vec<Vec<f64>> {
        let d = self.dimension();
        let n = self.sampling.runs.unwrap_or(0) as usize;
        // Scrambles differ by cell; the design stream is disjoint from runs.
        let scramble = sobol_scramble(seed, cell);
        match self.sampling.design {
            Design::LatinHypercube => {
                let mut rng = stream(seed, DESIGN_STREAM - cell);
                let mut cols: Vec<Vec<f64>> = Vec::with_capacity(d);
                for _ in 0..d {
                    // A uniform permutation (Fisher-Yates), then a uniform
                    // position inside each stratum.
                    let mut perm: Vec<usize> = (0..n).collect();
                    for i in (1..n).rev() {
                        let j = ((uniform01(&mut rng) * (i + 1) as f64) as usize).min(i);
                        perm.swap(i, j);
                    }
                    cols.push(perm.iter().map(|&p| (p as f64 + uniform01(&mut rng)) / n as f64).collect());
                }
                (0..n).map(|k| cols.iter().map(|c| c[k]).collect()).collect()
            }
            Design::Sobol => (0..n).map(|k| sobol_point(k, 0, d, scramble)).collect(),
            Design::Saltelli => {
                let inputs = self.inputs();
                let mut rows = Vec::with_capacity(n * (inputs.len() + 2));
                for k in 0..n {
                    let a = sobol_point(k, 0, d, scramble);
                    let b = sobol_point(k, d, d, scramble);
                    rows.push(a.clone());
                    rows.push(b.clone());
                    for (_, coords) in &inputs {
                        let mut ab = a.clone();
                        ab[coords.clone()].copy_from_slice(&b[coords.clone()]);
                        rows.push(ab);
                    }
                }
                rows
            }
            _ => Vec::new(),
        }
    }

    /// Resolves design point `point` of this cell from `source`.
    pub(super) fn resolve(&self, source: &mut Source) -> Resolved {
        let mut r = Resolved {
            altitude_km: 0.0,
            inclination_deg: 0.0,
            raan_deg: 0.0,
            u0_deg: 0.0,
            inertia: [0.0; 3],
            scale_s_m4: None,
            diagonal_s_m4: None,
            tensor_rotation: None,
            tensor_factor: None,
            moment: None,
            moment_magnitude: None,
            omega_deg_s: None,
            direction: None,
            label: Vec::new(),
            factors: Vec::new(),
        };
        let mut v = [f64::NAN; Factor::NUMBERS.len()];
        for (factor, n) in self.numbers() {
            if let Some(n) = n {
                v[factor.index()] = source.number(factor, n, &mut r);
            }
        }
        let value = |f: Factor| v[f.index()];
        r.altitude_km = value(Factor::Altitude);
        r.inclination_deg = value(Factor::Inclination);
        r.raan_deg = value(Factor::Raan);
        r.u0_deg = value(Factor::ArgumentOfLatitude);
        r.inertia = [0, 1, 2].map(|i| value(Factor::Inertia(i)));
        r.scale_s_m4 = self.number(Factor::TensorScale).map(|_| value(Factor::TensorScale));
        r.diagonal_s_m4 = self
            .number(Factor::TensorDiagonal(0))
            .map(|_| [0, 1, 2].map(|i| value(Factor::TensorDiagonal(i))));
        if let Some(m) = &self.body.residual_moment {
            let dir = match &m.direction {
                Choice::Fixed(d) if d.is_isotropic() => {
                    let (u1, u2) = (source.uniform(), source.uniform());
                    let (rho, sigma) = isotropic_from_unit(u1, u2);
                    let dir = unit_vector(rho, sigma);
                    r.factors.push(FactorValue {
                        factor: Factor::MomentDirection,
                        value: Value::Direction(dir.into()),
                    });
                    dir
                }
                Choice::Fixed(d) => d.vector(),
                Choice::Levels { levels } => {
                    let i = match &source.levels {
                        Some(idx) => idx[Factor::MomentDirection.index()],
                        None => ((source.uniform() * levels.len() as f64) as usize).min(levels.len() - 1),
                    };
                    if source.levels.is_some() {
                        r.label.push(format!("direction={}", levels[i].label()));
                    }
                    let dir = levels[i].vector();
                    r.factors.push(FactorValue {
                        factor: Factor::MomentDirection,
                        value: Value::Direction(dir.into()),
                    });
                    dir
                }
            };
            r.moment = Some(dir * value(Factor::MomentMagnitude));
            r.moment_magnitude = Some(value(Factor::MomentMagnitude));
        }
        r.omega_deg_s = self.number(Factor::SpinRate).map(|_| value(Factor::SpinRate));
        r.tensor_factor = self.number(Factor::TensorFactor).map(|_| value(Factor::TensorFactor));
        if self.drawn_initial() {
            let (u1, u2) = (source.uniform(), source.uniform());
            let (rho, sigma) = match &self.initial.direction {
                Some(InitialDirection::Cone { vector, half_angle_deg }) => {
                    crate::directions::cone_from_unit(*vector, *half_angle_deg, u1, u2)
                }
                _ => isotropic_from_unit(u1, u2),
            };
            r.factors.push(FactorValue {
                factor: Factor::InitialDirection,
                value: Value::Direction(unit_vector(rho, sigma).into()),
            });
            r.direction = Some((rho, sigma));
        }
        if self.body.magnetic_tensor.orientation == TensorOrientation::Random {
            r.tensor_rotation = Some(uniform_rotation(&mut source.rng));
        }
        r
    }

    /// The body in SI, body axes.
    pub(super) fn body(&self, r: &Resolved) -> Body {
        let t = &self.body.magnetic_tensor;
        let magnetic_tensor = match t.kind {
            TensorKind::Spherical => Matrix3::identity() * r.scale_s_m4.unwrap_or(0.0),
            TensorKind::Diagonal => {
                let d = Matrix3::from_diagonal(&Vector3::from(r.diagonal_s_m4.unwrap_or_default()));
                match r.tensor_rotation {
                    // Symmetrised so that rounding cannot make it asymmetric.
                    Some(rot) => {
                        let f = rot * d * rot.transpose();
                        (f + f.transpose()) * 0.5
                    }
                    None => d,
                }
            }
            TensorKind::Full => {
                let f = t.full_s_m4.unwrap_or_default();
                Matrix3::from_fn(|i, j| f[i][j])
            }
        };
        Body {
            inertia: Vector3::from(r.inertia),
            magnetic_tensor: magnetic_tensor * r.tensor_factor.unwrap_or(1.0),
            residual_moment: r.moment.unwrap_or_else(Vector3::zeros),
        }
    }

    /// The inputs of a Saltelli design (of its first cell), in the order of
    /// [`SaltelliRow::AB`]: the dotted key of each uncertain number, and
    /// `body.residual_moment.direction` and `initial.direction` for
    /// directions (an isotropic direction is one input of two coordinates).
    pub fn saltelli_inputs(&self) -> Vec<SaltelliInput> {
        self.expanded.first().map_or_else(Vec::new, |c| {
            c.scenario
                .inputs()
                .into_iter()
                .map(|(factor, coordinates)| SaltelliInput { factor, coordinates })
                .collect()
        })
    }

    /// How many runs the scenario expands to.
    pub fn run_count(&self) -> u64 {
        self.expanded.iter().map(Cell::run_count).sum()
    }

    /// The number of groups: cells times combinations of levels in
    /// factorial designs, cells otherwise.
    pub fn group_count(&self) -> usize {
        self.expanded
            .iter()
            .map(
                |c| {
                    if c.scenario.sampling.design == Design::Factorial {
                        c.scenario.combinations()
                    } else {
                        1
                    }
                },
            )
            .sum()
    }

    /// Run `run_id` alone (equal to row `run_id` of [`Scenario::runs`]).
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
            let after = self.expanded.partition_point(|c| c.offset <= run_id);
            let cell = &self.expanded[after.checked_sub(1)?];
            (run_id < cell.offset + cell.run_count()).then(|| (cell, run_id - cell.offset))
        } else {
            let m = self.expanded.len() as u64;
            let (cell, k) = (&self.expanded[(run_id % m) as usize], run_id / m);
            (k < cell.run_count()).then_some((cell, k))
        }
    }

    /// The run index of run `k` of `cell` (see [`Scenario::locate`]).
    fn run_id_of(&self, cell: &Cell, k: u64) -> u64 {
        if self.objects.is_empty() {
            cell.offset + k
        } else {
            k * self.expanded.len() as u64 + cell.index as u64
        }
    }

    /// Every run, in run-index order.
    pub fn runs(&self) -> Vec<RunSpec> {
        (0..self.run_count()).filter_map(|k| self.run(k)).collect()
    }

    /// Run `k` (within the cell) of `cell`; where its values are
    /// impossible, with the key and reason in `refused`.
    pub(super) fn try_run(&self, cell: &Cell, k: u64) -> RunSpec {
        let s = &cell.scenario;
        let dirs = &cell.directions;
        let (point, dir) = ((k as usize) / dirs.len(), dirs[(k as usize) % dirs.len()]);
        let run_id = self.run_id_of(cell, k);
        let (seed, rng) = run_stream(self.seed, run_id);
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
        let saltelli = (s.sampling.design == Design::Saltelli).then(|| {
            let inputs = s.inputs();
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
        let position = DesignPosition { cell: cell.index, point: point as u64, saltelli };
        let dir = r.direction.unwrap_or(dir);
        RunSpec { refused, ..s.build(run_id, seed, dir, r, position, redraws) }
    }

    /// Whether any value behind the validation key `key` (a table entry
    /// such as `body.inertia_kg_m2` or `body.magnetic_tensor`) is drawn.
    pub(super) fn key_is_random(&self, key: &str) -> bool {
        if key == "body.magnetic_tensor" && self.body.magnetic_tensor.orientation == TensorOrientation::Random
        {
            return true;
        }
        let under = |f: &Factor| {
            let entry = f.entry();
            entry == key || entry.strip_prefix(key).is_some_and(|rest| rest.starts_with('.'))
        };
        Factor::ALL.iter().filter(|f| under(f)).any(|f| self.is_random(*f))
    }

    /// Whether `factor` is drawn (a distribution, or levels of a random
    /// design, or an isotropic direction).
    pub(super) fn is_random(&self, factor: Factor) -> bool {
        let random_design = self.sampling.design != Design::Factorial;
        match factor {
            Factor::MomentDirection => match self.body.residual_moment.as_ref().map(|m| &m.direction) {
                Some(Choice::Fixed(d)) => d.is_isotropic(),
                Some(Choice::Levels { .. }) => random_design,
                None => false,
            },
            Factor::InitialDirection => self.drawn_initial(),
            number => self
                .number(number)
                .is_some_and(|n| n.distribution().is_some() || (random_design && !n.is_fixed())),
        }
    }

    /// The level index of every factor (by [`Factor::index`]) for
    /// combination `c` (first slowest).
    pub(super) fn level_indices(&self, c: usize) -> Vec<usize> {
        let mut counts: Vec<usize> = self.numbers().map(|(_, n)| n.map_or(1, Number::levels)).collect();
        counts.push(self.moment_direction_levels());
        let mut idx = vec![0; counts.len()];
        let mut rest = c;
        for f in (0..counts.len()).rev() {
            idx[f] = rest % counts[f];
            rest /= counts[f];
        }
        idx
    }

    pub(super) fn build(
        &self,
        run_id: u64,
        seed: u64,
        (rho, sigma): (f64, f64),
        r: Resolved,
        position: DesignPosition,
        redraws: u32,
    ) -> RunSpec {
        let elements = OrbitElements {
            altitude_km: r.altitude_km,
            inclination_deg: r.inclination_deg,
            raan0_deg: r.raan_deg,
            u0_deg: r.u0_deg,
        };
        let (field, switches) = self.model_of_cell();
        let body = self.body(&r);
        let i = &self.initial;
        let (initial_state, omega_initial_deg_s, rho0_deg, sigma0_deg) =
            match (i.omega_body_deg_s, i.attitude_quaternion) {
                (Some(w), Some(q)) => {
                    let omega = Vector3::from(w).map(f64::to_radians);
                    let y = state_from_attitude(&q, &omega);
                    // Impossible values (a refused run) have no direction.
                    let (rho, sigma) =
                        engine::Params::new(&elements, body.clone(), field.clone(), switches.clone()).map_or(
                            (f64::NAN, f64::NAN),
                            |params| {
                                let obs = engine::observables::observe(&params, 0.0, &y);
                                (obs.rho_deg, obs.sigma_deg)
                            },
                        );
                    (y, Vector3::from(w).norm(), rho, sigma)
                }
                _ => {
                    let w = r.omega_deg_s.unwrap_or(0.0);
                    (flat_spin(&Orbit::new(&elements), rho, sigma, w), w, rho, sigma)
                }
            };
        let defaults = Dop853Options::default();
        let config = RunConfig {
            horizon_days: self.horizon_years * engine::constants::DAYS_PER_YEAR,
            sample_interval_days: Some(self.sample_interval_days),
            integrator: Dop853Options {
                rtol: self.integrator.rtol.unwrap_or(defaults.rtol),
                atol: self.integrator.atol.unwrap_or(defaults.atol),
                ..defaults
            },
            max_steps: self.integrator.max_steps.unwrap_or(RunConfig::default().max_steps),
            keep_samples: true,
        };
        let group = if r.label.is_empty() {
            self.name.clone()
        } else {
            format!("{} {}", self.name, r.label.join(" "))
        };
        RunSpec {
            run_id,
            seed,
            group,
            position,
            elements,
            body,
            field,
            switches,
            initial_state,
            omega_initial_deg_s,
            rho0_deg,
            sigma0_deg,
            config,
            factors: r.factors,
            redraws,
            refused: None,
            write_trajectory: match &self.output.trajectories {
                TrajectorySelection::None => false,
                TrajectorySelection::All => true,
                TrajectorySelection::Runs(ids) => ids.contains(&run_id),
            },
        }
    }

    /// This cell's field and switches: the same in every run of it (they
    /// are the scenario's model, not sampled).
    fn model_of_cell(&self) -> (DipoleField, ModelSwitches) {
        let m = &self.model;
        let igrf = (m.field == super::format::FieldKind::Igrf).then(|| engine::field::IgrfChoice {
            epoch: self.orbit.epoch.clone().unwrap_or_default(),
            degree: m.igrf_degree,
        });
        let field = DipoleField {
            kind: m.dipole,
            sign: m.dipole_sign,
            tilt_longitude_deg: m.dipole_longitude_deg,
            igrf,
        };
        let switches = ModelSwitches {
            gravity_gradient: m.gravity_gradient,
            residual_moment: m.residual_moment,
            eddy_currents: m.eddy_currents,
            eddy_orbital_terms: m.eddy_orbital_terms,
        };
        (field, switches)
    }

    /// The model kind of run `run_id` (what runs must share to share SIMD
    /// lanes), without building the run: that of its cell.
    pub fn batch_kind(&self, run_id: u64) -> Option<engine::BatchKind> {
        let (cell, _) = self.locate(run_id)?;
        let (field, switches) = cell.scenario.model_of_cell();
        Some(engine::BatchKind::of(&field, &switches))
    }

    pub(super) fn err(text: &str, file: &str, key: &str, message: impl Into<String>) -> ScenarioError {
        let base = key.split('[').next().unwrap_or(key);
        ScenarioError {
            file: file.into(),
            line: line_of_key(text, base),
            key: base.into(),
            message: message.into(),
        }
    }
}

impl Cell {
    pub(super) fn run_count(&self) -> u64 {
        self.scenario.points() as u64 * self.directions.len() as u64
    }
}

/// The 32-bit scramble seed of cell `cell`'s Sobol' points from all 64 bits
/// of the scenario seed: the low word and the cell as before 0.7.0, with
/// the high word mixed in (splitmix64's finaliser, which keeps 0 at 0, so
/// every seed below 2^32 keeps its design).
pub(super) fn sobol_scramble(seed: u64, cell: u64) -> u32 {
    let mut z = seed >> 32;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (seed ^ cell.wrapping_mul(0x9e37_79b9_7f4a_7c15)) as u32 ^ (z ^ (z >> 32)) as u32
}

/// Point `k` of the Owen-scrambled Sobol' sequence in dimensions
/// `first..first + d` (sobol_burley: Burley's hash-based Owen scrambling,
/// 24-bit coordinates), centred in their 2^-24 cells.
fn sobol_point(k: usize, first: usize, d: usize, scramble: u32) -> Vec<f64> {
    (first..first + d)
        .map(|j| sobol_burley::sample(k as u32, j as u32, scramble) as f64 + 0.5 / (1u64 << 24) as f64)
        .collect()
}
