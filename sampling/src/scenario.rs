//! The scenario file: its serde structure, its validation, and its
//! expansion into runs.
//!
//! Every error names the file, the line and the key (`file:line: key: what`).
//! Unknown keys are errors (a misspelt key silently ignored would change a
//! published result).

use engine::initial::{dodecahedron_directions, flat_spin, state_from_attitude};
use engine::integrator::Dop853Options;
use engine::{Body, DipoleField, DipoleKind, ModelSwitches, OrbitElements, Params, RunConfig, StateVector};
use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use thiserror::Error;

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

/// A number of the scenario: a fixed value, or a factorial dimension.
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

/// The scenario as written (DESIGN.md's format; numbers fixed or `levels`).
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
    /// Design (only the fixed subset is read here).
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
    /// `[[cells]]`: explicit parameter sets, each a label and dotted keys
    /// that override the base scenario (e.g. MODEL.md's three prograde
    /// cells). Default: one cell, the base itself.
    #[serde(default)]
    pub cells: Vec<toml::Table>,
    /// The cells resolved against the base (filled by [`Scenario::parse`]).
    #[serde(skip)]
    expanded: Vec<Scenario>,
}

fn one() -> f64 {
    1.0
}

fn zero() -> Number {
    Number::Fixed(0.0)
}

/// `[sampling]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    /// `factorial` (the only design of the fixed subset).
    #[serde(default)]
    pub design: Option<String>,
    /// Runs of a random design (not read yet).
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
    pub inertia_kg_m2: [f64; 3],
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
    /// diagonal: the diagonal, S m^4.
    pub diagonal_s_m4: Option<[f64; 3]>,
    /// full: the symmetric matrix, S m^4.
    pub full_s_m4: Option<[[f64; 3]; 3]>,
}

/// A direction in body axes: a name or a vector.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum BodyDirection {
    /// `x`, `y`, `z` or `d` = (x + y + z)/sqrt 3.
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
    /// `dodecahedron` (20 runs) or `isotropic` (not in the fixed subset).
    Named(String),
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

/// `[integrator]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSection {
    /// Relative tolerance. Default: the engine's.
    pub rtol: Option<f64>,
    /// Absolute tolerance. Default: the engine's.
    pub atol: Option<f64>,
}

/// One fully specified run: everything the engine needs.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Index in the design, 0-based.
    pub run_id: u64,
    /// The scenario seed (no random draws in the fixed subset).
    pub seed: u64,
    /// Group label.
    pub group: String,
    /// The model's parameters, validated.
    pub params: Params,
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
}

/// One factorial cell's values: every `levels` resolved to one level.
#[derive(Clone, Debug, PartialEq)]
struct Resolved {
    altitude_km: f64,
    inclination_deg: f64,
    raan_deg: f64,
    u0_deg: f64,
    scale_s_m4: Option<f64>,
    moment: Option<(f64, BodyDirection)>,
    omega_deg_s: Option<f64>,
    /// `key=value` of every factor, for the group label.
    label: Vec<String>,
}

/// The factors of a scenario, in file-independent fixed order: dotted key and
/// number of levels (1 for a fixed value).
fn factor_counts(s: &Scenario) -> Vec<usize> {
    let n = |x: &Number| match x {
        Number::Fixed(_) => 1,
        Number::Levels { levels } => levels.len(),
    };
    let mut counts =
        vec![n(&s.orbit.altitude_km), n(&s.orbit.inclination_deg), n(&s.orbit.raan_deg), n(&s.orbit.u0_deg)];
    counts.push(s.body.magnetic_tensor.scale_s_m4.as_ref().map_or(1, n));
    counts.push(s.body.residual_moment.as_ref().map_or(1, |m| n(&m.magnitude_a_m2)));
    counts.push(s.body.residual_moment.as_ref().map_or(1, |m| match &m.direction {
        Choice::Fixed(_) => 1,
        Choice::Levels { levels } => levels.len(),
    }));
    counts.push(s.initial.omega_deg_s.as_ref().map_or(1, n));
    counts
}

