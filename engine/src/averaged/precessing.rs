//! The torques averaged over an axisymmetric body's free rotation about
//! any axis (docs/model.md, "Off-axis rotation of an axisymmetric body").
//!
//! A body with moments `J_t, J_t, J_a` about its axis `k` (body axis
//! `a`), left to itself, precesses regularly: K is fixed, k turns about
//! the unit `h = K / |K|` at the constant angle `acos(c)`, `c = K_a / |K|`
//! with `K_a = K . k`, at the rate `|K| / J_t`, and the body turns about k
//! relative to the plane of h and k at `beta = K_a (1 / J_a - 1 / J_t)`.
//! The angular velocity is `omega = K / J_t + beta k`. Over both turns
//! (a precession angle phi and a spin angle psi, each uniform), while the
//! field, its rate and the vertical stand still, a body tensor T averages
//! over psi to `T_t I + (T_aa - T_t) k k^T` (`T_t = (tr T - T_aa) / 2`),
//! a body vector m to `m_a k`, and then over phi
//!
//! ```text
//! <k> = c h,    <k k^T> = P = (1 - c^2) / 2 I + (3 c^2 - 1) / 2 h h^T,
//! ```
//!
//! so, with `v0 = K x B / J_t - dB/dt`, `dF = F_aa - F_t`, `dJ = J_a - J_t`:
//!
//! - eddy currents: `<M> = F_t v0 x B + F_t beta c (h x B) x B + dF (P v0) x B`;
//! - gravity gradient: `<M> = 3 mu / R^3 dJ (3 c^2 - 1) / 2 (h . r)(r x h)`;
//! - residual dipole: `<M> = m_a c (h x B)`;
//! - radiation: the closed form over a turn about k
//!   ([`crate::radiation::RadiationLanes::spin_averaged_torque`]) at
//!   [`super::RADIATION_PHASES`] equal steps of phi.
//!
//! K_a changes only by the torque along k: `dK_a/dt = <M . k>`, which is
//! `F_t [c h . (v0 x B) - beta (|B|^2 - B^T P B)]` for the eddy currents
//! and zero for the gravity gradient and the residual dipole. The state is
//! `[K_x, K_y, K_z, K_a]`, K in inertial axes. With c = +-1 this is the
//! spin about the axis of [`super::AveragedSystem`], to the same formulas.
//!
//! The average over psi needs psi to turn fast too: a rotation near the
//! plane across the axis (c near 0) or a body near a sphere (J_a near J_t)
//! turns slowly about k, and the full model takes it ([`Precessing::holds_at`]).
//! At a resonance between the two turns (j beta = l |K| / J_t for small j
//! and l) the parts of F and m that are not symmetric about the axis do not
//! average out over time; that slow drift is not modelled.

use nalgebra::{Matrix3, Vector3};

use super::{GYROSCOPIC_LIMIT, RADIATION_PHASES};
use crate::observables::ObservablesLanes;

/// The body axis of an axisymmetric body, the one whose moment differs
/// from the other two, which are equal (bit for bit); None for a sphere or
/// a body of three different moments.
pub(crate) fn symmetry_axis(inertia: &Vector3<f64>) -> Option<usize> {
    let [x, y, z] = [inertia.x, inertia.y, inertia.z];
    match (x == y, y == z, x == z) {
        (true, false, _) => Some(2),
        (false, true, _) => Some(0),
        (false, false, true) => Some(1),
        _ => None,
    }
}

/// Whether the model's eddy tensor is symmetric about body axis `a`:
/// diagonal in body axes, its two entries across `a` equal (bit for bit).
pub(crate) fn tensor_symmetric_about(model: &crate::kernel::ModelLanes<f64>, a: usize) -> bool {
    let (d, o) = (model.tensor.diagonal, model.tensor.off);
    let d = [d.x, d.y, d.z];
    d[(a + 1) % 3] == d[(a + 2) % 3] && [o.x, o.y, o.z].iter().all(|&x| x == 0.0)
}

