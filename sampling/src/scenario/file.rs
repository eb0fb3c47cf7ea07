//! The scenario file as written: every section and value type (serde
//! only). A [`ScenarioFile`] is unchecked; [`super::Plan::parse`] checks it
//! and makes the plan that runs are built from.

use engine::DipoleKind;
use serde::Deserialize;

use crate::distribution::{Distribution, LognormalSpec, NormalSpec, TruncatedNormalSpec};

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
    /// In a population: normal about the object's value v, sd = s |v|.
    RelativeNormal {
        /// s.
        relative_normal: f64,
    },
    /// In a population: uniform on [v (1 - h), v (1 + h)].
    RelativeUniform {
        /// h.
        relative_uniform: f64,
    },
    /// In a population: lognormal with median v (the object's value).
    RelativeLognormal {
        /// sigma of ln x.
        relative_lognormal: f64,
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
            Number::RelativeNormal { .. }
            | Number::RelativeUniform { .. }
            | Number::RelativeLognormal { .. } => {
                return None;
            }
        })
    }

    /// The relative kinds' name and spread (`relative_normal`, 0.1).
    pub fn relative(&self) -> Option<(&'static str, f64)> {
        match self {
            Number::RelativeNormal { relative_normal } => Some(("relative_normal", *relative_normal)),
            Number::RelativeUniform { relative_uniform } => Some(("relative_uniform", *relative_uniform)),
            Number::RelativeLognormal { relative_lognormal } => {
                Some(("relative_lognormal", *relative_lognormal))
            }
            _ => None,
        }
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
#[derive(Clone, Debug, PartialEq)]
pub enum Choice<T> {
    /// One value for every run.
    Fixed(T),
    /// A factorial dimension.
    Levels {
        /// The levels, in the order the runs take them.
        levels: Vec<T>,
    },
}

/// The scenario as written (docs/scenario-format.md), unchecked: what
/// serde reads. Only [`super::Plan::parse`] makes it a plan.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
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
    /// `[population]`: a table of objects, each its own group of
    /// `draws_per_object` runs. Default: none.
    #[serde(default)]
    pub population: Option<PopulationSection>,
    /// `[[cells]]`: explicit parameter sets, each a label and dotted keys
    /// that override the base scenario (e.g. docs/model.md's three prograde
    /// cells). Default: one cell, the base itself.
    #[serde(default)]
    pub cells: Vec<toml::Table>,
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
    /// A full-factorial grid over two drawn numbers (`grid`, `levels` each,
    /// at the centres of equal-probability strata), `runs` runs per grid
    /// point with the other uncertain inputs drawn: a regime map's design.
    Grid,
    /// Morris's elementary-effects screening: `trajectories` trajectories of
    /// k + 1 points on a grid of `levels` levels per input, each step
    /// moving one input by half the grid.
    Morris,
}

/// A Morris design's levels per input when `levels` is not given.
pub const MORRIS_LEVELS: u64 = 4;

impl Design {
    /// The name a scenario gives the design.
    pub fn name(self) -> &'static str {
        match self {
            Design::Factorial => "factorial",
            Design::MonteCarlo => "monte-carlo",
            Design::LatinHypercube => "latin-hypercube",
            Design::Sobol => "sobol",
            Design::Saltelli => "saltelli",
            Design::Grid => "grid",
            Design::Morris => "morris",
        }
    }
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
    /// Precision on demand (Monte Carlo): grow the campaign in rounds until
    /// every group's 95% Wilson half-width of every regime probability at
    /// the horizon is at most this. Default: none (one round of `runs`).
    #[serde(default)]
    pub target_halfwidth: Option<f64>,
    /// The cap on the campaign's runs when growing to `target_halfwidth`.
    #[serde(default)]
    pub max_runs: Option<u64>,
    /// Rank correlations imposed on the drawn numbers of a Monte Carlo or
    /// Latin hypercube sample (`[[sampling.correlations]]`), by Iman and
    /// Conover's rank reordering. Default: none (independent inputs).
    #[serde(default)]
    pub correlations: Vec<Correlation>,
    /// A grid design's two numbers, by their keys.
    #[serde(default)]
    pub grid: Vec<String>,
    /// A grid design's levels per number; a Morris design's levels per
    /// input (even; default 4).
    #[serde(default)]
    pub levels: Option<u64>,
    /// A Morris design's trajectories.
    #[serde(default)]
    pub trajectories: Option<u64>,
}

