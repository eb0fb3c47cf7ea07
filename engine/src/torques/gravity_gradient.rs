//! Gravity-gradient torque `M_G = 3 mu_G / |R|^5 * R_b x (J R_b)`.

use nalgebra::Vector3;

use crate::constants::MU_EARTH;

/// Gravity-gradient torque, N m, for the position `r_body` (m, body axes) and
/// the principal moments `inertia` (kg m^2).
#[inline]
pub fn gravity_gradient_torque(r_body: &Vector3<f64>, inertia: &Vector3<f64>) -> Vector3<f64> {
    let r2 = r_body.norm_squared();
    let coefficient = 3.0 * MU_EARTH / (r2 * r2 * r2.sqrt());
    coefficient * r_body.cross(&inertia.component_mul(r_body))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_gradient_torque_by_hand() {
        let r = 7_148_245.0_f64;
        let j = Vector3::new(2750.0, 2570.0, 4070.0);
        // Along a principal axis: no torque.
        assert_eq!(
            gravity_gradient_torque(&Vector3::new(0.0, r, 0.0), &j),
            Vector3::zeros()
        );
        // R_b = r (cos 30, sin 30, 0): R x JR = r^2 c s (J_y - J_x) z.
        let (s, c) = 30f64.to_radians().sin_cos();
        let m = gravity_gradient_torque(&Vector3::new(r * c, r * s, 0.0), &j);
        let expected = 3.0 * MU_EARTH / r.powi(3) * c * s * (2570.0 - 2750.0);
        // 3 omega_0^2 = 3 * 3.986e14 / r^3 = 3.2740e-6 /s^2 -> -2.5518e-4 N m.
        assert!((expected + 2.5518e-4).abs() < 1e-8, "{expected}");
        assert!(
            (m - Vector3::new(0.0, 0.0, expected)).norm() < 1e-15,
            "{m:?}"
        );
    }
}