/// The averaged dynamics of an axisymmetric body's free precession, state
/// `[K, K_a]` (N m s): K in inertial axes, K_a its component along the
/// body's axis.
pub(crate) struct Precessing<'a> {
    model: &'a crate::kernel::ModelLanes<f64>,
    /// The symmetry axis's index in body axes.
    a: usize,
    /// The moments along and across the axis, kg m^2.
    along: f64,
    across: f64,
    /// The eddy tensor's axial and transverse parts (S m^4).
    tensor_along: f64,
    tensor_across: f64,
    /// The residual moment's component along the axis, A m^2.
    moment_along: f64,
    /// Whether no torque depends on the spin angle about the axis: a
    /// tensor and a moment symmetric about it (F diagonal with its two
    /// moments across the axis equal, m along the axis) and no radiation.
    /// Then the average over that angle is exact however slowly it turns.
    spin_free: bool,
}

/// The regular precession of a state: h, |K|, c, beta.
struct Motion {
    h: Vector3<f64>,
    momentum: f64,
    c: f64,
    beta: f64,
}

impl Motion {
    /// The precession of the state `[K, K_a]` of a body of moments `along`
    /// and `across` its axis.
    fn of(y: &[f64; 4], along: f64, across: f64) -> Self {
        let kv = Vector3::new(y[0], y[1], y[2]);
        let momentum = kv.norm();
        let c = (y[3] / momentum).clamp(-1.0, 1.0);
        Motion { h: kv / momentum, momentum, c, beta: y[3] * (1.0 / along - 1.0 / across) }
    }

    /// The body's axis at the precession angle whose sine and cosine are
    /// `(sp, cp)`, and the unit vector across it in the plane of h and k,
    /// away from h: `k = c h + s d`, `e = s h - c d`, `d = cos phi u + sin
    /// phi w` for a basis (u, w) across h that depends on h alone.
    fn axis_at(&self, (sp, cp): (f64, f64)) -> (Vector3<f64>, Vector3<f64>) {
        let helper = if self.h.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let u = self.h.cross(&helper).normalize();
        let w = self.h.cross(&u);
        let d = u * cp + w * sp;
        let s = self.sine();
        (self.h * self.c + d * s, self.h * s - d * self.c)
    }

    /// The attitude (body to inertial) at precession angle `phi` and spin
    /// angle `psi` (sines and cosines): body axis `a` along k, `a + 1`
    /// along e turned by psi about k.
    fn attitude(&self, a: usize, phi: (f64, f64), (sp, cp): (f64, f64)) -> Matrix3<f64> {
        let (k, e) = self.axis_at(phi);
        let e2 = k.cross(&e);
        let mut att = Matrix3::zeros();
        att.set_column(a, &k);
        att.set_column((a + 1) % 3, &(e * cp + e2 * sp));
        att.set_column((a + 2) % 3, &(e2 * cp - e * sp));
        att
    }

    /// The averaged eddy-current torque (inertial, N m) and its component
    /// along k, for the tensor's parts `(F_t, F_aa - F_t)`, the moment
    /// `across` the axis, the field `b` and its rate.
    fn eddy_current(
        &self,
        (ft, df): (f64, f64),
        across: f64,
        b: &Vector3<f64>,
        rate: &Vector3<f64>,
    ) -> (Vector3<f64>, f64) {
        let p2 = self.axis_second_moment();
        let v0 = (self.h * (self.momentum / across)).cross(b) - rate;
        let torque =
            v0.cross(b) * ft + self.h.cross(b).cross(b) * (ft * self.beta * self.c) + (p2 * v0).cross(b) * df;
        let along =
            ft * (self.c * self.h.dot(&v0.cross(b)) - self.beta * (b.norm_squared() - b.dot(&(p2 * b))));
        (torque, along)
    }

    /// The averaged gravity-gradient torque (inertial, N m) for `dj` = J_a -
    /// J_t, the unit vertical `r` and 3 mu / R^3.
    fn gravity_gradient(&self, dj: f64, r: &Vector3<f64>, three_mu_over_r3: f64) -> Vector3<f64> {
        r.cross(&self.h) * (three_mu_over_r3 * dj * (3.0 * self.c * self.c - 1.0) / 2.0 * self.h.dot(r))
    }

