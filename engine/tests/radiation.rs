//! Radiation torques in runs: the kernel's torque against the facet law
//! of `engine::radiation` with the Sun of `engine::sun`, the shadow that
//! switches it off, the eclipse fraction of an orbit against its closed
//! form, and a spin-up that follows the torque.

use engine::radiation::{Facet, force_and_torque};
use engine::sun::SunPosition;
use engine::{Body, DipoleField, ModelSwitches, OrbitElements, Params, RunConfig, simulate};

const EPOCH: &str = "2013-03-20T11:02:00Z";

fn radiation_only() -> ModelSwitches {
    ModelSwitches { radiation: true, ..ModelSwitches::NONE }
}

/// A black box 2 x 2 x 2 m with a 10 x 2 m panel on a 3 m arm along +y,
/// facing +z: a lopsided shape with a large torque.
fn panel_body() -> Body {
    let plate = |normal: [f64; 3], centroid: [f64; 3], area: f64, optics: (f64, f64, f64)| Facet {
        area_m2: area,
        normal,
        centroid_m: centroid,
        absorbed: optics.0,
        specular: optics.1,
        diffuse: optics.2,
        emissivity: (0.8, 0.3),
    };
    let mut shape = Vec::new();
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut n = [0.0; 3];
            n[axis] = sign;
            shape.push(plate(n, n, 4.0, (0.6, 0.2, 0.2)));
        }
    }
    shape.push(plate([0.0, 0.0, 1.0], [0.0, 8.0, 0.0], 20.0, (0.8, 0.15, 0.05)));
    shape.push(plate([0.0, 0.0, -1.0], [0.0, 8.0, 0.0], 20.0, (0.3, 0.1, 0.6)));
    Body { shape, ..Body::default() }
}

/// A polar orbit through the Sun's direction at the 2013 March equinox
/// (the Sun near +x, the node at 0): beta angle near 0.
fn elements(u0_deg: f64) -> OrbitElements {
    OrbitElements {
        altitude_km: 700.0,
        inclination_deg: 90.0,
        raan0_deg: 0.0,
        u0_deg,
        epoch: Some(EPOCH.into()),
    }
}

fn params(u0_deg: f64, switches: ModelSwitches) -> Params {
    Params::new(&elements(u0_deg), panel_body(), DipoleField::default(), switches).unwrap()
}

