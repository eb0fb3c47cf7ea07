//! Spin averaging in runs: the averaged fast phase agrees with the full
//! model's, hands over where it should with the full model's bookkeeping
//! (samples, orbits, steps), gives the same bits in every lane width, and
//! brakes a sphere at J / (M <|B_perp|^2>).

use engine::averaged::Averaging;
use engine::{
    Body, DipoleField, LaneWidth, ModelSwitches, OrbitElements, Params, RunConfig, RunResult,
    initial::flat_spin, run_batch, simulate,
};
use nalgebra::{Matrix3, Vector3};

fn elements() -> OrbitElements {
    OrbitElements { altitude_km: 770.0, inclination_deg: 98.3, raan0_deg: 15.0, u0_deg: 40.0, epoch: None }
}

/// The typical satellite braking hard (`scale` F0), a small moment along z.
fn params(scale: f64) -> Params {
    let mut body = Body { residual_moment: Vector3::new(0.0, 0.0, 3.0), ..Default::default() };
    body.magnetic_tensor *= scale;
    Params::new(&elements(), body, DipoleField::default(), ModelSwitches::default()).unwrap()
}

fn config(days: f64, averaging: Option<Averaging>) -> RunConfig {
    RunConfig { horizon_days: days, sample_interval_days: Some(0.25), averaging, ..RunConfig::default() }
}

fn per_orbit_omega(r: &RunResult) -> Vec<f64> {
    r.per_orbit.orbits.iter().map(|o| o.omega_ratio.mean as f64).collect()
}

#[test]
fn the_averaged_fast_phase_brakes_as_the_full_model_and_hands_over_below_its_threshold() {
    // From 2 deg/s (omega / omega_0 = 33) under 60 F0 (an e-folding time
    // of about 13 days): the threshold 20 is crossed within a week.
    let p = params(60.0);
    let y0 = flat_spin(p.orbit(), 30.0, 120.0, 2.0);
    let averaging = Averaging { threshold: 20.0, phase: 1.3, precession_phase: 0.0 };
    let full = simulate(&p, &y0, &config(12.0, None));
    let averaged = simulate(&p, &y0, &config(12.0, Some(averaging)));
    assert!(full.outcome.is_completed() && averaged.outcome.is_completed());
    let handover = averaged.handover_days.expect("a hand-over");
    assert!(full.handover_days.is_none());
    // The same samples and orbits, in time.
    assert_eq!(averaged.samples.len(), full.samples.len());
    for (a, b) in averaged.samples.iter().zip(&full.samples) {
        assert_eq!(a.t_days.to_bits(), b.t_days.to_bits());
    }
    let (wa, wf) = (per_orbit_omega(&averaged), per_orbit_omega(&full));
    assert_eq!(wa.len(), wf.len());
    // The hand-over is at the end of the first orbit whose last omega is
    // below the threshold: an orbit's end, a few orbits after the mean
    // crossed it.
    let period_days = p.orbit().draconic_period() / 86400.0;
    let orbits = handover / period_days;
    assert!((orbits - orbits.round()).abs() < 1e-6, "at an orbit's end: {orbits}");
    let k = orbits.round() as usize;
    assert!(wa[k - 1] < 20.0 + 0.1 && wa[k - 2] > 20.0 - 0.1, "{:?}", &wa[k - 3..k + 1]);
    // The braking agrees orbit by orbit (the per-orbit mean of the full
    // model carries the spin's wobble, about 0.1%), before and after.
    for (i, (a, f)) in wa.iter().zip(&wf).enumerate() {
        assert!((a / f - 1.0).abs() < 3e-3, "orbit {i}: averaged {a}, full {f}");
    }
    // Far fewer steps for the same span.
    assert!(
        averaged.stats.steps * 3 < full.stats.steps * 2,
        "{} vs {}",
        averaged.stats.steps,
        full.stats.steps
    );
    // The spin axis: rho agrees too.
    let (ra, rf) = (averaged.samples[8].rho_deg, full.samples[8].rho_deg);
    assert!((ra - rf).abs() < 0.5, "rho {ra} vs {rf}");
}

