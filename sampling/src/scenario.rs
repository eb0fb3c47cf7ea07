//! The scenario file: its serde structure, its validation, and its
//! expansion into runs.
//!
//! Every error names the file, the line and the key (`file:line: key: what`).
//! Unknown keys are errors (a misspelt key silently ignored would change a
//! published result).
//!
//! ## How a scenario becomes runs
//!
//! A scenario has one or more cells (`[[cells]]`, or the base alone). In
//! each cell, every number is fixed, a factorial dimension (`levels`) or a
//! distribution. The design decides how they become runs:
//! - `factorial`: every combination of levels (the first factor slowest, in
//!   the order of [`FACTOR_KEYS`]); distributions are drawn per run;
//! - `monte-carlo`: `runs` points, every uncertain number drawn from the
//!   run's own stream (levels uniformly among them);
//! - `latin-hypercube`: `runs` points, each uncertain number's unit
//!   coordinate stratified into `runs` equal strata (one point per stratum),
//!   mapped through the distribution's quantile function;
//! - `sobol`: `runs` Owen-scrambled Sobol' points, mapped likewise;
//! - `saltelli`: the cross-design of Sobol' sensitivity, `runs` base points
//!   each giving the rows A, B and A_B^i (i = 1..d) of Saltelli (2010).
//!
//! Each design point is crossed with the initial-direction set (the 20
//! dodecahedron vertices, a Fibonacci lattice, or one fixed direction);
//! `isotropic` directions are uncertain inputs instead (two unit coordinates).
//!
//! ## Invalid draws
//!
//! Fixed values and levels are checked at parse time: an impossible body is
//! refused with its key. A random draw that gives an impossible body (an
//! inertia breaking the triangle inequality, say) is re-drawn from the run's
//! own stream, so the expansion stays a pure function of (scenario, run):
//! up to 1000 times; a scenario whose draws fail that often is refused at
//! parse time. For the Latin hypercube and Sobol' designs, the re-drawn
//! run leaves its stratum, which `RunSpec::redraws` records.

use engine::initial::{dodecahedron_directions, flat_spin, state_from_attitude};
use engine::integrator::Dop853Options;
use engine::{Body, DipoleField, DipoleKind, ModelSwitches, OrbitElements, Params, RunConfig, StateVector};
use nalgebra::{Matrix3, Vector3};
use rand_chacha::ChaCha20Rng;
use serde::Deserialize;
use thiserror::Error;

use crate::directions::{fibonacci, isotropic_from_unit, uniform_rotation};
use crate::distribution::{Distribution, LognormalSpec, NormalSpec, TruncatedNormalSpec};
use crate::seeds::{DESIGN_STREAM, run_stream, stream, uniform01};

/// A scenario that cannot be used, with where and why.
#[derive(Debug, Error, PartialEq)]
#[error("{file}{}: {key}{}{message}", line.map(|l| format!(":{l}")).unwrap_or_default(), if key.is_empty() { "" } else { ": " })]
pub struct ScenarioError {
    /// The file (or `embedded:NAME`).
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// The dotted key, e.g. `body.inertia_kg_m2`; empty for a syntax error.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

/// A number of the scenario: fixed, a factorial dimension, or a distribution.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Number {
    /// One value for every run.
    Fixed(f64),
    /// A factorial dimension: every level is crossed with every other.
    Levels {
        /// The levels, in the order the runs take them.
        levels: Vec<f64>,
    },
    /// Uniform on [a, b].
    Uniform {
        /// [a, b].
        uniform: [f64; 2],
    },
    /// Normal.
    Normal {
        /// { mean, sd }.
        normal: NormalSpec,
    },
    /// Normal truncated to [min, max].
    TruncatedNormal {
        /// { mean, sd, min, max }.
        truncated_normal: TruncatedNormalSpec,
    },
    /// Lognormal.
    Lognormal {
        /// { median, sigma }.
        lognormal: LognormalSpec,
    },
    /// Log-uniform on [a, b].
    LogUniform {
        /// [a, b].
        log_uniform: [f64; 2],
    },
    /// One of the values, equally likely.
    Choice {
        /// The values.
        choice: Vec<f64>,
    },
}

impl Number {
    /// The distribution, for the random kinds.
    pub fn distribution(&self) -> Option<Distribution> {
        Some(match self {
            Number::Fixed(_) | Number::Levels { .. } => return None,
            Number::Uniform { uniform } => Distribution::Uniform(uniform[0], uniform[1]),
            Number::Normal { normal } => Distribution::Normal(normal.clone()),
            Number::TruncatedNormal { truncated_normal } => {
                Distribution::TruncatedNormal(truncated_normal.clone())
            }
            Number::Lognormal { lognormal } => Distribution::Lognormal(lognormal.clone()),
            Number::LogUniform { log_uniform } => Distribution::LogUniform(log_uniform[0], log_uniform[1]),
            Number::Choice { choice } => Distribution::Choice(choice.clone()),
        })
    }

    fn levels(&self) -> usize {
        match self {
            Number::Levels { levels } => levels.len(),
            _ => 1,
        }
    }

    fn is_fixed(&self) -> bool {
        matches!(self, Number::Fixed(_))
    }
}

/// A non-numeric choice of the scenario (a direction): fixed, or a
/// factorial dimension.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Choice<T> {
    /// One value for every run.
    Fixed(T),
    /// A factorial dimension.
    Levels {
        /// The levels, in the order the runs take them.
        levels: Vec<T>,
    },
}

