//! The torques averaged over a fast spin (issue "Fast spinners"; the
//! derivation is in docs/model.md, "Spin averaging").
//!
//! A body spinning at `omega` about its principal axis `k`, that axis along
//! the unit vector `s` (inertial), turns its body-fixed quantities about `s`
//! once a spin period. Over a period short beside the orbit's, the field
//! `B`, its rate `dB/dt` and the vertical `r` are fixed in inertial axes,
//! and each torque is linear in a body tensor seen from inertial axes,
//! `R T R^T` (the eddy tensor F, the inertia J), or in a body vector `R m`
//! (the residual moment). Averaged over the spin angle, a body tensor keeps
//! its component along the axis and becomes isotropic across it:
//!
//! ```text
//! <R T R^T> = T_kk s s^T + (tr T - T_kk) / 2 (I - s s^T)
//! ```
//!
//! (the off-diagonal terms that couple the axis to the plane across it, and
//! those within that plane, average to zero), and a body vector keeps its
//! component along the axis: `<R m> = m_k s`. So, exactly for a uniform
//! spin about a fixed axis:
//!
//! - eddy currents: `<M_EC> = [F~ (omega s x B - dB/dt)] x B`, F~ the
//!   averaged tensor, all in inertial axes;
//! - gravity gradient: `<M_G> = 3 mu / R^3 (J_k - J_perp) (s . r) (r x s)`,
//!   `J_perp` the mean of the two other principal moments;
//! - residual dipole: `<M_M> = m_k (s x B)`.
//!
//! The three are what the spin-averaged dynamics integrate (`dK/dt` =
//! the averaged torque, K = J_k omega s); the functions here are in
//! inertial axes and plain `f64`.

use nalgebra::{Matrix3, Vector3};

mod precessing;

/// `<R T R^T>` over a spin about body axis `k` lying along the unit `s`
/// (inertial): `T`'s component along the axis kept, the rest made isotropic
/// across it. `tensor` is in body axes.
pub fn averaged_tensor(tensor: &Matrix3<f64>, k: usize, s: &Vector3<f64>) -> Matrix3<f64> {
    let along = tensor[(k, k)];
    let across = (tensor.trace() - along) / 2.0;
    let ss = s * s.transpose();
    ss * along + (Matrix3::identity() - ss) * across
}

/// The eddy-current torque averaged over the spin, N m, inertial axes:
/// `[F~ (omega s x B - dB/dt)] x B` with `averaged` = F~
/// ([`averaged_tensor`] of F), `omega` the spin rate (rad/s, positive about
/// `s`), `field` B (T) and `field_rate` dB/dt (T/s).
pub fn eddy_current_torque(
    averaged: &Matrix3<f64>,
    omega: f64,
    s: &Vector3<f64>,
    field: &Vector3<f64>,
    field_rate: &Vector3<f64>,
) -> Vector3<f64> {
    (averaged * ((s * omega).cross(field) - field_rate)).cross(field)
}

/// The gravity-gradient torque averaged over the spin, N m, inertial axes:
/// `3 mu / R^3 (J_k - J_perp) (s . r) (r x s)` for the principal moments
/// `inertia` (body), the spin axis `k` along `s`, the unit vertical
/// `vertical` and `three_mu_over_r3` = 3 mu / R^3.
pub fn gravity_gradient_torque(
    inertia: &Vector3<f64>,
    k: usize,
    s: &Vector3<f64>,
    vertical: &Vector3<f64>,
    three_mu_over_r3: f64,
) -> Vector3<f64> {
    let across = (inertia.sum() - inertia[k]) / 2.0;
    vertical.cross(s) * (three_mu_over_r3 * (inertia[k] - across) * s.dot(vertical))
}

/// The residual dipole's torque averaged over the spin, N m, inertial axes:
/// `m_k (s x B)` for the body moment `moment` (A m^2).
pub fn residual_dipole_torque(
    moment: &Vector3<f64>,
    k: usize,
    s: &Vector3<f64>,
    field: &Vector3<f64>,
) -> Vector3<f64> {
    s.cross(field) * moment[k]
}

/// The e-folding time (s) of a sphere's spin, J / (M <|B_perp|^2>): a
/// body with an isotropic tensor M (S m^4) and moment of inertia J (kg
/// m^2) loses `M |B_perp|^2 omega` of angular momentum a second along its
/// spin (the averaged eddy torque's component along `s`, without dB/dt),
/// `mean_b_perp2` the mean of |B_perp|^2 (T^2) over the orbit.
pub fn sphere_efold_s(inertia: f64, tensor: f64, mean_b_perp2: f64) -> f64 {
    inertia / (tensor * mean_b_perp2)
}

