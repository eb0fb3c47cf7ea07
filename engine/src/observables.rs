//! The observables of docs/model.md, computed in one place from a state.
//!
//! Angles are in degrees: `rho` and `sigma` of K in the osculating
//! (precessing) semi-orbital frame, `theta` between the smallest-moment axis
//! and K, `delta` between the smallest-moment axis and the local vertical,
//! `delta_m` between the field and the residual moment (undefined, `None`,
//! when the moment is zero).

use nalgebra::Vector3;

use crate::attitude::attitude_matrix;
use crate::dynamics::{Params, STATE_DIM, StateVector};
use crate::kernel::ModelLanes;
use crate::lanes::{Real, V3};
use crate::trig::atan2;

/// The observables at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observables {
    /// Time, days.
    pub t_days: f64,
    /// |omega| / omega_0.
    pub omega_ratio: f64,
    /// Angle between K and the orbit normal h, deg (0..180).
    pub rho_deg: f64,
    /// Angle from N to K's projection on the orbit plane, towards P, deg (0..360).
    pub sigma_deg: f64,
    /// Angle between the smallest-moment axis and K, deg (0..180).
    pub theta_deg: f64,
    /// Angle between the smallest-moment axis and the local vertical R, deg (0..180).
    pub delta_deg: f64,
    /// Angle between B and the residual moment m, deg; `None` when m = 0.
    pub delta_m_deg: Option<f64>,
    /// Rotational kinetic energy (1/2) omega . J omega, J.
    pub kinetic_energy_j: f64,
    /// |K| = |J omega|, N m s.
    pub angular_momentum_nms: f64,
    /// The share of the Sun's disc the Earth hides (0 lit, 1 umbra), when
    /// radiation is on.
    pub shadow: Option<f64>,
}

/// The angle between two vectors, rad, accurate near 0 and pi.
#[inline]
pub fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// An angle in degrees wrapped into [0, 360) (`rem_euclid` alone can
/// round a tiny negative angle up to exactly 360).
#[inline]
pub fn wrap_degrees(deg: f64) -> f64 {
    let w = deg.rem_euclid(360.0);
    if w >= 360.0 { 0.0 } else { w }
}

/// Index (0, 1, 2 for x, y, z) of the smallest principal moment; the first
/// on ties ([`crate::Body::smallest_axis`]).
pub fn smallest_axis(inertia: &Vector3<f64>) -> usize {
    crate::body::smallest_axis_of(inertia)
}

/// The observables of state `y` at time `t` (s): [`observe_lanes`] on one lane.
pub fn observe(params: &Params, t: f64, y: &StateVector) -> Observables {
    let o = observe_lanes(&ModelLanes::from_params(params), t, y, true);
    o.lane(0, t)
}

/// The observables lane by lane (see [`Observables`]); `delta_m_deg` is NaN
/// where the moment is zero, `sigma_deg` is NaN unless asked for.
#[derive(Clone, Copy, Debug)]
pub struct ObservablesLanes<R> {
    /// |omega| / omega_0.
    pub omega_ratio: R,
    /// rho, deg.
    pub rho_deg: R,
    /// sigma, deg.
    pub sigma_deg: R,
    /// theta, deg.
    pub theta_deg: R,
    /// delta, deg.
    pub delta_deg: R,
    /// delta_m, deg.
    pub delta_m_deg: R,
    /// Kinetic energy, J.
    pub kinetic_energy_j: R,
    /// |K|, N m s.
    pub angular_momentum_nms: R,
    /// The share of the Sun's disc hidden by the Earth (0 lit, 1 umbra),
    /// when radiation is on; NaN otherwise.
    pub shadow: R,
}

