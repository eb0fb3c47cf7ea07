//! Stops that coincide: a run steps exactly onto every sample time, orbit
//! boundary and its horizon, and where two of them fall within a few ulp
//! of each other they are one stop. A run that reaches its horizon never
//! fails because of where its stops fall (issue 24: `horizon_years = 1.8`
//! with `sample_interval_days = 0.05` failed every run with "step size
//! collapsed at t = 657.450000 days", the last sample a few ulp before the
//! horizon).

use engine::constants::{DAYS_PER_YEAR, SECONDS_PER_DAY};
use engine::{
    DipoleField, ModelSwitches, OrbitElements, Outcome, Params, RunConfig, RunResult, initial::flat_spin,
    simulate,
};
use proptest::prelude::*;

/// The typical satellite in SSO, spinning slowly (2 omega_0) so that a run
/// of days takes a few thousand steps.
fn typical() -> (Params, [f64; 7]) {
    let elements =
        OrbitElements { altitude_km: 770.0, inclination_deg: 98.3, raan0_deg: 0.0, u0_deg: 0.0, epoch: None };
    let mut body = engine::Body::default();
    body.residual_moment.x = 10.0;
    let params =
        Params::new(&elements, body, DipoleField::default(), ModelSwitches::default()).expect("valid");
    let omega = 2.0 * params.orbit().mean_motion.to_degrees();
    let y0 = flat_spin(params.orbit(), 30.0, 120.0, omega);
    (params, y0)
}

fn run(horizon_days: f64, sample_interval_days: f64) -> RunResult {
    let (params, y0) = typical();
    let config =
        RunConfig { horizon_days, sample_interval_days: Some(sample_interval_days), ..RunConfig::default() };
    simulate(&params, &y0, &config)
}

/// `x` moved by `ulps` units in the last place (either way).
fn nudge(x: f64, ulps: i64) -> f64 {
    f64::from_bits((x.to_bits() as i64 + ulps) as u64)
}

/// The run completed, with one sample for every sample time up to the
/// horizon (within the ulp that makes two stops one).
fn assert_completes(r: &RunResult, horizon_days: f64, dt_days: f64) {
    assert_eq!(r.outcome, Outcome::Completed, "horizon {horizon_days:e} days, samples every {dt_days:e}");
    let horizon = horizon_days * SECONDS_PER_DAY;
    let dt = dt_days * SECONDS_PER_DAY;
    let expected = (0u64..).take_while(|&k| k as f64 * dt <= horizon).count();
    assert_eq!(r.samples.len(), expected, "horizon {horizon_days:e} days, samples every {dt_days:e}");
    assert!((r.final_t_s - horizon).abs() <= 1e-6, "ended at {} s of {horizon}", r.final_t_s);
    for (k, s) in r.samples.iter().enumerate() {
        assert!(
            (s.t_days * SECONDS_PER_DAY - k as f64 * dt).abs() <= 1e-6,
            "sample {k} at {} days",
            s.t_days
        );
    }
}

#[test]
fn runs_reach_the_horizons_the_issue_named_with_a_last_sample_ulps_from_them() {
    // 1.8 years at 0.05 days: 13149 samples, the last one a few ulp from
    // the horizon as floating point has them; and the other pairs named.
    for (years, dt_days) in [(1.8, 0.05), (3.6, 0.1), (2.8, 0.7), (7.2, 0.2)] {
        let horizon_days = years * DAYS_PER_YEAR;
        let (horizon, dt) = (horizon_days * SECONDS_PER_DAY, dt_days * SECONDS_PER_DAY);
        let last = (horizon / dt).round() * dt;
        assert!(last != horizon && (last - horizon).abs() < 1e-6, "{years}: {last} vs {horizon}");
        assert_completes(&run(horizon_days, dt_days), horizon_days, dt_days);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    /// The last sample lands within a few ulp of the horizon, on either side.
    #[test]
    fn a_horizon_within_ulps_of_a_sample_time_completes(
        dt_days in 0.01f64..0.4,
        n in 1u32..12,
        ulps in -6i64..=6,
    ) {
        let horizon_days = nudge(n as f64 * dt_days, ulps);
        assert_completes(&run(horizon_days, dt_days), horizon_days, dt_days);
    }

    /// Sample times that land within a few ulp of orbit boundaries (an
    /// interval of m/j orbits, nudged), and a horizon on one of them.
    #[test]
    fn samples_within_ulps_of_orbit_boundaries_complete(
        m in 1u32..5,
        j in 1u32..4,
        ulps in -4i64..=4,
        orbits in 1u32..8,
    ) {
        let period_days = typical().0.orbit().draconic_period() / SECONDS_PER_DAY;
        let dt_days = nudge(period_days * m as f64 / j as f64, ulps);
        let horizon_days = nudge(period_days * orbits as f64, -ulps);
        let r = run(horizon_days, dt_days);
        assert_completes(&r, horizon_days, dt_days);
        prop_assert!(r.per_orbit.orbits.len() as u32 >= orbits.saturating_sub(1));
    }

    /// Decimal pairs as a user writes them: years with one decimal, days
    /// with two.
    #[test]
    fn decimal_horizons_and_intervals_complete(tenths in 1u32..40, hundredths in 1u32..100) {
        let horizon_days = tenths as f64 / 10.0 * DAYS_PER_YEAR;
        let dt_days = hundredths as f64 / 100.0;
        assert_completes(&run(horizon_days, dt_days), horizon_days, dt_days);
    }
}

#[test]
fn a_run_that_keeps_no_samples_takes_the_same_steps_to_the_same_state() {
    // A campaign keeps the samples only for the trajectories it writes.
    let (params, y0) = typical();
    let config = RunConfig { horizon_days: 3.0, sample_interval_days: Some(0.1), ..RunConfig::default() };
    let kept = simulate(&params, &y0, &config);
    let dropped = simulate(&params, &y0, &RunConfig { keep_samples: false, ..config });
    assert_eq!(kept.samples.len(), 31);
    assert!(dropped.samples.is_empty());
    assert_eq!(format!("{:?}", RunResult { samples: vec![], ..kept }), format!("{dropped:?}"));
}