#[test]
fn the_kernel_torque_is_the_facet_law_under_the_sun_and_nothing_in_the_umbra() {
    for thermal in [false, true] {
        let switches = ModelSwitches { thermal_reemission: thermal, ..radiation_only() };
        // u0 = 0: over the node at +x, toward the Sun. A turned attitude
        // and no spin, so that dw/dt = J^-1 torque.
        let p = params(0.0, switches.clone());
        let h = 0.5f64.sqrt();
        let q = [h, 0.3 * h, -0.5 * h, (1.0f64 - 0.5 - 0.09 - 0.25).sqrt()];
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        let q = q.map(|x| x / n);
        let y = [0.0, 0.0, 0.0, q[0], q[1], q[2], q[3]];
        let dy = p.derivative(0.0, &y);
        // The same torque from the facet law: the Sun from the satellite,
        // in body axes.
        let sun = SunPosition::at(engine::time::Epoch::parse(EPOCH).unwrap().julian_date());
        let r = p.orbit().at(0.0).position;
        let to_sun: Vec<f64> = (0..3).map(|i| sun.position()[i] - r[i]).collect();
        let ds = (to_sun.iter().map(|x| x * x).sum::<f64>()).sqrt();
        let s_inertial = nalgebra::Vector3::new(to_sun[0] / ds, to_sun[1] / ds, to_sun[2] / ds);
        let a = engine::attitude::rotation_matrix(&q);
        let s = a.transpose() * s_inertial;
        let pressure = SunPosition::flux_at(ds) / engine::radiation::SPEED_OF_LIGHT_M_S;
        assert_eq!(sun.lit_fraction([r.x, r.y, r.z]), 1.0);
        let (_, torque) = force_and_torque(&p.body().shape, [s.x, s.y, s.z], pressure, thermal);
        let j = p.body().inertia;
        for i in 0..3 {
            let expected = torque[i] / j[i];
            assert!(
                (dy[i] - expected).abs() <= 1e-9 * expected.abs().max(1e-12),
                "thermal {thermal}, axis {i}: {} vs {expected}",
                dy[i]
            );
        }
        // The scale: about P A arm, 4.6e-6 N/m^2 x 20 m^2 x 8 m = 7e-4 N m.
        let magnitude = (0..3).map(|i| (dy[i] * j[i]).powi(2)).sum::<f64>().sqrt();
        assert!((1e-4..3e-3).contains(&magnitude), "{magnitude}");
    }
    // u0 = 180: behind the Earth, in the umbra: no torque at all.
    let dark = params(180.0, radiation_only()).derivative(0.0, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    assert_eq!(&dark[..3], &[0.0, 0.0, 0.0]);
}

#[test]
fn radiation_needs_an_epoch_and_a_shape_and_is_off_by_default() {
    let no_epoch = OrbitElements { epoch: None, ..elements(0.0) };
    let e = Params::new(&no_epoch, panel_body(), DipoleField::default(), radiation_only()).unwrap_err();
    assert!(e.to_string().contains("epoch"), "{e}");
    let e =
        Params::new(&elements(0.0), Body::default(), DipoleField::default(), radiation_only()).unwrap_err();
    assert!(e.to_string().contains("shape"), "{e}");
    assert!(!ModelSwitches::default().radiation && !ModelSwitches::default().thermal_reemission);
    // A facet that cannot exist is refused by the body's check.
    let mut body = panel_body();
    body.shape[2].specular = 0.7;
    let e = Params::new(&elements(0.0), body, DipoleField::default(), radiation_only()).unwrap_err();
    assert!(e.to_string().contains("facet 2") && e.to_string().contains("sum to 1"), "{e}");
}

#[test]
fn an_orbit_through_the_sun_s_direction_is_eclipsed_for_asin_r_e_over_r_of_pi() {
    // With the Sun in the orbit's plane (beta = 0), the cylindrical shadow
    // covers an arc of 2 asin(R_E / r); the conical one differs by the
    // umbra's narrowing and the penumbra's half light, below 0.3% of the
    // orbit at 700 km.
    let p = params(0.0, radiation_only());
    let config = RunConfig { horizon_days: 0.3, ..RunConfig::default() };
    let y0 = engine::initial::flat_spin(p.orbit(), 0.0, 0.0, 0.5);
    let run = simulate(&p, &y0, &config);
    assert!(run.outcome.is_completed(), "{:?}", run.outcome);
    let r = p.orbit().radius_m;
    let expected = (engine::constants::EARTH_RADIUS_M / r).asin() / std::f64::consts::PI;
    let whole = &run.per_orbit.orbits[..run.per_orbit.orbits.len() - 1];
    assert!(whole.len() >= 2);
    for (i, o) in whole.iter().enumerate() {
        let eclipse = o.shadow.mean as f64;
        assert!((eclipse - expected).abs() < 3e-3, "orbit {i}: {eclipse} vs {expected}");
        assert_eq!((o.shadow.min, o.shadow.max), (0.0, 1.0));
    }
    // Without radiation there is no shadow to report.
    let off = params(0.0, ModelSwitches::NONE);
    let run = simulate(&off, &y0, &RunConfig { horizon_days: 0.1, ..RunConfig::default() });
    assert!(run.per_orbit.orbits.iter().all(|o| o.shadow.mean.is_nan()));
}

#[test]
fn a_body_held_in_the_sun_gains_the_angular_momentum_of_its_torque() {
    // A dawn-dusk orbit (the Sun along the orbit normal, never eclipsed)
    // and only radiation: starting at rest, the body turns slowly, and
    // over ten minutes the torque stays near its first value, so that
    // J omega(t) = torque t to about a percent.
    let elements = OrbitElements {
        altitude_km: 700.0,
        inclination_deg: 90.0,
        raan0_deg: 90.0,
        u0_deg: 0.0,
        epoch: Some(EPOCH.into()),
    };
    let mut body = panel_body();
    body.inertia = nalgebra::Vector3::new(4.0e5, 3.0e5, 6.0e5);
    let p = Params::new(&elements, body, DipoleField::default(), radiation_only()).unwrap();
    // Body z turned to inertial x, toward the Sun: the panel faces it.
    let h = 0.5f64.sqrt();
    let y0 = [0.0, 0.0, 0.0, h, 0.0, h, 0.0];
    let torque: Vec<f64> =
        p.derivative(0.0, &y0)[..3].iter().zip(p.body().inertia.iter()).map(|(w, j)| w * j).collect();
    let t = 600.0;
    let config = RunConfig {
        horizon_days: t / engine::constants::SECONDS_PER_DAY,
        sample_interval_days: Some(t / engine::constants::SECONDS_PER_DAY),
        ..RunConfig::default()
    };
    let run = simulate(&p, &y0, &config);
    let last = run.samples.last().unwrap();
    let momentum = last.angular_momentum_nms;
    let expected = torque.iter().map(|x| (x * t).powi(2)).sum::<f64>().sqrt();
    assert!(expected > 0.1, "{expected}");
    assert!((momentum / expected - 1.0).abs() < 0.01, "{momentum} vs {expected}");
}

/// `panel_body`'s facets with their outlines: the cube's faces and the
/// panel's two sides (y from 3 to 13 m, x from -1 to 1 m, at z = 0).
fn outlined_panel_body() -> Body {
    let mut body = panel_body();
    let mut outlines = Vec::new();
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |a: f64, b: f64| {
                let mut p = [0.0; 3];
                p[axis] = sign;
                p[u] = a;
                p[w] = b;
                p
            };
            let mut o = vec![corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
            if sign < 0.0 {
                o.reverse();
            }
            outlines.push(o);
        }
    }
    let front = vec![[-1.0, 3.0, 0.0], [1.0, 3.0, 0.0], [1.0, 13.0, 0.0], [-1.0, 13.0, 0.0]];
    let mut back = front.clone();
    back.reverse();
    outlines.extend([front, back]);
    body.outlines = outlines;
    body
}

