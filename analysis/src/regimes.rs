//! Final regimes: the classification of a run's motion over a window of its
//! per-orbit statistics, by the signatures of docs/model.md.
//!
//! A window (one year by default) is summarised by [`WindowFeatures`]: the
//! mean and the spread of the per-orbit mean omega/omega_0, the swing of
//! omega inside the orbits, and the ranges of rho, theta, delta and
//! delta_m. [`classify`] then decides, in this order:
//!
//! 1. `decelerating` when the deceleration stage has not ended by the end of
//!    the window (see [`crate::deceleration`]);
//! 2. `gravitational_stabilization` when omega/omega_0 is about 1 and the
//!    smallest axis stays near the local vertical all window (a libration
//!    about the vertical may swing omega: the lock is the signature);
//! 3. a steady rotation when the per-orbit means hardly move
//!    (`omega_std <= steady_std`) and their level lies in one of the bands:
//!    about 1.8 (`eddy_current_rotation`, the 9:5 resonance), about 1.9
//!    (`resonance_19_10`), about 2 (`magnetic_rotation`, which needs a
//!    residual moment to follow the field), and they do not drift;
//! 4. `magnetic_tumbling` when there is a residual moment, omega oscillates
//!    about 2 and K stays in a bounded cone about the orbit normal (rho
//!    never reaches the far side): quasi-periodic, not wandering;
//! 5. `chaos` otherwise.
//!
//! The thresholds are [`Thresholds`]; their defaults and the reasons for
//! them (what the engine's trajectories of each regime look like) are on
//! its fields.

use engine::stats::{OrbitStats, PerOrbitSeries};

/// The regimes, with the names in README.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Regime {
    /// Steady at omega/omega_0 near 1, smallest axis along the vertical.
    GravitationalStabilization,
    /// Steady near 2, about the orbit normal, following the field.
    MagneticRotation,
    /// Mean near 2, quasi-periodic oscillation.
    MagneticTumbling,
    /// Steady near 9/5.
    EddyCurrentRotation,
    /// Steady near 19/10.
    Resonance19To10,
    /// Irregular until the horizon.
    Chaos,
    /// Still in the deceleration stage.
    Decelerating,
}

impl Regime {
    /// Every regime, in the order tables list them.
    pub const ALL: [Regime; 7] = [
        Regime::GravitationalStabilization,
        Regime::MagneticRotation,
        Regime::MagneticTumbling,
        Regime::EddyCurrentRotation,
        Regime::Resonance19To10,
        Regime::Chaos,
        Regime::Decelerating,
    ];

    /// The name in the output files.
    pub fn name(self) -> &'static str {
        match self {
            Regime::GravitationalStabilization => "gravitational_stabilization",
            Regime::MagneticRotation => "magnetic_rotation",
            Regime::MagneticTumbling => "magnetic_tumbling",
            Regime::EddyCurrentRotation => "eddy_current_rotation",
            Regime::Resonance19To10 => "resonance_19_10",
            Regime::Chaos => "chaos",
            Regime::Decelerating => "decelerating",
        }
    }

    /// The regime of a name.
    pub fn from_name(name: &str) -> Option<Regime> {
        Regime::ALL.into_iter().find(|r| r.name() == name)
    }

    /// A short label for terminal tables.
    pub fn short(self) -> &'static str {
        match self {
            Regime::GravitationalStabilization => "grav",
            Regime::MagneticRotation => "mag-rot",
            Regime::MagneticTumbling => "mag-tumb",
            Regime::EddyCurrentRotation => "9:5",
            Regime::Resonance19To10 => "19:10",
            Regime::Chaos => "chaos",
            Regime::Decelerating => "decel",
        }
    }

    /// Its position in [`Regime::ALL`] (for per-regime count arrays).
    pub fn index(self) -> usize {
        self as usize
    }

    /// One letter for compact tables: G M T E R C D.
    pub fn letter(self) -> char {
        ['G', 'M', 'T', 'E', 'R', 'C', 'D'][self.index()]
    }

    /// Whether it is a final, settled motion (not chaos, not decelerating).
    pub fn is_settled(self) -> bool {
        !matches!(self, Regime::Chaos | Regime::Decelerating)
    }
}

