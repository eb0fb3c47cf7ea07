//! The observables of MODEL.md, computed in one place from a state.
//!
//! Angles are in degrees: `rho` and `sigma` of K in the osculating
//! (precessing) semi-orbital frame, `theta` between the smallest-moment axis
//! and K, `delta` between the smallest-moment axis and the local vertical,
//! `delta_m` between the field and the residual moment (undefined, `None`,
//! when the moment is zero).

use nalgebra::Vector3;

use crate::attitude::rotation_matrix;
use crate::dynamics::{Params, StateVector, omega_of, quaternion_of};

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
/// on ties. Body y for the typical satellite.
pub fn smallest_axis(inertia: &Vector3<f64>) -> usize {
    let mut best = 0;
    for i in 1..3 {
        if inertia[i] < inertia[best] {
            best = i;
        }
    }
    best
}

/// The observables of state `y` at time `t` (s).
pub fn observe(params: &Params, t: f64, y: &StateVector) -> Observables {
    let omega = omega_of(y);
    let a = rotation_matrix(&quaternion_of(y));
    let orbit = params.orbit.at(t);
    let inertia = &params.body.inertia;
    let momentum_body = inertia.component_mul(&omega);
    let momentum = a * momentum_body;
    let axis = Vector3::ith(smallest_axis(inertia), 1.0);
    let vertical_body = a.transpose() * orbit.radial;
    let moment = &params.body.residual_moment;
    let delta_m_deg = if *moment == Vector3::zeros() {
        None
    } else {
        let field_body = a.transpose() * params.field_at(t, &orbit, false).field;
        Some(angle_between(&field_body, moment).to_degrees())
    };
    let sigma = momentum.dot(&orbit.along).atan2(momentum.dot(&orbit.node));
    Observables {
        t_days: t / crate::constants::SECONDS_PER_DAY,
        omega_ratio: omega.norm() / params.orbit.mean_motion,
        rho_deg: angle_between(&momentum, &orbit.normal).to_degrees(),
        sigma_deg: wrap_degrees(sigma.to_degrees()),
        theta_deg: angle_between(&axis, &momentum_body).to_degrees(),
        delta_deg: angle_between(&axis, &vertical_body).to_degrees(),
        delta_m_deg,
        kinetic_energy_j: 0.5 * omega.dot(&momentum_body),
        angular_momentum_nms: momentum_body.norm(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::initial::{flat_spin, state_from_attitude};

    #[test]
    fn rho_and_sigma_of_known_directions() {
        let params = Params::typical();
        for (rho, sigma) in
            [(0.0, 0.0), (30.0, 0.0), (90.0, 90.0), (120.0, 250.0), (180.0, 0.0), (45.0, 359.0)]
        {
            let obs = observe(&params, 0.0, &flat_spin(&params.orbit, rho, sigma, 2.0));
            assert!((obs.rho_deg - rho).abs() < 1e-9, "rho {rho}: {}", obs.rho_deg);
            if rho > 0.0 && rho < 180.0 {
                assert!((obs.sigma_deg - sigma).abs() < 1e-9, "sigma {sigma}: {}", obs.sigma_deg);
            }
            // Spin about z, K along z: theta (smallest axis y vs K) is 90 deg.
            assert!((obs.theta_deg - 90.0).abs() < 1e-9);
            let omega0 = params.orbit.mean_motion;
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
        let mut params = params;
        params.body.residual_moment = Vector3::zeros();
        assert_eq!(observe(&params, 0.0, &y).delta_m_deg, None);
    }
}