/// A sphere shell's eddy-current tensor, S m^4: `(2 pi / 15) sigma (b^5 -
/// a^5)` for inner and outer radii `a` < `b` (m) and conductivity `sigma`
/// (S/m); `a = 0` for a solid sphere.
pub fn sphere_tensor(sigma: f64, inner_m: f64, outer_m: f64) -> f64 {
    2.0 * std::f64::consts::PI / 15.0 * sigma * (outer_m.powi(5) - inner_m.powi(5))
}

/// When and how a run is spin-averaged: averaged while omega / omega_0
/// stays above `threshold`, then handed over to the full model with the
/// spin angle `phase` (rad; the run's own draw).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Averaging {
    /// The omega / omega_0 below which the full model takes over.
    pub threshold: f64,
    /// The spin angle at the hand-over, rad.
    pub phase: f64,
    /// The precession angle at the hand-over of an axisymmetric body's
    /// free precession, rad (the spin angle is then about its axis).
    #[serde(default)]
    pub precession_phase: f64,
}

/// The averaged dynamics of one run: dK/dt = <M>, K the angular momentum
/// in inertial axes, for a spin about principal axis `k`, positive
/// (`sign` 1: body axis k along K) or negative (-1: against it).
pub(crate) struct AveragedSystem<'a> {
    model: &'a crate::kernel::ModelLanes<f64>,
    k: usize,
    sign: f64,
    inertia: Vector3<f64>,
    tensor: Matrix3<f64>,
    /// The moment with its axial component signed as the spin: its mean
    /// is `moment[k] s`.
    moment: Vector3<f64>,
}

impl<'a> AveragedSystem<'a> {
    pub(crate) fn new(model: &'a crate::kernel::ModelLanes<f64>, k: usize, sign: f64) -> Self {
        let (d, o) = (model.tensor.diagonal, model.tensor.off);
        let tensor = Matrix3::new(d.x, o.x, o.y, o.x, d.y, o.z, o.y, o.z, d.z);
        let mut moment = Vector3::from(model.moment);
        moment[k] *= sign;
        Self { model, k, sign, inertia: model.inertia.into(), tensor, moment }
    }

    /// The spin axis, the spin rate (rad/s) and the orbit point at time `t`
    /// for the angular momentum `y`.
    fn spin(&self, t: f64, y: &[f64; 3]) -> (Vector3<f64>, f64, crate::orbit::OrbitPoint<f64>) {
        let kv = Vector3::from(*y);
        let h = kv.norm();
        let p = self.model.orbit.point(self.model.orbit.node_angle(t), t);
        (kv / h, h / self.inertia[self.k], p)
    }

    /// The observables of the averaged state `y` at `t` (s): omega, rho and
    /// sigma from K; theta exactly (the spin axis is K); delta as the
    /// spin's mean (90 deg when the smallest axis turns across the spin,
    /// its angle to the vertical when the spin is about it); delta_m the
    /// angle between the field and the moment's mean `m_k s` (NaN when that
    /// is zero).
    pub(crate) fn observe(&self, t: f64, y: &[f64; 3]) -> crate::observables::ObservablesLanes<f64> {
        let (s, omega, p) = self.spin(t, y);
        let v = Vector3::from;
        let (normal, node, along, radial) = (v(p.normal), v(p.node), v(p.along), v(p.radial));
        let deg = 180.0 / std::f64::consts::PI;
        let angle = |a: &Vector3<f64>, b: &Vector3<f64>| crate::observables::angle_between(a, b) * deg;
        let smallest = crate::body::smallest_axis_of(&self.inertia);
        let sigma = crate::observables::wrap_degrees(s.dot(&along).atan2(s.dot(&node)) * deg);
        let axis = s * self.sign;
        let (theta, delta) =
            if smallest == self.k { (angle(&axis, &s), angle(&axis, &radial)) } else { (90.0, 90.0) };
        let delta_m = if self.moment[self.k] == 0.0 {
            f64::NAN
        } else {
            let (b, _) = self.model.field(t, &p, false);
            angle(&v(b), &(s * self.moment[self.k]))
        };
        let momentum = self.inertia[self.k] * omega;
        crate::observables::ObservablesLanes {
            omega_ratio: omega / self.model.mean_motion,
            rho_deg: angle(&s, &normal),
            sigma_deg: sigma,
            theta_deg: theta,
            delta_deg: delta,
            delta_m_deg: delta_m,
            kinetic_energy_j: 0.5 * momentum * omega,
            angular_momentum_nms: momentum,
            shadow: match &self.model.radiation {
                Some(radiation) => 1.0 - radiation.sunlight(t, &p, self.model.orbit.radius).2,
                None => f64::NAN,
            },
        }
    }