#[test]
fn averaging_gives_every_run_the_scalar_bits_in_every_width_and_leaves_others_alone() {
    let averaging = |phase: f64| Some(Averaging { threshold: 20.0, phase, precession_phase: 0.0 });
    let mut inputs = Vec::new();
    for (i, scale) in [60.0, 120.0, 15.0, 180.0, 90.0, 75.0, 150.0, 105.0, 135.0].iter().enumerate() {
        let p = params(*scale);
        let y0 = flat_spin(p.orbit(), 10.0 * i as f64, 35.0 * i as f64, 2.0);
        // Every third run without averaging, one tumbling (not averaged).
        let a = if i % 3 == 2 { None } else { averaging(0.4 * i as f64) };
        let y0 = if i == 4 {
            engine::initial::state_from_attitude(&[1.0, 0.0, 0.0, 0.0], &Vector3::new(0.01, 0.02, 0.03))
        } else {
            y0
        };
        inputs.push(engine::RunInput {
            params: p,
            initial_state: y0,
            config: config(6.0 + i as f64 * 0.5, a),
        });
    }
    let scalar: Vec<String> =
        inputs.iter().map(|i| format!("{:?}", simulate(&i.params, &i.initial_state, &i.config))).collect();
    let handed: usize = inputs
        .iter()
        .filter(|i| simulate(&i.params, &i.initial_state, &i.config).handover_days.is_some_and(|d| d > 0.0))
        .count();
    assert!(handed >= 4, "{handed} runs handed over");
    // The tumbling run is the full model's from the start: its hand-over
    // at 0, the rest as without averaging.
    let tumbling = &inputs[4];
    let run = simulate(&tumbling.params, &tumbling.initial_state, &tumbling.config);
    assert_eq!(run.handover_days, Some(0.0));
    let plain = simulate(
        &tumbling.params,
        &tumbling.initial_state,
        &RunConfig { averaging: None, ..tumbling.config.clone() },
    );
    assert_eq!(format!("{:?}", RunResult { handover_days: Some(0.0), ..plain }), scalar[4]);
    for width in LaneWidth::supported() {
        let mut queue = (0..inputs.len()).rev();
        let mut results: Vec<Option<RunResult>> = vec![None; inputs.len()];
        run_batch(width, &mut || queue.next().map(|i| (i as u64, inputs[i].clone())), &mut |i, r| {
            results[i as usize] = Some(r)
        });
        for (i, r) in results.iter().enumerate() {
            assert!(format!("{:?}", r.as_ref().unwrap()) == scalar[i], "{width}: run {i} differs");
        }
    }
}

#[test]
fn a_sphere_s_spin_e_folds_in_j_over_m_b_perp_squared() {
    // A sphere of J = 5 kg m^2 and M = 500 S m^4 (a LARES-like ball),
    // spinning at 10 rad/s about an axis in the orbit plane, no moment:
    // averaged from the start, its spin decays as exp(-t / tau) with tau =
    // J / (M <|B_perp|^2>), |B_perp|^2 averaged over the run's orbits.
    let mut body = Body {
        inertia: Vector3::new(5.0, 5.0, 5.0),
        residual_moment: Vector3::zeros(),
        ..Default::default()
    };
    body.magnetic_tensor = Matrix3::identity() * 500.0;
    let p = Params::new(&elements(), body, DipoleField::default(), ModelSwitches::default()).unwrap();
    let omega = 10.0;
    let y0 = engine::initial::state_from_attitude(&[1.0, 0.0, 0.0, 0.0], &Vector3::new(0.0, 0.0, omega));
    let days = 20.0;
    let run = simulate(
        &p,
        &y0,
        &config(days, Some(Averaging { threshold: 4.0, phase: 0.0, precession_phase: 0.0 })),
    );
    assert!(run.outcome.is_completed() && run.handover_days.is_none());
    // The mean |B_perp|^2 along the orbit for the (nearly fixed) axis z.
    let n = 20_000;
    let span = days * 86400.0;
    let mean_b_perp2: f64 = (0..n)
        .map(|i| {
            let t = span * (i as f64 + 0.5) / n as f64;
            let b = Vector3::from(p.field_at(t));
            b.x * b.x + b.y * b.y
        })
        .sum::<f64>()
        / n as f64;
    let tau = engine::averaged::sphere_efold_s(5.0, 500.0, mean_b_perp2);
    let last = run.samples.last().unwrap();
    let first = run.samples[0].omega_ratio;
    let expected = (-span / tau).exp();
    let got = last.omega_ratio / first;
    assert!((got / expected - 1.0).abs() < 2e-3, "{got} vs {expected} (tau {:.1} days)", tau / 86400.0);
    // Thousands of times fewer steps than a spin of 10 rad/s would take.
    assert!(run.stats.steps < 20_000, "{}", run.stats.steps);
}