/// The scenario as written (DESIGN.md's format).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name; also the group label of its runs.
    pub name: String,
    /// One line saying what it is.
    #[serde(default)]
    pub description: String,
    /// The scenario seed.
    #[serde(default)]
    pub seed: u64,
    /// Simulated span, years (of 365.25 days).
    pub horizon_years: f64,
    /// Trajectory resolution, days. Default: 1.
    #[serde(default = "one")]
    pub sample_interval_days: f64,
    /// The design. Default: factorial.
    #[serde(default)]
    pub sampling: Sampling,
    /// The orbit.
    pub orbit: OrbitSection,
    /// The body.
    pub body: BodySection,
    /// The initial state.
    pub initial: InitialSection,
    /// Model switches. Default: the full model.
    #[serde(default)]
    pub model: ModelSection,
    /// Integrator tolerances. Default: engine's defaults.
    #[serde(default)]
    pub integrator: IntegratorSection,
    /// Output options. Default: no trajectories.
    #[serde(default)]
    pub output: OutputSection,
    /// `[[cells]]`: explicit parameter sets, each a label and dotted keys
    /// that override the base scenario (e.g. MODEL.md's three prograde
    /// cells). Default: one cell, the base itself.
    #[serde(default)]
    pub cells: Vec<toml::Table>,
    /// The cells resolved against the base (filled by [`Scenario::parse`]).
    #[serde(skip)]
    expanded: Vec<Cell>,
}

fn one() -> f64 {
    1.0
}

fn zero() -> Number {
    Number::Fixed(0.0)
}

/// The designs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Design {
    /// Every combination of levels. The default.
    #[default]
    Factorial,
    /// Independent draws.
    MonteCarlo,
    /// Latin hypercube.
    LatinHypercube,
    /// Owen-scrambled Sobol' points.
    Sobol,
    /// Saltelli's cross-design (A, B, A_B^i).
    Saltelli,
}

/// `[sampling]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    /// The design. Default: factorial.
    #[serde(default)]
    pub design: Design,
    /// Points of a random design (for saltelli: base points).
    #[serde(default)]
    pub runs: Option<u64>,
}

/// `[orbit]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitSection {
    /// Altitude, km.
    pub altitude_km: Number,
    /// Inclination, deg.
    pub inclination_deg: Number,
    /// Node longitude at t = 0, deg. Default: 0.
    #[serde(default = "zero")]
    pub raan_deg: Number,
    /// Argument of latitude at t = 0, deg. Default: 0.
    #[serde(default = "zero")]
    pub u0_deg: Number,
}

/// `[body]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySection {
    /// Principal moments about body x, y, z, kg m^2.
    pub inertia_kg_m2: [Number; 3],
    /// `[body.magnetic_tensor]`.
    pub magnetic_tensor: TensorSection,
    /// `[body.residual_moment]`. Default: none.
    #[serde(default)]
    pub residual_moment: Option<MomentSection>,
}

/// `[body.magnetic_tensor]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TensorSection {
    /// `spherical`, `diagonal` or `full`.
    pub kind: String,
    /// spherical: F = scale I, S m^4.
    pub scale_s_m4: Option<Number>,
    /// diagonal: the diagonal, S m^4, in the tensor's own axes.
    pub diagonal_s_m4: Option<[Number; 3]>,
    /// full: the symmetric matrix, S m^4.
    pub full_s_m4: Option<[[f64; 3]; 3]>,
    /// diagonal: `body` (its axes are the body axes, the default) or
    /// `random` (axes uniform on SO(3), drawn per run).
    pub orientation: Option<String>,
}

/// A direction in body axes: a name or a vector.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum BodyDirection {
    /// `x`, `y`, `z`, `d` = (x + y + z)/sqrt 3, or `isotropic` (uniform).
    Named(String),
    /// A vector (normalised).
    Vector([f64; 3]),
}

/// `[body.residual_moment]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MomentSection {
    /// |m|, A m^2.
    pub magnitude_a_m2: Number,
    /// Its direction in body axes.
    pub direction: Choice<BodyDirection>,
}

/// The initial direction of K.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum InitialDirection {
    /// `dodecahedron` (20 directions per design point) or `isotropic`.
    Named(String),
    /// A fixed direction as a vector in the (N, P, h) basis (normalised).
    Vector {
        /// [N, P, h] components.
        vector: [f64; 3],
    },
    /// A Fibonacci lattice of N directions per design point.
    Fibonacci {
        /// N.
        fibonacci: usize,
    },
    /// A fixed direction.
    Angles {
        /// rho, deg.
        rho_deg: f64,
        /// sigma, deg.
        sigma_deg: f64,
    },
}

/// `[initial]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    /// Flat-spin rate about body z, deg/s.
    pub omega_deg_s: Option<Number>,
    /// Direction of K.
    pub direction: Option<InitialDirection>,
    /// A known body rate instead of a flat spin, deg/s (with `attitude_quaternion`).
    pub omega_body_deg_s: Option<[f64; 3]>,
    /// A known attitude, body -> inertial, [w, x, y, z].
    pub attitude_quaternion: Option<[f64; 4]>,
}
/// `[model]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// Default: true.
    #[serde(default = "yes")]
    pub gravity_gradient: bool,
    /// Default: true.
    #[serde(default = "yes")]
    pub residual_moment: bool,
    /// Default: true.
    #[serde(default = "yes")]
    pub eddy_currents: bool,
    /// Default: true.
    #[serde(default = "yes")]
    pub eddy_orbital_terms: bool,
    /// `aligned` or `tilted`. Default: aligned.
    #[serde(default)]
    pub dipole: DipoleKind,
    /// -1 (south, default) or +1.
    #[serde(default = "minus_one")]
    pub dipole_sign: f64,
    /// Tilted dipole: longitude of its axis at t = 0, deg. Default: 0.
    #[serde(default)]
    pub dipole_longitude_deg: f64,
}

fn yes() -> bool {
    true
}
fn minus_one() -> f64 {
    -1.0
}

impl Default for ModelSection {
    fn default() -> Self {
        Self {
            gravity_gradient: true,
            residual_moment: true,
            eddy_currents: true,
            eddy_orbital_terms: true,
            dipole: DipoleKind::Aligned,
            dipole_sign: -1.0,
            dipole_longitude_deg: 0.0,
        }
    }
}

/// Which runs of a campaign write their full trajectory.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum TrajectorySelection {
    /// `"none"` (the default) or `"all"`.
    Named(String),
    /// These run ids.
    Runs(Vec<u64>),
}

/// `[output]`: what a campaign writes besides runs.arrow.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Runs whose trajectory (samples every `sample_interval_days`) goes to
    /// `DIR/trajectories/run-NNNNNN.arrow`. Default: none.
    #[serde(default = "no_trajectories")]
    pub trajectories: TrajectorySelection,
}