    /// The averaged residual dipole's torque (inertial, N m) for the
    /// moment's axial component `m_a`.
    fn residual_dipole(&self, m_a: f64, b: &Vector3<f64>) -> Vector3<f64> {
        self.h.cross(b) * (m_a * self.c)
    }

    /// `<k k^T>` over the precession.
    fn axis_second_moment(&self) -> Matrix3<f64> {
        let c2 = self.c * self.c;
        Matrix3::identity() * ((1.0 - c2) / 2.0) + self.h * self.h.transpose() * ((3.0 * c2 - 1.0) / 2.0)
    }

    /// sin of the angle between k and h.
    fn sine(&self) -> f64 {
        (1.0 - self.c * self.c).max(0.0).sqrt()
    }
}

impl<'a> Precessing<'a> {
    pub(crate) fn new(model: &'a crate::kernel::ModelLanes<f64>, a: usize) -> Self {
        let inertia = Vector3::from(model.inertia);
        let (d, o) = (model.tensor.diagonal, model.tensor.off);
        let tensor = Matrix3::new(d.x, o.x, o.y, o.x, d.y, o.z, o.y, o.z, d.z);
        let tensor_along = tensor[(a, a)];
        Self {
            model,
            a,
            along: inertia[a],
            across: inertia[(a + 1) % 3],
            tensor_along,
            tensor_across: (tensor.trace() - tensor_along) / 2.0,
            moment_along: Vector3::from(model.moment)[a],
            spin_free: {
                let moment = Vector3::from(model.moment);
                tensor_symmetric_about(model, a)
                    && moment[(a + 1) % 3] == 0.0
                    && moment[(a + 2) % 3] == 0.0
                    && model.radiation.is_none()
            },
        }
    }

    /// The averaged state `[K, K_a]` of the full model's state `y`.
    pub(crate) fn state_of(&self, y: &crate::dynamics::StateVector) -> [f64; 4] {
        let inertia = Vector3::from(self.model.inertia);
        let w = Vector3::new(y[0], y[1], y[2]);
        let body = inertia.component_mul(&w);
        let k = crate::attitude::rotation_matrix(&[y[3], y[4], y[5], y[6]]) * body;
        [k.x, k.y, k.z, body[self.a]]
    }

    fn motion(&self, y: &[f64; 4]) -> Motion {
        Motion::of(y, self.along, self.across)
    }

    /// The slowest of |omega|, the precession's rate and the spin's about
    /// the axis (unless no torque depends on that spin's angle), over
    /// omega_0.
    fn rate_ratio(&self, m: &Motion) -> f64 {
        self.omega(m).min(self.precession(m)).min(self.spin(m)) / self.model.mean_motion
    }

    /// The precession's rate |K| / J_t, rad/s.
    fn precession(&self, m: &Motion) -> f64 {
        m.momentum / self.across
    }

    /// The rate of the spin about the axis that averaging must outrun:
    /// |beta|, or none (infinite) when no torque depends on its angle.
    fn spin(&self, m: &Motion) -> f64 {
        if self.spin_free { f64::INFINITY } else { m.beta.abs() }
    }

    /// Whether averaging holds at `(t, y)`: every turn faster than
    /// `threshold` times omega_0, and the torques' forced wobble (the rate
    /// at which they turn K and change c, over the slower turn) within
    /// [`GYROSCOPIC_LIMIT`].
    pub(crate) fn holds_at(&self, t: f64, y: &[f64; 4], threshold: f64) -> bool {
        use crate::integrator::OdeSystem;
        let m = self.motion(y);
        if self.rate_ratio(&m) < threshold {
            return false;
        }
        let dy = self.rhs(&(), t, 0.0, y);
        let torque = Vector3::new(dy[0], dy[1], dy[2]);
        let along = torque.dot(&m.h);
        let turning = (torque - m.h * along).norm();
        let nodding = (dy[3] - m.c * along).abs();
        let slower = self.precession(&m).min(self.spin(&m));
        turning.max(nodding) / (m.momentum * slower) <= GYROSCOPIC_LIMIT
    }

