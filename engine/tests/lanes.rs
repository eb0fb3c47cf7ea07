//! The batch path gives every run the bits of the scalar path, whatever the
//! lane width, the order runs come in, or what the other lanes do.
//!
//! Runs are compared through their `Debug` text, which prints every float
//! in its shortest round-trip form (so equal text is equal bits, NaN and the
//! sign of zero included): the samples, the per-orbit statistics, the step
//! counts, the outcome and the final state.

use engine::integrator::Dop853Options;
use engine::{
    DipoleField, DipoleKind, LaneWidth, ModelSwitches, OrbitElements, Outcome, Params, RunConfig, RunInput,
    RunResult, Work, initial::flat_spin, run_batch, run_batch_parking, simulate,
};
use nalgebra::Vector3;

fn bits(r: &RunResult) -> String {
    format!("{r:?}")
}

fn input(params: Params, rho: f64, sigma: f64, omega_deg_s: f64, config: RunConfig) -> RunInput {
    RunInput { initial_state: flat_spin(params.orbit(), rho, sigma, omega_deg_s), params, config }
}

/// A dozen runs of one model kind that end differently and at different
/// times: the fast braking phase, the slow chaotic phase, a run that stops
/// early (a short horizon), a step limit, a collapsing step size, runs on
/// other orbits and bodies, and samples at other intervals.
fn mixed_runs(field: DipoleField, switches: ModelSwitches) -> Vec<RunInput> {
    let params = |altitude_km: f64, inclination_deg: f64, moment: [f64; 3], scale: f64| {
        let mut body = engine::Body { residual_moment: Vector3::from(moment), ..Default::default() };
        body.magnetic_tensor *= scale;
        let elements =
            OrbitElements { altitude_km, inclination_deg, raan0_deg: 15.0, u0_deg: 40.0, epoch: None };
        Params::new(&elements, body, field.clone(), switches.clone()).expect("valid")
    };
    let days = |d: f64| RunConfig { horizon_days: d, ..RunConfig::default() };
    let typical = || params(770.0, 98.3, [10.0, 0.0, 0.0], 1.0);
    let two_omega0 = 2.0 * typical().orbit().mean_motion.to_degrees();
    vec![
        // The fast phase, braking hard (100 F0) so it decelerates within days.
        input(params(770.0, 98.3, [0.0, 20.0, 0.0], 100.0), 30.0, 120.0, 2.0, days(3.0)),
        // The slow phase, chaotic: lanes must agree step for step for weeks.
        input(typical(), 60.0, 10.0, two_omega0, days(40.0)),
        // Ends early, so its lane is refilled while the others go on.
        input(typical(), 100.0, 250.0, 2.0, days(0.3)),
        // A step limit: failed mid-run.
        input(typical(), 10.0, 0.0, 2.0, RunConfig { max_steps: 700, ..days(2.0) }),
        // An impossible tolerance: the step size collapses at once.
        input(
            typical(),
            45.0,
            45.0,
            1.0,
            RunConfig {
                integrator: Dop853Options { rtol: 1e-40, atol: 0.0, ..Dop853Options::default() },
                ..days(1.0)
            },
        ),
        // Other orbits and bodies in the neighbouring lanes.
        input(params(400.0, 51.6, [3.0, -4.0, 12.0], 2.0), 150.0, 300.0, 1.0, days(4.0)),
        input(params(1200.0, 0.0, [0.0, 0.0, 0.0], 0.5), 90.0, 90.0, 0.5, days(6.0)),
        input(params(600.0, 180.0, [5.0, 5.0, 5.0], 10.0), 20.0, 200.0, 3.0, days(2.5)),
        // Samples every 0.1 day, and none at all.
        input(typical(), 70.0, 200.0, 2.0, RunConfig { sample_interval_days: Some(0.1), ..days(1.5) }),
        input(typical(), 80.0, 30.0, 0.3, RunConfig { sample_interval_days: None, ..days(5.0) }),
        input(params(770.0, 81.7, [0.0, 10.0, 0.0], 2.0), 5.0, 5.0, two_omega0, days(20.0)),
        input(typical(), 175.0, 123.0, 2.0, days(1.0)),
    ]
}