fn no_trajectories() -> TrajectorySelection {
    TrajectorySelection::Named("none".into())
}

impl Default for OutputSection {
    fn default() -> Self {
        Self { trajectories: no_trajectories() }
    }
}

/// `[integrator]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSection {
    /// Relative tolerance. Default: the engine's.
    pub rtol: Option<f64>,
    /// Absolute tolerance. Default: the engine's.
    pub atol: Option<f64>,
    /// Give a run up (recorded as failed) after this many steps. Default: 10^9.
    pub max_steps: Option<u64>,
}

/// Which row of Saltelli's cross-design a run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SaltelliRow {
    /// Matrix A.
    A,
    /// Matrix B.
    B,
    /// A with column `i` taken from B (0-based factor index).
    AB(usize),
}

/// One fully specified run: everything the engine needs, and the values of
/// the uncertain factors it got.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Index in the design, 0-based.
    pub run_id: u64,
    /// The run's own seed: the first word of its stream (see [`crate::seeds`]).
    pub seed: u64,
    /// Group label: the cell and its combination of levels.
    pub group: String,
    /// The model's parameters, validated.
    pub params: Params,
    /// The orbit as given (km, deg).
    pub elements: OrbitElements,
    /// The initial state.
    pub initial_state: StateVector,
    /// Initial spin rate, deg/s.
    pub omega_initial_deg_s: f64,
    /// Initial direction of K, deg.
    pub rho0_deg: f64,
    /// Initial direction of K, deg.
    pub sigma0_deg: f64,
    /// How to integrate.
    pub config: RunConfig,
    /// `(factor, value)` of every uncertain input of the run, in factor order
    /// (categorical choices as their level index).
    pub factors: Vec<(String, f64)>,
    /// Saltelli designs: the base point and the row.
    pub saltelli: Option<(usize, SaltelliRow)>,
    /// How many times an impossible draw was re-drawn.
    pub redraws: u32,
    /// Whether a campaign writes this run's trajectory (`[output]`).
    pub write_trajectory: bool,
}

/// The numeric factors, in this fixed order (the order of factorial
/// crossing, first slowest, and of the unit coordinates of the random
/// designs), followed by the residual moment's direction.
pub const FACTOR_KEYS: [&str; 15] = [
    "orbit.altitude_km",
    "orbit.inclination_deg",
    "orbit.raan_deg",
    "orbit.u0_deg",
    "body.inertia_kg_m2[0]",
    "body.inertia_kg_m2[1]",
    "body.inertia_kg_m2[2]",
    "body.magnetic_tensor.scale_s_m4",
    "body.magnetic_tensor.diagonal_s_m4[0]",
    "body.magnetic_tensor.diagonal_s_m4[1]",
    "body.magnetic_tensor.diagonal_s_m4[2]",
    "body.residual_moment.magnitude_a_m2",
    "initial.omega_deg_s",
    "body.residual_moment.direction",
    "initial.direction",
];

/// One cell of a scenario: its scenario and, for the stratified designs,
/// its unit points.
#[derive(Clone, Debug, PartialEq)]
struct Cell {
    scenario: Scenario,
    /// Runs before this cell.
    offset: u64,
    /// Unit coordinates of each design point (latin-hypercube, sobol,
    /// saltelli rows), or empty.
    units: Vec<Vec<f64>>,
}

/// One run's values, resolved.
#[derive(Clone, Debug, PartialEq)]
struct Resolved {
    altitude_km: f64,
    inclination_deg: f64,
    raan_deg: f64,
    u0_deg: f64,
    inertia: [f64; 3],
    scale_s_m4: Option<f64>,
    diagonal_s_m4: Option<[f64; 3]>,
    tensor_rotation: Option<Matrix3<f64>>,
    /// The moment vector, A m^2 (body axes), and its magnitude.
    moment: Option<Vector3<f64>>,
    moment_magnitude: Option<f64>,
    omega_deg_s: Option<f64>,
    /// K's direction when drawn (isotropic).
    direction: Option<(f64, f64)>,
    label: Vec<String>,
    factors: Vec<(String, f64)>,
}

/// Where a run's uncertain values come from.
struct Source<'a> {
    /// Factorial: the level index of each factor (by [`FACTOR_KEYS`] slot).
    levels: Option<Vec<usize>>,
    /// Stratified designs: the point's unit coordinates, consumed in order.
    unit: Option<&'a [f64]>,
    next_unit: usize,
    rng: ChaCha20Rng,
}

impl Source<'_> {
    fn uniform(&mut self) -> f64 {
        match self.unit {
            Some(u) if self.next_unit < u.len() => {
                self.next_unit += 1;
                u[self.next_unit - 1]
            }
            _ => uniform01(&mut self.rng),
        }
    }

    fn number(&mut self, slot: usize, x: &Number, r: &mut Resolved) -> f64 {
        let key = FACTOR_KEYS[slot];
        match x {
            Number::Fixed(v) => *v,
            Number::Levels { levels } => {
                let i = match &self.levels {
                    Some(idx) => idx[slot],
                    None => ((self.uniform() * levels.len() as f64) as usize).min(levels.len() - 1),
                };
                if self.levels.is_some() {
                    r.label.push(format!("{}={}", short(key), levels[i]));
                }
                r.factors.push((key.into(), levels[i]));
                levels[i]
            }
            _ => {
                let d = x.distribution().expect("a distribution");
                let v = if self.unit.is_some() { d.quantile(self.uniform()) } else { d.draw(&mut self.rng) };
                r.factors.push((key.into(), v));
                v
            }
        }
    }
}

