//! Attitude quaternions (Hamilton, scalar first, body -> inertial) and their
//! kinematics `dq/dt = (1/2) q o (0, omega)`.

use nalgebra::{Matrix3, Vector3};

use crate::lanes::{M3, Real, V3};

/// A quaternion as `[w, x, y, z]`.
pub type Quat = [f64; 4];

/// The rotation matrix `A(q)` with `x_I = A x_B`: [`attitude_matrix`] on one lane.
///
/// It is divided by `|q|^2`, so it is exactly orthogonal even for a quaternion
/// that has drifted from unit length inside a step; the equations of motion
/// then do not depend on `|q|`, and renormalising at step ends is exact.
#[inline]
pub fn rotation_matrix(q: &Quat) -> Matrix3<f64> {
    let [a, b, c] = attitude_matrix(*q).rows;
    Matrix3::new(a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z)
}

/// `A(q)` lane by lane, by rows, divided by `|q|^2` (see [`rotation_matrix`]).
#[inline(always)]
pub fn attitude_matrix<R: Real>(q: [R; 4]) -> M3<R> {
    let [w, x, y, z] = q;
    let s = R::splat(2.0) / (w * w + x * x + y * y + z * z);
    let (xx, yy, zz) = (s * x * x, s * y * y, s * z * z);
    let (xy, xz, yz) = (s * x * y, s * x * z, s * y * z);
    let (wx, wy, wz) = (s * w * x, s * w * y, s * w * z);
    let one = R::splat(1.0);
    M3 {
        rows: [
            V3::new(one - yy - zz, xy - wz, xz + wy),
            V3::new(xy + wz, one - xx - zz, yz - wx),
            V3::new(xz - wy, yz + wx, one - xx - yy),
        ],
    }
}

/// `dq/dt = (1/2) q o (0, omega)`, omega in body axes.
#[inline]
pub fn quaternion_rate(q: &Quat, omega: &Vector3<f64>) -> Quat {
    quaternion_rate_lanes(*q, V3::from(*omega))
}

/// [`quaternion_rate`] lane by lane.
#[inline(always)]
pub fn quaternion_rate_lanes<R: Real>(q: [R; 4], omega: V3<R>) -> [R; 4] {
    let [w, x, y, z] = q;
    let (p, r, s) = (omega.x, omega.y, omega.z);
    let half = R::splat(0.5);
    [
        half * (-x * p - y * r - z * s),
        half * (w * p + y * s - z * r),
        half * (w * r + z * p - x * s),
        half * (w * s + x * r - y * p),
    ]
}

/// nalgebra's `UnitQuaternion::from_matrix` (Mueller's iteration from the
/// identity), stopped after [`ROTATION_ITERATIONS`]: unbounded, a matrix
/// that is not finite (a spin that overflowed) never converged and the run
/// never ended. A rotation converges long before, to the same bits; a
/// matrix that is not finite gives some rotation, and the run, whose spin
/// is then not finite either, fails as non-finite at its first step.
pub fn rotation_quaternion(a: &Matrix3<f64>) -> nalgebra::UnitQuaternion<f64> {
    let r = nalgebra::Rotation3::from_matrix_eps(
        a,
        f64::EPSILON,
        ROTATION_ITERATIONS,
        nalgebra::Rotation3::identity(),
    );
    nalgebra::UnitQuaternion::from_rotation_matrix(&r)
}

/// The most iterations [`rotation_quaternion`] takes.
pub const ROTATION_ITERATIONS: usize = 10_000;

