//! The classifier and the deceleration stage on synthetic per-orbit series
//! with each regime's signature, built orbit by orbit.

use analysis::deceleration::deceleration;
use analysis::regimes::{Regime, Settings, WindowFeatures, classify, classify_run, window_ends};
use engine::stats::{OrbitStats, PerOrbitSeries, Summary};

/// 100 minutes, close to the real orbit at 770 km.
const PERIOD_S: f64 = 6000.0;
const ORBITS_PER_DAY: f64 = 86400.0 / PERIOD_S;

/// One orbit's statistics: omega's mean and swing, rho, theta, delta and
/// delta_m (NaN for no moment) as (mean, half-range).
#[derive(Clone, Copy)]
struct Orbit {
    omega: f64,
    swing: f64,
    rho: (f64, f64),
    theta: (f64, f64),
    delta: (f64, f64),
    delta_m: (f64, f64),
}

fn summary((mean, half): (f64, f64)) -> Summary {
    Summary { mean: mean as f32, min: (mean - half) as f32, max: (mean + half) as f32 }
}

impl Orbit {
    fn stats(self) -> OrbitStats {
        OrbitStats {
            omega_ratio: summary((self.omega, self.swing / 2.0)),
            rho_deg: summary(self.rho),
            theta_deg: summary(self.theta),
            delta_deg: summary(self.delta),
            delta_m_deg: summary(self.delta_m),
            shadow: Summary { mean: f32::NAN, min: f32::NAN, max: f32::NAN },
        }
    }
}

/// A flat spin about the normal, unsettled axes.
fn spin(omega: f64) -> Orbit {
    Orbit {
        omega,
        swing: 0.01,
        rho: (60.0, 3.0),
        theta: (90.0, 0.5),
        delta: (90.0, 80.0),
        delta_m: (90.0, 89.0),
    }
}

/// A small pseudo-random number in [0, 1), reproducible.
fn noise(i: usize, salt: u64) -> f64 {
    let mut x = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ salt;
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

/// Chaotic tumbling: omega wandering over 0.5..3, K and the axes all over.
fn chaos(i: usize) -> Orbit {
    Orbit {
        omega: 0.5 + 2.5 * noise(i, 1),
        swing: 0.8,
        rho: (180.0 * noise(i, 2), 20.0),
        theta: (180.0 * noise(i, 3), 30.0),
        delta: (90.0, 89.0),
        delta_m: (90.0, 89.0),
    }
}

/// A series of `days`: exponential braking from 33.4 with e-folding time
/// `tau` days down to 3 (about 2410 days for tau = 1000), then `chaos_days`
/// of chaos, then `settled` for the rest.
fn series(days: f64, tau: f64, chaos_days: f64, settled: impl Fn(usize) -> Orbit) -> (PerOrbitSeries, f64) {
    let end = tau * (33.4f64 / 3.0).ln();
    let n = (days * ORBITS_PER_DAY).round() as usize;
    let orbits = (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) / ORBITS_PER_DAY;
            let o = if t < end {
                spin(33.4 * (-t / tau).exp())
            } else if t < end + chaos_days {
                chaos(i)
            } else {
                settled(i)
            };
            o.stats()
        })
        .collect();
    (PerOrbitSeries { period_s: PERIOD_S, orbits }, end)
}

fn nine_fifths(_: usize) -> Orbit {
    Orbit {
        omega: 1.7977,
        swing: 0.08,
        rho: (1.0, 0.5),
        theta: (90.0, 2.0),
        delta: (90.0, 89.0),
        delta_m: (84.5, 1.0),
    }
}

fn magnetic(_: usize) -> Orbit {
    Orbit {
        omega: 1.998,
        swing: 0.05,
        rho: (2.0, 1.0),
        theta: (90.0, 1.0),
        delta: (90.0, 89.0),
        delta_m: (14.0, 3.0),
    }
}

fn resonance_19_10(i: usize) -> Orbit {
    Orbit {
        omega: 1.921 + 0.005 * (noise(i, 7) - 0.5),
        swing: 0.08,
        rho: (16.0, 3.0),
        theta: (90.0, 6.0),
        delta: (90.0, 89.0),
        delta_m: (85.0, 21.0),
    }
}

/// Libration about the local vertical: delta near 180, omega about 1.
fn gravitational(i: usize) -> Orbit {
    let phase = 2.0 * std::f64::consts::PI * i as f64 / 37.0;
    Orbit {
        omega: 1.0 + 0.1 * phase.sin(),
        swing: 0.2,
        rho: (3.0, 1.0),
        theta: (90.0, 5.0),
        delta: (175.0, 4.0),
        delta_m: (f64::NAN, f64::NAN),
    }
}