#[test]
fn a_shaded_panel_pushes_with_its_lit_share_only() {
    let switches = ModelSwitches { self_shadowing: true, ..radiation_only() };
    let p =
        Params::new(&elements(0.0), outlined_panel_body(), DipoleField::default(), switches.clone()).unwrap();
    let sun = SunPosition::at(engine::time::Epoch::parse(EPOCH).unwrap().julian_date());
    let r = p.orbit().at(0.0).position;
    let s_in = (nalgebra::Vector3::from(sun.position()) - r).normalize();
    let pressure = SunPosition::flux_at((nalgebra::Vector3::from(sun.position()) - r).norm())
        / engine::radiation::SPEED_OF_LIGHT_M_S;
    let j = p.body().inertia;
    let table = engine::shadow::ShadowTable::of(&p.body().shape, &p.body().outlines).expect("not convex");
    // The Sun low over the panel from the cube's side: 15 and 40 deg up
    // from the panel's plane (the cube hides part of the panel at 15, less
    // at 40: its shadow reaches 2 / tan(e) - 2 m past the cube).
    for elevation in [15f64, 40.0] {
        let e = elevation.to_radians();
        let s_body = nalgebra::Vector3::new(0.0, -e.cos(), e.sin());
        let turn = nalgebra::UnitQuaternion::rotation_between(&s_body, &s_in).unwrap();
        let q = [turn.w, turn.i, turn.j, turn.k];
        let a = engine::attitude::rotation_matrix(&q);
        let q = if (a.transpose() * s_in - s_body).norm() < 1e-9 { q } else { [q[0], -q[1], -q[2], -q[3]] };
        let a = engine::attitude::rotation_matrix(&q);
        assert!((a.transpose() * s_in - s_body).norm() < 1e-9);
        let dy = p.derivative(0.0, &[0.0, 0.0, 0.0, q[0], q[1], q[2], q[3]]);
        let s = [s_body.x, s_body.y, s_body.z];
        let lit: Vec<f64> = (0..p.body().shape.len()).map(|k| table.lit_share(k, s)).collect();
        // The panel's front (facet 6) is partly shaded, as the geometry
        // says: lit beyond y = 1 + 1 / tan(e)... of its 10 m from y = 3.
        let want = ((13.0 - (1.0 + 1.0 / e.tan()).max(3.0)) / 10.0).clamp(0.0, 1.0);
        assert!((lit[6] - want).abs() < 0.05, "{elevation} deg: {} against {want}", lit[6]);
        let shaded: Vec<Facet> =
            p.body().shape.iter().zip(&lit).map(|(f, l)| Facet { area_m2: f.area_m2 * l, ..*f }).collect();
        let (_, expected) = force_and_torque(&shaded, s, pressure, false);
        let (_, whole) = force_and_torque(&p.body().shape, s, pressure, false);
        // To 1e-9 of the torque (the run's Sun is its ephemeris fitted to
        // 1e-13, the test's the formula itself).
        let size = expected.iter().map(|x| x.abs()).fold(0.0, f64::max);
        for i in 0..3 {
            let got = dy[i] * j[i];
            assert!((got - expected[i]).abs() <= 1e-9 * size, "{elevation}: axis {i}: {got} vs {expected:?}");
        }
        if elevation < 20.0 {
            // At 15 deg the shadow takes a fifth of the torque.
            assert!(
                (whole[0] - expected[0]).abs() > 0.15 * whole[0].abs(),
                "the shadow matters: {whole:?} {expected:?}"
            );
        }
    }
    // Self-shadowing needs the outlines, and radiation.
    let e = Params::new(&elements(0.0), panel_body(), DipoleField::default(), switches).unwrap_err();
    assert!(e.to_string().contains("outlines"), "{e}");
    let off = ModelSwitches { self_shadowing: true, ..ModelSwitches::NONE };
    assert!(Params::new(&elements(0.0), outlined_panel_body(), DipoleField::default(), off).is_err());
}