    /// The attitude (body to inertial) of a spin about body axis `k` along
    /// the unit `s` (against it for a negative spin), turned by `phase`
    /// about it from a reference that depends on `s` alone.
    fn attitude(&self, s: &Vector3<f64>, phase: f64) -> Matrix3<f64> {
        self.turned(&self.reference(s), phase.sin_cos())
    }

    /// The reference of [`Self::attitude`] for the spin axis `s`: the axis
    /// (signed as the spin) and two unit vectors across it.
    fn reference(&self, s: &Vector3<f64>) -> [Vector3<f64>; 3] {
        let axis = s * self.sign;
        let helper = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let e1 = axis.cross(&helper).normalize();
        let e2 = axis.cross(&e1);
        [axis, e1, e2]
    }

    /// The attitude of the reference `[axis, e1, e2]` turned by the angle
    /// whose sine and cosine are `(sp, cp)`.
    fn turned(&self, [axis, e1, e2]: &[Vector3<f64>; 3], (sp, cp): (f64, f64)) -> Matrix3<f64> {
        let mut a = Matrix3::zeros();
        a.set_column(self.k, axis);
        a.set_column((self.k + 1) % 3, &(e1 * cp + e2 * sp));
        a.set_column((self.k + 2) % 3, &(e2 * cp - e1 * sp));
        a
    }

    /// The full model's state at the hand-over: the spin about body axis
    /// `k` (along K, or against it for a negative spin) at rate |K| / J_k,
    /// turned by `phase` about it.
    pub(crate) fn full_state(&self, y: &[f64; 3], phase: f64) -> crate::dynamics::StateVector {
        let kv = Vector3::from(*y);
        let omega = kv.norm() / self.inertia[self.k];
        let q = crate::attitude::rotation_quaternion(&self.attitude(&kv.normalize(), phase));
        let mut w = [0.0; 3];
        w[self.k] = omega * self.sign;
        [w[0], w[1], w[2], q.w, q.i, q.j, q.k]
    }

    /// The radiation torque averaged over the spin, inertial axes (N m): in
    /// closed form facet group by facet group
    /// ([`crate::radiation::RadiationLanes::spin_averaged_torque`]), or,
    /// with self-shadowing (whose shares move with the Sun in body axes),
    /// the kernel's torque at [`RADIATION_PHASES`] equal steps of the spin
    /// angle, turned to inertial axes and averaged: numerical, since a
    /// facet is lit over part of a turn only, with an error that falls as
    /// the square of the steps' number (below 1e-3 of the torque at 32).
    fn radiation_torque(
        &self,
        radiation: &crate::radiation::RadiationLanes<f64>,
        t: f64,
        s: &Vector3<f64>,
        p: &crate::orbit::OrbitPoint<f64>,
    ) -> Vector3<f64> {
        let sunlight = radiation.sunlight(t, p, self.model.orbit.radius);
        if sunlight.2 <= 0.0 {
            return Vector3::zeros();
        }
        let reference = self.reference(s);
        // In closed form where the shares are all 1 (no self-shadowing).
        if let Some(torque) =
            radiation.spin_averaged_torque(sunlight, &(s * self.sign), &self.turned(&reference, (0.0, 1.0)))
        {
            return torque;
        }
        // Otherwise numerically.
        let phases = radiation_phases();
        let mut sum = Vector3::zeros();
        for &phase in phases {
            let a = self.turned(&reference, phase);
            let body = radiation.torque_in(sunlight, &a.into());
            sum += a * Vector3::from(body);
        }
        sum / RADIATION_PHASES as f64
    }
}

/// The spin angles the radiation torque is averaged over.
pub(crate) const RADIATION_PHASES: usize = 32;

/// The sines and cosines of [`RADIATION_PHASES`] equal steps of a turn,
/// once per process (the same values as computed each time: the same bits).
pub(crate) fn radiation_phases() -> &'static [(f64, f64); RADIATION_PHASES] {
    static PHASES: std::sync::OnceLock<[(f64, f64); RADIATION_PHASES]> = std::sync::OnceLock::new();
    PHASES.get_or_init(|| {
        let two_pi = 2.0 * std::f64::consts::PI;
        std::array::from_fn(|i| (two_pi * i as f64 / RADIATION_PHASES as f64).sin_cos())
    })
}

