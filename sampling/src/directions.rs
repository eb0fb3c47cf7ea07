//! Direction sets: Fibonacci lattices and uniform directions on the sphere,
//! and uniform attitudes on SO(3).

use nalgebra::{Matrix3, Vector3};
use rand_chacha::ChaCha20Rng;

pub use engine::initial::angles_of;
pub use engine::observables::wrap_degrees;

use crate::seeds::uniform01;

/// The `n` points of the Fibonacci lattice on the unit sphere, as (rho,
/// sigma) in degrees in the (N, P, h) basis: `cos rho = 1 - (2i + 1)/n`,
/// `sigma = 360 i / phi` (mod 360), i = 0..n.
pub fn fibonacci(n: usize) -> Vec<(f64, f64)> {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    (0..n)
        .map(|i| {
            let z = 1.0 - (2 * i + 1) as f64 / n as f64;
            let sigma = (360.0 * i as f64 / phi).rem_euclid(360.0);
            (z.clamp(-1.0, 1.0).acos().to_degrees(), sigma)
        })
        .collect()
}

/// A direction uniform on the sphere from two uniforms in [0, 1):
/// `cos rho = 1 - 2 u1`, `sigma = 360 u2`. Returns (rho, sigma) in degrees.
pub fn isotropic_from_unit(u1: f64, u2: f64) -> (f64, f64) {
    ((1.0 - 2.0 * u1).clamp(-1.0, 1.0).acos().to_degrees(), 360.0 * u2)
}

/// A direction uniform on the spherical cap of half-angle `half_angle_deg`
/// about the unit `axis` (in its basis), from two uniforms in [0, 1):
/// `cos c = 1 - u1 (1 - cos half_angle)` from the axis, at azimuth
/// `360 u2` about it. Returns (rho, sigma) in degrees.
pub fn cone_from_unit(axis: [f64; 3], half_angle_deg: f64, u1: f64, u2: f64) -> (f64, f64) {
    let a = Vector3::from(axis).normalize();
    let cos_c = 1.0 - u1 * (1.0 - half_angle_deg.to_radians().cos());
    let sin_c = (1.0 - cos_c * cos_c).max(0.0).sqrt();
    // Two unit vectors across the axis.
    let helper = if a.z.abs() < 0.9 { Vector3::z() } else { Vector3::x() };
    let e1 = a.cross(&helper).normalize();
    let e2 = a.cross(&e1);
    let (sp, cp) = (std::f64::consts::TAU * u2).sin_cos();
    angles_of(&(a * cos_c + (e1 * cp + e2 * sp) * sin_c))
}

/// A direction given in inertial axes by its right ascension and
/// declination (deg), as (rho, sigma) in degrees in the (N, P, h) basis of
/// `orbit` at t = 0 (its frame, in which [`engine::initial::flat_spin`]
/// places a direction; docs/model.md, Frames).
pub fn inertial_to_orbit(ra_deg: f64, dec_deg: f64, orbit: &engine::Orbit) -> (f64, f64) {
    let (sa, ca) = ra_deg.to_radians().sin_cos();
    let (sd, cd) = dec_deg.to_radians().sin_cos();
    let s = Vector3::new(cd * ca, cd * sa, sd);
    let (n, p, h) = orbit.frame(0.0);
    angles_of(&Vector3::new(s.dot(&n), s.dot(&p), s.dot(&h)))
}

/// A direction uniform on the sphere, drawn from `rng`.
pub fn isotropic(rng: &mut ChaCha20Rng) -> (f64, f64) {
    let u1 = uniform01(rng);
    let u2 = uniform01(rng);
    isotropic_from_unit(u1, u2)
}

/// The unit vector of the direction (rho, sigma), deg, in its basis: polar
/// angle from the third axis, azimuth from the first towards the second.
pub fn unit_vector(rho_deg: f64, sigma_deg: f64) -> Vector3<f64> {
    let (sr, cr) = rho_deg.to_radians().sin_cos();
    let (ss, cs) = sigma_deg.to_radians().sin_cos();
    Vector3::new(sr * cs, sr * ss, cr)
}

/// A unit vector uniform on the sphere, drawn from `rng` (body axes).
pub fn isotropic_vector(rng: &mut ChaCha20Rng) -> Vector3<f64> {
    let (rho, sigma) = isotropic(rng);
    unit_vector(rho, sigma)
}

