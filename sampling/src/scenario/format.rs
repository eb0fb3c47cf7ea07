//! The scenario file's structure: every section and value type (serde).

use engine::{DipoleKind, OrbitElements, Params, RunConfig, StateVector};
use serde::Deserialize;
use thiserror::Error;

use crate::distribution::{Distribution, LognormalSpec, NormalSpec, TruncatedNormalSpec};

use super::expand::Cell;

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

    pub(super) fn levels(&self) -> usize {
        match self {
            Number::Levels { levels } => levels.len(),
            _ => 1,
        }
    }

    pub(super) fn is_fixed(&self) -> bool {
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
    /// How runs are classified and reported. Default: yearly windows,
    /// reports at 5, 10 and 25 years and the horizon.
    #[serde(default)]
    pub analysis: AnalysisSection,
    /// `[[cells]]`: explicit parameter sets, each a label and dotted keys
    /// that override the base scenario (e.g. MODEL.md's three prograde
    /// cells). Default: one cell, the base itself.
    #[serde(default)]
    pub cells: Vec<toml::Table>,
    /// The cells resolved against the base (filled by [`Scenario::parse`]).
    #[serde(skip)]
    pub(super) expanded: Vec<Cell>,
}

pub(super) fn one() -> f64 {
    1.0
}

pub(super) fn zero() -> Number {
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

pub(super) fn yes() -> bool {
    true
}
pub(super) fn minus_one() -> f64 {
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

pub(super) fn no_trajectories() -> TrajectorySelection {
    TrajectorySelection::Named("none".into())
}

impl Default for OutputSection {
    fn default() -> Self {
        Self { trajectories: no_trajectories() }
    }
}

/// `[analysis]`: the classification's windows and the reported times. The
/// thresholds of the decision itself are fixed in `analysis::regimes`
/// (documented there), so that regimes mean the same in every campaign.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSection {
    /// Length of a classification window, years. Default: 1.
    #[serde(default = "one")]
    pub window_years: f64,
    /// Times at which regime probabilities are reported, years (the horizon
    /// is always added). Default: [5, 10, 25].
    #[serde(default = "default_report_years")]
    pub report_years: Vec<f64>,
    /// omega/omega_0 at which the deceleration stage ends. Default: 3.
    #[serde(default = "three")]
    pub deceleration_end_omega: f64,
}

pub(super) fn default_report_years() -> Vec<f64> {
    vec![5.0, 10.0, 25.0]
}

pub(super) fn three() -> f64 {
    3.0
}

impl Default for AnalysisSection {
    fn default() -> Self {
        Self { window_years: 1.0, report_years: default_report_years(), deceleration_end_omega: 3.0 }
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

/// One input of a Saltelli design.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SaltelliInput {
    /// The dotted key (a direction: `body.residual_moment.direction` or
    /// `initial.direction`).
    pub name: String,
    /// Its positions in a run's [`RunSpec::factors`] (two for an isotropic
    /// direction: polar angle and azimuth).
    pub coordinates: std::ops::Range<usize>,
}

/// Which row of Saltelli's cross-design a run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SaltelliRow {
    /// Matrix A.
    A,
    /// Matrix B.
    B,
    /// A with input `i` taken from B (0-based index into
    /// [`Scenario::saltelli_inputs`]; both coordinates of a direction).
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