#[test]
fn the_eclipse_shortens_with_the_beta_angle_as_the_shadow_s_geometry_says() {
    // Polar orbits with their nodes turned from the equinox Sun, which
    // puts the Sun beta out of the orbit's plane: the shadow covers
    // acos(sqrt(1 - (R_E/r)^2) / cos(beta)) / pi of the orbit (the
    // cylinder's; the cone's umbra and half-lit penumbra change it by a
    // few tenths of a percent), none beyond asin(R_E / r). Each orbit's
    // fraction is a trapezoid over the observed steps; these runs' steps
    // are long, so each ends on the shadow's edges (engine::eclipse) and is
    // observed there, and the trapezoid has a point at every corner of the
    // lit share: within 0.3% of the orbit (it was 1.5%, off the edges'
    // timing, when the steps crossed the edges).
    let r_e = engine::constants::EARTH_RADIUS_M;
    for beta_deg in [0.0f64, 30.0, 55.0, 80.0] {
        let elements = OrbitElements { raan0_deg: beta_deg, ..elements(0.0) };
        let p = Params::new(&elements, panel_body(), DipoleField::default(), radiation_only()).unwrap();
        let r = p.orbit().radius_m;
        // The Sun's angle to the orbit's plane, from the orbit's own
        // normal (two positions a quarter orbit apart) and the Sun.
        let quarter = 0.5 * std::f64::consts::PI / p.orbit().mean_motion;
        let normal = p.orbit().at(0.0).position.cross(&p.orbit().at(quarter).position).normalize();
        let sun = SunPosition::at(engine::time::Epoch::parse(EPOCH).unwrap().julian_date());
        let beta = nalgebra::Vector3::from(sun.position()).normalize().dot(&normal).asin();
        assert!(beta.to_degrees() > beta_deg - 15.0, "the node moves beta: {}", beta.to_degrees());
        let c = (1.0 - (r_e / r).powi(2)).sqrt() / beta.cos();
        let expected = if c < 1.0 { c.acos() / std::f64::consts::PI } else { 0.0 };
        let config = RunConfig { horizon_days: 0.3, ..RunConfig::default() };
        let run = simulate(&p, &engine::initial::flat_spin(p.orbit(), 0.0, 0.0, 0.5), &config);
        let whole = &run.per_orbit.orbits[..run.per_orbit.orbits.len() - 1];
        for (i, o) in whole.iter().enumerate() {
            let eclipse = o.shadow.mean as f64;
            assert!(
                (eclipse - expected).abs() < 3e-3,
                "node {beta_deg}, beta {}, orbit {i}: {eclipse} vs {expected}",
                beta.to_degrees()
            );
        }
    }
}