impl std::fmt::Display for Regime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The summary of a window of per-orbit statistics that the decision uses.
/// Angles in degrees; the delta_m fields are NaN without a residual moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowFeatures {
    /// Orbits in the window.
    pub orbits: usize,
    /// Mean of the per-orbit means of omega/omega_0.
    pub omega_mean: f64,
    /// Standard deviation of the per-orbit means of omega/omega_0.
    pub omega_std: f64,
    /// Smallest and largest per-orbit mean of omega/omega_0.
    pub omega_low: f64,
    /// See `omega_low`.
    pub omega_high: f64,
    /// Drift of the per-orbit means: the mean over the window's second half
    /// minus that over its first half.
    pub omega_drift: f64,
    /// Mean swing of omega/omega_0 inside an orbit (max - min).
    pub omega_swing: f64,
    /// Mean of rho.
    pub rho_mean: f64,
    /// Largest angle between K and the orbit normal's line (rho folded
    /// onto 0..90) over the window.
    pub rho_cone: f64,
    /// Range of theta reached (max - min).
    pub theta_range: f64,
    /// Largest angle between the smallest axis and the local vertical line
    /// (delta folded onto 0..90) over the window.
    pub vertical_max: f64,
    /// Mean of delta_m.
    pub delta_m_mean: f64,
    /// Range of delta_m reached (max - min).
    pub delta_m_range: f64,
}

impl WindowFeatures {
    /// The features of `orbits` (NaN-filled for an empty slice).
    pub fn of(orbits: &[OrbitStats]) -> WindowFeatures {
        let n = orbits.len();
        let mean = |f: fn(&OrbitStats) -> f32| orbits.iter().map(|o| f(o) as f64).sum::<f64>() / n as f64;
        let low =
            |f: fn(&OrbitStats) -> f32| orbits.iter().map(|o| f(o) as f64).fold(f64::INFINITY, f64::min);
        let high =
            |f: fn(&OrbitStats) -> f32| orbits.iter().map(|o| f(o) as f64).fold(f64::NEG_INFINITY, f64::max);
        let omega_mean = mean(|o| o.omega_ratio.mean);
        let omega_var =
            orbits.iter().map(|o| (o.omega_ratio.mean as f64 - omega_mean).powi(2)).sum::<f64>() / n as f64;
        // delta near 0 or 180 both mean "along the vertical line": fold.
        let vertical_max = orbits
            .iter()
            .map(|o| (o.delta_deg.max as f64).min(180.0 - o.delta_deg.min as f64))
            .fold(f64::NEG_INFINITY, f64::max);
        let empty = n == 0;
        let nan_if_empty = |x: f64| if empty { f64::NAN } else { x };
        WindowFeatures {
            orbits: n,
            omega_mean,
            omega_std: omega_var.sqrt(),
            omega_low: nan_if_empty(low(|o| o.omega_ratio.mean)),
            omega_high: nan_if_empty(high(|o| o.omega_ratio.mean)),
            omega_drift: {
                let half = |o: &[OrbitStats]| {
                    o.iter().map(|o| o.omega_ratio.mean as f64).sum::<f64>() / o.len() as f64
                };
                if n < 2 { f64::NAN } else { half(&orbits[n / 2..]) - half(&orbits[..n / 2]) }
            },
            omega_swing: mean(|o| o.omega_ratio.max - o.omega_ratio.min),
            rho_mean: mean(|o| o.rho_deg.mean),
            rho_cone: nan_if_empty(
                orbits
                    .iter()
                    .map(|o| (o.rho_deg.max as f64).min(180.0 - o.rho_deg.min as f64))
                    .fold(f64::NEG_INFINITY, f64::max),
            ),
            theta_range: nan_if_empty(high(|o| o.theta_deg.max) - low(|o| o.theta_deg.min)),
            vertical_max: nan_if_empty(vertical_max),
            delta_m_mean: mean(|o| o.delta_m_deg.mean),
            delta_m_range: nan_if_empty(high(|o| o.delta_m_deg.max) - low(|o| o.delta_m_deg.min)),
        }
    }
}