/// The short name of a dotted key (its last part), for labels.
fn short(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

fn pick(key: &str, x: &Number, index: usize, label: &mut Vec<String>) -> f64 {
    match x {
        Number::Fixed(v) => *v,
        Number::Levels { levels } => {
            label.push(format!("{}={}", short(key), levels[index]));
            levels[index]
        }
    }
}

impl BodyDirection {
    fn label(&self) -> String {
        match self {
            BodyDirection::Named(n) => n.clone(),
            BodyDirection::Vector(v) => format!("[{},{},{}]", v[0], v[1], v[2]),
        }
    }
}

impl Scenario {
    /// Parses a scenario's text; `file` names it in messages. Every cell
    /// and every combination of levels is checked here, so a scenario that
    /// parses expands without error.
    pub fn parse(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let mut scenario: Scenario = toml::from_str(text).map_err(|e| from_toml_error(&e, text, file))?;
        if scenario.cells.is_empty() {
            scenario.check_all(text, file, "")?;
            scenario.expanded = vec![scenario.clone()];
        } else {
            let mut expanded = Vec::new();
            for i in 0..scenario.cells.len() {
                let cell = scenario.cell(i, text, file)?;
                cell.check_all(text, file, &format!("cells[{i}]: "))?;
                expanded.push(cell);
            }
            scenario.expanded = expanded;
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

    fn combinations(&self) -> usize {
        factor_counts(self).iter().product()
    }

    /// Combination `c` of the levels (first factor slowest).
    fn resolve(&self, c: usize) -> Resolved {
        let counts = factor_counts(self);
        let mut idx = vec![0; counts.len()];
        let mut rest = c;
        for f in (0..counts.len()).rev() {
            idx[f] = rest % counts[f];
            rest /= counts[f];
        }
        let mut label = Vec::new();
        let o = &self.orbit;
        let altitude_km = pick("orbit.altitude_km", &o.altitude_km, idx[0], &mut label);
        let inclination_deg = pick("orbit.inclination_deg", &o.inclination_deg, idx[1], &mut label);
        let raan_deg = pick("orbit.raan_deg", &o.raan_deg, idx[2], &mut label);
        let u0_deg = pick("orbit.u0_deg", &o.u0_deg, idx[3], &mut label);
        let scale_s_m4 =
            self.body.magnetic_tensor.scale_s_m4.as_ref().map(|x| pick("scale_s_m4", x, idx[4], &mut label));
        let moment = self.body.residual_moment.as_ref().map(|m| {
            let magnitude = pick("magnitude_a_m2", &m.magnitude_a_m2, idx[5], &mut label);
            let dir = match &m.direction {
                Choice::Fixed(d) => d.clone(),
                Choice::Levels { levels } => {
                    label.push(format!("direction={}", levels[idx[6]].label()));
                    levels[idx[6]].clone()
                }
            };
            (magnitude, dir)
        });
        let omega_deg_s =
            self.initial.omega_deg_s.as_ref().map(|x| pick("omega_deg_s", x, idx[7], &mut label));
        Resolved { altitude_km, inclination_deg, raan_deg, u0_deg, scale_s_m4, moment, omega_deg_s, label }
    }

    fn check_all(&self, text: &str, file: &str, prefix: &str) -> Result<(), ScenarioError> {
        let counts = factor_counts(self);
        if let Some(pos) = counts.iter().position(|&n| n == 0) {
            let key = [
                "orbit.altitude_km",
                "orbit.inclination_deg",
                "orbit.raan_deg",
                "orbit.u0_deg",
                "body.magnetic_tensor.scale_s_m4",
                "body.residual_moment.magnitude_a_m2",
                "body.residual_moment.direction",
                "initial.omega_deg_s",
            ][pos];
            return Err(Self::err(text, file, key, "levels must not be empty"));
        }
        for c in 0..self.combinations() {
            self.validate(&self.resolve(c), text, file).map_err(|mut e| {
                e.message = format!("{prefix}{}", e.message);
                e
            })?;
        }
        Ok(())
    }

    fn err(text: &str, file: &str, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: file.into(),
            line: line_of_key(text, key),
            key: key.into(),
            message: message.into(),
        }
    }
    /// The physical checks that serde cannot do, each naming its key.
    fn validate(&self, r: &Resolved, text: &str, file: &str) -> Result<(), ScenarioError> {
        let e = |key: &str, msg: String| Err(Self::err(text, file, key, msg));
        let finite = |key: &str, x: f64| -> Result<(), ScenarioError> {
            if x.is_finite() {
                Ok(())
            } else {
                Err(Self::err(text, file, key, format!("must be a finite number, got {x}")))
            }
        };
        finite("horizon_years", self.horizon_years)?;
        if self.horizon_years <= 0.0 {
            return e("horizon_years", format!("must be positive, got {}", self.horizon_years));
        }
        finite("sample_interval_days", self.sample_interval_days)?;
        if self.sample_interval_days <= 0.0 {
            return e("sample_interval_days", format!("must be positive, got {}", self.sample_interval_days));
        }
        if let Some(design) = &self.sampling.design
            && design != "factorial"
        {
            return e(
                "sampling.design",
                format!(
                    "design `{design}` is not supported yet: this version reads fixed-value scenarios (factorial)"
                ),
            );
        }
        finite("orbit.altitude_km", r.altitude_km)?;
        if r.altitude_km <= 0.0 {
            return e("orbit.altitude_km", format!("must be above the surface, got {} km", r.altitude_km));
        }
        finite("orbit.inclination_deg", r.inclination_deg)?;
        if !(0.0..=180.0).contains(&r.inclination_deg) {
            return e("orbit.inclination_deg", format!("must be within 0..180, got {}", r.inclination_deg));
        }
        finite("orbit.raan_deg", r.raan_deg)?;
        finite("orbit.u0_deg", r.u0_deg)?;
        for x in self.body.inertia_kg_m2 {
            finite("body.inertia_kg_m2", x)?;
        }
        let t = &self.body.magnetic_tensor;
        match t.kind.as_str() {
            "spherical" if r.scale_s_m4.is_none() => {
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
        if let Some((magnitude, direction)) = &r.moment {
            finite("body.residual_moment.magnitude_a_m2", *magnitude)?;
            if *magnitude < 0.0 {
                return e("body.residual_moment.magnitude_a_m2", format!("must be >= 0, got {magnitude}"));
            }
            match direction {
                BodyDirection::Named(n) if !["x", "y", "z", "d"].contains(&n.as_str()) => {
                    return e(
                        "body.residual_moment.direction",
                        format!("unknown direction `{n}`, expected x, y, z, d or [mx, my, mz]"),
                    );
                }
                BodyDirection::Vector(v)
                    if !(v.iter().all(|x| x.is_finite()) && Vector3::from(*v).norm() > 0.0) =>
                {
                    return e("body.residual_moment.direction", "must be a finite, nonzero vector".into());
                }
                _ => {}
            }
        }
        // The body as a whole (triangle inequality, tensor definiteness).
        self.body(r).validate().map_err(|err| {
            let key = match err {
                engine::body::BodyError::NonFinite { what: "magnetic tensor" }
                | engine::body::BodyError::AsymmetricTensor
                | engine::body::BodyError::IndefiniteTensor(_) => "body.magnetic_tensor",
                _ => "body.inertia_kg_m2",
            };
            Self::err(text, file, key, err.to_string())
        })?;
        let i = &self.initial;
        match (i.omega_body_deg_s, i.attitude_quaternion) {
            (Some(w), Some(q)) => {
                if i.omega_deg_s.is_some() || i.direction.is_some() {
                    return e(
                        "initial",
                        "give either omega_deg_s with direction, or omega_body_deg_s with attitude_quaternion".into(),
                    );
                }
                for x in w {
                    finite("initial.omega_body_deg_s", x)?;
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
                let Some(w) = r.omega_deg_s else {
                    return e("initial.omega_deg_s", "is required (the flat-spin rate, deg/s)".into());
                };
                finite("initial.omega_deg_s", w)?;
                if w < 0.0 {
                    return e("initial.omega_deg_s", format!("must be >= 0, got {w}"));
                }
                match &i.direction {
                    None => return e("initial.direction", "is required".into()),
                    Some(InitialDirection::Named(n)) if n != "dodecahedron" => {
                        return e(
                            "initial.direction",
                            format!(
                                "`{n}` is not supported in this version; use \"dodecahedron\" or {{ rho_deg = .., sigma_deg = .. }}"
                            ),
                        );
                    }
                    Some(InitialDirection::Angles { rho_deg, sigma_deg }) => {
                        finite("initial.direction", *rho_deg)?;
                        finite("initial.direction", *sigma_deg)?;
                        if !(0.0..=180.0).contains(rho_deg) {
                            return e(
                                "initial.direction",
                                format!("rho_deg must be within 0..180, got {rho_deg}"),
                            );
                        }
                    }
                    _ => {}
                }
            }
        }
        if self.model.dipole_sign != 1.0 && self.model.dipole_sign != -1.0 {
            return e("model.dipole_sign", format!("must be -1 or +1, got {}", self.model.dipole_sign));
        }
        finite("model.dipole_longitude_deg", self.model.dipole_longitude_deg)?;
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

    /// The body in SI, body axes.
    fn body(&self, r: &Resolved) -> Body {
        let t = &self.body.magnetic_tensor;
        let magnetic_tensor = match t.kind.as_str() {
            "spherical" => Matrix3::identity() * r.scale_s_m4.unwrap_or(0.0),
            "diagonal" => Matrix3::from_diagonal(&Vector3::from(t.diagonal_s_m4.unwrap_or_default())),
            _ => {
                let f = t.full_s_m4.unwrap_or_default();
                Matrix3::from_fn(|i, j| f[i][j])
            }
        };
        let residual_moment = match &r.moment {
            None => Vector3::zeros(),
            Some((magnitude, direction)) => {
                let dir = match direction {
                    BodyDirection::Named(n) => match n.as_str() {
                        "x" => Vector3::x(),
                        "y" => Vector3::y(),
                        "z" => Vector3::z(),
                        _ => Vector3::new(1.0, 1.0, 1.0) / 3f64.sqrt(),
                    },
                    BodyDirection::Vector(v) => Vector3::from(*v).normalize(),
                };
                dir * *magnitude
            }
        };
        Body { inertia: Vector3::from(self.body.inertia_kg_m2), magnetic_tensor, residual_moment }
    }

    /// The initial directions of K, (rho, sigma) in degrees, one per run.
    fn directions(&self) -> Vec<(f64, f64)> {
        match &self.initial.direction {
            Some(InitialDirection::Angles { rho_deg, sigma_deg }) => vec![(*rho_deg, *sigma_deg)],
            Some(InitialDirection::Named(_)) => dodecahedron_directions().to_vec(),
            None => vec![(f64::NAN, f64::NAN)],
        }
    }

    /// How many runs the scenario expands to.
    pub fn run_count(&self) -> u64 {
        self.expanded.iter().map(|c| (c.combinations() * c.directions().len()) as u64).sum()
    }

    /// The number of groups (cells times combinations of levels).
    pub fn group_count(&self) -> usize {
        self.expanded.iter().map(Scenario::combinations).sum()
    }

    /// Run `run_id` alone (equal to row `run_id` of [`Scenario::runs`]).
    /// Runs are ordered by cell (file order), then by combination of levels
    /// (the first factor slowest: altitude, inclination, RAAN, u0, tensor
    /// scale, moment magnitude, moment direction, spin rate), then by
    /// initial direction (fastest).
    pub fn run(&self, run_id: u64) -> Option<RunSpec> {
        let mut k = run_id as usize;
        for cell in &self.expanded {
            let dirs = cell.directions();
            let n = cell.combinations() * dirs.len();
            if k < n {
                return Some(cell.build(run_id, self.seed, k / dirs.len(), dirs[k % dirs.len()]));
            }
            k -= n;
        }
        None
    }

    fn build(&self, run_id: u64, seed: u64, combination: usize, (rho, sigma): (f64, f64)) -> RunSpec {
        let r = self.resolve(combination);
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
        let params = Params::new(&elements, self.body(&r), field, switches).expect("validated at parse time");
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
            ..RunConfig::default()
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
            initial_state,
            omega_initial_deg_s,
            rho0_deg,
            sigma0_deg,
            config,
        }
    }

    /// Every run, in run-index order.
    pub fn runs(&self) -> Vec<RunSpec> {
        (0..self.run_count()).filter_map(|k| self.run(k)).collect()
    }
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
