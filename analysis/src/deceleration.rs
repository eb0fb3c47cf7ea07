//! The deceleration stage: when the eddy currents' exponential braking of
//! the initial fast spin ends, and its e-folding time.
//!
//! **Definition.** The stage ends at the middle of the first orbit whose
//! mean omega/omega_0 is at or below `end_omega` (default 3). Why 3: in the
//! engine's trajectories of the paper scenarios the per-orbit means fall
//! smoothly (month-to-month scatter about 1.5% of omega, all of it the
//! trend) down to omega/omega_0 = 3.0-3.4, where the first irregular jumps
//! appear; below 3 lie only the slow motions and final regimes (the highest,
//! magnetic tumbling, oscillates about 2 by about 0.5). A level is robust
//! where a "departure from the fit" is not: the braking rate itself drifts
//! by 20-30% over the stage as K's direction changes the field across the
//! spin axis, so a single exponential never fits the whole stage to the
//! precision a departure test would need. The first crossing is used, so a
//! later excursion above the level in the chaotic stage does not move it.
//!
//! **e-folding time.** The least-squares slope of ln(omega) against time
//! over the orbits of the stage, tau = -1/slope (days). It averages the
//! drifting rate over the stage; null with fewer than
//! [`MIN_FIT_ORBITS`] orbits in the stage or a non-negative slope.
//!
//! A run that starts at or below `end_omega` has no deceleration stage: it
//! ends at 0 with no e-folding time. A run that never reaches `end_omega`
//! within the horizon is still decelerating: its end is null (its regime is
//! `decelerating`), while its e-folding time is fitted over the whole run,
//! since the braking rate is known even where the stage has not ended (the
//! time tables' `efold` columns count such runs).

use engine::stats::PerOrbitSeries;

/// Default level of omega/omega_0 that ends the stage.
pub const DEFAULT_END_OMEGA: f64 = 3.0;

/// Fewest orbits in the stage for an e-folding fit.
pub const MIN_FIT_ORBITS: usize = 10;

/// The deceleration stage of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deceleration {
    /// When it ended, days; `None` if it had not by the horizon.
    pub end_days: Option<f64>,
    /// The fitted e-folding time of omega over the stage, days.
    pub efold_days: Option<f64>,
}

/// The deceleration stage of `series` with the level `end_omega`.
pub fn deceleration(series: &PerOrbitSeries, end_omega: f64) -> Deceleration {
    let orbits = &series.orbits;
    let end = orbits.iter().position(|o| (o.omega_ratio.mean as f64) <= end_omega);
    let stage = &orbits[..end.unwrap_or(orbits.len())];
    Deceleration {
        end_days: end.map(|i| if i == 0 { 0.0 } else { series.mid_time_days(i) }),
        efold_days: efold(series, stage.len()),
    }
}

/// tau = -1/slope of ln(omega) over the first `n` orbits.
fn efold(series: &PerOrbitSeries, n: usize) -> Option<f64> {
    if n < MIN_FIT_ORBITS {
        return None;
    }
    let points = || {
        (0..n).filter_map(|i| {
            let w = series.orbits[i].omega_ratio.mean as f64;
            (w > 0.0).then(|| (series.mid_time_days(i), w.ln()))
        })
    };
    let count = points().count() as f64;
    let (mt, my) = points().fold((0.0, 0.0), |(a, b), (t, y)| (a + t / count, b + y / count));
    let (sty, stt) =
        points().fold((0.0, 0.0), |(a, b), (t, y)| (a + (t - mt) * (y - my), b + (t - mt).powi(2)));
    let slope = sty / stt;
    (slope < 0.0).then(|| -1.0 / slope)
}