/// One `[[sampling.correlations]]`: the Spearman rank correlation of two
/// drawn numbers, by their keys.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Correlation {
    /// The two numbers' keys (`body.magnetic_tensor.scale_s_m4`, ...).
    pub factors: Vec<String>,
    /// Their Spearman rank correlation, in (-1, 1).
    pub spearman: f64,
}

/// `[population]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PopulationSection {
    /// The objects: a table file (CSV or Arrow IPC, relative to the
    /// scenario file), which despin's loader reads and writes into the
    /// scenario text inline, so that a campaign's scenario stands alone;
    /// or the inline rows, one table per object.
    pub objects: Objects,
    /// Runs per object.
    pub draws_per_object: u64,
}

/// `[population] objects`: a table file not yet read, or the rows, inline:
/// `{ id = "..", name = "..", altitude_km = .., .. }`.
pub type Objects = FileOrRows<toml::Table>;

impl Rows for toml::Table {
    const EXPECTED: &'static str =
        "a table file's name (\"objects.csv\") or the rows, [{ id = \"a\", altitude_km = 700 }, ...]";
}

/// A key that names a file, or holds its rows written in (by despin's
/// loader, which reads the file, or by hand).
#[derive(Clone, Debug, PartialEq)]
pub enum FileOrRows<T> {
    /// The file's name, not yet read.
    File(String),
    /// Its rows.
    Inline(Vec<T>),
}

/// The rows of a [`FileOrRows`]: what a message says the key takes.
pub trait Rows {
    /// The key's forms, for a value that is neither a name nor rows.
    const EXPECTED: &'static str;
}

/// A string is the file's name and an array its rows, each a `T`; a row
/// that is no `T` is refused by its number and what is wrong with it,
/// anything else as not [`Rows::EXPECTED`].
impl<'de, T: serde::de::DeserializeOwned + Rows> Deserialize<'de> for FileOrRows<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        match toml::Value::deserialize(d)? {
            toml::Value::String(name) => Ok(FileOrRows::File(name)),
            toml::Value::Array(rows) => rows
                .into_iter()
                .enumerate()
                .map(|(i, row)| {
                    row.try_into::<T>().map_err(|e| {
                        // serde's words for a row's keys, without the
                        // backticks by which a message names the scenario's
                        // own key.
                        let why = e
                            .message()
                            .trim()
                            .replace("missing field", "no key")
                            .replace("unknown field", "unknown key");
                        let why = match why.find("expected struct ") {
                            Some(k) => format!("{}expected a table", &why[..k]),
                            None => why.replace("expected a map", "expected a table"),
                        };
                        D::Error::custom(format!("row {}: {}", i + 1, why.replace('`', "")))
                    })
                })
                .collect::<Result<_, _>>()
                .map(FileOrRows::Inline),
            other => Err(D::Error::custom(format!("expected {}, got {other}", T::EXPECTED))),
        }
    }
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
    /// The UTC epoch of t = 0, `2013-06-01T00:00:00Z` (required for the
    /// IGRF, which it dates and whose Earth rotation it places): a string,
    /// or a TOML date or date-time, kept as its text. Default: none.
    #[serde(default, deserialize_with = "epoch_text")]
    pub epoch: Option<String>,
    /// The local time of the ascending node at the epoch, hours (0 to 24):
    /// places the node by the Sun instead of `raan_deg`, the natural key of
    /// a Sun-synchronous orbit. Needs `epoch`. Default: none.
    #[serde(default)]
    pub ltan_hours: Option<f64>,
}