/// A windmill: a 2 m cube and four 2 x 1 m vanes on 3 m arms in the x-y
/// plane, each turned 30 deg about its arm the same way, so that light
/// along z turns it about z.
fn windmill() -> Body {
    use engine::radiation::Facet;
    let mut shape = Vec::new();
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut n = [0.0; 3];
            n[axis] = sign;
            shape.push(Facet {
                area_m2: 4.0,
                normal: n,
                centroid_m: n,
                absorbed: 0.6,
                specular: 0.2,
                diffuse: 0.2,
                emissivity: (0.0, 0.0),
            });
        }
    }
    let (s, c) = 30f64.to_radians().sin_cos();
    for k in 0..4 {
        let phi = std::f64::consts::FRAC_PI_2 * k as f64;
        let (sp, cp) = phi.sin_cos();
        let arm = [cp, sp, 0.0];
        let across = [-sp, cp, 0.0];
        for side in [1.0, -1.0] {
            let normal = [side * (c * 0.0 + s * across[0]), side * s * across[1], side * c];
            shape.push(Facet {
                area_m2: 2.0,
                normal,
                centroid_m: arm.map(|x| 3.0 * x),
                absorbed: 0.2,
                specular: 0.7,
                diffuse: 0.1,
                emissivity: (0.0, 0.0),
            });
        }
    }
    Body {
        shape,
        residual_moment: Vector3::zeros(),
        inertia: Vector3::new(300.0, 300.0, 500.0),
        ..Default::default()
    }
}

/// `body` under radiation alone, at 700 km and 98 deg from the March
/// equinox of 2013.
fn at_equinox(body: Body) -> Params {
    let elements = OrbitElements {
        altitude_km: 700.0,
        inclination_deg: 98.0,
        raan0_deg: 0.0,
        u0_deg: 0.0,
        epoch: Some("2013-03-20T00:00:00Z".into()),
    };
    let switches = ModelSwitches { radiation: true, ..ModelSwitches::NONE };
    Params::new(&elements, body, DipoleField::default(), switches).unwrap()
}

#[test]
fn radiation_averaged_over_the_spin_turns_a_windmill_as_the_full_model_does() {
    // Radiation alone on a windmill spinning at 0.3 rad/s about z, the Sun
    // near the spin axis's side: over two days the spin rate changes by
    // the windmill torque's average, and the averaged model follows the
    // full one within a percent of that change.
    let p = at_equinox(windmill());
    let omega = 0.3;
    // The spin axis along inertial x (toward the Sun at the equinox).
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let y0 = engine::initial::state_from_attitude(&[h, 0.0, h, 0.0], &Vector3::new(0.0, 0.0, omega));
    let days = 2.0;
    let averaging = Averaging { threshold: 4.0, phase: 0.0, precession_phase: 0.0 };
    let full = simulate(&p, &y0, &config(days, None));
    let averaged = simulate(&p, &y0, &config(days, Some(averaging)));
    assert!(full.outcome.is_completed() && averaged.outcome.is_completed());
    assert!(averaged.handover_days.is_none(), "averaged throughout");
    let change = |r: &RunResult| r.samples.last().unwrap().omega_ratio / r.samples[0].omega_ratio - 1.0;
    let (cf, ca) = (change(&full), change(&averaged));
    assert!(cf.abs() > 1e-3, "the windmill turns: {cf}");
    assert!((ca / cf - 1.0).abs() < 0.01, "averaged {ca} vs full {cf}");
    // The eclipse is recorded by the averaged orbits as by the full ones.
    let (ef, ea) = (full.per_orbit.orbits[3].shadow.mean, averaged.per_orbit.orbits[3].shadow.mean);
    assert!((ef - ea).abs() < 0.01, "{ef} vs {ea}");
    assert!(averaged.stats.steps * 50 < full.stats.steps, "{} vs {}", averaged.stats.steps, full.stats.steps);
}

#[test]
fn the_step_limit_counts_the_averaged_steps_too() {
    let p = params(60.0);
    let y0 = flat_spin(p.orbit(), 30.0, 120.0, 2.0);
    let config = RunConfig {
        max_steps: 500,
        ..config(12.0, Some(Averaging { threshold: 20.0, phase: 1.3, precession_phase: 0.0 }))
    };
    let run = simulate(&p, &y0, &config);
    assert!(matches!(run.outcome, engine::Outcome::StepLimit { .. }), "{:?}", run.outcome);
    assert_eq!(run.stats.steps, 500);
}

