//! The circular orbit with J2 nodal precession and the draconic rate.
//!
//! The orbit is a pure function of time: `Orbit::at(t)` gives the position,
//! the velocity and the semi-orbital frame (N, P, h) of MODEL.md at `t`
//! seconds after the start.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::constants::{EARTH_RADIUS_M, J2, MU_EARTH};
use crate::trig::sin_cos;

/// A circular orbit, as the user gives it (edges in km and degrees).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrbitElements {
    /// Altitude above the equatorial radius, km. Default: 770.
    pub altitude_km: f64,
    /// Inclination, degrees. Default: 98.3 (sun-synchronous at 770 km).
    pub inclination_deg: f64,
    /// Longitude of the ascending node at t = 0, degrees. Default: 0.
    pub raan0_deg: f64,
    /// Argument of latitude at t = 0, degrees. Default: 0.
    pub u0_deg: f64,
}

impl Default for OrbitElements {
    fn default() -> Self {
        Self { altitude_km: 770.0, inclination_deg: 98.3, raan0_deg: 0.0, u0_deg: 0.0 }
    }
}

/// The orbit with its derived rates, SI inside.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    /// Orbit radius R_O, m.
    pub radius_m: f64,
    /// Inclination, rad.
    pub inclination: f64,
    /// Node longitude at t = 0, rad.
    pub raan0: f64,
    /// Argument of latitude at t = 0, rad.
    pub u0: f64,
    /// Keplerian mean motion omega_0, rad/s: the unit of every reported rate.
    pub mean_motion: f64,
    /// Draconic rate omega_D = du/dt, rad/s.
    pub draconic_rate: f64,
    /// Nodal precession rate n_Omega, rad/s.
    pub nodal_rate: f64,
    cos_i: f64,
    sin_i: f64,
}

/// Where the satellite is at one instant, and the semi-orbital frame there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitState {
    /// Position R, m (inertial).
    pub position: Vector3<f64>,
    /// Unit vector along R (the local vertical, upwards).
    pub radial: Vector3<f64>,
    /// Velocity v, m/s (inertial), including the node's motion.
    pub velocity: Vector3<f64>,
    /// Unit vector to the ascending node, N (= S_z).
    pub node: Vector3<f64>,
    /// Direction of the velocity at the node, P = h x N (= S_x).
    pub along: Vector3<f64>,
    /// Orbit normal h (= S_y).
    pub normal: Vector3<f64>,
}

impl Orbit {
    /// The orbit of the given elements, with MODEL.md's rates.
    pub fn new(elements: &OrbitElements) -> Self {
        let radius_m = EARTH_RADIUS_M + elements.altitude_km * 1e3;
        let inclination = elements.inclination_deg.to_radians();
        let (sin_i, cos_i) = inclination.sin_cos();
        let mean_motion = (MU_EARTH / radius_m.powi(3)).sqrt();
        let re_over_r2 = (EARTH_RADIUS_M / radius_m).powi(2);
        let nodal_rate = -1.5 * J2 * MU_EARTH.sqrt() * EARTH_RADIUS_M.powi(2) / radius_m.powf(3.5) * cos_i;
        let draconic_rate = mean_motion * (1.0 - 1.5 * J2 * re_over_r2 * (1.0 - 4.0 * cos_i * cos_i));
        Self {
            radius_m,
            inclination,
            raan0: elements.raan0_deg.to_radians(),
            u0: elements.u0_deg.to_radians(),
            mean_motion,
            draconic_rate,
            nodal_rate,
            cos_i,
            sin_i,
        }
    }

    /// Draconic period 2 pi / omega_D, s: the length of one "orbit" in the
    /// per-orbit statistics.
    pub fn draconic_period(&self) -> f64 {
        std::f64::consts::TAU / self.draconic_rate
    }

    /// The semi-orbital frame (N, P, h) at time `t` (s), without the position.
    #[inline(always)]
    pub fn frame(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (so, co) = sin_cos(self.raan0 + self.nodal_rate * t);
        let node = Vector3::new(co, so, 0.0);
        let along = Vector3::new(-self.cos_i * so, self.cos_i * co, self.sin_i);
        let normal = Vector3::new(self.sin_i * so, -self.sin_i * co, self.cos_i);
        (node, along, normal)
    }

    /// Position, velocity and frame at time `t` (s).
    #[inline(always)]
    pub fn at(&self, t: f64) -> OrbitState {
        let (node, along, normal) = self.frame(t);
        let (su, cu) = sin_cos(self.u0 + self.draconic_rate * t);
        let radial = cu * node + su * along;
        let position = self.radius_m * radial;
        // v = R_O omega_D (-sin u N + cos u P) + n_Omega Z x R, with Z x R = (-R_y, R_x, 0).
        let velocity = self.radius_m * self.draconic_rate * (cu * along - su * node)
            + self.nodal_rate * Vector3::new(-position.y, position.x, 0.0);
        OrbitState { position, radial, velocity, node, along, normal }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::SECONDS_PER_DAY;

    fn sso() -> Orbit {
        Orbit::new(&OrbitElements::default())
    }

    #[test]
    fn nodal_precession_of_the_sun_synchronous_orbit_is_0_965_deg_per_day() {
        let rate_deg_day = sso().nodal_rate.to_degrees() * SECONDS_PER_DAY;
        assert!((rate_deg_day - 0.965).abs() < 0.001, "n_Omega = {rate_deg_day} deg/day");
    }

    #[test]
    fn period_and_spin_rate_unit_match_model_md() {
        let orbit = sso();
        let period_min = std::f64::consts::TAU / orbit.mean_motion / 60.0;
        assert!((period_min - 100.2).abs() < 0.05, "period {period_min} min");
        let two_deg_s = 2f64.to_radians() / orbit.mean_motion;
        assert!((two_deg_s - 33.4).abs() < 0.05, "2 deg/s = {two_deg_s} omega_0");
    }

    #[test]
    fn frame_is_right_handed_and_orthonormal_and_velocity_is_tangent() {
        let orbit = sso();
        for t in [0.0, 1234.5, 3.0e7] {
            let s = orbit.at(t);
            assert!((s.along.cross(&s.normal) - s.node).norm() < 1e-15);
            assert!((s.normal.cross(&s.node) - s.along).norm() < 1e-15);
            assert!((s.position.norm() - orbit.radius_m).abs() < 1e-6);
            assert!(s.position.dot(&s.velocity).abs() < 1e-6 * orbit.radius_m);
        }
    }

    #[test]
    fn velocity_is_the_derivative_of_position() {
        let orbit = sso();
        let (t, dt) = (5.0e5, 1e-2);
        let fd = (orbit.at(t + dt).position - orbit.at(t - dt).position) / (2.0 * dt);
        let v = orbit.at(t).velocity;
        assert!((fd - v).norm() < 1e-6 * v.norm(), "fd {fd:?} v {v:?}");
    }

    #[test]
    fn node_and_start_point_follow_the_elements() {
        let orbit = Orbit::new(&OrbitElements { raan0_deg: 90.0, u0_deg: 90.0, ..Default::default() });
        let s = orbit.at(0.0);
        assert!((s.node - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        // u0 = 90 deg: at the highest latitude, R along P.
        assert!((s.position / orbit.radius_m - s.along).norm() < 1e-15);
        let polar = Orbit::new(&OrbitElements { inclination_deg: 90.0, ..Default::default() });
        assert!(polar.nodal_rate.abs() < 1e-20);
        assert!((polar.draconic_rate / polar.mean_motion - 0.998_707).abs() < 1e-6);
    }
}