/// An epoch as its text: a string as written, or a TOML date or date-time
/// (`epoch = 2013-06-01`, unquoted, is TOML's own date) in its RFC 3339
/// form, which [`engine::time::Epoch::parse`] then checks like any string.
fn epoch_text<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<String>, D::Error> {
    match toml::Value::deserialize(d)? {
        toml::Value::String(text) => Ok(Some(text)),
        toml::Value::Datetime(date) => Ok(Some(date.to_string())),
        other => Err(serde::de::Error::custom(format!(
            "expected a UTC date, \"2013-06-01\" or \"2013-06-01T00:00:00Z\", got {other}"
        ))),
    }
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
    /// `[body.shape]`: the facets radiation pushes. Default: none.
    #[serde(default)]
    pub shape: Option<super::shape::ShapeSection>,
}

/// The kind of magnetic tensor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TensorKind {
    /// F = scale I.
    Spherical,
    /// A diagonal tensor in its own axes (the body's, or random ones).
    Diagonal,
    /// A full symmetric matrix.
    Full,
}

/// The axes of a diagonal tensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TensorOrientation {
    /// The body axes. The default.
    #[default]
    Body,
    /// Axes uniform on SO(3), drawn per run.
    Random,
}

/// `[body.magnetic_tensor]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TensorSection {
    /// `spherical`, `diagonal` or `full`.
    pub kind: TensorKind,
    /// spherical: F = scale I, S m^4.
    pub scale_s_m4: Option<Number>,
    /// diagonal: the diagonal, S m^4, in the tensor's own axes.
    pub diagonal_s_m4: Option<[Number; 3]>,
    /// full: the symmetric matrix, S m^4.
    pub full_s_m4: Option<[[f64; 3]; 3]>,
    /// A factor multiplying the whole tensor, of any kind (a common scale
    /// for what is uncertain about a diagonal or full tensor). Default: 1.
    #[serde(default)]
    pub scale_factor: Option<Number>,
    /// diagonal: `body` (its axes are the body axes, the default) or
    /// `random` (axes uniform on SO(3), drawn per run).
    #[serde(default)]
    pub orientation: TensorOrientation,
}

/// A named direction in body axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyAxis {
    /// Body x.
    X,
    /// Body y.
    Y,
    /// Body z.
    Z,
    /// The diagonal (x + y + z)/sqrt 3.
    D,
}

/// A direction in body axes: a named axis, uniform on the sphere, or a vector.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyDirection {
    /// `x`, `y`, `z` or `d` = (x + y + z)/sqrt 3.
    Axis(BodyAxis),
    /// `isotropic`: uniform on the sphere, drawn per run.
    Isotropic,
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
#[derive(Clone, Debug, PartialEq)]
pub enum InitialDirection {
    /// `dodecahedron`: the 20 vertices, crossed with every design point.
    Dodecahedron,
    /// `isotropic`: uniform on the sphere, drawn per run.
    Isotropic,
    /// A fixed direction as a vector in the (N, P, h) basis (normalised).
    Vector {
        /// [N, P, h] components.
        vector: [f64; 3],
    },
    /// `{ cone = { vector = [n, p, h], half_angle_deg = a } }`: uniform on
    /// the spherical cap of half-angle a about the vector, drawn per run
    /// (a measured spin axis and its uncertainty).
    Cone {
        /// The cap's axis, [N, P, h] components.
        vector: [f64; 3],
        /// Its half-angle, deg.
        half_angle_deg: f64,
    },
    /// `{ ra_dec_deg = [ra, dec] }`: a measured spin axis in inertial
    /// axes (right ascension and declination, deg), placed in the (N, P, h)
    /// basis by each run's own node and inclination at t = 0.
    Inertial {
        /// Right ascension, deg.
        ra_deg: f64,
        /// Declination, deg.
        dec_deg: f64,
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
    /// The angle of body z from K, deg (0 to 180; absent: the flat spin).
    pub nutation_deg: Option<Number>,
    /// K's azimuth in body axes from body x about z, deg (with `nutation_deg`).
    pub nutation_azimuth_deg: Option<Number>,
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
    /// Solar radiation pressure on `[body.shape]`, with the Earth's
    /// shadow; needs `orbit.epoch`. Default: false.
    #[serde(default)]
    pub radiation: bool,
    /// With `radiation`, the recoil of re-emitted heat. Default: false.
    #[serde(default)]
    pub thermal_reemission: bool,
    /// With radiation, the shape's facets shading one another (from their
    /// outlines: a builder's shape or an OBJ file, not a facet table).
    /// Default: false.
    #[serde(default)]
    pub self_shadowing: bool,
    /// `aligned` or `tilted`. Default: aligned.
    #[serde(default)]
    pub dipole: DipoleKind,
    /// -1 (south, default) or +1.
    #[serde(default = "minus_one")]
    pub dipole_sign: f64,
    /// Tilted dipole: longitude of its axis at t = 0, deg. Default: 0.
    #[serde(default)]
    pub dipole_longitude_deg: f64,
    /// `dipole` (the default) or `igrf` (IGRF-14 from `orbit.epoch` on).
    #[serde(default)]
    pub field: FieldKind,
    /// The IGRF's degree and order, 1 to 13. Default: 13.
    #[serde(default = "thirteen")]
    pub igrf_degree: usize,
    /// How the IGRF is evaluated along the orbit: `exact` (the spherical
    /// harmonics at every stage, the default) or `ephemeris` (Chebyshev
    /// segments in time fitted to it, within 0.001 nT). Only with
    /// `field = "igrf"`. Default: exact.
    #[serde(default)]
    pub igrf_evaluation: Option<engine::field::IgrfEvaluation>,
}

/// `[model] field`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FieldKind {
    /// The centred dipole of `[model] dipole`.
    #[default]
    Dipole,
    /// IGRF-14.
    Igrf,
}