/// The largest forced wobble of the spin axis, rad, for the motion to count
/// as near a principal axis. A torque M across K turns it at |M_perp| / |K|;
/// the body follows by coning at |K| / J_t about K (J_t the moments across
/// the spin), and averaging holds while the coning is much faster than the
/// turning: their ratio, |M_perp| J_max / |K|^2 (J_max the largest moment,
/// so that a spin about the largest axis is measured against its own
/// rate), is the angle the torque makes the axis wobble by. Above the
/// limit the full model takes over (from the start, or at the end of the
/// orbit). For the paper's satellite, spun about its largest axis, the
/// gravity gradient gives at most 0.005 at omega / omega_0 = 10, so the
/// threshold comes first; a body spun about its smallest axis with moments
/// ten times larger across it cones ten times slower and reaches the limit
/// near omega / omega_0 = 120.
pub const GYROSCOPIC_LIMIT: f64 = 0.01;

impl AveragedSystem<'_> {
    /// Each averaged torque at `t` for the angular momentum `y`, inertial
    /// axes, N m, in the order of [`crate::diagnostics::TORQUE_NAMES`]
    /// (zero for a torque switched off): what `dK/dt` sums.
    pub(crate) fn torques(&self, t: f64, y: &[f64; 3]) -> [Vector3<f64>; 4] {
        let (s, omega, p) = self.spin(t, y);
        let sw = &self.model.switches;
        let v = Vector3::from;
        let mut parts = [Vector3::zeros(); 4];
        if sw.gravity_gradient {
            let r = v(p.radial);
            parts[0] = gravity_gradient_torque(&self.inertia, self.k, &s, &r, self.model.three_mu_over_r3);
        }
        if sw.residual_moment || sw.eddy_currents {
            let with_rate = sw.eddy_currents && sw.eddy_orbital_terms;
            let (b, rate) = self.model.field(t, &p, with_rate);
            let (b, rate) = (v(b), v(rate));
            if sw.residual_moment {
                parts[1] = residual_dipole_torque(&self.moment, self.k, &s, &b);
            }
            if sw.eddy_currents {
                parts[2] =
                    eddy_current_torque(&averaged_tensor(&self.tensor, self.k, &s), omega, &s, &b, &rate);
            }
        }
        if let Some(radiation) = &self.model.radiation {
            parts[3] = self.radiation_torque(radiation, t, &s, &p);
        }
        parts
    }

    /// The spin axis's forced wobble, rad: |M_perp| J_max / |K|^2 for the
    /// averaged torque M.
    pub(crate) fn wobble(&self, t: f64, y: &[f64; 3]) -> f64 {
        use crate::integrator::OdeSystem;
        let m = Vector3::from(self.rhs(&(), t, 0.0, y));
        let kv = Vector3::from(*y);
        let s = kv.normalize();
        let across = (m - s * m.dot(&s)).norm();
        across * self.inertia.max() / kv.norm_squared()
    }
}

impl crate::integrator::OdeSystem<f64, 3> for AveragedSystem<'_> {
    type Base = ();

    fn base(&self, _t: f64) {}

    fn rhs(&self, _: &(), t: f64, _dt: f64, y: &[f64; 3]) -> [f64; 3] {
        // Summed from +0 in a fixed order, a torque switched off adding +0:
        // the sum is never -0, so each +0 leaves its bits as they are.
        let torque = self.torques(t, y).iter().fold(Vector3::zeros(), |sum, part| sum + part);
        [torque.x, torque.y, torque.z]
    }

    /// Every component against |K|: they pass through zero as K turns.
    fn tolerance_scale(&self, y: &[f64; 3], y_new: &[f64; 3]) -> [f64; 3] {
        let n = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [n(y).max(n(y_new)); 3]
    }
}

/// The principal axis a state spins about and the spin's sign, if it is a
/// spin about an axis of the largest or the smallest moment (the stable
/// ones; any axis of a sphere) to within 1e-9 of its rate: None for a
/// tumbling body, the intermediate axis, or no spin.
pub(crate) fn spin_axis(inertia: &Vector3<f64>, y: &crate::dynamics::StateVector) -> Option<(usize, f64)> {
    let w = Vector3::new(y[0], y[1], y[2]);
    let n = w.norm();
    let k = w.iamax();
    let across = (w - Vector3::ith(k, w[k])).norm();
    let stable = inertia[k] == inertia.max() || inertia[k] == inertia.min();
    (n > 0.0 && across <= 1e-9 * n && stable).then_some((k, w[k].signum()))
}