#[test]
fn a_cancelled_run_stops_in_its_averaged_part_and_is_parked_never_delivered() {
    use std::cell::Cell;
    use std::sync::atomic::{AtomicBool, Ordering};
    // 40 years averaged from 2 deg/s: about a million averaged steps
    // unless stopped.
    let p = params(1.0);
    let y0 = flat_spin(p.orbit(), 30.0, 120.0, 2.0);
    let config =
        config(40.0 * 365.25, Some(Averaging { threshold: 10.0, phase: 1.3, precession_phase: 0.0 }));
    let input = engine::RunInput { params: p.clone(), initial_state: y0, config: config.clone() };
    for width in LaneWidth::supported() {
        // The caller cancels at its 200th question: the part stops there.
        let asked = Cell::new(0u32);
        let cancelled = || {
            asked.set(asked.get() + 1);
            asked.get() > 200
        };
        let (mut delivered, mut parked) = (Vec::new(), Vec::new());
        let mut work = Some(engine::Work::Start(7, input.clone()));
        engine::run_batch_parking(
            width,
            &mut || work.take(),
            &mut |token, _| delivered.push(token),
            &mut |_| asked.get() > 200,
            &mut |run| parked.push(run),
            &cancelled,
        );
        assert!(delivered.is_empty(), "{width}: a cancelled run is no result");
        assert_eq!(parked.iter().map(|r| r.token()).collect::<Vec<_>>(), [7], "{width}");
        assert_eq!(asked.get(), 201, "{width}: asked before every step, and stopped at the first yes");
        // Resumed all the same, it ends as interrupted, not as a result.
        let mut resume = parked.pop().map(engine::Work::Resume);
        let mut outcome = None;
        engine::run_batch_parking(
            width,
            &mut || resume.take(),
            &mut |_, r| outcome = Some(r.outcome),
            &mut |_| false,
            &mut |_| unreachable!("nothing parks"),
            &|| false,
        );
        let outcome = outcome.expect("delivered");
        assert!(matches!(outcome, engine::Outcome::Interrupted { .. }), "{outcome:?}");
        let reason = outcome.reason().unwrap();
        assert!(reason.starts_with("interrupted in its spin-averaged part at t = "), "{reason}");
        let read = engine::Outcome::from_reason(&reason).expect("a reason runs.arrow can be read back by");
        assert_eq!(read.reason().as_deref(), Some(reason.as_str()));
    }
    // The scalar path's cancellation: the flag set, the run ends at once
    // (None), though its averaged part is 40 years long.
    let flag = AtomicBool::new(true);
    assert!(engine::simulate_cancellable(&p, &y0, &config, &flag).is_none());
    flag.store(false, Ordering::SeqCst);
    let short = RunConfig { horizon_days: 2.0, ..config };
    assert!(engine::simulate_cancellable(&p, &y0, &short, &flag).is_some_and(|r| r.outcome.is_completed()));
}

/// A rod spun about its axis (the smallest moment, ten times smaller than
/// the others), braked with an e-folding time of about five days: it cones
/// ten times slower than it spins, so the gravity gradient's wobble,
/// 1.5 (J_x - J_z) omega_0^2 J_x / |K|^2 at most, passes the gyroscopic
/// limit (0.01) near omega / omega_0 = 120, well above the threshold 10.
fn rod() -> Params {
    let body = Body {
        inertia: Vector3::new(1000.0, 1000.0, 100.0),
        magnetic_tensor: Matrix3::identity() * 4.0e5,
        residual_moment: Vector3::zeros(),
        ..Default::default()
    };
    Params::new(&elements(), body, DipoleField::default(), ModelSwitches::default()).unwrap()
}