/// A flat facet of absorbed 0.7, specular 0.2 and diffuse 0.1, with its
/// front and back emissivities.
fn facet(
    normal: [f64; 3],
    centroid: [f64; 3],
    area: f64,
    emissivity: (f64, f64),
) -> engine::radiation::Facet {
    engine::radiation::Facet {
        area_m2: area,
        normal,
        centroid_m: centroid,
        absorbed: 0.7,
        specular: 0.2,
        diffuse: 0.1,
        emissivity,
    }
}

/// The +x, -x, +y and -y faces of a 2 m cube, each of `area`.
fn cube_sides(area: f64, emissivity: (f64, f64)) -> Vec<engine::radiation::Facet> {
    [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]
        .into_iter()
        .map(|n| facet(n, n, area, emissivity))
        .collect()
}

fn check_every_width(inputs: &[RunInput]) {
    // Which widths this check ran, past the harness's capture, for the log.
    {
        use std::io::Write;
        let widths: Vec<String> = LaneWidth::supported().iter().map(|w| w.to_string()).collect();
        let _ =
            writeln!(std::io::stderr(), "lanes: checked against the scalar path at {}", widths.join(", "));
    }
    let scalar: Vec<String> =
        inputs.iter().map(|i| bits(&simulate(&i.params, &i.initial_state, &i.config))).collect();
    for width in LaneWidth::supported() {
        // In order, and in reverse (other neighbours in every lane).
        for reversed in [false, true] {
            let mut order: Vec<usize> = (0..inputs.len()).collect();
            if reversed {
                order.reverse();
            }
            let mut queue = order.into_iter();
            let mut results: Vec<Option<RunResult>> = vec![None; inputs.len()];
            run_batch(width, &mut || queue.next().map(|i| (i as u64, inputs[i].clone())), &mut |i, r| {
                assert!(results[i as usize].is_none(), "run {i} delivered twice");
                results[i as usize] = Some(r);
            });
            for (i, r) in results.iter().enumerate() {
                let r = r.as_ref().unwrap_or_else(|| panic!("{width}: run {i} never delivered"));
                assert!(
                    bits(r) == scalar[i],
                    "{width} (reversed {reversed}): run {i} differs from the scalar path"
                );
            }
        }
    }
}

#[test]
fn every_lane_width_gives_every_run_the_scalar_bits() {
    let inputs = mixed_runs(DipoleField::default(), ModelSwitches::default());
    // The mix really covers what it claims.
    let outcomes: Vec<Outcome> =
        inputs.iter().map(|i| simulate(&i.params, &i.initial_state, &i.config).outcome).collect();
    assert!(matches!(outcomes[3], Outcome::StepLimit { .. }), "{:?}", outcomes[3]);
    assert!(matches!(outcomes[4], Outcome::StepSizeCollapse { .. }), "{:?}", outcomes[4]);
    assert_eq!(outcomes.iter().filter(|o| o.is_completed()).count(), inputs.len() - 2);
    let fast = simulate(&inputs[0].params, &inputs[0].initial_state, &inputs[0].config);
    let first = fast.samples.first().unwrap().omega_ratio;
    let last = fast.samples.last().unwrap().omega_ratio;
    assert!(last < 0.8 * first, "the fast run brakes: {first} -> {last}");
    check_every_width(&inputs);
}

#[test]
fn the_tilted_dipole_and_switched_off_terms_give_the_scalar_bits_too() {
    let tilted = DipoleField { kind: DipoleKind::Tilted, sign: 1.0, tilt_longitude_deg: 70.0, igrf: None };
    let switches =
        ModelSwitches { gravity_gradient: false, eddy_orbital_terms: false, ..ModelSwitches::default() };
    check_every_width(&mixed_runs(tilted, switches));
}

#[test]
fn the_igrf_gives_the_scalar_bits_in_every_width() {
    let choice = engine::field::IgrfChoice {
        epoch: "2013-06-01T00:00:00Z".into(),
        degree: 4,
        evaluation: engine::field::IgrfEvaluation::Exact,
    };
    let igrf = DipoleField { igrf: Some(choice), ..DipoleField::default() };
    let runs = mixed_runs(igrf, ModelSwitches::default());
    // Not the dipole's runs: the field is another.
    let dipole = mixed_runs(DipoleField::default(), ModelSwitches::default());
    let (a, b) = (&runs[0], &dipole[0]);
    assert_ne!(
        simulate(&a.params, &a.initial_state, &a.config).final_state,
        simulate(&b.params, &b.initial_state, &b.config).final_state
    );
    check_every_width(&runs);
}