/// A band of omega/omega_0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Lower edge (inclusive).
    pub low: f64,
    /// Upper edge (exclusive).
    pub high: f64,
}

impl Band {
    /// Whether `x` lies in the band.
    pub fn contains(self, x: f64) -> bool {
        x >= self.low && x < self.high
    }
}

/// The decision's thresholds. The defaults come from the engine's own
/// trajectories of the paper scenarios (the per-window features of all 440
/// forty-year runs were printed and looked at; the field docs say what
/// each regime showed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// Largest standard deviation of the per-orbit mean omega/omega_0 over
    /// a window for a steady rotation (9:5, 19:10, magnetic). Default 0.05:
    /// settled runs stay below 0.01 (9:5 0.005-0.008, 19:10 0.006,
    /// magnetic rotation 0.000-0.01; up to 0.02 while still settling),
    /// tumbling has 0.08-0.2 and chaotic years 0.4-0.7.
    pub steady_std: f64,
    /// Largest drift (second half's mean minus the first's) of a steady
    /// rotation. Default 0.02: a settled rotation drifts by less than 0.001
    /// a year, while a run sliding from 2.1 down to 9:5 passes through the
    /// 19:10 and magnetic bands with drifts of 0.03-0.08 a year and would
    /// otherwise be called those.
    pub steady_drift: f64,
    /// Gravitational stabilisation: omega/omega_0 in [0.85, 1.15).
    pub gravitational: Band,
    /// Gravitational stabilisation: the smallest axis stays within this
    /// angle of the vertical line all window, deg. Default 45: stabilised
    /// runs stay within 1-16 deg, and one librating widely within 33 deg
    /// for thirty years; chaotic years reach 175-180.
    pub vertical_max_deg: f64,
    /// Gravitational stabilisation: largest standard deviation of the
    /// per-orbit means. Default 0.25: a wide libration about the vertical
    /// swings omega by itself (0.11 in the 33 deg case), so the lock to the
    /// vertical, not a steady omega, is the signature.
    pub gravitational_std: f64,
    /// 9:5: [1.75, 1.85). The resonance sits at 1.7977 (docs/model.md); runs
    /// with K a few degrees off the normal settle at 1.764.
    pub eddy_9_5: Band,
    /// 19:10: [1.85, 1.95). Observed at 1.921, displaced from 1.8976 by
    /// the tilt of K (rho stays at 15-20 deg).
    pub resonance_19_10: Band,
    /// Magnetic rotation: [1.95, 2.1). It sits at 2 u' = 1.9975.
    pub magnetic: Band,
    /// Magnetic tumbling: the window mean in [1.8, 2.3), omega oscillating
    /// (the standard deviation above `steady_std`, and the drift at most
    /// half of it, where a steady slide has 1.7 times it). Observed at 2.01-2.05
    /// with standard deviations 0.08-0.2. The slow approach to 9:5 from
    /// below (1.70-1.75, K's cone shrinking) stays out of it.
    pub tumbling: Band,
    /// Magnetic tumbling: K stays within this angle of the orbit normal's
    /// line, deg. Default 60: tumbling keeps 20-30 deg, chaotic years reach
    /// 130-175. Tumbling also needs a residual moment (it is the moment's
    /// torque that drives it).
    pub tumbling_rho_max_deg: f64,
}