/// A rotation uniform on SO(3) (Shoemake's method: a uniform unit
/// quaternion from three uniforms). Uniform Euler angles are not uniform.
pub fn uniform_rotation(rng: &mut ChaCha20Rng) -> Matrix3<f64> {
    let (u1, u2, u3) = (uniform01(rng), uniform01(rng), uniform01(rng));
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let tau = std::f64::consts::TAU;
    let q = [a * (tau * u2).sin(), a * (tau * u2).cos(), b * (tau * u3).sin(), b * (tau * u3).cos()];
    engine::attitude::rotation_matrix(&[q[3], q[0], q[1], q[2]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seeds::stream;

    #[test]
    fn fibonacci_points_are_spread_evenly() {
        let pts = fibonacci(200);
        assert_eq!(pts.len(), 200);
        // Equal-area: as many points with cos rho > 0 as below.
        let north = pts.iter().filter(|(r, _)| *r < 90.0).count();
        assert_eq!(north, 100);
        // Mean direction near zero.
        let mean: Vector3<f64> = pts.iter().map(|(r, s)| unit_vector(*r, *s)).sum::<Vector3<f64>>() / 200.0;
        assert!(mean.norm() < 0.01, "{mean:?}");
    }

    #[test]
    fn an_inertial_axis_is_placed_by_the_node_and_inclination() {
        let orbit = |raan0_deg: f64, inclination_deg: f64| {
            engine::Orbit::new(&engine::OrbitElements {
                altitude_km: 800.0,
                inclination_deg,
                raan0_deg,
                u0_deg: 0.0,
                epoch: None,
            })
        };
        let inertial_to_orbit = |ra, dec, raan, inc| inertial_to_orbit(ra, dec, &orbit(raan, inc));
        // The pole is h of an equatorial orbit, and sits at rho = i from h.
        assert!(inertial_to_orbit(123.0, 90.0, 40.0, 0.0).0.abs() < 1e-12);
        let (rho, sigma) = inertial_to_orbit(0.0, 90.0, 40.0, 30.0);
        assert!((rho - 30.0).abs() < 1e-12, "{rho}");
        // The pole leans from h towards P (P has +sin i along Z).
        assert!((sigma - 90.0).abs() < 1e-12, "{sigma}");
        // The node itself is N (sigma 0, rho 90) and the orbit normal h.
        let (rho, sigma) = inertial_to_orbit(250.0, 0.0, 250.0, 52.0);
        assert!((rho - 90.0).abs() < 1e-12 && wrap_degrees(sigma).abs() < 1e-12, "{rho} {sigma}");
        let (ra, dec) = (250.0_f64 - 90.0, 90.0 - 52.0);
        let (rho, _) = inertial_to_orbit(ra, dec, 250.0, 52.0);
        assert!(rho.abs() < 1e-9, "{rho}");
        // Back to inertial through unit_vector: the same vector.
        let (raan, inc, ra, dec) = (214.87_f64, 52.64_f64, 272.36_f64, -65.78_f64);
        let (rho, sigma) = inertial_to_orbit(ra, dec, raan, inc);
        let v = unit_vector(rho, sigma);
        let (so, co) = raan.to_radians().sin_cos();
        let (si, ci) = inc.to_radians().sin_cos();
        let inertial = Vector3::new(co, so, 0.0) * v.x
            + Vector3::new(-ci * so, ci * co, si) * v.y
            + Vector3::new(si * so, -si * co, ci) * v.z;
        let want = Vector3::new(
            dec.to_radians().cos() * ra.to_radians().cos(),
            dec.to_radians().cos() * ra.to_radians().sin(),
            dec.to_radians().sin(),
        );
        assert!((inertial - want).norm() < 1e-12);
    }

    #[test]
    fn cone_directions_fill_their_cap_uniformly() {
        let axis = [-0.4716, -0.0120, -0.8818];
        let a = Vector3::from(axis).normalize();
        let mut rng = stream(2, 1);
        let (n, half) = (20_000, 3.0f64);
        let mut inner = 0;
        let mut mean = Vector3::zeros();
        for _ in 0..n {
            let (rho, sigma) = cone_from_unit(axis, half, uniform01(&mut rng), uniform01(&mut rng));
            let v = unit_vector(rho, sigma);
            let angle = v.dot(&a).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(angle <= half + 1e-9, "{angle}");
            inner += (angle <= half / 2.0) as usize;
            mean += v;
        }
        // Uniform on the cap: the inner half-angle holds (1 - cos(a/2)) /
        // (1 - cos a) of it (0.2500 to 1e-4 here); the mean is along the axis.
        let expected = (1.0 - (half / 2.0).to_radians().cos()) / (1.0 - half.to_radians().cos());
        assert!((inner as f64 / n as f64 - expected).abs() < 0.01, "{inner}");
        assert!((mean.normalize() - a).norm() < 1e-3);
    }

    #[test]
    fn isotropic_vectors_have_the_moments_of_the_uniform_sphere() {
        let mut rng = stream(1, 1);
        let n = 40_000;
        let (mut m, mut zz) = (Vector3::zeros(), 0.0);
        for _ in 0..n {
            let v = isotropic_vector(&mut rng);
            m += v;
            zz += v.z * v.z;
        }
        // E[v] = 0, E[z^2] = 1/3; standard errors 0.003 and 0.0015.
        assert!((m / n as f64).norm() < 0.015);
        assert!((zz / n as f64 - 1.0 / 3.0).abs() < 0.006);
    }

    #[test]
    fn uniform_rotations_are_rotations_with_uniform_axes() {
        let mut rng = stream(2, 3);
        let n = 20_000;
        let mut trace = 0.0;
        let mut z_axis_zz = 0.0;
        for _ in 0..n {
            let r = uniform_rotation(&mut rng);
            assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12);
            assert!((r.determinant() - 1.0).abs() < 1e-12);
            trace += r.trace();
            z_axis_zz += (r * Vector3::z()).z.powi(2);
        }
        // Haar measure: E[R] = 0, so E[trace] = 0 (uniform Euler angles give
        // a positive mean), and the image of any axis is uniform: E[z^2] = 1/3.
        assert!((trace / n as f64).abs() < 0.03, "{}", trace / n as f64);
        assert!((z_axis_zz / n as f64 - 1.0 / 3.0).abs() < 0.01);
    }
}