/// Lanes whose times lie in different five-year intervals of IGRF-14 (a
/// run refilled at t = 0 beside runs past 2015-01-01) take each its own
/// interval's coefficients in the lanes; 0.7.0 fell back to the scalar
/// path lane by lane. The bits are the scalar path's either way.
#[test]
fn the_igrf_across_an_interval_boundary_gives_the_scalar_bits() {
    let choice = engine::field::IgrfChoice {
        epoch: "2014-12-31T00:00:00Z".into(),
        degree: 6,
        evaluation: engine::field::IgrfEvaluation::Exact,
    };
    let igrf = DipoleField { igrf: Some(choice.clone()), ..DipoleField::default() };
    let runs = mixed_runs(igrf.clone(), ModelSwitches::default());
    assert!(runs.iter().any(|r| r.config.horizon_days > 1.5), "some run crosses 2015-01-01");
    check_every_width(&runs);
    // One model per epoch and degree, shared by every run that asks for it.
    let params = |field: &DipoleField| {
        Params::new(
            &OrbitElements::default(),
            engine::Body::default(),
            field.clone(),
            ModelSwitches::default(),
        )
        .unwrap()
    };
    let (a, b) = (params(&igrf), params(&igrf));
    assert!(std::sync::Arc::ptr_eq(a.igrf().unwrap(), b.igrf().unwrap()));
    let other = DipoleField { igrf: Some(engine::field::IgrfChoice { degree: 5, ..choice }), ..igrf };
    assert!(!std::sync::Arc::ptr_eq(a.igrf().unwrap(), params(&other).igrf().unwrap()));
}

/// IGRF-14 by its ephemeris (Chebyshev segments along each run's orbit):
/// each lane fits and evaluates its own run's segments, so the bits are
/// the scalar path's in every width, within a five-year interval and
/// across one.
#[test]
fn the_igrf_ephemeris_gives_the_scalar_bits_in_every_width() {
    for epoch in ["2013-06-01T00:00:00Z", "2014-12-31T00:00:00Z"] {
        let choice = engine::field::IgrfChoice {
            epoch: epoch.into(),
            degree: 13,
            evaluation: engine::field::IgrfEvaluation::Ephemeris,
        };
        let field = DipoleField { igrf: Some(choice), ..DipoleField::default() };
        check_every_width(&mixed_runs(field, ModelSwitches::default()));
    }
}

/// The ephemeris changes a run by less than what a comparison with an
/// exact integration needs: over 30 days of the typical satellite's fast
/// phase at rtol 1e-11, omega by less than 1e-8 of itself.
#[test]
fn the_igrf_ephemeris_integrates_as_the_exact_field_does() {
    let run = |evaluation| {
        let choice =
            engine::field::IgrfChoice { epoch: "2013-06-01T00:00:00Z".into(), degree: 13, evaluation };
        let field = DipoleField { igrf: Some(choice), ..DipoleField::default() };
        let elements = OrbitElements {
            altitude_km: 770.0,
            inclination_deg: 98.3,
            raan0_deg: 15.0,
            u0_deg: 40.0,
            epoch: None,
        };
        let body = engine::Body { residual_moment: Vector3::new(10.0, 0.0, 0.0), ..Default::default() };
        let params = Params::new(&elements, body, field, ModelSwitches::default()).unwrap();
        let y0 = engine::initial::flat_spin(params.orbit(), 30.0, 40.0, 2.0);
        let config = RunConfig {
            horizon_days: 30.0,
            sample_interval_days: None,
            integrator: Dop853Options { rtol: 1e-11, atol: 1e-14, ..Dop853Options::default() },
            ..RunConfig::default()
        };
        simulate(&params, &y0, &config).final_state
    };
    let (exact, fitted) =
        (run(engine::field::IgrfEvaluation::Exact), run(engine::field::IgrfEvaluation::Ephemeris));
    let omega = |y: &engine::StateVector| Vector3::new(y[0], y[1], y[2]);
    let gap = (omega(&exact) - omega(&fitted)).norm() / omega(&exact).norm();
    assert!(gap < 1e-8, "omega differs by {gap:e} of itself");
    assert!(gap > 0.0, "the two evaluations are different arithmetic");
}