/// The steady levels of omega/omega_0 of the locked regimes (docs/model.md):
/// the gravity-gradient lock at 1, 9:5 at 1.8, 19:10 at 1.9 and the
/// magnetic rotation at 2 (in orbital rates). The figures draw them; each
/// lies in its regime's band of [`Thresholds`] (tested), the one place
/// both are defined.
pub const LEVELS: [(f64, Regime); 4] = [
    (1.0, Regime::GravitationalStabilization),
    (1.8, Regime::EddyCurrentRotation),
    (1.9, Regime::Resonance19To10),
    (2.0, Regime::MagneticRotation),
];

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            steady_std: 0.05,
            steady_drift: 0.02,
            gravitational: Band { low: 0.85, high: 1.15 },
            vertical_max_deg: 45.0,
            gravitational_std: 0.25,
            eddy_9_5: Band { low: 1.75, high: 1.85 },
            resonance_19_10: Band { low: 1.85, high: 1.95 },
            magnetic: Band { low: 1.95, high: 2.1 },
            tumbling: Band { low: 1.8, high: 2.3 },
            tumbling_rho_max_deg: 60.0,
        }
    }
}

/// The regime of a window with features `f`; `decelerating` when the
/// deceleration stage had not ended by the window's end.
pub fn classify(f: &WindowFeatures, th: &Thresholds, decelerating: bool) -> Regime {
    if decelerating {
        return Regime::Decelerating;
    }
    if f.orbits == 0 || !f.omega_mean.is_finite() {
        return Regime::Chaos;
    }
    let w = f.omega_mean;
    if th.gravitational.contains(w)
        && f.vertical_max <= th.vertical_max_deg
        && f.omega_std <= th.gravitational_std
    {
        return Regime::GravitationalStabilization;
    }
    let has_moment = f.delta_m_mean.is_finite();
    if f.omega_std <= th.steady_std && f.omega_drift.abs() <= th.steady_drift {
        if th.eddy_9_5.contains(w) {
            return Regime::EddyCurrentRotation;
        }
        if th.resonance_19_10.contains(w) {
            return Regime::Resonance19To10;
        }
        if has_moment && th.magnetic.contains(w) {
            return Regime::MagneticRotation;
        }
    }
    // Tumbling oscillates: omega moves, but about a level, not sliding (a
    // linear slide has |drift| = sqrt(3) std; many oscillations, about 0).
    let oscillating = f.omega_std > th.steady_std && f.omega_drift.abs() <= 0.5 * f.omega_std;
    if has_moment && oscillating && th.tumbling.contains(w) && f.rho_cone <= th.tumbling_rho_max_deg {
        return Regime::MagneticTumbling;
    }
    Regime::Chaos
}

pub use engine::stats::{MAX_WINDOWS, window_count};

/// Windows of a run: window k covers `[end_k - length, end_k)` with
/// `end_k = min((k + 1) length, horizon)`, so the last one ends at the
/// horizon (and overlaps its predecessor when the horizon is not a whole
/// number of windows).
pub fn window_ends(horizon_days: f64, length_days: f64) -> Vec<f64> {
    let n = window_count(horizon_days, length_days) as usize;
    (1..=n).map(|k| (k as f64 * length_days).min(horizon_days)).collect()
}

/// The orbits of `series` whose middle lies in `[start, end)` days.
pub fn orbits_in(series: &PerOrbitSeries, start: f64, end: f64) -> &[OrbitStats] {
    let period_days = series.period_s / engine::constants::SECONDS_PER_DAY;
    if period_days <= 0.0 || series.orbits.is_empty() {
        return &[];
    }
    let first = ((start / period_days - 0.5).ceil().max(0.0) as usize).min(series.orbits.len());
    let last = ((end / period_days - 0.5).ceil().max(0.0) as usize).min(series.orbits.len());
    &series.orbits[first..last.max(first)]
}

/// What a run's classification depends on besides its statistics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Length of a classification window, days (default one year: long
    /// enough to hold about 5,000 orbits and several of the slow
    /// oscillations of tumbling and chaos, short enough to date a
    /// transition to the year).
    pub window_days: f64,
    /// omega/omega_0 at which the deceleration stage ends.
    pub end_omega: f64,
    /// The decision's thresholds.
    pub thresholds: Thresholds,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            window_days: engine::constants::DAYS_PER_YEAR,
            end_omega: crate::deceleration::DEFAULT_END_OMEGA,
            thresholds: Thresholds::default(),
        }
    }
}