    /// |omega| of the precession `m`, rad/s.
    fn omega(&self, m: &Motion) -> f64 {
        let precession = self.precession(m);
        (precession * precession + 2.0 * precession * m.beta * m.c + m.beta * m.beta).sqrt()
    }

    /// The radiation torque and its component along k, averaged over both
    /// turns: the closed form over psi at [`RADIATION_PHASES`] steps of phi
    /// (None with self-shadowing).
    fn radiation(
        &self,
        radiation: &crate::radiation::RadiationLanes<f64>,
        t: f64,
        m: &Motion,
        p: &crate::orbit::OrbitPoint<f64>,
    ) -> Option<(Vector3<f64>, f64)> {
        let sunlight = radiation.sunlight(t, p, self.model.orbit.radius);
        if sunlight.2 <= 0.0 {
            return Some((Vector3::zeros(), 0.0));
        }
        let (mut sum, mut along) = (Vector3::zeros(), 0.0);
        for &phi in super::radiation_phases() {
            let reference = m.attitude(self.a, phi, (0.0, 1.0));
            let k = reference.column(self.a).into_owned();
            let torque = radiation.spin_averaged_torque(sunlight, &k, &reference)?;
            along += torque.dot(&k);
            sum += torque;
        }
        let n = RADIATION_PHASES as f64;
        Some((sum / n, along / n))
    }

    /// Each averaged torque at `t` for the state `y`, inertial axes, N m,
    /// in the order of [`crate::diagnostics::TORQUE_NAMES`] (zero for a
    /// torque switched off), and each one's mean component along the
    /// symmetry axis's rate (the eddy currents' and radiation's: the
    /// others have none). `dK/dt` and `dK_a/dt` sum them.
    pub(crate) fn torques_along(&self, t: f64, y: &[f64; 4]) -> ([Vector3<f64>; 4], [f64; 4]) {
        let m = self.motion(y);
        let p = self.model.orbit.point(self.model.orbit.node_angle(t), t);
        let sw = &self.model.switches;
        let v = Vector3::from;
        let (mut parts, mut along) = ([Vector3::zeros(); 4], [0.0; 4]);
        if sw.gravity_gradient {
            parts[0] =
                m.gravity_gradient(self.along - self.across, &v(p.radial), self.model.three_mu_over_r3);
        }
        if sw.residual_moment || sw.eddy_currents {
            let with_rate = sw.eddy_currents && sw.eddy_orbital_terms;
            let (b, rate) = self.model.field(t, &p, with_rate);
            let (b, rate) = (v(b), v(rate));
            if sw.residual_moment {
                parts[1] = m.residual_dipole(self.moment_along, &b);
            }
            if sw.eddy_currents {
                let tensor = (self.tensor_across, self.tensor_along - self.tensor_across);
                (parts[2], along[2]) = m.eddy_current(tensor, self.across, &b, &rate);
            }
        }
        if let Some(radiation) = &self.model.radiation {
            // Self-shadowing is declined before a run is averaged so.
            (parts[3], along[3]) = self.radiation(radiation, t, &m, &p).unwrap_or_default();
        }
        (parts, along)
    }

