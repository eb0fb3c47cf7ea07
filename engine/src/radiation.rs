//! Radiation force and torque on a faceted shape: solar radiation pressure
//! on flat facets that absorb, reflect specularly and reflect diffusely,
//! and optionally the recoil of the absorbed light re-emitted as heat
//! (Lambertian and instantaneous, from a front and a back of their own
//! emissivities: the YORP part).
//!
//! The first pieces of radiation torques (issue "Radiation torques"), with
//! [`crate::sun`]: no run uses them yet, and there are no shapes or
//! scenario keys. No self-shadowing: every facet whose front faces the Sun
//! is lit.
//!
//! The law is the flat plate's (Montenbruck and Gill, Satellite Orbits,
//! 2000, eq. 3.73; D-SPOSE's `srp_force`): with P the radiation pressure
//! (flux / c), A the facet's area, n its outward unit normal, s the unit
//! vector to the Sun and cos(theta) = n . s > 0, the fractions absorbed
//! (rho_a), reflected specularly (rho_s) and diffusely (rho_d) summing to 1,
//!
//! `F = -P A cos(theta) [(1 - rho_s) s + 2 (rho_s cos(theta) + rho_d / 3) n]`.
//!
//! Thermal re-emission: the absorbed power P c A cos(theta) rho_a leaves
//! the plate again as heat, a share eps_f / (eps_f + eps_b) from the front
//! and the rest from the back, each Lambertian (a recoil of 2/3 of its
//! power over c along the normal), so
//!
//! `F_th = -(2/3) P A cos(theta) rho_a (eps_f - eps_b) / (eps_f + eps_b) n`.
//!
//! The torque about the centre of mass is the facet's centroid (relative to
//! the centre of mass) crossed with its force, summed over the facets.

/// The speed of light, m/s.
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;

/// One flat facet, in body axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Facet {
    /// Area, m^2.
    pub area_m2: f64,
    /// Outward unit normal (the front).
    pub normal: [f64; 3],
    /// Centroid relative to the centre of mass, m.
    pub centroid_m: [f64; 3],
    /// Fraction absorbed.
    pub absorbed: f64,
    /// Fraction reflected specularly.
    pub specular: f64,
    /// Fraction reflected diffusely.
    pub diffuse: f64,
    /// Emissivities of the front and the back, for the thermal part (both 0:
    /// no thermal re-emission).
    pub emissivity: (f64, f64),
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl Facet {
    /// The radiation force on the facet, N, under pressure `pressure_pa`
    /// (flux / c, times the lit share) from the unit direction `sun` to the
    /// Sun (body axes); with `thermal`, the re-emission's recoil too.
    pub fn force(&self, sun: [f64; 3], pressure_pa: f64, thermal: bool) -> [f64; 3] {
        let cos = dot(self.normal, sun);
        if cos <= 0.0 {
            return [0.0; 3];
        }
        let scale = pressure_pa * self.area_m2 * cos;
        let mut along_normal = 2.0 * (self.specular * cos + self.diffuse / 3.0);
        let (front, back) = self.emissivity;
        if thermal && front + back > 0.0 {
            along_normal += 2.0 / 3.0 * self.absorbed * (front - back) / (front + back);
        }
        std::array::from_fn(|i| -scale * ((1.0 - self.specular) * sun[i] + along_normal * self.normal[i]))
    }
}