#[test]
fn runs_parked_mid_way_and_resumed_in_other_lanes_give_the_scalar_bits() {
    let inputs = mixed_runs(DipoleField::default(), ModelSwitches::default());
    let scalar: Vec<String> =
        inputs.iter().map(|i| bits(&simulate(&i.params, &i.initial_state, &i.config))).collect();
    let widths = LaneWidth::supported();
    for (k, &first) in widths.iter().enumerate() {
        let mut results: Vec<Option<RunResult>> = vec![None; inputs.len()];
        let mut parked = Vec::new();
        let mut queue = 0..inputs.len();
        let mut asked = 0u64;
        run_batch_parking(
            first,
            &mut || queue.next().map(|i| Work::Start(i as u64, inputs[i].clone())),
            &mut |i, r| results[i as usize] = Some(r),
            &mut |_| {
                asked += 1;
                asked == 300
            },
            &mut |p| parked.push(p),
            &|| false,
        );
        assert!(!parked.is_empty(), "{first}: the batch parked its runs");
        // Resume them in every other width in turn (with the runs not yet
        // started), parking again now and then, until every run is done.
        let mut queue = queue.peekable();
        let mut round = 0;
        while !parked.is_empty() || queue.peek().is_some() {
            let width = widths[(k + 1 + round) % widths.len()];
            round += 1;
            let mut asked = 0u64;
            let mut pool = std::mem::take(&mut parked);
            let mut again = Vec::new();
            run_batch_parking(
                width,
                &mut || {
                    pool.pop()
                        .map(Work::Resume)
                        .or_else(|| queue.next().map(|i| Work::Start(i as u64, inputs[i].clone())))
                },
                &mut |i, r| results[i as usize] = Some(r),
                &mut |_| {
                    asked += 1;
                    asked.is_multiple_of(2000)
                },
                &mut |p| again.push(p),
                &|| false,
            );
            parked = pool;
            parked.extend(again);
        }
        assert!(round >= 2, "{first}: parked more than once");
        for (i, r) in results.iter().enumerate() {
            let r = r.as_ref().unwrap_or_else(|| panic!("{first}: run {i} never delivered"));
            assert!(bits(r) == scalar[i], "{first} then others: run {i} differs from the scalar path");
        }
    }
}

#[test]
fn the_widths_detected_are_those_whose_features_the_cpu_reports() {
    // An independent source: the kernel's list of the CPU's flags.
    let Ok(cpuinfo) = std::fs::read_to_string("/proc/cpuinfo") else {
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "skipped: no /proc/cpuinfo to check the detected widths against");
        return;
    };
    let flags: Vec<&str> = cpuinfo
        .lines()
        .find(|l| l.starts_with("flags"))
        .map(|l| l.split_whitespace().collect())
        .unwrap_or_default();
    for width in [LaneWidth::Scalar, LaneWidth::Avx2x4, LaneWidth::Avx512x8] {
        let reported = width.features().iter().all(|f| flags.contains(f));
        assert_eq!(width.is_supported(), reported, "{width}: features {:?}", width.features());
    }
    let width = LaneWidth::detect();
    assert_eq!(Some(&width), LaneWidth::supported().last(), "detect gives the widest");
    assert_eq!(width.to_string().parse::<LaneWidth>(), Ok(width));
    assert_eq!("auto".parse::<LaneWidth>(), Ok(width));
    assert_eq!("1".parse::<LaneWidth>(), Ok(LaneWidth::Scalar));
    let err = "3".parse::<LaneWidth>().unwrap_err();
    assert!(err.contains("unknown lane width \"3\""), "{err}");
}