#[test]
fn torques_that_turn_the_spin_axis_fast_hand_over_to_the_full_model_early() {
    let p = rod();
    let omega0_deg_s = p.orbit().mean_motion.to_degrees();
    let averaging = Averaging { threshold: 10.0, phase: 0.4, precession_phase: 0.0 };
    // From omega / omega_0 = 300: averaged until the gravity gradient
    // wobbles the axis by 0.01 rad, then the full model.
    let y0 = flat_spin(p.orbit(), 45.0, 30.0, 300.0 * omega0_deg_s);
    let averaged = simulate(&p, &y0, &config(8.0, Some(averaging)));
    let full = simulate(&p, &y0, &config(8.0, None));
    assert!(averaged.outcome.is_completed() && full.outcome.is_completed());
    let handover = averaged.handover_days.expect("a hand-over");
    let period_days = p.orbit().draconic_period() / 86400.0;
    let k = (handover / period_days).round() as usize;
    let wa = per_orbit_omega(&averaged);
    assert!(wa[k - 1] > 80.0 && wa[k - 1] < 140.0, "handed over at omega / omega_0 = {}", wa[k - 1]);
    // Up to it, and after it, the braking is the full model's (to 0.3%,
    // most of it gathered as the wobble nears the limit).
    let wf = per_orbit_omega(&full);
    for (i, (a, f)) in wa.iter().zip(&wf).enumerate() {
        assert!((a / f - 1.0).abs() < 5e-3, "orbit {i}: averaged {a}, full {f}");
    }
    // Too strong from the start: the full model runs from t = 0 (the
    // hand-over at 0), with its bits.
    let y1 = flat_spin(p.orbit(), 45.0, 30.0, 60.0 * omega0_deg_s);
    let declined = simulate(&p, &y1, &config(1.0, Some(averaging)));
    let plain = simulate(&p, &y1, &config(1.0, None));
    assert_eq!(declined.handover_days, Some(0.0));
    assert_eq!(plain.handover_days, None);
    assert_eq!(declined.final_state.map(f64::to_bits), plain.final_state.map(f64::to_bits));
    assert_eq!(declined.stats.steps, plain.stats.steps);
}

/// A rocket body: an axisymmetric body about x (4000 and 20,000 kg m^2),
/// a tensor larger across its axis than along it and a residual moment
/// mostly along it, braked with an e-folding time of about ten days.
fn stage() -> Params {
    let body = Body {
        inertia: Vector3::new(4000.0, 20000.0, 20000.0),
        magnetic_tensor: Matrix3::from_diagonal(&Vector3::new(1.2e7, 2.0e7, 2.0e7)),
        residual_moment: Vector3::new(4.0, 0.5, 0.0),
        ..Default::default()
    };
    Params::new(&elements(), body, DipoleField::default(), ModelSwitches::default()).unwrap()
}

#[test]
fn an_axisymmetric_body_tumbling_off_its_axes_is_averaged_over_both_turns_as_the_full_model_runs() {
    // Spun at omega / omega_0 of about 105 with K at 68 deg from the axis:
    // the averaged precession brakes, turns K and nods the axis toward the
    // plane across K as the full model does, orbit by orbit, and hands
    // over when the slower turn falls below the threshold.
    let p = stage();
    let w = Vector3::new(0.1, 0.045, 0.02);
    let q = nalgebra::UnitQuaternion::from_euler_angles(0.4, -0.3, 1.1);
    let y0 = engine::initial::state_from_attitude(&[q.w, q.i, q.j, q.k], &w);
    let averaging = Averaging { threshold: 20.0, phase: 1.3, precession_phase: 2.2 };
    let days = 6.0;
    let full = simulate(&p, &y0, &config(days, None));
    let averaged = simulate(&p, &y0, &config(days, Some(averaging)));
    assert!(full.outcome.is_completed() && averaged.outcome.is_completed());
    let (wa, wf) = (per_orbit_omega(&averaged), per_orbit_omega(&full));
    assert_eq!(wa.len(), wf.len());
    assert!(
        wf[0] > 100.0 && *wf.last().unwrap() < 0.8 * wf[0],
        "it brakes: {} to {}",
        wf[0],
        wf.last().unwrap()
    );
    let mean = |r: &RunResult, f: &dyn Fn(&engine::stats::OrbitStats) -> f64| {
        r.per_orbit.orbits.iter().map(f).collect::<Vec<_>>()
    };
    let theta = |o: &engine::stats::OrbitStats| o.theta_deg.mean as f64;
    let rho = |o: &engine::stats::OrbitStats| o.rho_deg.mean as f64;
    let (ta, tf) = (mean(&averaged, &theta), mean(&full, &theta));
    let (ra, rf) = (mean(&averaged, &rho), mean(&full, &rho));
    for i in 0..wa.len() {
        assert!((wa[i] / wf[i] - 1.0).abs() < 3e-3, "orbit {i}: omega averaged {}, full {}", wa[i], wf[i]);
        assert!((ta[i] - tf[i]).abs() < 0.3, "orbit {i}: theta averaged {}, full {}", ta[i], tf[i]);
        assert!((ra[i] - rf[i]).abs() < 0.3, "orbit {i}: rho averaged {}, full {}", ra[i], rf[i]);
    }
    // The axis nods: theta moves by more than the tolerance above.
    assert!((tf[0] - tf.last().unwrap()).abs() > 1.0, "theta {} to {}", tf[0], tf.last().unwrap());
    // Averaged for four days, until the axis nodded near the plane across
    // K (theta 86 deg), where the spin about it has slowed below 20
    // omega_0: then the full model, from the run's draws of both angles.
    let handover = averaged.handover_days.expect("a hand-over");
    assert!(handover > 3.0 && handover < 5.0, "{handover}");
    assert!(averaged.stats.steps * 4 < full.stats.steps, "{} vs {}", averaged.stats.steps, full.stats.steps);
}