    /// The observables of `y` at `t`: omega, rho, sigma and the energy
    /// exactly; theta exactly when the axis is the smallest moment's (90 deg,
    /// its mean, when the smallest axes turn about it); delta the mean over
    /// the precession of the axis's angle to the vertical (90 deg likewise);
    /// delta_m from the moment's mean `m_a c h`.
    pub(crate) fn observe(&self, t: f64, y: &[f64; 4]) -> ObservablesLanes<f64> {
        let m = self.motion(y);
        let p = self.model.orbit.point(self.model.orbit.node_angle(t), t);
        let v = Vector3::from;
        let (normal, node, along, radial) = (v(p.normal), v(p.node), v(p.along), v(p.radial));
        let deg = 180.0 / std::f64::consts::PI;
        let angle = |a: &Vector3<f64>, b: &Vector3<f64>| crate::observables::angle_between(a, b) * deg;
        let sigma = crate::observables::wrap_degrees(m.h.dot(&along).atan2(m.h.dot(&node)) * deg);
        let smallest = self.along < self.across;
        let (theta, delta) = if smallest {
            let phases = super::radiation_phases();
            let mean = phases.iter().map(|&phi| angle(&m.axis_at(phi).0, &radial)).sum::<f64>()
                / phases.len() as f64;
            (m.c.acos() * deg, mean)
        } else {
            (90.0, 90.0)
        };
        let moment = self.moment_along * m.c;
        let delta_m = if moment == 0.0 {
            f64::NAN
        } else {
            let (b, _) = self.model.field(t, &p, false);
            angle(&v(b), &(m.h * moment))
        };
        crate::observables::ObservablesLanes {
            omega_ratio: self.omega(&m) / self.model.mean_motion,
            rho_deg: angle(&m.h, &normal),
            sigma_deg: sigma,
            theta_deg: theta,
            delta_deg: delta,
            delta_m_deg: delta_m,
            kinetic_energy_j: 0.5 * (m.momentum * self.precession(&m) + m.beta * y[3]),
            angular_momentum_nms: m.momentum,
            shadow: match &self.model.radiation {
                Some(radiation) => 1.0 - radiation.sunlight(t, &p, self.model.orbit.radius).2,
                None => f64::NAN,
            },
        }
    }

    /// The full model's state at the hand-over: the free precession of `y`
    /// at precession angle `phi` and spin angle `psi` (rad; the run's
    /// draws), omega = J^-1 A^T K.
    pub(crate) fn full_state(&self, y: &[f64; 4], phi: f64, psi: f64) -> crate::dynamics::StateVector {
        let m = self.motion(y);
        let att = m.attitude(self.a, phi.sin_cos(), psi.sin_cos());
        let body = att.transpose() * (m.h * m.momentum);
        let inertia = Vector3::from(self.model.inertia);
        let w = body.component_div(&inertia);
        let q = crate::attitude::rotation_quaternion(&att);
        [w.x, w.y, w.z, q.w, q.i, q.j, q.k]
    }
}

