//! A cell's designs and runs: its factors and levels, its unit points,
//! resolving a run's values from their source, and building the run. Works
//! on one cell's [`ScenarioFile`] (the base with the cell's keys set);
//! numbering runs across cells is the plan's.

use engine::initial::{dodecahedron_directions, flat_spin, state_from_attitude};
use engine::integrator::Dop853Options;
use engine::{Body, DipoleField, ModelSwitches, Orbit, OrbitElements, RunConfig};
use nalgebra::{Matrix3, Vector3};
use rand_chacha::ChaCha20Rng;

use crate::directions::{fibonacci, isotropic_from_unit, uniform_rotation, unit_vector};
use crate::factor::{Factor, FactorValue, Value};
use crate::seeds::{DESIGN_STREAM, stream, uniform01};
use crate::spec::{DesignPosition, RunSpec};

use super::correlations::{Pair, impose};
use super::file::*;

/// One cell of a scenario: its scenario and, for the stratified designs,
/// its unit points.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Cell {
    /// The base scenario with the cell's keys (or the object's row) set.
    pub(super) file: ScenarioFile,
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

/// The node's right ascension (deg, 0 to 360) whose local time at `epoch`
/// is `ltan_hours`: the Sun's right ascension plus 15 deg per hour from
/// noon ([`engine::sun`]'s ephemeris, 0.01 deg). `epoch` is checked at
/// parse.
fn node_of_local_time(ltan_hours: f64, epoch: &str) -> f64 {
    let jd = engine::time::Epoch::parse(epoch).expect("checked at parse").julian_date();
    let [x, y, _] = engine::sun::SunPosition::at(jd).direction;
    (y.atan2(x).to_degrees() + 15.0 * (ltan_hours - 12.0)).rem_euclid(360.0)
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
    /// The shape's numbers (NaN where not given).
    pub(super) shape: super::shape::ShapeNumbers,
    /// The moment vector, A m^2 (body axes), and its magnitude.
    pub(super) moment: Option<Vector3<f64>>,
    pub(super) moment_magnitude: Option<f64>,
    pub(super) omega_deg_s: Option<f64>,
    /// Body z's angle from K and K's azimuth about it, deg (a nutated spin).
    pub(super) nutation: Option<(f64, f64)>,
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

impl ScenarioFile {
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
            Factor::PanelTilt => b.shape.as_ref().and_then(|s| s.panel_tilt_deg.as_ref()),
            Factor::ComOffset => b.shape.as_ref().and_then(|s| s.com_offset_m.as_ref()),
            Factor::Specular => b.shape.as_ref().and_then(|s| s.specular.as_ref()),
            Factor::Diffuse => b.shape.as_ref().and_then(|s| s.diffuse.as_ref()),
            Factor::PanelSpecular => b.shape.as_ref().and_then(|s| s.panel_specular.as_ref()),
            Factor::PanelDiffuse => b.shape.as_ref().and_then(|s| s.panel_diffuse.as_ref()),
            Factor::Nutation => self.initial.nutation_deg.as_ref(),
            Factor::NutationAzimuth => self.initial.nutation_azimuth_deg.as_ref(),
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
    /// of all [`ScenarioFile::inputs`]).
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

    /// The keys of the numbers drawn from a distribution (those a grid or a
    /// correlation can name), in unit-coordinate order.
    pub(super) fn drawn_numbers(&self) -> Vec<&'static str> {
        self.inputs()
            .into_iter()
            .filter(|(f, r)| r.len() == 1 && self.number(*f).is_some_and(|n| n.distribution().is_some()))
            .map(|(f, _)| f.key())
            .collect()
    }

    /// The unit coordinate of the drawn number whose key is `key`.
    pub(super) fn coordinate_of(&self, key: &str) -> Option<usize> {
        self.inputs().into_iter().find(|(f, r)| f.key() == key && r.len() == 1).map(|(_, r)| r.start)
    }

    /// `[[sampling.correlations]]` as pairs of unit coordinates (those
    /// whose keys are not drawn numbers are left out here: the checks
    /// refuse them at parse).
    pub(super) fn correlation_pairs(&self) -> Vec<Pair> {
        self.sampling
            .correlations
            .iter()
            .filter_map(|c| {
                let [a, b] = [c.factors.first()?, c.factors.get(1)?].map(|k| self.coordinate_of(k));
                Some(Pair { a: a?, b: b?, spearman: c.spearman })
            })
            .collect()
    }

    /// Whether K's initial direction is drawn per run (isotropic, or in a
    /// cone): a factor of two uniforms.
    pub(super) fn drawn_initial(&self) -> bool {
        matches!(&self.initial.direction, Some(InitialDirection::Isotropic | InitialDirection::Cone { .. }))
    }

    /// How many initial directions [`ScenarioFile::directions`] gives, without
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
            Design::Morris => "sampling.trajectories",
            _ => "sampling.runs",
        }
    }

    /// The initial directions crossed with every design point.
    pub(super) fn directions(&self) -> Vec<(f64, f64)> {
        match &self.initial.direction {
            Some(InitialDirection::Angles { rho_deg, sigma_deg }) => vec![(*rho_deg, *sigma_deg)],
            Some(InitialDirection::Fibonacci { fibonacci: n }) => fibonacci(*n),
            Some(InitialDirection::Vector { vector: v }) => {
                vec![crate::directions::angles_of(&Vector3::from(*v).normalize())]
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
            Design::Grid => {
                let levels = self.sampling.levels.unwrap_or(0) as usize;
                levels.saturating_mul(levels).saturating_mul(self.sampling.runs.unwrap_or(0) as usize)
            }
            Design::Morris => {
                (self.sampling.trajectories.unwrap_or(0) as usize).saturating_mul(self.inputs().len() + 1)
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
                impose(&mut cols, &self.correlation_pairs(), &mut rng);
                (0..n).map(|k| cols.iter().map(|c| c[k]).collect()).collect()
            }
            // A grid: its two numbers at the centres of `levels` strata each,
            // the first fastest, `runs` points per grid point; the other
            // coordinates drawn from the design stream.
            Design::Grid => {
                let levels = self.sampling.levels.unwrap_or(0) as usize;
                let axes: Vec<Option<usize>> =
                    self.sampling.grid.iter().map(|k| self.coordinate_of(k)).collect();
                let mut rng = stream(seed, DESIGN_STREAM - cell);
                let mut points = Vec::with_capacity(self.points());
                for g in 0..levels * levels {
                    let at = [g % levels, g / levels].map(|i| (i as f64 + 0.5) / levels as f64);
                    for _ in 0..n {
                        let point: Vec<f64> = (0..d)
                            .map(|c| match axes.iter().position(|a| *a == Some(c)) {
                                Some(axis) => at[axis],
                                None => uniform01(&mut rng),
                            })
                            .collect();
                        points.push(point);
                    }
                }
                points
            }
            // Correlated Monte Carlo: the whole sample is drawn at once (from
            // the design stream) so that it can be reordered.
            Design::MonteCarlo if !self.sampling.correlations.is_empty() => {
                let mut rng = stream(seed, DESIGN_STREAM - cell);
                let mut cols: Vec<Vec<f64>> =
                    (0..d).map(|_| (0..n).map(|_| uniform01(&mut rng)).collect()).collect();
                impose(&mut cols, &self.correlation_pairs(), &mut rng);
                (0..n).map(|k| cols.iter().map(|c| c[k]).collect()).collect()
            }
            Design::Sobol => (0..n).map(|k| sobol_point(k, 0, d, scramble)).collect(),
            Design::Morris => self.morris_points(&mut stream(seed, DESIGN_STREAM - cell)),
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

    /// The points of a Morris design (Morris 1991): per trajectory, each
    /// input's two levels `l` and `l + p/2` of a grid of `p` (`l` uniform
    /// below `p/2`), a start at either, and the inputs moved to their other
    /// level one at a time in a uniformly random order, so that trajectory
    /// `t` has k + 1 points and each step moves one input by half the
    /// grid (up or down). Level `l` is the unit coordinate `(l + 1/2) / p`,
    /// the centre of the l-th of p equal-probability strata (the grid's
    /// ends are then quantiles inside the distribution, never its infinite
    /// tails); both coordinates of an isotropic direction move together.
    /// Trajectories are drawn in order from `rng`, each taking the same
    /// number of draws, so the first r of a larger design are these.
    fn morris_points(&self, rng: &mut rand_chacha::ChaCha20Rng) -> Vec<Vec<f64>> {
        let inputs = self.inputs();
        let d = self.dimension();
        let p = self.sampling.levels.unwrap_or(MORRIS_LEVELS) as usize;
        let half = p / 2;
        let r = self.sampling.trajectories.unwrap_or(0) as usize;
        let level = |l: usize| (l as f64 + 0.5) / p as f64;
        let mut points = Vec::with_capacity(self.points());
        for _ in 0..r {
            // Each coordinate's lower level and whether the input starts high.
            let low: Vec<usize> =
                (0..d).map(|_| ((uniform01(rng) * half as f64) as usize).min(half - 1)).collect();
            let mut high: Vec<bool> = inputs.iter().map(|_| uniform01(rng) < 0.5).collect();
            let mut order: Vec<usize> = (0..inputs.len()).collect();
            for i in (1..order.len()).rev() {
                let j = ((uniform01(rng) * (i + 1) as f64) as usize).min(i);
                order.swap(i, j);
            }
            let point = |high: &[bool]| {
                let mut x = vec![0.0; d];
                for ((_, coordinates), &up) in inputs.iter().zip(high) {
                    for c in coordinates.clone() {
                        x[c] = level(low[c] + if up { half } else { 0 });
                    }
                }
                x
            };
            points.push(point(&high));
            for &i in &order {
                high[i] = !high[i];
                points.push(point(&high));
            }
        }
        points
    }

    /// The input that step `step` (1 to k) of a Morris trajectory moves,
    /// and whether up: from the design's points (`points` of this cell).
    pub(super) fn morris_move(
        points: &[Vec<f64>],
        inputs: &[(Factor, std::ops::Range<usize>)],
        point: usize,
    ) -> Option<Factor> {
        let (before, after) = (points.get(point.checked_sub(1)?)?, points.get(point)?);
        inputs.iter().find(|(_, c)| before[c.start] != after[c.start]).map(|(f, _)| *f)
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
            shape: super::shape::ShapeNumbers::of(|_| f64::NAN),
            moment: None,
            moment_magnitude: None,
            omega_deg_s: None,
            nutation: None,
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
        r.raan_deg = match (self.orbit.ltan_hours, &self.orbit.epoch) {
            (Some(ltan), Some(epoch)) => node_of_local_time(ltan, epoch),
            _ => value(Factor::Raan),
        };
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
        r.nutation = self.number(Factor::Nutation).map(|_| {
            let azimuth =
                self.number(Factor::NutationAzimuth).map_or(0.0, |_| value(Factor::NutationAzimuth));
            (value(Factor::Nutation), azimuth)
        });
        r.tensor_factor = self.number(Factor::TensorFactor).map(|_| value(Factor::TensorFactor));
        r.shape = super::shape::ShapeNumbers::of(value);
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
            shape: self.body.shape.as_ref().map_or_else(Vec::new, |s| s.facets(&r.shape)),
            sides: self.body.shape.as_ref().map_or_else(Vec::new, |s| s.sides(&r.shape)),
            // Only a run that shades itself carries the outlines (checked
            // at parse: its shape has them).
            outlines: match &self.body.shape {
                Some(s) if self.model.radiation && self.model.self_shadowing => {
                    s.outlines(&r.shape).unwrap_or_default()
                }
                _ => Vec::new(),
            },
        }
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
            epoch: self.orbit.epoch.clone(),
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
                    let orbit = Orbit::new(&elements);
                    // A measured axis is placed by the run's own orbit frame.
                    let (rho, sigma) = match &i.direction {
                        Some(InitialDirection::Inertial { ra_deg, dec_deg }) => {
                            crate::directions::inertial_to_orbit(*ra_deg, *dec_deg, &orbit)
                        }
                        _ => (rho, sigma),
                    };
                    let y = match r.nutation {
                        Some(nutation) => {
                            let inertia = Vector3::from(r.inertia);
                            engine::initial::nutated_spin(&orbit, (rho, sigma), w, &inertia, nutation)
                        }
                        None => flat_spin(&orbit, rho, sigma, w),
                    };
                    (y, w, rho, sigma)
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
            averaging: (self.integrator.averaging != Some(AveragingMode::Off)).then(|| {
                // The spin angle at the hand-over, then the precession
                // angle (an axisymmetric body's): from a stream of the
                // run's own seed word, apart from its draws.
                let mut angles = stream(seed, 0);
                let two_pi = 2.0 * std::f64::consts::PI;
                let phase = two_pi * uniform01(&mut angles);
                let precession_phase = two_pi * uniform01(&mut angles);
                let threshold = self.integrator.averaging_threshold.unwrap_or(DEFAULT_AVERAGING_THRESHOLD);
                engine::averaged::Averaging { threshold, phase, precession_phase }
            }),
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
    pub(super) fn model_of_cell(&self) -> (DipoleField, ModelSwitches) {
        let m = &self.model;
        let igrf = (m.field == FieldKind::Igrf).then(|| engine::field::IgrfChoice {
            epoch: self.orbit.epoch.clone().unwrap_or_default(),
            degree: m.igrf_degree,
            evaluation: m.igrf_evaluation.unwrap_or_default(),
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
            radiation: m.radiation,
            thermal_reemission: m.thermal_reemission,
            self_shadowing: m.self_shadowing,
        };
        (field, switches)
    }

    /// How many facets each run of this cell has (the lanes of a batch
    /// must have as many).
    pub(super) fn facet_count(&self) -> usize {
        self.body.shape.as_ref().map_or(0, |s| s.facet_count())
    }
}

impl Cell {
    pub(super) fn run_count(&self) -> u64 {
        self.file.points() as u64 * self.directions.len() as u64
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
