//! Eddy-current torque `M_EC = [F (omega x B_b - Bdot_b)] x B_b`.
//!
//! The bracket is minus the rate of change of the field seen from the body,
//! so the torque vanishes when the field is frozen in the body. Passing a zero
//! `field_rate_body` gives the fast-rotation approximation (MODEL.md's
//! option, never the default).

use nalgebra::{Matrix3, Vector3};

/// Eddy-current torque, N m. `tensor` is F (S m^4), `omega` the angular
/// velocity (rad/s), `field_body` B_b (T) and `field_rate_body` A^T dB/dt
/// (T/s), all in body axes.
#[inline(always)]
pub fn eddy_current_torque(
    tensor: &Matrix3<f64>,
    omega: &Vector3<f64>,
    field_body: &Vector3<f64>,
    field_rate_body: &Vector3<f64>,
) -> Vector3<f64> {
    let seen_rate = omega.cross(field_body) - field_rate_body;
    (tensor * seen_rate).cross(field_body)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eddy_current_torque_brakes_a_spin_across_the_field() {
        // Spin 0.03 rad/s about z, B = 2e-5 T along x, F = 6.25e4 I:
        // omega x B = 6e-7 y; (F * 6e-7 y) x (2e-5 x) = -F 1.2e-11 z = -7.5e-7 z N m.
        let f = Matrix3::identity() * 6.25e4;
        let m = eddy_current_torque(
            &f,
            &Vector3::new(0.0, 0.0, 0.03),
            &Vector3::new(2e-5, 0.0, 0.0),
            &Vector3::zeros(),
        );
        assert!((m - Vector3::new(0.0, 0.0, -7.5e-7)).norm() < 1e-20, "{m:?}");
    }

    #[test]
    fn no_torque_when_the_field_is_frozen_in_the_body() {
        // The body turns with omega and the field turns with it: Bdot = omega x B.
        let f = Matrix3::new(3.0, 1.0, 0.5, 1.0, 2.0, 0.2, 0.5, 0.2, 4.0) * 1e4;
        let omega = Vector3::new(0.01, -0.02, 0.03);
        let b = Vector3::new(1e-5, 2e-5, -3e-5);
        let m = eddy_current_torque(&f, &omega, &b, &omega.cross(&b));
        assert_eq!(m, Vector3::zeros());
    }

    #[test]
    fn a_spin_along_the_field_feels_no_torque_from_a_spherical_tensor() {
        let f = Matrix3::identity() * 6.25e4;
        let b = Vector3::new(1e-5, 2e-5, -3e-5);
        let m = eddy_current_torque(&f, &(b * 1e3), &b, &Vector3::zeros());
        assert!(m.norm() < 1e-25);
    }
}