/// What the averaged part of a run recorded, and the full model's state
/// and time where it takes over.
pub(crate) struct Prefix {
    pub(crate) t: f64,
    pub(crate) y: crate::dynamics::StateVector,
    pub(crate) samples: Vec<crate::observables::Observables>,
    pub(crate) orbits: Vec<crate::stats::OrbitStats>,
    pub(crate) next_sample: u64,
    pub(crate) next_orbit: u64,
    pub(crate) stats: crate::integrator::StepStats,
    pub(crate) observations: u64,
    /// How the averaged part failed, if it did (the run ends there).
    pub(crate) failure: Option<crate::integrator::StepError>,
    /// Whether the full model took over (false: the horizon, or a
    /// failure, came first).
    pub(crate) handed_over: bool,
    /// Whether it was stopped by its `abandon` (the run is being
    /// cancelled): then it holds no result.
    pub(crate) abandoned: bool,
}

/// A spin-averaged dynamics of `N` states that a run's fast phase takes.
trait Averaged<const N: usize>: crate::integrator::OdeSystem<f64, N, Base = ()> {
    /// The observables of the averaged state `y` at `t`.
    fn observe(&self, t: f64, y: &[f64; N]) -> crate::observables::ObservablesLanes<f64>;
    /// Whether averaging still holds at an orbit's end `(t, y)`, observed
    /// as `obs`.
    fn holds(
        &self,
        t: f64,
        y: &[f64; N],
        obs: &crate::observables::ObservablesLanes<f64>,
        threshold: f64,
    ) -> bool;
    /// The full model's state at the hand-over, turned by the run's draws.
    fn full_state(&self, y: &[f64; N], averaging: &Averaging) -> crate::dynamics::StateVector;
    /// Each averaged torque at `(t, y)`, inertial axes (what `dK/dt` sums).
    fn torques(&self, t: f64, y: &[f64; N]) -> [Vector3<f64>; 4];
}

/// Called at the start and after every step of a run's averaged part with
/// the time (s), each averaged torque (inertial axes, N m, in the order of
/// [`crate::diagnostics::TORQUE_NAMES`]) and whether the time is a step's
/// end: a step is also seen at [`OBSERVED_POINTS`] - 1 points within it.
pub(crate) type TorqueObserver<'a> = dyn FnMut(f64, &[Vector3<f64>; 4], bool) + 'a;

/// The points of each averaged step an observer sees the torques at (its
/// end among them). An averaged step spans a good part of an orbit, over
/// which the torques swing at twice the orbital rate, so a trapezoid over
/// the steps' ends alone misjudged an orbit's RMS by up to 15% (a tumbling
/// stage's, orbit by orbit); within a step the state (K) moves little and
/// is taken as linear.
const OBSERVED_POINTS: usize = 8;

impl Averaged<3> for AveragedSystem<'_> {
    fn observe(&self, t: f64, y: &[f64; 3]) -> crate::observables::ObservablesLanes<f64> {
        AveragedSystem::observe(self, t, y)
    }

    fn holds(
        &self,
        t: f64,
        y: &[f64; 3],
        obs: &crate::observables::ObservablesLanes<f64>,
        threshold: f64,
    ) -> bool {
        !(obs.omega_ratio < threshold || self.wobble(t, y) > GYROSCOPIC_LIMIT)
    }

    fn full_state(&self, y: &[f64; 3], averaging: &Averaging) -> crate::dynamics::StateVector {
        AveragedSystem::full_state(self, y, averaging.phase)
    }

    fn torques(&self, t: f64, y: &[f64; 3]) -> [Vector3<f64>; 4] {
        AveragedSystem::torques(self, t, y)
    }
}

impl Averaged<4> for precessing::Precessing<'_> {
    fn observe(&self, t: f64, y: &[f64; 4]) -> crate::observables::ObservablesLanes<f64> {
        precessing::Precessing::observe(self, t, y)
    }

    fn holds(
        &self,
        t: f64,
        y: &[f64; 4],
        _: &crate::observables::ObservablesLanes<f64>,
        threshold: f64,
    ) -> bool {
        self.holds_at(t, y, threshold)
    }

    fn full_state(&self, y: &[f64; 4], averaging: &Averaging) -> crate::dynamics::StateVector {
        precessing::Precessing::full_state(self, y, averaging.precession_phase, averaging.phase)
    }

    fn torques(&self, t: f64, y: &[f64; 4]) -> [Vector3<f64>; 4] {
        self.torques_along(t, y).0
    }
}

/// The averaged part of a run from `y0` at t = 0, when `config` asks for
/// averaging and the run is a fast spin about a stable principal axis
/// whose torques wobble it little ([`GYROSCOPIC_LIMIT`]), or an
/// axisymmetric body's fast free precession about any axis
/// ([`precessing`]); None otherwise (the full model runs from the start).
/// It steps onto the sample times and orbit ends as the full model does,
/// records their observations, and hands over at the end of the first
/// orbit where averaging no longer holds: its last omega / omega_0 (for a
/// precession, the slowest of its turns) below the threshold, or its
/// wobble past the limit. `abandon` is asked before every step: true
/// stops the part there, marked [`Prefix::abandoned`] (a run being
/// cancelled; what it holds then is no result).
pub(crate) fn prefix(
    model: &crate::kernel::ModelLanes<f64>,
    y0: &crate::dynamics::StateVector,
    config: &crate::run::RunConfig,
    period: f64,
    abandon: &dyn Fn() -> bool,
) -> Option<Prefix> {
    prefix_observed(model, y0, config, period, None, abandon)
}