impl crate::integrator::OdeSystem<f64, 4> for Precessing<'_> {
    type Base = ();

    fn base(&self, _t: f64) {}

    fn rhs(&self, _: &(), t: f64, _dt: f64, y: &[f64; 4]) -> [f64; 4] {
        // Summed from +0 in a fixed order (see the principal spin's rhs).
        let (parts, along) = self.torques_along(t, y);
        let torque = parts.iter().fold(Vector3::zeros(), |sum, part| sum + part);
        let along = along.iter().fold(0.0, |sum, part| sum + part);
        [torque.x, torque.y, torque.z, along]
    }

    /// Every component against |K|.
    fn tolerance_scale(&self, y: &[f64; 4], y_new: &[f64; 4]) -> [f64; 4] {
        let n = |v: &[f64; 4]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [n(y).max(n(y_new)); 4]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::{Sym3, V3};

    /// A state of `|K|` 50 N m s along a general direction, at the cosine
    /// `c` between K and the axis.
    fn state(c: f64) -> [f64; 4] {
        let h = Vector3::new(0.3, -0.5, 0.8).normalize() * 50.0;
        [h.x, h.y, h.z, 50.0 * c]
    }

    /// The sines and cosines of `n` equal steps of a turn, from `start`.
    fn turn(n: usize, start: f64) -> Vec<(f64, f64)> {
        (0..n).map(|i| (start + std::f64::consts::TAU * i as f64 / n as f64).sin_cos()).collect()
    }

    #[test]
    fn the_symmetry_axis_is_the_odd_moment_of_two_equal_ones() {
        assert_eq!(symmetry_axis(&Vector3::new(5.0, 5.0, 2.0)), Some(2));
        assert_eq!(symmetry_axis(&Vector3::new(9.0, 5.0, 5.0)), Some(0));
        assert_eq!(symmetry_axis(&Vector3::new(5.0, 1.0, 5.0)), Some(1));
        assert_eq!(symmetry_axis(&Vector3::new(5.0, 5.0, 5.0)), None);
        assert_eq!(symmetry_axis(&Vector3::new(5.0, 5.0 + 1e-12, 2.0)), None);
    }

    #[test]
    fn the_attitude_moves_as_the_free_precession_of_euler_s_equations() {
        // Euler's equations by RK4 from the attitude at (phi, psi) and
        // omega = J^-1 A^T K: after a time T the body is at (phi + |K| T /
        // J_t, psi + beta T), and K = A J omega is unchanged.
        for (a, along, across, c) in
            [(2, 300.0, 1000.0, 0.6), (0, 1500.0, 900.0, -0.3), (1, 40.0, 700.0, 0.95)]
        {
            let y = state(c);
            let m = Motion::of(&y, along, across);
            let mut inertia = Vector3::repeat(across);
            inertia[a] = along;
            let (phi0, psi0) = (0.7f64, -1.9f64);
            let mut att = m.attitude(a, phi0.sin_cos(), psi0.sin_cos());
            let mut w = (att.transpose() * (m.h * m.momentum)).component_div(&inertia);
            let rate = |w: &Vector3<f64>| -(w.cross(&inertia.component_mul(w))).component_div(&inertia);
            let skew = |w: &Vector3<f64>| w.cross_matrix();
            let (time, n) = (400.0, 400_000);
            let dt = time / n as f64;
            for _ in 0..n {
                let (k1w, k1a) = (rate(&w), att * skew(&w));
                let (w2, a2) = (w + k1w * (dt / 2.0), att + k1a * (dt / 2.0));
                let (k2w, k2a) = (rate(&w2), a2 * skew(&w2));
                let (w3, a3) = (w + k2w * (dt / 2.0), att + k2a * (dt / 2.0));
                let (k3w, k3a) = (rate(&w3), a3 * skew(&w3));
                let (w4, a4) = (w + k3w * dt, att + k3a * dt);
                let (k4w, k4a) = (rate(&w4), a4 * skew(&w4));
                w += (k1w + k2w * 2.0 + k3w * 2.0 + k4w) * (dt / 6.0);
                att += (k1a + k2a * 2.0 + k3a * 2.0 + k4a) * (dt / 6.0);
            }
            let expected = m.attitude(
                a,
                (phi0 + m.momentum / across * time).sin_cos(),
                (psi0 + m.beta * time).sin_cos(),
            );
            assert!((att - expected).norm() < 1e-8, "axis {a}: {att} vs {expected}");
            let k = att * inertia.component_mul(&w);
            assert!((k - m.h * m.momentum).norm() < 1e-8 * m.momentum);
            assert!(m.beta.abs() * time > 1.0 && m.momentum / across * time > 1.0, "both turn");
        }
    }

    #[test]
    fn each_averaged_torque_is_the_kernel_s_torque_averaged_over_both_turns() {
        // A full eddy tensor, a moment off every axis, a field and its rate
        // and a vertical in general directions: the integrands are
        // trigonometric polynomials of degree at most 4 in phi and 2 in psi,
        // so 8 x 8 equal steps average them exactly.
        let sym = Sym3 { diagonal: V3::new(9.0e5, 1.1e6, 1.0e6), off: V3::new(1.2e5, -0.7e5, 0.4e5) };
        let f = Matrix3::new(9.0e5, 1.2e5, -0.7e5, 1.2e5, 1.1e6, 0.4e5, -0.7e5, 0.4e5, 1.0e6);
        let moment = Vector3::new(3.0, -7.0, 12.0);
        let b = Vector3::new(1.1e-5, -2.3e-5, 3.4e-5);
        let db = Vector3::new(-4.0e-8, 1.5e-8, 2.2e-8);
        let r = Vector3::new(0.2, 0.9, -0.4).normalize();
        let three_mu = 3.0e-6;
        for (a, along, across) in [(2, 300.0, 1000.0), (0, 1500.0, 900.0), (1, 40.0, 700.0)] {
            let mut inertia = Vector3::repeat(across);
            inertia[a] = along;
            for c in [0.8, 0.35, -0.6, 1.0, -1.0] {
                let m = Motion::of(&state(c), along, across);
                let (mut eddy, mut eddy_along) = (Vector3::zeros(), 0.0);
                let (mut gravity, mut gravity_along, mut magnetic, mut magnetic_along) =
                    (Vector3::zeros(), 0.0, Vector3::zeros(), 0.0);
                let steps = 8;
                for &phi in &turn(steps, 0.3) {
                    for &psi in &turn(steps, -0.2) {
                        let att = m.attitude(a, phi, psi);
                        let k = att.column(a).into_owned();
                        let body = |v: &Vector3<f64>| V3::from(att.transpose() * v);
                        let w = V3::from((att.transpose() * (m.h * m.momentum)).component_div(&inertia));
                        let e = att
                            * Vector3::from(crate::torques::eddy_current_torque(
                                &sym,
                                w,
                                body(&b),
                                body(&db),
                            ));
                        let g = att
                            * Vector3::from(crate::torques::gravity_gradient_torque(
                                body(&r),
                                V3::from(inertia),
                                three_mu,
                            ));
                        let mm = att
                            * Vector3::from(crate::torques::residual_dipole_torque(
                                V3::from(moment),
                                body(&b),
                            ));
                        (eddy, eddy_along) = (eddy + e, eddy_along + e.dot(&k));
                        (gravity, gravity_along) = (gravity + g, gravity_along + g.dot(&k));
                        (magnetic, magnetic_along) = (magnetic + mm, magnetic_along + mm.dot(&k));
                    }
                }
                let n = (steps * steps) as f64;
                let tensor = ((f.trace() - f[(a, a)]) / 2.0, f[(a, a)] - (f.trace() - f[(a, a)]) / 2.0);
                let (closed, closed_along) = m.eddy_current(tensor, across, &b, &db);
                let close = |x: &Vector3<f64>, y: &Vector3<f64>, what: &str| {
                    assert!(
                        (x - y).norm() <= 1e-12 * x.norm().max(y.norm()),
                        "{what} a {a} c {c}: {x:?} vs {y:?}"
                    );
                };
                close(&(eddy / n), &closed, "eddy");
                let scale = eddy.norm() / n;
                assert!((eddy_along / n - closed_along).abs() <= 1e-12 * scale, "eddy along k, c {c}");
                close(&(gravity / n), &m.gravity_gradient(along - across, &r, three_mu), "gravity");
                assert!((gravity_along / n).abs() <= 1e-12 * gravity.norm() / n + 1e-30);
                close(&(magnetic / n), &m.residual_dipole(moment[a], &b), "magnetic");
                assert!((magnetic_along / n).abs() <= 1e-12 * magnetic.norm() / n + 1e-30);
            }
        }
    }

    #[test]
    fn at_c_one_the_averages_are_the_principal_spin_s() {
        // k along h: the formulas of a spin about a principal axis.
        let f = Matrix3::new(9.0e5, 1.2e5, -0.7e5, 1.2e5, 1.1e6, 0.4e5, -0.7e5, 0.4e5, 1.0e6);
        let (a, along, across) = (2, 300.0, 1000.0);
        let inertia = Vector3::new(across, across, along);
        let b = Vector3::new(1.1e-5, -2.3e-5, 3.4e-5);
        let db = Vector3::new(-4.0e-8, 1.5e-8, 2.2e-8);
        let r = Vector3::new(0.2, 0.9, -0.4).normalize();
        let m = Motion::of(&state(1.0), along, across);
        let omega = m.momentum / along;
        let tensor = ((f.trace() - f[(a, a)]) / 2.0, f[(a, a)] - (f.trace() - f[(a, a)]) / 2.0);
        let spin = super::super::eddy_current_torque(
            &super::super::averaged_tensor(&f, a, &m.h),
            omega,
            &m.h,
            &b,
            &db,
        );
        let (precessing, _) = m.eddy_current(tensor, across, &b, &db);
        assert!((spin - precessing).norm() < 1e-12 * spin.norm());
        let g = super::super::gravity_gradient_torque(&inertia, a, &m.h, &r, 3e-6);
        assert!((g - m.gravity_gradient(along - across, &r, 3e-6)).norm() < 1e-12 * g.norm());
    }
}