#[test]
fn a_windmill_of_four_tilted_mirrors_spins_up_at_its_closed_form_rate() {
    // Four mirror vanes of 2 m^2 at 5 m from the axis, each turned 30 deg
    // about its radius, the Sun along the axis (body z held toward it on a
    // dawn-dusk orbit, never eclipsed). Each vane is pushed by
    // 2 P A cos^2(a) along its normal, whose azimuthal part gives the
    // torque about z: 4 * 2 P A R cos^2(a) sin(a), the others cancelling.
    let (area, radius, tilt) = (2.0, 5.0, 30f64.to_radians());
    let shape: Vec<Facet> = (0..4)
        .map(|k| {
            let phi = std::f64::consts::FRAC_PI_2 * k as f64;
            let (radial, azimuthal) = ([phi.cos(), phi.sin(), 0.0], [-phi.sin(), phi.cos(), 0.0]);
            Facet {
                area_m2: area,
                normal: std::array::from_fn(|i| tilt.cos() * [0.0, 0.0, 1.0][i] + tilt.sin() * azimuthal[i]),
                centroid_m: radial.map(|x| radius * x),
                absorbed: 0.0,
                specular: 1.0,
                diffuse: 0.0,
                emissivity: (0.0, 0.0),
            }
        })
        .collect();
    let body = Body { shape, inertia: nalgebra::Vector3::new(6.0e3, 6.0e3, 1.0e4), ..Body::default() };
    let elements = OrbitElements { raan0_deg: 90.0, ..elements(0.0) };
    let p = Params::new(&elements, body, DipoleField::default(), radiation_only()).unwrap();
    let h = 0.5f64.sqrt();
    let y0 = [0.0, 0.0, 0.0, h, 0.0, h, 0.0];
    let sun = SunPosition::at(engine::time::Epoch::parse(EPOCH).unwrap().julian_date());
    let to_sun = nalgebra::Vector3::from(sun.position()) - p.orbit().at(0.0).position;
    let pressure = SunPosition::flux_at(to_sun.norm()) / engine::radiation::SPEED_OF_LIGHT_M_S;
    // The Sun is along body z to within a few hundredths of a degree.
    let a = engine::attitude::rotation_matrix(&[y0[3], y0[4], y0[5], y0[6]]);
    assert!((a.transpose() * to_sun.normalize()).z > 0.999_99);
    let torque = 4.0 * 2.0 * pressure * area * radius * tilt.cos().powi(2) * tilt.sin();
    let t = 3600.0;
    let config = RunConfig {
        horizon_days: t / engine::constants::SECONDS_PER_DAY,
        sample_interval_days: Some(t / engine::constants::SECONDS_PER_DAY),
        ..RunConfig::default()
    };
    let run = simulate(&p, &y0, &config);
    assert!(run.outcome.is_completed(), "{:?}", run.outcome);
    let momentum = run.samples.last().unwrap().angular_momentum_nms;
    assert!((momentum / (torque * t) - 1.0).abs() < 1e-3, "{momentum} vs {}", torque * t);
}