/// [`prefix`], calling `observer` with each averaged torque at the start
/// and after every step of the averaged part (the same steps and bits:
/// the torques are computed beside the integration, never fed back).
pub(crate) fn prefix_observed(
    model: &crate::kernel::ModelLanes<f64>,
    y0: &crate::dynamics::StateVector,
    config: &crate::run::RunConfig,
    period: f64,
    observer: Option<&mut TorqueObserver<'_>>,
    abandon: &dyn Fn() -> bool,
) -> Option<Prefix> {
    let averaging = config.averaging?;
    let inertia = Vector3::new(model.inertia.x, model.inertia.y, model.inertia.z);
    if let Some((k, sign)) = spin_axis(&inertia, y0) {
        let w = Vector3::new(y0[0], y0[1], y0[2]);
        if w.norm() / model.mean_motion <= averaging.threshold {
            return None;
        }
        if pumped_across(model, &inertia, k) {
            return None;
        }
        let a = crate::attitude::rotation_matrix(&[y0[3], y0[4], y0[5], y0[6]]);
        let momentum = a * inertia.component_mul(&w);
        let system = AveragedSystem::new(model, k, sign);
        let y = [momentum.x, momentum.y, momentum.z];
        // Torques too strong for the spin: not near a principal axis for long.
        if system.wobble(0.0, &y) > GYROSCOPIC_LIMIT {
            return None;
        }
        return Some(averaged_part(&system, y, y0, config, &averaging, period, observer, abandon));
    }
    let a = precessing::symmetry_axis(&inertia)?;
    // Self-shadowing's shares would need the kernel at every step of both
    // turns: the full model takes those.
    if model.radiation.as_ref().is_some_and(|r| r.self_shadowing()) {
        return None;
    }
    let system = precessing::Precessing::new(model, a);
    let y = system.state_of(y0);
    if !system.holds_at(0.0, &y, averaging.threshold) {
        return None;
    }
    Some(averaged_part(&system, y, y0, config, &averaging, period, observer, abandon))
}

/// Whether an axisymmetric body spinning about body axis `k` across its
/// symmetry axis a has torques whose mean over a turn can lie along a.
/// Across a (the spin axis and the third axis having equal moments) no
/// gyroscopic stiffness holds the spin where it is in the body: Euler's
/// equation along a is J_a domega_a/dt = M_a, so a mean M_a spins the body
/// up about its axis without bound and turns the spin within the body,
/// which an average over the spin (whose state is K alone) cannot follow.
/// The gravity gradient has none; the residual dipole's mean is (B . n)
/// n . (a x m), none when the moment has no part along the third axis;
/// the eddy currents' none when the tensor is symmetric about a (a
/// precession's formulas at c = 0); radiation's in general some (a
/// windmill's: averaged, its change of K over two days was 1.1-1.3% off
/// the full model's). Such a run takes the full model from the start.
fn pumped_across(model: &crate::kernel::ModelLanes<f64>, inertia: &Vector3<f64>, k: usize) -> bool {
    let Some(a) = precessing::symmetry_axis(inertia) else {
        return false;
    };
    if a == k {
        return false;
    }
    let third = 3 - a - k;
    let sw = &model.switches;
    (sw.residual_moment && Vector3::from(model.moment)[third] != 0.0)
        || (sw.eddy_currents && !precessing::tensor_symmetric_about(model, a))
        || model.radiation.is_some()
}

