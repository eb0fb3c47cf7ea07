//! Eddy-current torque `M_EC = [F (omega x B_b - Bdot_b)] x B_b`.
//!
//! The bracket is minus the rate of change of the field seen from the body,
//! so the torque vanishes when the field is frozen in the body. Passing a zero
//! `field_rate_body` gives the fast-rotation approximation (the model's
//! option, never the default).

use crate::lanes::{Real, Sym3, V3};

/// Eddy-current torque, N m. `tensor` is F (S m^4), `omega` the angular
/// velocity (rad/s), `field_body` B_b (T) and `field_rate_body` A^T dB/dt
/// (T/s), all in body axes.
#[inline(always)]
pub fn eddy_current_torque<R: Real>(
    tensor: &Sym3<R>,
    omega: V3<R>,
    field_body: V3<R>,
    field_rate_body: V3<R>,
) -> V3<R> {
    let seen_rate = omega.cross(field_body).minus(field_rate_body);
    tensor.apply(seen_rate).cross(field_body)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> V3<f64> {
        V3::new(x, y, z)
    }

    fn spherical(f: f64) -> Sym3<f64> {
        Sym3 { diagonal: v(f, f, f), off: v(0.0, 0.0, 0.0) }
    }

    #[test]
    fn eddy_current_torque_brakes_a_spin_across_the_field() {
        // Spin 0.03 rad/s about z, B = 2e-5 T along x, F = 6.25e4 I:
        // omega x B = 6e-7 y; (F * 6e-7 y) x (2e-5 x) = -F 1.2e-11 z = -7.5e-7 z N m.
        let m =
            eddy_current_torque(&spherical(6.25e4), v(0.0, 0.0, 0.03), v(2e-5, 0.0, 0.0), v(0.0, 0.0, 0.0));
        assert!((m.z + 7.5e-7).abs() < 1e-20 && m.x == 0.0 && m.y == 0.0, "{m:?}");
    }

    #[test]
    fn no_torque_when_the_field_is_frozen_in_the_body() {
        // The body turns with omega and the field turns with it: Bdot = omega x B.
        let f = Sym3 { diagonal: v(3e4, 2e4, 4e4), off: v(1e4, 0.5e4, 0.2e4) };
        let omega = v(0.01, -0.02, 0.03);
        let b = v(1e-5, 2e-5, -3e-5);
        let m = eddy_current_torque(&f, omega, b, omega.cross(b));
        assert_eq!(m, v(0.0, 0.0, 0.0));
    }

    #[test]
    fn a_spin_along_the_field_feels_no_torque_from_a_spherical_tensor() {
        let b = v(1e-5, 2e-5, -3e-5);
        let m = eddy_current_torque(&spherical(6.25e4), b.scale(1e3), b, v(0.0, 0.0, 0.0));
        assert!(m.dot(m).sqrt() < 1e-25);
    }
}