pub(super) fn thirteen() -> usize {
    13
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
            radiation: false,
            thermal_reemission: false,
            self_shadowing: false,
            dipole: DipoleKind::Aligned,
            dipole_sign: -1.0,
            dipole_longitude_deg: 0.0,
            field: FieldKind::Dipole,
            igrf_degree: 13,
            igrf_evaluation: None,
        }
    }
}

/// Which runs of a campaign write their full trajectory.
#[derive(Clone, Debug, PartialEq)]
pub enum TrajectorySelection {
    /// `"none"`: the default.
    None,
    /// `"all"`.
    All,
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
    TrajectorySelection::None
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
    /// Spin averaging: `auto` (the default, when absent) integrates a
    /// fast spin about a stable principal axis averaged over the spin
    /// until omega / omega_0 falls below `averaging_threshold`, then the
    /// full model; `off` the full model throughout.
    pub averaging: Option<AveragingMode>,
    /// The omega / omega_0 of the hand-over, above the deceleration's end
    /// (3). Default: [`DEFAULT_AVERAGING_THRESHOLD`].
    pub averaging_threshold: Option<f64>,
}

/// `[integrator] averaging`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AveragingMode {
    /// Spin-averaged while the spin is fast, then the full model.
    Auto,
    /// The full model throughout.
    Off,
}

/// The hand-over's omega / omega_0 when a scenario gives none.
pub const DEFAULT_AVERAGING_THRESHOLD: f64 = 10.0;

// The value types that serde cannot tell apart by shape alone are read
// through a `toml::Value`, so that a wrong value gets a message that says
// what was expected (serde's untagged enums only say "no variant matched").

fn custom<E: serde::de::Error>(message: String) -> E {
    E::custom(message)
}

impl<'de> Deserialize<'de> for BodyDirection {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const EXPECTED: &str = "expected x, y, z, d, isotropic or [mx, my, mz]";
        match toml::Value::deserialize(d)? {
            toml::Value::String(name) => Ok(match name.as_str() {
                "x" => BodyDirection::Axis(BodyAxis::X),
                "y" => BodyDirection::Axis(BodyAxis::Y),
                "z" => BodyDirection::Axis(BodyAxis::Z),
                "d" => BodyDirection::Axis(BodyAxis::D),
                "isotropic" => BodyDirection::Isotropic,
                other => return Err(custom(format!("unknown direction `{other}`, {EXPECTED}"))),
            }),
            v @ toml::Value::Array(_) => v
                .try_into::<[f64; 3]>()
                .map(BodyDirection::Vector)
                .map_err(|_| custom(format!("a direction vector is three numbers, {EXPECTED}"))),
            other => Err(custom(format!("invalid direction {other}, {EXPECTED}"))),
        }
    }
}