/// The short name of a dotted key (its last part), for labels.
fn short(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

impl BodyDirection {
    fn label(&self) -> String {
        match self {
            BodyDirection::Named(n) => n.clone(),
            BodyDirection::Vector(v) => format!("[{},{},{}]", v[0], v[1], v[2]),
        }
    }

    fn is_isotropic(&self) -> bool {
        matches!(self, BodyDirection::Named(n) if n == "isotropic")
    }

    /// The unit vector (isotropic handled by the caller).
    fn vector(&self) -> Vector3<f64> {
        match self {
            BodyDirection::Named(n) => match n.as_str() {
                "x" => Vector3::x(),
                "y" => Vector3::y(),
                "z" => Vector3::z(),
                _ => Vector3::new(1.0, 1.0, 1.0) / 3f64.sqrt(),
            },
            BodyDirection::Vector(v) => Vector3::from(*v).normalize(),
        }
    }
}

const MAX_REDRAWS: u32 = 1000;

impl Scenario {
    /// Parses a scenario's text; `file` names it in messages. Every cell,
    /// every combination of levels and every run of a random design is
    /// checked here, so a scenario that parses expands without error.
    pub fn parse(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let mut scenario: Scenario = toml::from_str(text).map_err(|e| from_toml_error(&e, text, file))?;
        let cells = if scenario.cells.is_empty() {
            vec![scenario.clone()]
        } else {
            (0..scenario.cells.len()).map(|i| scenario.cell(i, text, file)).collect::<Result<_, _>>()?
        };
        let mut offset = 0;
        for (i, cell) in cells.into_iter().enumerate() {
            let prefix = if scenario.cells.is_empty() { String::new() } else { format!("cells[{i}]: ") };
            let with_prefix = |mut e: ScenarioError| {
                e.message = format!("{prefix}{}", e.message);
                e
            };
            cell.check_static(text, file).map_err(with_prefix)?;
            let units = cell.unit_points(scenario.seed, i as u64);
            let c = Cell { scenario: cell, offset, units };
            offset += c.run_count();
            scenario.expanded.push(c);
        }
        // Every run resolves to a valid body (fixed values and levels are
        // refused with their key; random draws are re-drawn).
        for (i, c) in scenario.expanded.iter().enumerate() {
            let prefix = if scenario.cells.is_empty() { String::new() } else { format!("cells[{i}]: ") };
            for k in 0..c.run_count() {
                scenario
                    .try_run(c, k)
                    .map_err(|(key, message)| Self::err(text, file, &key, format!("{prefix}{message}")))?;
            }
        }
        Ok(scenario)
    }

    /// Cell `i`: the base scenario with the cell's keys set.
    fn cell(&self, i: usize, text: &str, file: &str) -> Result<Scenario, ScenarioError> {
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

    /// The numbers of [`FACTOR_KEYS`] (all but the direction), in order.
    fn numbers(&self) -> Vec<Option<&Number>> {
        let b = &self.body;
        let t = &b.magnetic_tensor;
        let diag = |i: usize| t.diagonal_s_m4.as_ref().map(|d| &d[i]);
        vec![
            Some(&self.orbit.altitude_km),
            Some(&self.orbit.inclination_deg),
            Some(&self.orbit.raan_deg),
            Some(&self.orbit.u0_deg),
            Some(&b.inertia_kg_m2[0]),
            Some(&b.inertia_kg_m2[1]),
            Some(&b.inertia_kg_m2[2]),
            t.scale_s_m4.as_ref(),
            diag(0),
            diag(1),
            diag(2),
            b.residual_moment.as_ref().map(|m| &m.magnitude_a_m2),
            self.initial.omega_deg_s.as_ref(),
        ]
    }

    fn moment_direction_levels(&self) -> usize {
        match self.body.residual_moment.as_ref().map(|m| &m.direction) {
            Some(Choice::Levels { levels }) => levels.len(),
            _ => 1,
        }
    }

    /// The number of level combinations (factorial).
    fn combinations(&self) -> usize {
        self.numbers().iter().map(|n| n.map_or(1, Number::levels)).product::<usize>()
            * self.moment_direction_levels()
    }

    /// Dimension of the unit points: one per uncertain number, one for a
    /// direction with levels, two per isotropic direction.
    fn dimension(&self) -> usize {
        let numbers = self.numbers().iter().filter(|n| n.is_some_and(|n| !n.is_fixed())).count();
        let moment = match self.body.residual_moment.as_ref().map(|m| &m.direction) {
            Some(Choice::Levels { .. }) => 1,
            Some(Choice::Fixed(d)) if d.is_isotropic() => 2,
            _ => 0,
        };
        let initial = if self.isotropic_initial() { 2 } else { 0 };
        numbers + moment + initial
    }

    fn isotropic_initial(&self) -> bool {
        matches!(&self.initial.direction, Some(InitialDirection::Named(n)) if n == "isotropic")
    }

    /// The initial directions crossed with every design point.
    fn directions(&self) -> Vec<(f64, f64)> {
        match &self.initial.direction {
            Some(InitialDirection::Angles { rho_deg, sigma_deg }) => vec![(*rho_deg, *sigma_deg)],
            Some(InitialDirection::Fibonacci { fibonacci: n }) => fibonacci(*n),
            Some(InitialDirection::Vector { vector: v }) => {
                let v = Vector3::from(*v).normalize();
                let sigma = crate::directions::wrap_degrees(v.y.atan2(v.x).to_degrees());
                vec![(v.z.clamp(-1.0, 1.0).acos().to_degrees(), sigma)]
            }
            Some(InitialDirection::Named(n)) if n == "dodecahedron" => dodecahedron_directions().to_vec(),
            // isotropic: drawn per run; a known state: no direction.
            _ => vec![(f64::NAN, f64::NAN)],
        }
    }

    /// Design points of this cell.
    fn points(&self) -> usize {
        match self.sampling.design {
            Design::Factorial => self.combinations(),
            Design::Saltelli => self.sampling.runs.unwrap_or(0) as usize * (self.dimension() + 2),
            _ => self.sampling.runs.unwrap_or(0) as usize,
        }
    }

    /// The unit coordinates of every design point of a stratified design.
    fn unit_points(&self, seed: u64, cell: u64) -> Vec<Vec<f64>> {
        let d = self.dimension();
        let n = self.sampling.runs.unwrap_or(0) as usize;
        // Scrambles differ by cell; the design stream is disjoint from runs.
        let scramble = (seed ^ cell.wrapping_mul(0x9e37_79b9_7f4a_7c15)) as u32;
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
                let mut rows = Vec::with_capacity(n * (d + 2));
                for k in 0..n {
                    let a = sobol_point(k, 0, d, scramble);
                    let b = sobol_point(k, d, d, scramble);
                    rows.push(a.clone());
                    rows.push(b.clone());
                    for i in 0..d {
                        let mut ab = a.clone();
                        ab[i] = b[i];
                        rows.push(ab);
                    }
                }
                rows
            }
            _ => Vec::new(),
        }
    }

    /// The structural checks, independent of the drawn values.
    fn check_static(&self, text: &str, file: &str) -> Result<(), ScenarioError> {
        let e = |key: &str, msg: String| Err(Self::err(text, file, key, msg));
        if !(self.horizon_years.is_finite() && self.horizon_years > 0.0) {
            return e("horizon_years", format!("must be a positive number, got {}", self.horizon_years));
        }
        if !(self.sample_interval_days.is_finite() && self.sample_interval_days > 0.0) {
            return e(
                "sample_interval_days",
                format!("must be a positive number, got {}", self.sample_interval_days),
            );
        }
        let design = self.sampling.design;
        match (design, self.sampling.runs) {
            (Design::Factorial, _) => {}
            (_, None | Some(0)) => return e("sampling.runs", "is required (> 0) for a random design".into()),
            (Design::Sobol | Design::Saltelli, Some(n)) if n > 1 << 16 => {
                return e("sampling.runs", format!("the Sobol' designs take at most 65536 points, got {n}"));
            }
            _ => {}
        }
        for (slot, n) in self.numbers().iter().enumerate() {
            let Some(n) = n else { continue };
            let key = FACTOR_KEYS[slot].split('[').next().unwrap_or_default();
            match n {
                Number::Levels { levels } if levels.is_empty() => {
                    return e(key, "levels must not be empty".into());
                }
                Number::Levels { levels } if levels.iter().any(|x| !x.is_finite()) => {
                    return e(key, "levels must be finite numbers".into());
                }
                Number::Fixed(x) if !x.is_finite() => {
                    return e(key, format!("must be a finite number, got {x}"));
                }
                _ => {}
            }
            if let Some(d) = n.distribution() {
                d.check().or_else(|m| e(key, m))?;
            }
        }
        let d = self.dimension();
        if matches!(design, Design::Sobol | Design::Saltelli) && 2 * d > sobol_burley::NUM_DIMENSIONS as usize
        {
            return e("sampling.design", format!("too many uncertain inputs ({d}) for the Sobol' generator"));
        }
        if design == Design::Saltelli && self.directions().len() > 1 {
            return e(
                "initial.direction",
                "a saltelli design needs every input in the design: use a fixed or \"isotropic\" direction"
                    .into(),
            );
        }
        let t = &self.body.magnetic_tensor;
        match t.kind.as_str() {
            "spherical" if t.scale_s_m4.is_none() => {
                return e("body.magnetic_tensor.scale_s_m4", "is required for kind = \"spherical\"".into());
            }
            "diagonal" if t.diagonal_s_m4.is_none() => {
                return e("body.magnetic_tensor.diagonal_s_m4", "is required for kind = \"diagonal\"".into());
            }
            "full" if t.full_s_m4.is_none() => {
                return e("body.magnetic_tensor.full_s_m4", "is required for kind = \"full\"".into());
            }
            "spherical" | "diagonal" | "full" => {}
            other => {
                return e(
                    "body.magnetic_tensor.kind",
                    format!("unknown kind `{other}`, expected spherical, diagonal or full"),
                );
            }
        }
        match t.orientation.as_deref() {
            None | Some("body") => {}
            Some("random") if t.kind == "diagonal" => {}
            Some(o) => {
                return e(
                    "body.magnetic_tensor.orientation",
                    format!("`{o}`: expected \"body\" or \"random\" (random needs kind = \"diagonal\")"),
                );
            }
        }
        if let Some(m) = &self.body.residual_moment {
            let dirs: Vec<&BodyDirection> = match &m.direction {
                Choice::Fixed(d) => vec![d],
                Choice::Levels { levels } if levels.is_empty() => {
                    return e("body.residual_moment.direction", "levels must not be empty".into());
                }
                Choice::Levels { levels } => levels.iter().collect(),
            };
            for d in dirs {
                match d {
                    BodyDirection::Named(n) if !["x", "y", "z", "d", "isotropic"].contains(&n.as_str()) => {
                        return e(
                            "body.residual_moment.direction",
                            format!(
                                "unknown direction `{n}`, expected x, y, z, d, isotropic or [mx, my, mz]"
                            ),
                        );
                    }
                    BodyDirection::Named(n)
                        if n == "isotropic" && matches!(m.direction, Choice::Levels { .. }) =>
                    {
                        return e("body.residual_moment.direction", "isotropic cannot be a level".into());
                    }
                    BodyDirection::Vector(v)
                        if !(v.iter().all(|x| x.is_finite()) && Vector3::from(*v).norm() > 0.0) =>
                    {
                        return e(
                            "body.residual_moment.direction",
                            "must be a finite, nonzero vector".into(),
                        );
                    }
                    _ => {}
                }
            }
        }
        let i = &self.initial;
        match (i.omega_body_deg_s, i.attitude_quaternion) {
            (Some(w), Some(q)) => {
                if i.omega_deg_s.is_some() || i.direction.is_some() {
                    return e(
                        "initial",
                        "give either omega_deg_s with direction, or omega_body_deg_s with attitude_quaternion".into(),
                    );
                }
                if !w.iter().all(|x| x.is_finite()) {
                    return e("initial.omega_body_deg_s", "must be finite numbers".into());
                }
                let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                if !n.is_finite() || (n - 1.0).abs() > 1e-6 {
                    return e(
                        "initial.attitude_quaternion",
                        format!("must be a unit quaternion, its norm is {n}"),
                    );
                }
            }
            (Some(_), None) => {
                return e("initial.attitude_quaternion", "is required with omega_body_deg_s".into());
            }
            (None, Some(_)) => {
                return e("initial.omega_body_deg_s", "is required with attitude_quaternion".into());
            }
            (None, None) => {
                if i.omega_deg_s.is_none() {
                    return e("initial.omega_deg_s", "is required (the flat-spin rate, deg/s)".into());
                }
                match &i.direction {
                    None => return e("initial.direction", "is required".into()),
                    Some(InitialDirection::Named(n)) if n != "dodecahedron" && n != "isotropic" => {
                        return e(
                            "initial.direction",
                            format!(
                                "unknown direction set `{n}`: expected \"dodecahedron\", \"isotropic\", {{ fibonacci = N }} or {{ rho_deg = .., sigma_deg = .. }}"
                            ),
                        );
                    }
                    Some(InitialDirection::Vector { vector: v })
                        if !(v.iter().all(|x| x.is_finite()) && Vector3::from(*v).norm() > 0.0) =>
                    {
                        return e("initial.direction", "vector must be finite and nonzero".into());
                    }
                    Some(InitialDirection::Fibonacci { fibonacci: 0 }) => {
                        return e("initial.direction", "fibonacci needs at least one point".into());
                    }
                    Some(InitialDirection::Angles { rho_deg, sigma_deg })
                        if !(rho_deg.is_finite()
                            && sigma_deg.is_finite()
                            && (0.0..=180.0).contains(rho_deg)) =>
                    {
                        return e(
                            "initial.direction",
                            format!("rho_deg must be within 0..180, got {rho_deg}"),
                        );
                    }
                    _ => {}
                }
            }
        }
        if let TrajectorySelection::Named(n) = &self.output.trajectories
            && n != "none"
            && n != "all"
        {
            return e(
                "output.trajectories",
                format!("`{n}`: expected \"none\", \"all\" or a list of run ids"),
            );
        }
        if self.model.dipole_sign != 1.0 && self.model.dipole_sign != -1.0 {
            return e("model.dipole_sign", format!("must be -1 or +1, got {}", self.model.dipole_sign));
        }
        if !self.model.dipole_longitude_deg.is_finite() {
            return e("model.dipole_longitude_deg", "must be a finite number".into());
        }
        for (key, v) in [("integrator.rtol", self.integrator.rtol), ("integrator.atol", self.integrator.atol)]
        {
            if let Some(x) = v
                && !(x.is_finite() && x > 0.0 && x < 1.0)
            {
                return e(key, format!("must be within (0, 1), got {x}"));
            }
        }
        Ok(())
    }

    /// Resolves design point `point` of this cell from `source`.
    fn resolve(&self, source: &mut Source) -> Resolved {
        let mut r = Resolved {
            altitude_km: 0.0,
            inclination_deg: 0.0,
            raan_deg: 0.0,
            u0_deg: 0.0,
            inertia: [0.0; 3],
            scale_s_m4: None,
            diagonal_s_m4: None,
            tensor_rotation: None,
            moment: None,
            moment_magnitude: None,
            omega_deg_s: None,
            direction: None,
            label: Vec::new(),
            factors: Vec::new(),
        };
        let numbers = self.numbers();
        let mut v = [f64::NAN; 13];
        for (slot, n) in numbers.iter().enumerate() {
            if let Some(n) = n {
                v[slot] = source.number(slot, n, &mut r);
            }
        }
        r.altitude_km = v[0];
        r.inclination_deg = v[1];
        r.raan_deg = v[2];
        r.u0_deg = v[3];
        r.inertia = [v[4], v[5], v[6]];
        r.scale_s_m4 = numbers[7].map(|_| v[7]);
        r.diagonal_s_m4 = numbers[8].map(|_| [v[8], v[9], v[10]]);
        if let Some(m) = &self.body.residual_moment {
            let dir = match &m.direction {
                Choice::Fixed(d) if d.is_isotropic() => {
                    let (u1, u2) = (source.uniform(), source.uniform());
                    let (rho, sigma) = isotropic_from_unit(u1, u2);
                    let (sr, cr) = rho.to_radians().sin_cos();
                    let (ss, cs) = sigma.to_radians().sin_cos();
                    r.factors.push(("body.residual_moment.direction.theta_deg".into(), rho));
                    r.factors.push(("body.residual_moment.direction.phi_deg".into(), sigma));
                    Vector3::new(sr * cs, sr * ss, cr)
                }
                Choice::Fixed(d) => d.vector(),
                Choice::Levels { levels } => {
                    let i = match &source.levels {
                        Some(_) => source.levels.as_ref().map_or(0, |idx| idx[13]),
                        None => ((source.uniform() * levels.len() as f64) as usize).min(levels.len() - 1),
                    };
                    if source.levels.is_some() {
                        r.label.push(format!("direction={}", levels[i].label()));
                    }
                    r.factors.push((FACTOR_KEYS[13].into(), i as f64));
                    levels[i].vector()
                }
            };
            r.moment = Some(dir * v[11]);
            r.moment_magnitude = Some(v[11]);
        }
        r.omega_deg_s = numbers[12].map(|_| v[12]);
        if self.isotropic_initial() {
            let (u1, u2) = (source.uniform(), source.uniform());
            let (rho, sigma) = isotropic_from_unit(u1, u2);
            r.factors.push(("initial.direction.rho_deg".into(), rho));
            r.factors.push(("initial.direction.sigma_deg".into(), sigma));
            r.direction = Some((rho, sigma));
        }
        if self.body.magnetic_tensor.orientation.as_deref() == Some("random") {
            r.tensor_rotation = Some(uniform_rotation(&mut source.rng));
        }
        r
    }

    /// The physical checks of one run's values: `Err((key, why))`.
    fn validate(&self, r: &Resolved) -> Result<(), (String, String)> {
        let e = |key: &str, msg: String| Err((key.to_string(), msg));
        let checks = [
            ("orbit.altitude_km", r.altitude_km),
            ("orbit.inclination_deg", r.inclination_deg),
            ("orbit.raan_deg", r.raan_deg),
            ("orbit.u0_deg", r.u0_deg),
        ];
        for (key, x) in checks {
            if !x.is_finite() {
                return e(key, format!("must be a finite number, got {x}"));
            }
        }
        if r.altitude_km <= 0.0 {
            return e("orbit.altitude_km", format!("must be above the surface, got {} km", r.altitude_km));
        }
        if !(0.0..=180.0).contains(&r.inclination_deg) {
            return e("orbit.inclination_deg", format!("must be within 0..180, got {}", r.inclination_deg));
        }
        if let Some(m) = r.moment
            && !m.iter().all(|x| x.is_finite())
        {
            return e("body.residual_moment.magnitude_a_m2", "must be a finite number".into());
        }
        if let Some(mag) = r.moment_magnitude
            && mag < 0.0
        {
            return e("body.residual_moment.magnitude_a_m2", format!("must be >= 0, got {mag}"));
        }
        if let Some(w) = r.omega_deg_s
            && !(w.is_finite() && w >= 0.0)
        {
            return e("initial.omega_deg_s", format!("must be >= 0, got {w}"));
        }
        self.body(r).validate().map_err(|err| {
            let key = match err {
                engine::body::BodyError::NonFinite { what: "magnetic tensor" }
                | engine::body::BodyError::AsymmetricTensor
                | engine::body::BodyError::IndefiniteTensor(_) => "body.magnetic_tensor",
                engine::body::BodyError::NonFinite { what: "residual moment" } => "body.residual_moment",
                _ => "body.inertia_kg_m2",
            };
            (key.to_string(), err.to_string())
        })
    }

    /// The body in SI, body axes.
    fn body(&self, r: &Resolved) -> Body {
        let t = &self.body.magnetic_tensor;
        let magnetic_tensor = match t.kind.as_str() {
            "spherical" => Matrix3::identity() * r.scale_s_m4.unwrap_or(0.0),
            "diagonal" => {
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
            _ => {
                let f = t.full_s_m4.unwrap_or_default();
                Matrix3::from_fn(|i, j| f[i][j])
            }
        };
        Body {
            inertia: Vector3::from(r.inertia),
            magnetic_tensor,
            residual_moment: r.moment.unwrap_or_else(Vector3::zeros),
        }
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
    /// (factorial: the first factor of [`FACTOR_KEYS`] slowest), then by
    /// initial direction (fastest).
    pub fn run(&self, run_id: u64) -> Option<RunSpec> {
        let cell = self.expanded.iter().find(|c| run_id >= c.offset && run_id < c.offset + c.run_count())?;
        Some(self.try_run(cell, run_id - cell.offset).expect("checked at parse time"))
    }

    /// Every run, in run-index order.
    pub fn runs(&self) -> Vec<RunSpec> {
        (0..self.run_count()).filter_map(|k| self.run(k)).collect()
    }

    /// Run `k` (within the cell) of `cell`, or the key and reason why its
    /// values are impossible.
    fn try_run(&self, cell: &Cell, k: u64) -> Result<RunSpec, (String, String)> {
        let s = &cell.scenario;
        let dirs = s.directions();
        let (point, dir) = ((k as usize) / dirs.len(), dirs[(k as usize) % dirs.len()]);
        let run_id = cell.offset + k;
        let (seed, rng) = run_stream(self.seed, run_id);
        let levels = (s.sampling.design == Design::Factorial).then(|| s.level_indices(point));
        let unit = cell.units.get(point).map(Vec::as_slice);
        let mut source = Source { levels, unit, next_unit: 0, rng };
        let mut redraws = 0;
        let r = loop {
            let r = s.resolve(&mut source);
            match s.validate(&r) {
                Ok(()) => break r,
                // Only random values can be re-drawn; a fixed value or a level is refused.
                Err(err) if !s.key_is_random(&err.0) => return Err(err),
                Err(err) if redraws >= MAX_REDRAWS => {
                    return Err((err.0, format!("{} ({MAX_REDRAWS} re-draws all impossible)", err.1)));
                }
                Err(_) => {
                    redraws += 1;
                    // Later attempts draw from the run's stream only.
                    source.unit = None;
                }
            }
        };
        let saltelli = (s.sampling.design == Design::Saltelli).then(|| {
            let d = s.dimension();
            let (base, row) = (point / (d + 2), point % (d + 2));
            (
                base,
                match row {
                    0 => SaltelliRow::A,
                    1 => SaltelliRow::B,
                    i => SaltelliRow::AB(i - 2),
                },
            )
        });
        let dir = r.direction.unwrap_or(dir);
        Ok(s.build(run_id, seed, dir, r, saltelli, redraws))
    }

    /// Whether any value behind the validation key `key` is drawn.
    fn key_is_random(&self, key: &str) -> bool {
        let slots: &[usize] = match key {
            "body.inertia_kg_m2" => &[4, 5, 6],
            "body.magnetic_tensor" => {
                if self.body.magnetic_tensor.orientation.as_deref() == Some("random") {
                    return true;
                }
                &[7, 8, 9, 10]
            }
            "body.residual_moment" | "body.residual_moment.magnitude_a_m2" => &[11, 13],
            _ => {
                return FACTOR_KEYS
                    .iter()
                    .position(|k| *k == key)
                    .is_some_and(|i| self.is_random(FACTOR_KEYS[i]));
            }
        };
        slots.iter().any(|&i| self.is_random(FACTOR_KEYS[i]))
    }

    /// Whether the factor `key` is drawn (a distribution, or levels of a
    /// random design, or an isotropic direction).
    fn is_random(&self, key: &str) -> bool {
        if key.contains(".direction.") {
            return true;
        }
        let random_design = self.sampling.design != Design::Factorial;
        match FACTOR_KEYS.iter().position(|k| *k == key) {
            Some(13) => random_design,
            Some(slot) => self.numbers()[slot]
                .is_some_and(|n| n.distribution().is_some() || (random_design && !n.is_fixed())),
            None => false,
        }
    }

    /// The level index of every factor slot for combination `c` (first slowest).
    fn level_indices(&self, c: usize) -> Vec<usize> {
        let mut counts: Vec<usize> = self.numbers().iter().map(|n| n.map_or(1, Number::levels)).collect();
        counts.push(self.moment_direction_levels());
        let mut idx = vec![0; counts.len()];
        let mut rest = c;
        for f in (0..counts.len()).rev() {
            idx[f] = rest % counts[f];
            rest /= counts[f];
        }
        idx
    }

    fn build(
        &self,
        run_id: u64,
        seed: u64,
        (rho, sigma): (f64, f64),
        r: Resolved,
        saltelli: Option<(usize, SaltelliRow)>,
        redraws: u32,
    ) -> RunSpec {
        let m = &self.model;
        let elements = OrbitElements {
            altitude_km: r.altitude_km,
            inclination_deg: r.inclination_deg,
            raan0_deg: r.raan_deg,
            u0_deg: r.u0_deg,
        };
        let field =
            DipoleField { kind: m.dipole, sign: m.dipole_sign, tilt_longitude_deg: m.dipole_longitude_deg };
        let switches = ModelSwitches {
            gravity_gradient: m.gravity_gradient,
            residual_moment: m.residual_moment,
            eddy_currents: m.eddy_currents,
            eddy_orbital_terms: m.eddy_orbital_terms,
        };
        let params = Params::new(&elements, self.body(&r), field, switches).expect("validated");
        let elements_kept = elements.clone();
        let i = &self.initial;
        let (initial_state, omega_initial_deg_s, rho0_deg, sigma0_deg) =
            match (i.omega_body_deg_s, i.attitude_quaternion) {
                (Some(w), Some(q)) => {
                    let omega = Vector3::from(w).map(f64::to_radians);
                    let y = state_from_attitude(&q, &omega);
                    let obs = engine::observables::observe(&params, 0.0, &y);
                    (y, Vector3::from(w).norm(), obs.rho_deg, obs.sigma_deg)
                }
                _ => {
                    let w = r.omega_deg_s.unwrap_or(0.0);
                    (flat_spin(&params.orbit, rho, sigma, w), w, rho, sigma)
                }
            };
        let defaults = engine::simulate::default_integrator();
        let config = RunConfig {
            horizon_days: self.horizon_years * engine::constants::DAYS_PER_YEAR,
            sample_interval_days: Some(self.sample_interval_days),
            integrator: Dop853Options {
                rtol: self.integrator.rtol.unwrap_or(defaults.rtol),
                atol: self.integrator.atol.unwrap_or(defaults.atol),
                ..defaults
            },
            max_steps: self.integrator.max_steps.unwrap_or(RunConfig::default().max_steps),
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
            params,
            elements: elements_kept,
            initial_state,
            omega_initial_deg_s,
            rho0_deg,
            sigma0_deg,
            config,
            factors: r.factors,
            saltelli,
            redraws,
            write_trajectory: match &self.output.trajectories {
                TrajectorySelection::Named(n) => n == "all",
                TrajectorySelection::Runs(ids) => ids.contains(&run_id),
            },
        }
    }

    fn err(text: &str, file: &str, key: &str, message: impl Into<String>) -> ScenarioError {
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
    fn run_count(&self) -> u64 {
        (self.scenario.points() * self.scenario.directions().len()) as u64
    }
}

/// Point `k` of the Owen-scrambled Sobol' sequence in dimensions
/// `first..first + d` (sobol_burley: Burley's hash-based Owen scrambling,
/// 24-bit coordinates), centred in their 2^-24 cells.
fn sobol_point(k: usize, first: usize, d: usize, scramble: u32) -> Vec<f64> {
    (first..first + d)
        .map(|j| sobol_burley::sample(k as u32, j as u32, scramble) as f64 + 0.5 / (1u64 << 24) as f64)
        .collect()
}

/// A toml error as a [`ScenarioError`]: its line from the span, its key
/// from the message where serde names one.
fn from_toml_error(e: &toml::de::Error, text: &str, file: &str) -> ScenarioError {
    let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
    let mut message = e.message().trim().to_string();
    if message.contains("invalid type: map") {
        message.push_str(" (this key takes a plain value, not levels or a distribution)");
    }
    if message.contains("did not match any variant of untagged enum Number") {
        message = "expected a number or { levels = [...] }".into();
    }
    if message.contains("did not match any variant of untagged enum Choice") {
        message = "expected a direction (x, y, z, d or [mx, my, mz]) or { levels = [...] }".into();
    }
    // serde names the offending field in backticks ("unknown field `foo`", "missing field `bar`").
    let key = message.split('`').nth(1).filter(|_| message.contains("field")).unwrap_or("").to_string();
    // A wrong value's key is the one assigned on its line; a syntax error has none.
    let data_error = ["invalid type", "invalid value", "unknown variant", "invalid length", "expected a"]
        .iter()
        .any(|p| message.starts_with(p));
    let key = if key.is_empty() && data_error {
        line.and_then(|l| text.lines().nth(l - 1)).and_then(key_on_line).unwrap_or_default()
    } else {
        key
    };
    ScenarioError { file: file.into(), line, key, message }
}

/// The key assigned on a line of TOML (`key = ...`), if any.
fn key_on_line(line: &str) -> Option<String> {
    let (k, _) = line.split_once('=')?;
    let k = k.trim();
    (!k.is_empty() && !k.starts_with('#') && !k.starts_with('[')).then(|| k.to_string())
}

/// The 1-based line where the dotted key `a.b.c` is set: the line `c = ...`
/// after the header `[a.b]`, or `b.c = ...` after `[a]`, or a line opening
/// the table `[a.b.c]` itself.
pub fn line_of_key(text: &str, dotted: &str) -> Option<usize> {
    let parts: Vec<&str> = dotted.split('.').collect();
    let mut table: Vec<String> = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(header) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            table = header
                .trim_matches(|c| c == '[' || c == ']')
                .split('.')
                .map(|s| s.trim().to_string())
                .collect();
            if table.iter().map(String::as_str).eq(parts.iter().copied()) {
                return Some(n + 1);
            }
            continue;
        }
        let Some(key) = key_on_line(line) else { continue };
        let full: Vec<String> = table
            .iter()
            .cloned()
            .chain(key.split('.').map(|s| s.trim().trim_matches('"').to_string()))
            .collect();
        if full.iter().map(String::as_str).eq(parts.iter().copied()) {
            return Some(n + 1);
        }
    }
    None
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
