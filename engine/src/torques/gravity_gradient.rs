//! Gravity-gradient torque `M_G = 3 mu_G / |R|^5 * R_b x (J R_b)`, written
//! with the unit vertical: `3 mu_G / |R|^3 * r_b x (J r_b)`, r_b = R_b / |R|.

use crate::lanes::{Real, V3};

/// Gravity-gradient torque, N m, for the unit vertical `r_hat_body` (body
/// axes), the principal moments `inertia` (kg m^2) and
/// `three_mu_over_r3 = 3 mu_G / |R|^3` (1/s^2, 3 omega_0^2 on a circular orbit).
#[inline(always)]
pub fn gravity_gradient_torque<R: Real>(r_hat_body: V3<R>, inertia: V3<R>, three_mu_over_r3: R) -> V3<R> {
    r_hat_body.cross(inertia.component_mul(r_hat_body)).scale(three_mu_over_r3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::MU_EARTH;

    #[test]
    fn gravity_gradient_torque_by_hand() {
        let r = 7_148_245.0_f64;
        let scale = 3.0 * MU_EARTH / r.powi(3);
        let j = V3::new(2750.0, 2570.0, 4070.0);
        // Along a principal axis: no torque.
        assert_eq!(gravity_gradient_torque(V3::new(0.0, 1.0, 0.0), j, scale), V3::new(0.0, 0.0, 0.0));
        // r_b = (cos 30, sin 30, 0): r x Jr = c s (J_y - J_x) z.
        let (s, c) = 30f64.to_radians().sin_cos();
        let m = gravity_gradient_torque(V3::new(c, s, 0.0), j, scale);
        let expected = 3.0 * MU_EARTH / r.powi(3) * c * s * (2570.0 - 2750.0);
        // 3 omega_0^2 = 3 * 3.986e14 / r^3 = 3.2740e-6 /s^2 -> -2.5518e-4 N m.
        assert!((expected + 2.5518e-4).abs() < 1e-8, "{expected}");
        assert!((m.z - expected).abs() < 1e-15 && m.x == 0.0 && m.y == 0.0, "{m:?}");
    }
}