impl<R: Real> ObservablesLanes<R> {
    /// Lane `i`, at time `t` (s).
    #[inline(always)]
    pub fn lane(&self, i: usize, t: f64) -> Observables {
        let delta_m = self.delta_m_deg.lane(i);
        Observables {
            t_days: t / crate::constants::SECONDS_PER_DAY,
            omega_ratio: self.omega_ratio.lane(i),
            rho_deg: self.rho_deg.lane(i),
            sigma_deg: self.sigma_deg.lane(i),
            theta_deg: self.theta_deg.lane(i),
            delta_deg: self.delta_deg.lane(i),
            delta_m_deg: (!delta_m.is_nan()).then_some(delta_m),
            kinetic_energy_j: self.kinetic_energy_j.lane(i),
            angular_momentum_nms: self.angular_momentum_nms.lane(i),
            shadow: Some(self.shadow.lane(i)).filter(|x| !x.is_nan()),
        }
    }
}

/// The angle between two vectors, rad, lane by lane: `atan2(|a x b|, a . b)`,
/// accurate near 0 and pi.
#[inline(always)]
pub fn angle_between_lanes<R: Real>(a: V3<R>, b: V3<R>) -> R {
    let c = a.cross(b);
    atan2(c.dot(c).sqrt(), a.dot(b))
}