/// The averaged part of a run by `system` from its state `y` at t = 0
/// (`y0` the full model's): see [`prefix`].
#[allow(clippy::too_many_arguments)]
fn averaged_part<S: Averaged<N>, const N: usize>(
    system: &S,
    mut y: [f64; N],
    y0: &crate::dynamics::StateVector,
    config: &crate::run::RunConfig,
    averaging: &Averaging,
    period: f64,
    mut observer: Option<&mut TorqueObserver<'_>>,
    abandon: &dyn Fn() -> bool,
) -> Prefix {
    use crate::constants::SECONDS_PER_DAY;
    use crate::integrator::{Dop853, reached_from};
    let mut t = 0.0;
    let mut stepper = Dop853::<N>::new(config.integrator.clone());
    stepper.start(system, t, &y);
    let horizon = config.horizon_days * SECONDS_PER_DAY;
    let sample_dt = config.sample_interval_days.map(|d| d * SECONDS_PER_DAY);
    let mut acc = crate::stats::OrbitAccumulator::<f64>::new();
    let first = system.observe(t, &y);
    acc.start_lane(0, t, &first.lane(0, t));
    if let Some(observer) = observer.as_deref_mut() {
        observer(t, &system.torques(t, &y), true);
    }
    let mut out = Prefix {
        t,
        y: *y0,
        samples: Vec::new(),
        orbits: Vec::new(),
        next_sample: 0,
        next_orbit: 1,
        stats: Default::default(),
        observations: 1,
        failure: None,
        handed_over: false,
        abandoned: false,
    };
    if sample_dt.is_some() {
        if config.keep_samples {
            out.samples.push(first.lane(0, t));
        }
        out.next_sample = 1;
    }
    loop {
        if t >= reached_from(horizon) || stepper.stats().steps >= config.max_steps {
            break;
        }
        if abandon() {
            out.abandoned = true;
            break;
        }
        let (t_sample, t_orbit) =
            crate::run::next_stops(horizon, sample_dt, out.next_sample, period, out.next_orbit);
        let (t_before, y_before) = (t, y);
        if let Err(e) = stepper.step(system, &mut t, &mut y, horizon.min(t_sample).min(t_orbit)) {
            out.failure = Some(e);
            break;
        }
        if let Some(observer) = observer.as_deref_mut() {
            for i in 1..OBSERVED_POINTS {
                let f = i as f64 / OBSERVED_POINTS as f64;
                let ti = t_before + f * (t - t_before);
                let yi: [f64; N] = std::array::from_fn(|c| y_before[c] + f * (y[c] - y_before[c]));
                observer(ti, &system.torques(ti, &yi), false);
            }
            observer(t, &system.torques(t, &y), true);
        }
        let obs = system.observe(t, &y);
        acc.add(1, t, &obs);
        out.observations += 1;
        if t >= reached_from(t_sample) {
            if config.keep_samples {
                out.samples.push(obs.lane(0, t));
            }
            out.next_sample += 1;
        }
        if t >= reached_from(t_orbit) {
            out.orbits.push(acc.finish_lane(0));
            out.next_orbit += 1;
            if !system.holds(t, &y, &obs, averaging.threshold) {
                out.handed_over = true;
                break;
            }
        }
    }
    // An orbit cut by the horizon or a failure is closed here, since the
    // full model starts its own accumulator at the hand-over.
    if !out.handed_over && !acc.lane_is_empty(0) {
        out.orbits.push(acc.finish_lane(0));
    }
    out.t = t;
    out.y = system.full_state(&y, averaging);
    out.stats = stepper.stats();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::rotation_matrix;
    use crate::lanes::{Sym3, V3};

    /// An attitude (body to inertial) whose body axis `k` lies along `s`,
    /// turned by `phase` about it.
    fn attitude(k: usize, s: &Vector3<f64>, phase: f64) -> Matrix3<f64> {
        // Two axes across s, then the body axes k, k+1, k+2 onto s, e1, e2.
        let helper = if s.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let e1 = s.cross(&helper).normalize();
        let e2 = s.cross(&e1);
        let (sp, cp) = phase.sin_cos();
        let (u, w) = (e1 * cp + e2 * sp, e2 * cp - e1 * sp);
        let mut a = Matrix3::zeros();
        a.set_column(k, s);
        a.set_column((k + 1) % 3, &u);
        a.set_column((k + 2) % 3, &w);
        a
    }

    /// The mean over `n` equal steps of the spin angle of `torque(A)`, the
    /// instantaneous torque (inertial) for the attitude A.
    fn spin_mean(
        k: usize,
        s: &Vector3<f64>,
        n: usize,
        torque: impl Fn(&Matrix3<f64>) -> Vector3<f64>,
    ) -> Vector3<f64> {
        let two_pi = 2.0 * std::f64::consts::PI;
        (0..n).map(|i| torque(&attitude(k, s, two_pi * i as f64 / n as f64))).sum::<Vector3<f64>>() / n as f64
    }

    fn close(a: &Vector3<f64>, b: &Vector3<f64>) {
        let scale = a.norm().max(b.norm());
        assert!((a - b).norm() <= 1e-12 * scale, "{a:?} vs {b:?}");
    }

    #[test]
    fn the_helper_attitude_is_a_rotation_with_axis_k_along_s() {
        let s = Vector3::new(0.3, -0.5, 0.8).normalize();
        for k in 0..3 {
            let a = attitude(k, &s, 0.7);
            assert!(
                (a.transpose() * a - Matrix3::identity()).norm() < 1e-14
                    && (a.determinant() - 1.0).abs() < 1e-14
            );
            close(&(a * Vector3::ith(k, 1.0)), &s);
            // The same as a quaternion's matrix (the kernel's convention).
            let q = crate::attitude::rotation_quaternion(&a);
            let m = rotation_matrix(&[q.w, q.i, q.j, q.k]);
            assert!((m - a).norm() < 1e-12);
        }
    }

    #[test]
    fn each_averaged_torque_is_the_kernel_s_torque_averaged_over_the_spin() {
        // A full eddy tensor, unequal moments, a moment off every axis, a
        // field and its rate and a vertical in general directions; the
        // integrands are trigonometric polynomials of degree 2 in the spin
        // angle, so 8 equal steps average them exactly.
        let f = Matrix3::new(9.0e5, 1.2e5, -0.7e5, 1.2e5, 1.1e6, 0.4e5, -0.7e5, 0.4e5, 1.0e6);
        let sym = Sym3 { diagonal: V3::new(9.0e5, 1.1e6, 1.0e6), off: V3::new(1.2e5, -0.7e5, 0.4e5) };
        let inertia = Vector3::new(16980.0, 124801.0, 129180.0);
        let moment = Vector3::new(3.0, -7.0, 12.0);
        let b = Vector3::new(1.1e-5, -2.3e-5, 3.4e-5);
        let db = Vector3::new(-4.0e-8, 1.5e-8, 2.2e-8);
        let r = Vector3::new(0.2, 0.9, -0.4).normalize();
        let three_mu = 3.0e-6;
        for k in 0..3 {
            for s in [Vector3::new(0.3, -0.5, 0.8).normalize(), Vector3::new(-0.9, 0.1, 0.2).normalize()] {
                let omega = 0.0466;
                let eddy = spin_mean(k, &s, 8, |a| {
                    let body = |v: &Vector3<f64>| V3::from(a.transpose() * v);
                    let w = body(&(s * omega));
                    a * Vector3::from(crate::torques::eddy_current_torque(&sym, w, body(&b), body(&db)))
                });
                close(&eddy, &eddy_current_torque(&averaged_tensor(&f, k, &s), omega, &s, &b, &db));
                let gravity = spin_mean(k, &s, 8, |a| {
                    let rb = V3::from(a.transpose() * r);
                    a * Vector3::from(crate::torques::gravity_gradient_torque(
                        rb,
                        V3::from(inertia),
                        three_mu,
                    ))
                });
                close(&gravity, &gravity_gradient_torque(&inertia, k, &s, &r, three_mu));
                let magnetic = spin_mean(k, &s, 8, |a| {
                    a * Vector3::from(crate::torques::residual_dipole_torque(
                        V3::from(moment),
                        V3::from(a.transpose() * b),
                    ))
                });
                close(&magnetic, &residual_dipole_torque(&moment, k, &s, &b));
            }
        }
    }

    #[test]
    fn a_sphere_s_spin_brakes_at_m_b_perp_squared_over_j_and_its_axis_turns_toward_the_field() {
        // F = M I: the averaged torque along s is -M |B_perp|^2 omega, and
        // across s M omega (s . B) B_perp, for any axis.
        let m = 500.0;
        let f = Matrix3::identity() * m;
        let s = Vector3::new(0.0, 0.6, 0.8);
        let b = Vector3::new(2e-5, 1e-5, -3e-5);
        let omega = 0.5;
        let t = eddy_current_torque(&averaged_tensor(&f, 2, &s), omega, &s, &b, &Vector3::zeros());
        let b_perp = b - s * s.dot(&b);
        assert!((t.dot(&s) + m * b_perp.norm_squared() * omega).abs() < 1e-12 * t.norm());
        close(&(t - s * t.dot(&s)), &(b_perp * (m * omega * s.dot(&b))));
        // The e-folding time and the shell's tensor: (2 pi / 15) sigma b^5
        // for a solid sphere, and D-SPOSE's analytic 506 S m^4 for LARES
        // (radius 0.182 m) at a conductivity of 6.04e6 S/m.
        let lares = sphere_tensor(6.04e6, 0.0, 0.182);
        assert!((lares / 506.0 - 1.0).abs() < 2e-3, "{lares}");
        assert!(
            (sphere_tensor(1.0, 0.5, 1.0) - 2.0 * std::f64::consts::PI / 15.0 * (1.0 - 0.5f64.powi(5))).abs()
                < 1e-15
        );
        assert_eq!(sphere_efold_s(10.0, 500.0, 4e-10), 10.0 / (500.0 * 4e-10));
    }
}