impl<'de, T: serde::de::DeserializeOwned> Deserialize<'de> for Choice<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let value = toml::Value::deserialize(d)?;
        if let toml::Value::Table(t) = &value
            && t.contains_key("levels")
        {
            if let Some(other) = t.keys().find(|k| *k != "levels") {
                return Err(custom(format!("unknown field `{other}` beside levels")));
            }
            let levels =
                t["levels"].clone().try_into::<Vec<T>>().map_err(|e| custom(e.message().to_string()))?;
            return Ok(Choice::Levels { levels });
        }
        value.try_into::<T>().map(Choice::Fixed).map_err(|e| custom(e.message().to_string()))
    }
}

impl<'de> Deserialize<'de> for InitialDirection {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const EXPECTED: &str = "expected \"dodecahedron\", \"isotropic\", { fibonacci = N }, { rho_deg = .., sigma_deg = .. }, { vector = [n, p, h] }, { cone = { vector = [n, p, h], half_angle_deg = .. } } or { ra_dec_deg = [ra, dec] }";
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Cone {
            vector: [f64; 3],
            half_angle_deg: f64,
        }
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Angles {
            rho_deg: f64,
            sigma_deg: f64,
        }
        let value = toml::Value::deserialize(d)?;
        let table_of = |value: toml::Value| -> Result<InitialDirection, String> {
            let toml::Value::Table(t) = &value else { unreachable!() };
            let message = |e: toml::de::Error| format!("{} ({EXPECTED})", e.message().trim());
            if let Some(v) = t.get("vector").filter(|_| t.len() == 1) {
                return Ok(InitialDirection::Vector { vector: v.clone().try_into().map_err(message)? });
            }
            if let Some(c) = t.get("cone").filter(|_| t.len() == 1) {
                let c: Cone = c.clone().try_into().map_err(message)?;
                return Ok(InitialDirection::Cone { vector: c.vector, half_angle_deg: c.half_angle_deg });
            }
            if let Some(v) = t.get("ra_dec_deg").filter(|_| t.len() == 1) {
                let [ra_deg, dec_deg]: [f64; 2] = v.clone().try_into().map_err(message)?;
                return Ok(InitialDirection::Inertial { ra_deg, dec_deg });
            }
            if let Some(n) = t.get("fibonacci").filter(|_| t.len() == 1) {
                return Ok(InitialDirection::Fibonacci { fibonacci: n.clone().try_into().map_err(message)? });
            }
            let a: Angles = value.try_into().map_err(message)?;
            Ok(InitialDirection::Angles { rho_deg: a.rho_deg, sigma_deg: a.sigma_deg })
        };
        match value {
            toml::Value::String(name) => match name.as_str() {
                "dodecahedron" => Ok(InitialDirection::Dodecahedron),
                "isotropic" => Ok(InitialDirection::Isotropic),
                other => Err(custom(format!("unknown direction set `{other}`: {EXPECTED}"))),
            },
            v @ toml::Value::Table(_) => table_of(v).map_err(custom),
            other => Err(custom(format!("invalid direction {other}: {EXPECTED}"))),
        }
    }
}

impl<'de> Deserialize<'de> for TrajectorySelection {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const EXPECTED: &str = "expected \"none\", \"all\" or a list of run ids";
        match toml::Value::deserialize(d)? {
            toml::Value::String(name) => match name.as_str() {
                "none" => Ok(TrajectorySelection::None),
                "all" => Ok(TrajectorySelection::All),
                other => Err(custom(format!("`{other}`: {EXPECTED}"))),
            },
            v @ toml::Value::Array(_) => v
                .try_into::<Vec<u64>>()
                .map(TrajectorySelection::Runs)
                .map_err(|_| custom(format!("run ids are whole numbers >= 0: {EXPECTED}"))),
            other => Err(custom(format!("invalid value {other}: {EXPECTED}"))),
        }
    }
}