#[test]
fn radiation_gives_the_scalar_bits_in_every_width_through_the_shadows() {
    // Runs at other epochs, on other orbits, with panels at other tilts,
    // each crossing the Earth's shadow a dozen times or more (penumbra
    // lanes beside lit and dark ones), with and without the thermal part,
    // and shading themselves (each lane reading its own table); without
    // shading, beside a lane whose facets make fewer groups of one normal
    // and one optics (two +x facets in place of the -y face), which the
    // batch fills with groups that add nothing.
    let panel = |tilt_deg: f64, split: bool| {
        let (s, c) = tilt_deg.to_radians().sin_cos();
        let facet =
            |normal: [f64; 3], centroid: [f64; 3], area: f64| facet(normal, centroid, area, (0.85, 0.4));
        let mut shape = cube_sides(6.0, (0.85, 0.4));
        shape.push(facet([0.0, -s, c], [0.0, 7.0, 0.0], 30.0));
        shape.push(facet([0.0, s, -c], [0.0, 7.0, 0.0], 30.0));
        if split {
            shape[3] = facet([1.0, 0.0, 0.0], [1.0, 0.3, -0.5], 2.0);
        }
        // The outlines, for self-shadowing: the four faces of a 2 m cube
        // and the 3 x 10 m panel (the cube shades the panel and the panel
        // the cube's +y face).
        let mut outlines: Vec<Vec<[f64; 3]>> = shape[..4]
            .iter()
            .map(|f| {
                let axis = if f.normal[0] != 0.0 { 0 } else { 1 };
                let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
                let corner = |a: f64, b: f64| {
                    let mut p = f.normal;
                    p[u] = a;
                    p[w] = b;
                    p
                };
                let mut o = vec![corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
                if f.normal[axis] < 0.0 {
                    o.reverse();
                }
                o
            })
            .collect();
        let corner = |a: f64, b: f64| [1.5 * a, 7.0 + 5.0 * b * c, 5.0 * b * s];
        let front = vec![corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
        let mut back = front.clone();
        back.reverse();
        outlines.extend([front, back]);
        (shape, outlines)
    };
    let run = |epoch: &str,
               altitude_km: f64,
               inclination_deg: f64,
               tilt: f64,
               (thermal, shading): (bool, bool),
               days: f64,
               split: bool| {
        let elements = OrbitElements {
            altitude_km,
            inclination_deg,
            raan0_deg: 40.0,
            u0_deg: 10.0,
            epoch: Some(epoch.into()),
        };
        let (shape, outlines) = panel(tilt, split);
        let outlines = if shading { outlines } else { Vec::new() };
        let body = engine::Body { shape, outlines, ..Default::default() };
        let switches = ModelSwitches {
            radiation: true,
            thermal_reemission: thermal,
            self_shadowing: shading,
            ..ModelSwitches::default()
        };
        let params = Params::new(&elements, body, DipoleField::default(), switches).expect("valid");
        input(params, 40.0, 100.0, 1.0, RunConfig { horizon_days: days, ..RunConfig::default() })
    };
    for thermal in [(false, false), (true, false), (true, true)] {
        let split = !thermal.1;
        let inputs = vec![
            run("2013-03-20T11:02:00Z", 770.0, 98.3, 0.0, thermal, 1.5, false),
            run("2013-06-21T05:04:00Z", 700.0, 51.6, 15.0, thermal, 1.0, split),
            run("2014-01-01", 500.0, 90.0, -4.5, thermal, 2.0, false),
            run("2013-03-20T11:02:00Z", 1200.0, 30.0, 30.0, thermal, 0.7, false),
            run("2016-10-19", 1336.0, 66.0, 60.0, thermal, 1.2, split),
        ];
        let shadowed = simulate(&inputs[0].params, &inputs[0].initial_state, &inputs[0].config);
        assert!(shadowed.per_orbit.orbits.iter().any(|o| o.shadow.mean > 0.2), "the runs cross the shadow");
        check_every_width(&inputs);
    }
}

#[test]
fn smooth_cylinders_give_the_scalar_bits_in_every_width() {
    // Rocket bodies with smooth sides (their caps two facets) of other
    // sizes, axes, centre-of-mass offsets and optics, with and without the
    // thermal part, beside a lane of two plain facets and no side, which
    // the batch fills with a side that adds nothing.
    let cap = |normal: [f64; 3], centroid: [f64; 3]| engine::radiation::Facet {
        area_m2: 7.0,
        normal,
        centroid_m: centroid,
        absorbed: 0.6,
        specular: 0.3,
        diffuse: 0.1,
        emissivity: (0.8, 0.0),
    };
    let run =
        |epoch: &str, axis: [f64; 3], offset: f64, radius: f64, thermal: bool, side: bool, days: f64| {
            let elements = OrbitElements {
                altitude_km: 800.0,
                inclination_deg: 71.0,
                raan0_deg: 120.0,
                u0_deg: 30.0,
                epoch: Some(epoch.into()),
            };
            let end = |sign: f64| axis.map(|x| sign * x);
            let shape = vec![cap(end(1.0), end(5.0 - offset)), cap(end(-1.0), end(-5.0 - offset))];
            let sides = if side {
                vec![engine::radiation::CylinderSide {
                    axis,
                    offset_m: -offset,
                    radius_m: radius,
                    length_m: 10.0,
                    absorbed: 0.5,
                    specular: 0.2,
                    diffuse: 0.3,
                    emissivity: 0.9,
                }]
            } else {
                Vec::new()
            };
            let body = engine::Body {
                shape,
                sides,
                inertia: nalgebra::Vector3::new(2.0e4, 1.9e4, 3.0e3),
                ..Default::default()
            };
            let switches =
                ModelSwitches { radiation: true, thermal_reemission: thermal, ..ModelSwitches::default() };
            let params = Params::new(&elements, body, DipoleField::default(), switches).expect("valid");
            input(params, 60.0, 100.0, 0.5, RunConfig { horizon_days: days, ..RunConfig::default() })
        };
    for thermal in [false, true] {
        let inputs = vec![
            run("2013-03-20T11:02:00Z", [0.0, 0.0, 1.0], 1.2, 1.5, thermal, true, 1.5),
            run("2016-06-21", [1.0, 0.0, 0.0], -0.7, 2.0, thermal, true, 1.0),
            run("2014-01-01", [0.0, 0.0, 1.0], 0.0, 1.0, thermal, false, 2.0),
            run("2020-09-01", [0.0, 1.0, 0.0], 2.5, 1.2, thermal, true, 0.8),
            run("2013-03-20T11:02:00Z", [0.0, 0.0, 1.0], 0.4, 3.0, thermal, true, 1.2),
        ];
        check_every_width(&inputs);
    }
}

/// Slow runs with radiation end their long steps on the Earth's shadow's
/// edges (engine::eclipse): beside fast runs that do not, and beside one
/// another at other places on other orbits, every width gives the scalar
/// bits; and the stops do what they are for, a slow run's steps are
/// rarely rejected at the shadow.
#[test]
fn slow_runs_stop_at_the_shadow_s_edges_and_give_the_scalar_bits_in_every_width() {
    // A 2 m cube and a 16 m^2 panel on a 5 m arm along x.
    let mut shape = cube_sides(4.0, (0.0, 0.0));
    shape.push(facet([0.0, 0.0, 1.0], [5.0, 0.0, 0.0], 16.0, (0.0, 0.0)));
    shape.push(facet([0.0, 0.0, -1.0], [5.0, 0.0, 0.0], 16.0, (0.0, 0.0)));
    let run = |raan_deg: f64, u0_deg: f64, altitude_km: f64, omega_deg_s: f64, days: f64| {
        let elements = OrbitElements {
            altitude_km,
            inclination_deg: 98.4,
            raan0_deg: raan_deg,
            u0_deg,
            epoch: Some("2013-06-01T00:00:00Z".into()),
        };
        let body = engine::Body {
            inertia: Vector3::new(2750.0, 2570.0, 4070.0),
            shape: shape.clone(),
            ..Default::default()
        };
        let switches = ModelSwitches { radiation: true, ..ModelSwitches::default() };
        let params = Params::new(&elements, body, DipoleField::default(), switches).expect("valid");
        input(params, 30.0, 60.0, omega_deg_s, RunConfig { horizon_days: days, ..RunConfig::default() })
    };
    // Nodes at 22:00 local time (a third of each orbit in shadow) and
    // elsewhere, slow (twice the orbital rate) and fast.
    let inputs = vec![
        run(218.5, 0.0, 765.0, 0.12, 1.0),
        run(218.5, 100.0, 765.0, 2.0, 0.3),
        run(300.0, 45.0, 600.0, 0.12, 0.8),
        run(218.5, 200.0, 900.0, 0.1, 1.2),
        run(150.0, 10.0, 765.0, 0.15, 0.6),
        run(0.0, 0.0, 765.0, 0.12, 0.5),
    ];
    check_every_width(&inputs);
    // Without the stops this run took 343 steps and 250 rejected attempts
    // (measured); with them 258 and 93.
    let slow = simulate(&inputs[0].params, &inputs[0].initial_state, &inputs[0].config);
    let (steps, rejected) = (slow.stats.steps, slow.stats.rejected);
    assert!(slow.per_orbit.orbits.iter().any(|o| o.shadow.mean > 0.2), "the run crosses the shadow");
    assert!(steps + rejected < 400, "{steps} steps and {rejected} rejected attempts");
}