#[test]
fn radiation_averaged_over_both_turns_moves_a_precessing_windmill_as_the_full_model_does() {
    // The windmill (axisymmetric about z) precessing with K at 14 deg from
    // its axis, under radiation alone for two days: the change in K, an
    // average over the precession of the turn-averaged closed form, is the
    // full model's within 0.3% of its size (measured: 0.06%).
    let inertia = windmill().inertia;
    let p = at_equinox(windmill());
    let q = nalgebra::UnitQuaternion::from_euler_angles(0.3, 1.2, -0.4);
    let w = Vector3::new(0.1, 0.0, 0.25);
    let y0 = engine::initial::state_from_attitude(&[q.w, q.i, q.j, q.k], &w);
    let averaging = Averaging { threshold: 4.0, phase: 0.5, precession_phase: 1.5 };
    let days = 2.0;
    let full = simulate(&p, &y0, &config(days, None));
    let averaged = simulate(&p, &y0, &config(days, Some(averaging)));
    assert!(full.outcome.is_completed() && averaged.outcome.is_completed());
    assert!(averaged.handover_days.is_none(), "averaged throughout");
    let momentum = |y: &engine::StateVector| {
        let a = engine::attitude::rotation_matrix(&[y[3], y[4], y[5], y[6]]);
        a * inertia.component_mul(&Vector3::new(y[0], y[1], y[2]))
    };
    let k0 = momentum(&y0);
    let (df, da) = (momentum(&full.final_state) - k0, momentum(&averaged.final_state) - k0);
    assert!(df.norm() > 1e-3 * k0.norm(), "radiation moves K: {df:?}");
    assert!((da - df).norm() < 3e-3 * df.norm(), "averaged {da:?} vs full {df:?}");
    assert!(averaged.stats.steps * 50 < full.stats.steps, "{} vs {}", averaged.stats.steps, full.stats.steps);
}