/// Twelve of the sixteen triangles of D-SPOSE's input/sc_geometry.txt
/// (its TOPEX/Poseidon), as that file has them: inward normal, three
/// vertices (body axes, m), and the visible coefficients in its order:
/// diffuse, specular, absorbed. The four of the y faces, whose absorption
/// is negative there, are left out (despin refuses them), and the -x
/// face's absorption is 0.390 where the file has 0.370, so that its
/// fractions sum to 1, as despin's law assumes (D-SPOSE's takes ca + crd
/// for 1 - crs).
const DSPOSE_ROWS: [[f64; 15]; 12] = [
    [
        -1.0, 0.0, 0.0, 1.74065, 1.51235, 1.02695, 1.74065, 1.51235, -1.12495, 1.74065, -0.67635, -1.12495,
        0.375, 0.201, 0.424,
    ],
    [
        -1.0, 0.0, 0.0, 1.74065, -0.67635, -1.12495, 1.74065, -0.67635, 1.02695, 1.74065, 1.51235, 1.02695,
        0.375, 0.201, 0.424,
    ],
    [
        0.0, 0.0, -1.0, -2.06065, 1.51235, 1.02695, -2.06065, -0.67635, 1.02695, 1.74065, -0.67635, 1.02695,
        0.390, 0.239, 0.371,
    ],
    [
        0.0, 0.0, -1.0, 1.74065, -0.67635, 1.02695, 1.74065, 1.51235, 1.02695, -2.06065, 1.51235, 1.02695,
        0.390, 0.239, 0.371,
    ],
    [
        0.0, 0.0, 1.0, -2.06065, 1.51235, -1.12495, -2.06065, -0.67635, -1.12495, 1.74065, -0.67635,
        -1.12495, 0.363, 0.275, 0.362,
    ],
    [
        0.0, 0.0, 1.0, 1.74065, -0.67635, -1.12495, 1.74065, 1.51235, -1.12495, -2.06065, 1.51235, -1.12495,
        0.363, 0.275, 0.362,
    ],
    [
        1.0, 0.0, 0.0, -2.06065, 1.51235, 1.02695, -2.06065, 1.51235, -1.12495, -2.06065, -0.67635, -1.12495,
        0.386, 0.224, 0.390,
    ],
    [
        1.0, 0.0, 0.0, -2.06065, -0.67635, -1.12495, -2.06065, -0.67635, 1.02695, -2.06065, 1.51235, 1.02695,
        0.386, 0.224, 0.390,
    ],
    [
        -0.9659258262890682,
        0.0,
        -0.2588190451025211,
        0.2670514244191599,
        -1.8490772727272728,
        -1.6427776133769625,
        -0.5870514244191598,
        -1.8490772727272728,
        1.5447776133769626,
        -0.5870514244191598,
        -9.57635,
        1.5447776133769626,
        0.22,
        0.05,
        0.73,
    ],
    [
        -0.9659258262890682,
        0.0,
        -0.2588190451025211,
        0.2670514244191599,
        -1.8490772727272728,
        -1.6427776133769625,
        0.2670514244191599,
        -9.57635,
        -1.6427776133769625,
        -0.5870514244191598,
        -9.57635,
        1.5447776133769626,
        0.22,
        0.05,
        0.73,
    ],
    [
        0.9659258262890682,
        0.0,
        0.2588190451025211,
        0.2670514244191599,
        -1.8490772727272728,
        -1.6427776133769625,
        -0.5870514244191598,
        -1.8490772727272728,
        1.5447776133769626,
        -0.5870514244191598,
        -9.57635,
        1.5447776133769626,
        0.66,
        0.17,
        0.17,
    ],
    [
        0.9659258262890682,
        0.0,
        0.2588190451025211,
        0.2670514244191599,
        -1.8490772727272728,
        -1.6427776133769625,
        0.2670514244191599,
        -9.57635,
        -1.6427776133769625,
        -0.5870514244191598,
        -9.57635,
        1.5447776133769626,
        0.66,
        0.17,
        0.17,
    ],
];

#[test]
fn d_spose_s_srp_force_and_torque_on_its_topex_facets_are_despin_s_to_rounding() {
    // D-SPOSE (src/c-transforms/srp.c and srp_force.c), transcribed: with
    // the light's direction `light` (from the Sun), the inward normal n_in,
    // cos_alpha = light . n_in and the projected area Ap = A cos_alpha of a
    // surface in view, f = (ca + crd) Ap light + (2 crd / 3 Ap + 2 crs Ap
    // cos_alpha) n_in, times the pressure; the torque is the vertices'
    // mean crossed with f.
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let row = |r: &[f64; 15]| {
        let v = |k: usize| [r[3 + 3 * k], r[4 + 3 * k], r[5 + 3 * k]];
        let c = cross(sub(v(1), v(0)), sub(v(2), v(0)));
        let area = 0.5 * dot(c, c).sqrt();
        let centroid = std::array::from_fn(|i| (v(0)[i] + v(1)[i] + v(2)[i]) / 3.0);
        ([r[0], r[1], r[2]], area, centroid, (r[12], r[13], r[14]))
    };
    let pressure = 4.56e-6;
    for sun in
        [[0.6, 0.0, 0.8], [-0.48, 0.6, -0.64], [0.36, -0.48, 0.8], [0.0, -1.0, 0.0], [0.8, 0.36, -0.48]]
    {
        let light = sun.map(|x: f64| -x);
        let (mut f_ref, mut g_ref) = ([0.0; 3], [0.0; 3]);
        let mut facets = Vec::new();
        for r in &DSPOSE_ROWS {
            let (inward, area, centroid, (crd, crs, ca)) = row(r);
            facets.push(Facet {
                area_m2: area,
                normal: inward.map(|x| -x),
                centroid_m: centroid,
                absorbed: ca,
                specular: crs,
                diffuse: crd,
                emissivity: (0.0, 0.0),
            });
            let cos_alpha = dot(light, inward);
            if cos_alpha > 0.0 {
                let ap = cos_alpha * area;
                let f: [f64; 3] = std::array::from_fn(|i| {
                    pressure
                        * ((ca + crd) * ap * light[i]
                            + (2.0 * crd / 3.0 * ap + 2.0 * crs * ap * cos_alpha) * inward[i])
                });
                let g = cross(centroid, f);
                for i in 0..3 {
                    f_ref[i] += f[i];
                    g_ref[i] += g[i];
                }
            }
        }
        let (f, g) = force_and_torque(&facets, sun, pressure, false);
        let scale = pressure * 100.0;
        for i in 0..3 {
            assert!((f[i] - f_ref[i]).abs() < 1e-14 * scale, "{sun:?}: force {f:?} against {f_ref:?}");
            assert!((g[i] - g_ref[i]).abs() < 1e-13 * scale, "{sun:?}: torque {g:?} against {g_ref:?}");
        }
    }
}