/// The unit quaternion of a rotation matrix (Shepperd's method, stable for
/// every rotation), with `w >= 0`.
pub fn quaternion_from_matrix(a: &Matrix3<f64>) -> Quat {
    let trace = a.trace();
    let q = if trace > a[(0, 0)].max(a[(1, 1)]).max(a[(2, 2)]) {
        let s = 2.0 * (1.0 + trace).sqrt();
        [0.25 * s, (a[(2, 1)] - a[(1, 2)]) / s, (a[(0, 2)] - a[(2, 0)]) / s, (a[(1, 0)] - a[(0, 1)]) / s]
    } else if a[(0, 0)] >= a[(1, 1)] && a[(0, 0)] >= a[(2, 2)] {
        let s = 2.0 * (1.0 + a[(0, 0)] - a[(1, 1)] - a[(2, 2)]).sqrt();
        [(a[(2, 1)] - a[(1, 2)]) / s, 0.25 * s, (a[(0, 1)] + a[(1, 0)]) / s, (a[(0, 2)] + a[(2, 0)]) / s]
    } else if a[(1, 1)] >= a[(2, 2)] {
        let s = 2.0 * (1.0 + a[(1, 1)] - a[(0, 0)] - a[(2, 2)]).sqrt();
        [(a[(0, 2)] - a[(2, 0)]) / s, (a[(0, 1)] + a[(1, 0)]) / s, 0.25 * s, (a[(1, 2)] + a[(2, 1)]) / s]
    } else {
        let s = 2.0 * (1.0 + a[(2, 2)] - a[(0, 0)] - a[(1, 1)]).sqrt();
        [(a[(1, 0)] - a[(0, 1)]) / s, (a[(0, 2)] + a[(2, 0)]) / s, (a[(1, 2)] + a[(2, 1)]) / s, 0.25 * s]
    };
    let sign = if q[0] < 0.0 { -1.0 } else { 1.0 };
    let n = sign / (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [q[0] * n, q[1] * n, q[2] * n, q[3] * n]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_about_z_by_90_degrees_maps_x_to_y() {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let a = rotation_matrix(&[h, 0.0, 0.0, h]);
        assert!((a * Vector3::x() - Vector3::y()).norm() < 1e-15);
        assert!((a * Vector3::z() - Vector3::z()).norm() < 1e-15);
        // Scaling q changes nothing.
        assert!((rotation_matrix(&[3.0 * h, 0.0, 0.0, 3.0 * h]) - a).norm() < 1e-15);
    }

    #[test]
    fn matrix_and_quaternion_round_trip() {
        for q in [[0.1, 0.7, -0.3, 0.2], [0.0, 0.0, 1.0, 0.0], [0.9, 0.0, 0.1, -0.4], [0.01, -0.5, 0.5, 0.7]]
        {
            let a = rotation_matrix(&q);
            let back = rotation_matrix(&quaternion_from_matrix(&a));
            assert!((a - back).norm() < 1e-14, "{q:?}");
            assert!((a * a.transpose() - Matrix3::identity()).norm() < 1e-14);
        }
    }

    #[test]
    fn quaternion_rate_turns_the_body_at_omega() {
        // dA/dt = A [omega]x: compare by finite difference of one Euler step.
        let q = [0.9, 0.1, -0.3, 0.2];
        let omega = Vector3::new(0.3, -0.2, 0.5);
        let dq = quaternion_rate(&q, &omega);
        let dt = 1e-7;
        let q2 = [q[0] + dt * dq[0], q[1] + dt * dq[1], q[2] + dt * dq[2], q[3] + dt * dq[3]];
        let da = (rotation_matrix(&q2) - rotation_matrix(&q)) / dt;
        let expected = rotation_matrix(&q) * omega.cross_matrix();
        assert!((da - expected).norm() < 1e-6, "{da} vs {expected}");
    }

    #[test]
    fn the_rotation_quaternion_is_nalgebras_and_ends_on_a_matrix_that_is_not_finite() {
        use nalgebra::{Rotation3, UnitQuaternion, Vector3};
        // nalgebra's own iteration, unbounded, to the same bits: rotations
        // all round, half turns (where the iteration from the identity
        // starts worst) among them.
        let mut angles = vec![std::f64::consts::PI, -std::f64::consts::PI, std::f64::consts::PI - 1e-9];
        angles.extend((0..40).map(|k| -3.1 + 0.155 * k as f64));
        for (k, angle) in angles.into_iter().enumerate() {
            let axis = Vector3::new((k as f64 * 0.7).sin(), (k as f64 * 1.3).cos(), 0.4 - 0.03 * k as f64);
            let a = *Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix();
            let ours = rotation_quaternion(&a);
            let theirs = UnitQuaternion::from_matrix(&a);
            assert_eq!(ours.coords, theirs.coords, "angle {angle}");
        }
        // A spin that overflowed made a NaN attitude, on which the
        // unbounded iteration never returned: now it does.
        let q = rotation_quaternion(&Matrix3::from_element(f64::NAN));
        assert!((q.coords.norm() - 1.0).abs() < 1e-12, "{q:?}");
    }
}