/// A run's classification.
#[derive(Clone, Debug, PartialEq)]
pub struct RunClassification {
    /// The regime of the last window (ending at the horizon).
    pub regime: Regime,
    /// The features of the last window.
    pub features: WindowFeatures,
    /// The regime of every window, in time order (see [`window_ends`]).
    pub windows: Vec<Regime>,
    /// The deceleration stage.
    pub deceleration: crate::deceleration::Deceleration,
    /// When the final regime set in, days: the start of the last unbroken
    /// stretch of windows in one settled regime, refined to the orbit for
    /// the steady regimes (the end of the last orbit, in that stretch's
    /// first window or the window before, whose mean omega lay outside the
    /// regime's band); for magnetic tumbling, whose omega leaves any band
    /// orbit by orbit, the start of the stretch's first window. Never
    /// before the end of the deceleration. `None` for chaos and
    /// decelerating.
    pub final_regime_days: Option<f64>,
}

impl Thresholds {
    /// The band of omega/omega_0 a settled regime lives in.
    pub fn band(&self, regime: Regime) -> Option<Band> {
        match regime {
            Regime::GravitationalStabilization => Some(self.gravitational),
            Regime::MagneticRotation => Some(self.magnetic),
            Regime::MagneticTumbling => Some(self.tumbling),
            Regime::EddyCurrentRotation => Some(self.eddy_9_5),
            Regime::Resonance19To10 => Some(self.resonance_19_10),
            Regime::Chaos | Regime::Decelerating => None,
        }
    }
}

/// Classifies every window of a run that reached `horizon_days`.
pub fn classify_run(series: &PerOrbitSeries, horizon_days: f64, settings: &Settings) -> RunClassification {
    let deceleration = crate::deceleration::deceleration(series, settings.end_omega);
    let ends = window_ends(horizon_days, settings.window_days);
    let mut windows = Vec::with_capacity(ends.len());
    let mut last_features = WindowFeatures::of(&[]);
    for &end in &ends {
        let start = (end - settings.window_days).max(0.0);
        let regime = match deceleration.end_days {
            Some(t) if t < end => {
                let f = WindowFeatures::of(orbits_in(series, start.max(t), end));
                last_features = f;
                classify(&f, &settings.thresholds, false)
            }
            _ => {
                last_features = WindowFeatures::of(orbits_in(series, start, end));
                Regime::Decelerating
            }
        };
        windows.push(regime);
    }
    let regime = *windows.last().unwrap_or(&Regime::Decelerating);
    let final_regime_days = regime.is_settled().then(|| {
        let k0 = windows.iter().rposition(|r| *r != regime).map_or(0, |k| k + 1);
        let stretch_start = if k0 == 0 { 0.0 } else { ends[k0] - settings.window_days };
        let decel_end = deceleration.end_days.unwrap_or(0.0);
        if regime == Regime::MagneticTumbling {
            // Its omega swings out of any band orbit by orbit: date it to
            // the first window wholly in it.
            return stretch_start.max(decel_end);
        }
        // The steady regimes: the end of the last orbit outside the band,
        // searched from the window before the stretch.
        let from = if k0 == 0 { 0.0 } else { ends[k0 - 1] - settings.window_days };
        let from = from.max(0.0).max(decel_end);
        let band = settings.thresholds.band(regime).expect("settled regimes have bands");
        let period_days = series.period_s / engine::constants::SECONDS_PER_DAY;
        let first = orbits_in(series, 0.0, from).len();
        let span = orbits_in(series, from, ends[k0]);
        span.iter()
            .rposition(|o| !band.contains(o.omega_ratio.mean as f64))
            .map_or(from, |i| (first + i + 1) as f64 * period_days)
    });
    RunClassification { regime, features: last_features, windows, deceleration, final_regime_days }
}