#[test]
fn the_torque_record_holds_the_facet_law_s_torque_the_sun_and_the_shadow() {
    // A run with every torque on: at each sample the radiation part is the
    // facet law at the recorded quaternion and Sun, and zero in the umbra;
    // the Sun is a unit vector, the lit share 0 or 1 but for the penumbra;
    // the record's eclipse share agrees with the run's.
    let switches = ModelSwitches { radiation: true, ..ModelSwitches::default() };
    let p = params(0.0, switches);
    let config = RunConfig { horizon_days: 0.2, sample_interval_days: Some(0.002), ..RunConfig::default() };
    let y0 = engine::initial::flat_spin(p.orbit(), 20.0, 10.0, 0.5);
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let (run, record) = engine::diagnostics::simulate_with_torques(&p, &y0, &config, &cancel).unwrap();
    assert_eq!(record.samples.len(), run.samples.len());
    let (mut lit, mut dark) = (0, 0);
    for s in &record.samples {
        let sun = s.sun.expect("an epoch places the Sun");
        assert!((sun.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12);
        let sunlit = s.sunlit.unwrap();
        let (torques, q) = (s.torques.expect("the full model's torques"), s.q.expect("its attitude"));
        let a = engine::attitude::rotation_matrix(&q);
        let b = a.transpose() * nalgebra::Vector3::from(sun);
        // The pressure at the satellite: the Sun's distance changes by
        // 1e-4 within the run, far below the tolerance below.
        let sun_at = SunPosition::at(engine::time::Epoch::parse(EPOCH).unwrap().julian_date() + s.t_days);
        let pressure = SunPosition::flux_at(nalgebra::Vector3::from(sun_at.position()).norm())
            / engine::radiation::SPEED_OF_LIGHT_M_S
            * sunlit;
        let (_, expected) = force_and_torque(&p.body().shape, [b.x, b.y, b.z], pressure, false);
        let norm = expected.iter().map(|x| x * x).sum::<f64>().sqrt();
        for c in 0..3 {
            assert!(
                (torques[3][c] - expected[c]).abs() <= 1e-3 * norm + 1e-15,
                "t {} d, axis {c}: {:?} vs {expected:?}",
                s.t_days,
                torques[3]
            );
        }
        if sunlit == 0.0 {
            dark += 1;
            assert_eq!(torques[3], [0.0; 3]);
        } else if sunlit == 1.0 {
            lit += 1;
        }
        // Every other torque acts too.
        assert!((0..3).all(|k| torques[k].iter().any(|x| *x != 0.0)));
    }
    assert!(lit > 0 && dark > 0, "lit {lit}, dark {dark}");
    // The share of dark samples is the eclipse fraction, within sampling.
    let eclipse: f64 = run.per_orbit.orbits[0].shadow.mean as f64;
    let dark_share = dark as f64 / record.samples.len() as f64;
    assert!((dark_share - eclipse).abs() < 0.03, "{dark_share} vs {eclipse}");
    assert_eq!(record.orbits.len(), run.per_orbit.orbits.len());
    assert!(record.orbits.iter().all(|o| o.rms.iter().all(|x| *x > 0.0)));
}