/// The observables of every lane's state `y` at its time `t` (s), with
/// despin's own trigonometry, so that a lane gives the scalar bits.
#[inline(always)]
pub fn observe_lanes<R: Real>(
    m: &ModelLanes<R>,
    t: R,
    y: &[R; STATE_DIM],
    with_sigma: bool,
) -> ObservablesLanes<R> {
    let degrees = R::splat(180.0 / std::f64::consts::PI);
    let omega = V3::new(y[0], y[1], y[2]);
    let a = attitude_matrix([y[3], y[4], y[5], y[6]]);
    let p = m.orbit.point(m.orbit.node_angle(t), t);
    let momentum_body = m.inertia.component_mul(omega);
    let momentum = a.apply(momentum_body);
    let vertical_body = a.apply_transpose(p.radial);
    let (field, _) = m.field(t, &p, false);
    let field_body = a.apply_transpose(field);
    let no_moment = m.moment.dot(m.moment).le_bits(R::splat(0.0));
    let delta_m = angle_between_lanes(field_body, m.moment) * degrees;
    let sigma_deg = if with_sigma {
        // Wrapped into [0, 360) (a tiny negative angle becomes 0, never 360).
        let sigma = atan2(momentum.dot(p.along), momentum.dot(p.node)) * degrees;
        let wrapped = R::blend(sigma.lt_bits(R::splat(0.0)), sigma, sigma + R::splat(360.0));
        R::blend(R::splat(360.0).le_bits(wrapped), wrapped, R::splat(0.0))
    } else {
        R::splat(f64::NAN)
    };
    ObservablesLanes {
        omega_ratio: omega.dot(omega).sqrt() / m.mean_motion,
        rho_deg: angle_between_lanes(momentum, p.normal) * degrees,
        sigma_deg,
        theta_deg: angle_between_lanes(m.smallest_axis, momentum_body) * degrees,
        delta_deg: angle_between_lanes(m.smallest_axis, vertical_body) * degrees,
        delta_m_deg: R::blend(no_moment, delta_m, R::splat(f64::NAN)),
        kinetic_energy_j: R::splat(0.5) * omega.dot(momentum_body),
        angular_momentum_nms: momentum_body.dot(momentum_body).sqrt(),
        shadow: match &m.radiation {
            Some(radiation) => R::splat(1.0) - radiation.sunlight(t, &p, m.orbit.radius).2,
            None => R::splat(f64::NAN),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Body;
    use crate::initial::{flat_spin, state_from_attitude};

    #[test]
    fn rho_and_sigma_of_known_directions() {
        let params = Params::typical();
        for (rho, sigma) in
            [(0.0, 0.0), (30.0, 0.0), (90.0, 90.0), (120.0, 250.0), (180.0, 0.0), (45.0, 359.0)]
        {
            let obs = observe(&params, 0.0, &flat_spin(params.orbit(), rho, sigma, 2.0));
            assert!((obs.rho_deg - rho).abs() < 1e-9, "rho {rho}: {}", obs.rho_deg);
            if rho > 0.0 && rho < 180.0 {
                assert!((obs.sigma_deg - sigma).abs() < 1e-9, "sigma {sigma}: {}", obs.sigma_deg);
            }
            // Spin about z, K along z: theta (smallest axis y vs K) is 90 deg.
            assert!((obs.theta_deg - 90.0).abs() < 1e-9);
            let omega0 = params.orbit().mean_motion;
            assert!((obs.omega_ratio - 2f64.to_radians() / omega0).abs() < 1e-12);
        }
    }

    #[test]
    fn delta_delta_m_and_energy_by_hand() {
        // Identity attitude at t = 0: body axes = inertial axes; R = R_O X
        // (u0 = 0, RAAN0 = 0, N = X). The smallest axis y is across R: delta = 90.
        // B at the equator is along +Z; m = 10 x: delta_m = 90.
        let params = Params::typical();
        let y = state_from_attitude(&[1.0, 0.0, 0.0, 0.0], &Vector3::new(0.01, 0.0, 0.02));
        let obs = observe(&params, 0.0, &y);
        assert!((obs.delta_deg - 90.0).abs() < 1e-12);
        assert!((obs.delta_m_deg.unwrap() - 90.0).abs() < 1e-12);
        let energy = 0.5 * (2750.0 * 1e-4 + 4070.0 * 4e-4);
        assert!((obs.kinetic_energy_j - energy).abs() < 1e-12);
        let momentum = (27.5f64.powi(2) + 81.4f64.powi(2)).sqrt();
        assert!((obs.angular_momentum_nms - momentum).abs() < 1e-12);
        // A quarter turn about z puts body y along -X = -R: delta = 180.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let obs = observe(&params, 0.0, &state_from_attitude(&[h, 0.0, 0.0, h], &Vector3::zeros()));
        assert!((obs.delta_deg - 180.0).abs() < 1e-12);
        // Body x now along +Y, the field along +Z: still 90; no moment -> None.
        let body = Body { residual_moment: Vector3::zeros(), ..params.body().clone() };
        let params = params.with_body(body).unwrap();
        assert_eq!(observe(&params, 0.0, &y).delta_m_deg, None);
    }

    #[test]
    fn delta_m_under_igrf_is_the_angle_to_the_igrf_field_not_the_dipoles() {
        // Identity attitude at t = 0 and R = R_O X (u0 = 0, RAAN0 = 0): a
        // moment along the IGRF's B there has delta_m = 0; the dipole's B
        // (along +Z at the equator) is some 17 deg away from it.
        let field = crate::DipoleField {
            igrf: Some(crate::field::IgrfChoice {
                epoch: "2013-06-01T00:00:00Z".into(),
                degree: 8,
                evaluation: Default::default(),
            }),
            ..crate::DipoleField::default()
        };
        let params = Params::typical().with_field(field).unwrap();
        let r = params.orbit().radius_m;
        let (b, _) = params.igrf().unwrap().sample(0.0, [r, 0.0, 0.0], [0.0, 0.0, 0.0], false);
        let b = Vector3::from(b);
        assert!(b.normalize().z.acos().to_degrees() > 10.0, "the case tells the fields apart: {b:?}");
        let body = Body { residual_moment: b.normalize() * 10.0, ..params.body().clone() };
        let params = params.with_body(body).unwrap();
        let y = state_from_attitude(&[1.0, 0.0, 0.0, 0.0], &Vector3::new(0.01, 0.0, 0.02));
        let delta_m = observe(&params, 0.0, &y).delta_m_deg.unwrap();
        assert!(delta_m < 1e-6, "delta_m = {delta_m} deg");
    }
}