/// The radiation force (N) and the torque about the centre of mass (N m)
/// on `facets`, body axes, for the unit direction `sun` to the Sun (body
/// axes) and the radiation pressure `pressure_pa`.
pub fn force_and_torque(
    facets: &[Facet],
    sun: [f64; 3],
    pressure_pa: f64,
    thermal: bool,
) -> ([f64; 3], [f64; 3]) {
    let (mut force, mut torque) = ([0.0; 3], [0.0; 3]);
    for f in facets {
        let df = f.force(sun, pressure_pa, thermal);
        let dt = cross(f.centroid_m, df);
        for i in 0..3 {
            force[i] += df[i];
            torque[i] += dt[i];
        }
    }
    (force, torque)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plate(normal: [f64; 3], centroid: [f64; 3], optics: (f64, f64, f64)) -> Facet {
        Facet {
            area_m2: 2.0,
            normal,
            centroid_m: centroid,
            absorbed: optics.0,
            specular: optics.1,
            diffuse: optics.2,
            emissivity: (0.0, 0.0),
        }
    }

    fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() <= tol)
    }

    #[test]
    fn a_plate_facing_the_sun_is_pushed_by_one_two_or_five_thirds_of_p_a() {
        let (p, z) = (4.5e-6, [0.0, 0.0, 1.0]);
        // Black: P A along the light; a mirror: twice that; a diffuser:
        // 1 + 2/3 times, all away from the Sun.
        for (optics, factor) in [((1.0, 0.0, 0.0), 1.0), ((0.0, 1.0, 0.0), 2.0), ((0.0, 0.0, 1.0), 5.0 / 3.0)]
        {
            let f = plate(z, [0.0; 3], optics).force(z, p, false);
            assert!(close(f, [0.0, 0.0, -factor * p * 2.0], 1e-20), "{optics:?}: {f:?}");
        }
        // Lit from behind: nothing.
        assert_eq!(plate(z, [0.0; 3], (1.0, 0.0, 0.0)).force([0.0, 0.0, -1.0], p, false), [0.0; 3]);
        // At 60 deg a mirror is pushed along its normal only, by 2 P A cos^2.
        let s = [60f64.to_radians().sin(), 0.0, 0.5];
        let f = plate(z, [0.0; 3], (0.0, 1.0, 0.0)).force(s, p, false);
        assert!(close(f, [0.0, 0.0, -2.0 * p * 2.0 * 0.25], 1e-20), "{f:?}");
    }

    #[test]
    fn a_faceted_sphere_has_the_known_radiation_coefficients_and_no_torque() {
        // A sphere of radius 1 m in 200 x 400 latitude-longitude facets:
        // its force is P pi R^2 (1 + 4/9 rho_d) (absorbing and specular
        // spheres 1, a diffuse one 13/9), and its torque about its centre 0.
        let (p, sun) = (1.0, [0.0, 0.0, 1.0]);
        let facets = |optics: (f64, f64, f64)| {
            let (nt, np) = (200, 400);
            let mut v = Vec::new();
            for i in 0..nt {
                let (t0, t1) = (
                    std::f64::consts::PI * i as f64 / nt as f64,
                    std::f64::consts::PI * (i + 1) as f64 / nt as f64,
                );
                for j in 0..np {
                    let phi = std::f64::consts::TAU * (j as f64 + 0.5) / np as f64;
                    let theta = 0.5 * (t0 + t1);
                    let n = [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()];
                    let area = (t0.cos() - t1.cos()) * std::f64::consts::TAU / np as f64;
                    v.push(plate(n, n, optics));
                    v.last_mut().unwrap().area_m2 = area;
                }
            }
            v
        };
        for (optics, coefficient) in
            [((1.0, 0.0, 0.0), 1.0), ((0.0, 1.0, 0.0), 1.0), ((0.0, 0.0, 1.0), 13.0 / 9.0)]
        {
            let (f, t) = force_and_torque(&facets(optics), sun, p, false);
            let expected = -p * std::f64::consts::PI * coefficient;
            assert!((f[2] - expected).abs() < 2e-4 * expected.abs(), "{optics:?}: {f:?} vs {expected}");
            assert!(f[0].abs() < 1e-9 && f[1].abs() < 1e-9 && t.iter().all(|x| x.abs() < 1e-9), "{t:?}");
        }
    }

    #[test]
    fn an_offset_panel_turns_the_body_and_heat_from_a_hotter_front_pushes_it() {
        // A black panel 10 m out along x, facing the Sun along z: the torque
        // is the arm crossed with the force, (10, 0, 0) x (0, 0, -P A) =
        // (0, 10 P A, 0).
        let p = 4.5e-6;
        let facet = plate([0.0, 0.0, 1.0], [10.0, 0.0, 0.0], (1.0, 0.0, 0.0));
        let (f, t) = force_and_torque(&[facet], [0.0, 0.0, 1.0], p, false);
        assert!(close(f, [0.0, 0.0, -2.0 * p], 1e-20));
        assert!(close(t, [0.0, 2.0 * p * 10.0, 0.0], 1e-18), "{t:?}");
        // Re-emitted heat: equal emissivities cancel; a front that emits
        // all of it adds 2/3 of the absorbed push along -n.
        let equal = Facet { emissivity: (0.8, 0.8), ..facet };
        assert_eq!(equal.force([0.0, 0.0, 1.0], p, true), facet.force([0.0, 0.0, 1.0], p, false));
        let front = Facet { emissivity: (0.9, 0.0), ..facet };
        let f = front.force([0.0, 0.0, 1.0], p, true);
        assert!(close(f, [0.0, 0.0, -2.0 * p * (1.0 + 2.0 / 3.0)], 1e-20), "{f:?}");
        // Without `thermal`, emissivities change nothing.
        assert_eq!(front.force([0.0, 0.0, 1.0], p, false), facet.force([0.0, 0.0, 1.0], p, false));
    }
}
