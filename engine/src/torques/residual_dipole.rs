//! Torque of the residual magnetic dipole, `M_M = m x B_b`.

use crate::lanes::{Real, V3};

/// Residual-dipole torque, N m, for the moment `moment` (A m^2) and the field
/// `field_body` (T), both in body axes.
#[inline(always)]
pub fn residual_dipole_torque<R: Real>(moment: V3<R>, field_body: V3<R>) -> V3<R> {
    moment.cross(field_body)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn residual_dipole_torque_by_hand() {
        // 10 A m^2 along x in a 2e-5 T field along y: 2e-4 N m about z.
        let m = residual_dipole_torque(V3::new(10.0, 0.0, 0.0), V3::new(0.0, 2e-5, 0.0));
        assert_eq!(m, V3::new(0.0, 0.0, 2e-4));
        // A moment along the field feels no torque.
        let b = V3::new(1e-5, -2e-5, 3e-5);
        assert_eq!(residual_dipole_torque(b.scale(1e6), b), V3::new(0.0, 0.0, 0.0));
    }
}