#[test]
fn a_spin_across_the_axis_that_the_torques_can_turn_in_the_body_runs_the_full_model() {
    // The stage spinning across its axis, between body y and z: a spin
    // about a principal axis that is no body axis (c = 0), so the body does
    // not turn about its axis and the average over that turn does not
    // hold: declined, with the full model's bits.
    let p = stage();
    let y0 = engine::initial::state_from_attitude(&[1.0, 0.0, 0.0, 0.0], &Vector3::new(0.0, 0.08, 0.06));
    let averaging = Averaging { threshold: 20.0, phase: 1.3, precession_phase: 2.2 };
    let declined = simulate(&p, &y0, &config(0.5, Some(averaging)));
    let plain = simulate(&p, &y0, &config(0.5, None));
    assert_eq!(declined.handover_days, Some(0.0));
    assert_eq!(declined.final_state.map(f64::to_bits), plain.final_state.map(f64::to_bits));
    // A spin about body z, across the axis x: the moment's part along y
    // (the third axis) gives the torque a mean along the axis, which would
    // spin the body up about it (nothing holds a spin across the axis in
    // place in the body): declined too. With the moment in the x-z plane
    // instead, no torque has such a mean, and the spin is averaged and
    // brakes as the full model does.
    let flat_z = engine::initial::state_from_attitude(&[1.0, 0.0, 0.0, 0.0], &Vector3::new(0.0, 0.0, 0.1));
    let declined = simulate(&p, &flat_z, &config(0.5, Some(averaging)));
    assert_eq!(declined.handover_days, Some(0.0));
    let body = Body { residual_moment: Vector3::new(4.0, 0.0, 0.5), ..stage().body().clone() };
    let p_xz = Params::new(&elements(), body, DipoleField::default(), ModelSwitches::default()).unwrap();
    let averaged = simulate(&p_xz, &flat_z, &config(1.0, Some(averaging)));
    let full = simulate(&p_xz, &flat_z, &config(1.0, None));
    assert_eq!(averaged.handover_days, None);
    let (wa, wf) = (per_orbit_omega(&averaged), per_orbit_omega(&full));
    assert!(wa.len() == wf.len() && wa.len() > 10);
    for (i, (a, f)) in wa.iter().zip(&wf).enumerate() {
        assert!((a / f - 1.0).abs() < 1e-3, "orbit {i}: averaged {a}, full {f}");
    }
    // A nutation of c = 0.03 whose spin about the axis (12 omega_0, the
    // threshold 20) is too slow to average: declined, with the full
    // model's bits.
    let y1 = engine::initial::state_from_attitude(&[1.0, 0.0, 0.0, 0.0], &Vector3::new(0.015, 0.08, 0.06));
    let declined = simulate(&p, &y1, &config(0.5, Some(averaging)));
    let plain = simulate(&p, &y1, &config(0.5, None));
    assert_eq!(declined.handover_days, Some(0.0));
    assert_eq!(declined.final_state.map(f64::to_bits), plain.final_state.map(f64::to_bits));
    // A body of three different moments tumbling: declined too.
    let mut body = Body { inertia: Vector3::new(4000.0, 20000.0, 21000.0), ..Default::default() };
    body.magnetic_tensor *= 100.0;
    let p3 = Params::new(&elements(), body, DipoleField::default(), ModelSwitches::default()).unwrap();
    let y1 = engine::initial::state_from_attitude(&[1.0, 0.0, 0.0, 0.0], &Vector3::new(0.1, 0.045, 0.02));
    let run = simulate(&p3, &y1, &config(0.2, Some(averaging)));
    assert_eq!(run.handover_days, Some(0.0));
}

#[test]
fn a_body_whose_torques_ignore_its_turn_about_its_axis_stays_averaged_however_slow_that_turn() {
    // The stage's slow nutation above (its spin about the axis 12 omega_0,
    // below the threshold of 20), but with its moment along the axis: no
    // torque depends on the angle about the axis, so the average over it
    // is exact and the run is averaged, orbit by orbit as the full model.
    let body = Body { residual_moment: Vector3::new(4.0, 0.0, 0.0), ..stage().body().clone() };
    let p = Params::new(&elements(), body, DipoleField::default(), ModelSwitches::default()).unwrap();
    let y0 = engine::initial::state_from_attitude(&[1.0, 0.0, 0.0, 0.0], &Vector3::new(0.015, 0.08, 0.06));
    let averaging = Averaging { threshold: 20.0, phase: 1.3, precession_phase: 2.2 };
    let averaged = simulate(&p, &y0, &config(1.0, Some(averaging)));
    let full = simulate(&p, &y0, &config(1.0, None));
    assert_eq!(averaged.handover_days, None, "averaged throughout");
    let (wa, wf) = (per_orbit_omega(&averaged), per_orbit_omega(&full));
    assert!(wa.len() == wf.len() && wa.len() > 10 && averaged.samples.len() == 5);
    assert!(averaged.stats.steps * 20 < full.stats.steps, "{} vs {}", averaged.stats.steps, full.stats.steps);
    for (i, (a, f)) in wa.iter().zip(&wf).enumerate() {
        assert!((a / f - 1.0).abs() < 1e-3, "orbit {i}: averaged {a}, full {f}");
    }
    for (a, f) in averaged.samples.iter().zip(&full.samples) {
        assert!((a.theta_deg - f.theta_deg).abs() < 0.3, "theta {} vs {}", a.theta_deg, f.theta_deg);
    }
    // Off the axis by a hair, the moment makes the turn matter: declined.
    let body = Body { residual_moment: Vector3::new(4.0, 1e-3, 0.0), ..stage().body().clone() };
    let p = Params::new(&elements(), body, DipoleField::default(), ModelSwitches::default()).unwrap();
    assert_eq!(simulate(&p, &y0, &config(0.2, Some(averaging))).handover_days, Some(0.0));
}