/// Quasi-periodic oscillation about 2 by 0.3, K within 25 deg of the normal.
fn tumbling(i: usize) -> Orbit {
    let phase = 2.0 * std::f64::consts::PI * i as f64 / 300.0;
    Orbit {
        omega: 2.0 + 0.3 * phase.sin(),
        swing: 0.25,
        rho: (20.0 + 5.0 * phase.cos(), 3.0),
        theta: (90.0, 15.0),
        delta: (90.0, 89.0),
        delta_m: (40.0, 30.0),
    }
}

const YEAR: f64 = 365.25;

/// How a settled orbit looks, by index.
type Settled = fn(usize) -> Orbit;

#[test]
fn every_regime_is_recognised_from_its_signature_and_dated() {
    let settings = Settings::default();
    let cases: [(&str, Settled, Regime); 5] = [
        ("9:5", nine_fifths, Regime::EddyCurrentRotation),
        ("magnetic", magnetic, Regime::MagneticRotation),
        ("19:10", resonance_19_10, Regime::Resonance19To10),
        ("gravitational", gravitational, Regime::GravitationalStabilization),
        ("tumbling", tumbling, Regime::MagneticTumbling),
    ];
    for (name, settled, expected) in cases {
        // Braking ends at 2410 days, chaos until 4000, then the regime.
        let chaos_days = 4000.0 - 1000.0 * (33.4f64 / 3.0).ln();
        let (s, end) = series(12.0 * YEAR, 1000.0, chaos_days, settled);
        let c = classify_run(&s, 12.0 * YEAR, &settings);
        assert_eq!(c.regime, expected, "{name}: {:?}", c.features);
        // The stage ends at the first orbit at or below 3, and the fit
        // recovers the e-folding time.
        let d = c.deceleration.end_days.unwrap();
        assert!((d - end).abs() <= 1.0 / ORBITS_PER_DAY, "{name}: ended at {d}, expected {end}");
        let tau = c.deceleration.efold_days.unwrap();
        assert!((tau / 1000.0 - 1.0).abs() < 1e-4, "{name}: e-folding {tau}");
        // Windows: decelerating for the 6 braking years, chaos through the
        // 11th year (4000 days), settled in every window after.
        let names: Vec<Regime> = c.windows.clone();
        assert_eq!(names.len(), 12);
        assert!(names[..6].iter().all(|r| *r == Regime::Decelerating), "{name}: {names:?}");
        assert!(names[7..10].iter().all(|r| *r == Regime::Chaos), "{name}: {names:?}");
        assert!(names[11..].iter().all(|r| *r == expected), "{name}: {names:?}");
        // The final regime set in at the end of chaos: to the orbit for the
        // steady regimes, to the window (the first wholly in it) for
        // tumbling, whose omega leaves any band orbit by orbit.
        let set = c.final_regime_days.unwrap();
        let expected_set = if expected == Regime::MagneticTumbling { 11.0 * YEAR } else { 4000.0 };
        assert!((set - expected_set).abs() <= 1.0 / ORBITS_PER_DAY, "{name}: set in at {set}");
    }
}

#[test]
fn chaos_to_the_horizon_is_chaos_with_no_settling_time() {
    let (s, _) = series(10.0 * YEAR, 800.0, 1e9, nine_fifths);
    let c = classify_run(&s, 10.0 * YEAR, &Settings::default());
    assert_eq!(c.regime, Regime::Chaos);
    assert_eq!(c.final_regime_days, None);
    assert!(c.features.omega_std > 0.5 && c.features.rho_cone > 60.0, "{:?}", c.features);
}

#[test]
fn a_run_still_braking_at_the_horizon_is_decelerating_with_no_end() {
    // tau = 3000 days: omega reaches 3 after 19.8 years; the horizon is 15.
    let (s, _) = series(15.0 * YEAR, 3000.0, 0.0, nine_fifths);
    let c = classify_run(&s, 15.0 * YEAR, &Settings::default());
    assert_eq!(c.regime, Regime::Decelerating);
    assert!(c.windows.iter().all(|r| *r == Regime::Decelerating));
    assert_eq!(c.deceleration.end_days, None);
    // The e-folding time is still measured over the stage so far.
    assert!((c.deceleration.efold_days.unwrap() / 3000.0 - 1.0).abs() < 1e-4);
    assert_eq!(c.final_regime_days, None);
}

#[test]
fn a_run_starting_slow_has_no_deceleration_stage() {
    let s =
        PerOrbitSeries { period_s: PERIOD_S, orbits: (0..2000).map(|i| nine_fifths(i).stats()).collect() };
    let d = deceleration(&s, 3.0);
    assert_eq!((d.end_days, d.efold_days), (Some(0.0), None));
    let c = classify_run(&s, 2000.0 / ORBITS_PER_DAY, &Settings { window_days: 30.0, ..Settings::default() });
    assert_eq!(c.regime, Regime::EddyCurrentRotation);
    assert_eq!(c.final_regime_days, Some(0.0));
}

fn features(orbits: impl Fn(usize) -> Orbit, n: usize) -> WindowFeatures {
    let stats: Vec<OrbitStats> = (0..n).map(|i| orbits(i).stats()).collect();
    WindowFeatures::of(&stats)
}

#[test]
fn the_signatures_that_are_not_enough_are_refused() {
    let th = Settings::default().thresholds;
    // Steady at 2 but without a residual moment: nothing follows the field.
    let no_moment = |i| Orbit { delta_m: (f64::NAN, f64::NAN), ..magnetic(i) };
    assert_eq!(classify(&features(no_moment, 5000), &th, false), Regime::Chaos);
    // Oscillating about 2 without a moment is not magnetic tumbling either.
    let no_moment = |i| Orbit { delta_m: (f64::NAN, f64::NAN), ..tumbling(i) };
    assert_eq!(classify(&features(no_moment, 5000), &th, false), Regime::Chaos);
    // omega about 1 without the lock to the vertical is not stabilisation.
    let unlocked = |i| Orbit { delta: (90.0, 80.0), ..gravitational(i) };
    assert_eq!(classify(&features(unlocked, 5000), &th, false), Regime::Chaos);
    // Sliding steadily from 1.98 to 1.83 over the window (a run on its way
    // to 9:5): in the 19:10 band on average, but drifting, so not 19:10.
    let sliding = |i: usize| Orbit { omega: 1.98 - 0.15 * i as f64 / 5000.0, ..resonance_19_10(i) };
    let f = features(sliding, 5000);
    assert!(f.omega_std < th.steady_std && f.omega_drift < -0.07, "{f:?}");
    assert_eq!(classify(&f, &th, false), Regime::Chaos);
    // A tumbling-like oscillation whose K wanders to the far side is chaos.
    let wide = |i| Orbit { rho: (90.0, 80.0), ..tumbling(i) };
    assert_eq!(classify(&features(wide, 5000), &th, false), Regime::Chaos);
    // Decelerating overrides everything.
    assert_eq!(classify(&features(nine_fifths, 5000), &th, true), Regime::Decelerating);
}

#[test]
fn windows_end_every_window_length_and_at_the_horizon() {
    assert_eq!(window_ends(3.0 * YEAR, YEAR), vec![YEAR, 2.0 * YEAR, 3.0 * YEAR]);
    assert_eq!(window_ends(2.5 * YEAR, YEAR), vec![YEAR, 2.0 * YEAR, 2.5 * YEAR]);
    assert_eq!(window_ends(100.0, YEAR), vec![100.0]);
}

#[test]
fn regime_names_round_trip() {
    for r in Regime::ALL {
        assert_eq!(Regime::from_name(r.name()), Some(r));
        assert_eq!(Regime::ALL[r.index()], r);
    }
    let letters: String = Regime::ALL.iter().map(|r| r.letter()).collect();
    assert_eq!(letters, "GMTERCD");
    assert_eq!(Regime::from_name("spinning"), None);
    let names: Vec<&str> = Regime::ALL.iter().map(|r| r.name()).collect();
    assert_eq!(
        names,
        [
            "gravitational_stabilization",
            "magnetic_rotation",
            "magnetic_tumbling",
            "eddy_current_rotation",
            "resonance_19_10",
            "chaos",
            "decelerating"
        ]
    );
}

#[test]
fn each_level_the_figures_draw_lies_in_its_regimes_band() {
    use analysis::regimes::{LEVELS, Thresholds};
    let th = Thresholds::default();
    for (level, regime) in LEVELS {
        let band = th.band(regime).unwrap_or_else(|| panic!("{regime:?} has no band"));
        assert!(band.contains(level), "{regime:?}: level {level} outside [{}, {})", band.low, band.high);
    }
    assert_eq!(th.band(Regime::Chaos), None);
    // The levels are the model's: the 9:5 and 19:10 resonances and twice
    // the orbital rate, to the bands' precision.
    assert_eq!(LEVELS.map(|(l, _)| l), [1.0, 1.8, 1.9, 2.0]);
}