#[test]
fn radiation_on_a_spin_across_the_axis_runs_the_full_model() {
    // A long windmill (its vanes and box, 100 kg m^2 about z and 300
    // across) spinning about body y, across its axis, under radiation: the
    // vanes' torque has a mean along z over a turn and spins the body up
    // about z, turning the spin within the body (from y by 30 deg in two
    // days), which an average over the spin cannot follow (averaged, its
    // change of K was 1.3% off the full model's). Declined, with the full
    // model's bits.
    let body = Body { inertia: Vector3::new(300.0, 300.0, 100.0), ..windmill() };
    let p = at_equinox(body);
    let q = nalgebra::UnitQuaternion::from_euler_angles(0.3, 1.2, -0.4);
    let y0 = engine::initial::state_from_attitude(&[q.w, q.i, q.j, q.k], &Vector3::new(0.0, 0.3, 0.0));
    let averaging = Averaging { threshold: 4.0, phase: 0.5, precession_phase: 1.5 };
    let full = simulate(&p, &y0, &config(2.0, None));
    let declined = simulate(&p, &y0, &config(2.0, Some(averaging)));
    assert_eq!(declined.handover_days, Some(0.0));
    assert_eq!(declined.final_state.map(f64::to_bits), full.final_state.map(f64::to_bits));
    // The spin has turned within the body, toward -x.
    let w = full.final_state;
    let turned = w[0].atan2(w[1]).to_degrees();
    assert!(turned < -10.0, "turned by {turned} deg");
}

#[test]
fn the_torque_record_of_an_averaged_run_takes_its_averaged_torques_then_the_full_model_s() {
    // `despin simulate --torques` on a run with `averaging = "auto"`: the
    // same run, a sample per sample and an orbit per orbit, the body-axis
    // torques and the attitude absent while averaged (no attitude is
    // integrated then) and present after the hand-over.
    let p = params(60.0);
    let y0 = flat_spin(p.orbit(), 30.0, 120.0, 2.0);
    let config = config(12.0, Some(Averaging { threshold: 20.0, phase: 1.3, precession_phase: 0.0 }));
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let (run, record) = engine::diagnostics::simulate_with_torques(&p, &y0, &config, &cancel).unwrap();
    let plain = simulate(&p, &y0, &config);
    assert!(format!("{run:?}") == format!("{plain:?}"), "the record changed the run");
    let handover = run.handover_days.expect("a hand-over within the 12 days");
    assert_eq!(record.samples.len(), run.samples.len());
    assert_eq!(record.orbits.len(), run.per_orbit.orbits.len());
    let (mut averaged, mut full) = (0, 0);
    for (s, o) in record.samples.iter().zip(&run.samples) {
        assert_eq!(s.t_days.to_bits(), o.t_days.to_bits());
        if s.t_days <= handover {
            assert!(s.torques.is_none() && s.q.is_none(), "averaged at {} d", s.t_days);
            averaged += 1;
        } else {
            let (torques, q) = (s.torques.expect("torques"), s.q.expect("attitude"));
            assert!(
                torques[2].iter().any(|x| *x != 0.0)
                    && (q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-9
            );
            full += 1;
        }
    }
    assert!(averaged > 4 && full > 4, "{averaged} averaged, {full} full samples");
    // A spherical tensor's eddy torque, [F (omega x B - dB/dt)] x B in
    // inertial axes, does not depend on the spin angle: its average over
    // the spin is itself, so the eddy RMS runs on across the hand-over (the
    // last averaged orbit against the first full one, omega 0.3% apart).
    let period_days = run.per_orbit.period_s / 86400.0;
    let k = (handover / period_days).round() as usize;
    let (before, after) = (record.orbits[k - 1].rms[2], record.orbits[k].rms[2]);
    assert!(before > 0.0 && (after / before - 1.0).abs() < 0.02, "eddy RMS {before} then {after}");
    // The residual moment lies along the spin (z): its averaged torque
    // m_z (s x B) is the instantaneous one, so it runs on likewise.
    let (before, after) = (record.orbits[k - 1].rms[1], record.orbits[k].rms[1]);
    assert!(before > 0.0 && (after / before - 1.0).abs() < 0.02, "dipole RMS {before} then {after}");
    // The observer sees the full model from the hand-over, not from t = 0.
    let mut first = None;
    engine::simulate_observed(&p, &y0, &config, |t, _| {
        first.get_or_insert(t);
    });
    let first = first.expect("observed");
    assert!((first - handover * 86400.0).abs() < 1e-6, "first observed at {first} s");
}
