//! Compact per-orbit statistics of a run: the mean, minimum and maximum of
//! omega/omega_0 and of the angles over each draconic orbit, from every
//! accepted step. Daily samples alias the orbital oscillations of the slow
//! regimes; these statistics do not, and a 40-year run (about 210,000 orbits)
//! needs about 13 MB of them in `f32`.

use crate::observables::Observables;

/// Mean, minimum and maximum of one observable over one orbit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Time-weighted mean (trapezoidal over the accepted steps).
    pub mean: f32,
    /// Smallest value at a step end.
    pub min: f32,
    /// Largest value at a step end.
    pub max: f32,
}

/// The statistics of one orbit. Angles in degrees; `delta_m_deg` is NaN when
/// the residual moment is zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitStats {
    /// omega/omega_0.
    pub omega_ratio: Summary,
    /// rho, deg.
    pub rho_deg: Summary,
    /// theta, deg.
    pub theta_deg: Summary,
    /// delta, deg.
    pub delta_deg: Summary,
    /// delta_m, deg.
    pub delta_m_deg: Summary,
}

/// The per-orbit statistics of a run: orbit `i` covers
/// `[i period, (i + 1) period)`; the last one may be cut by the horizon.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PerOrbitSeries {
    /// Length of one orbit (draconic period), s.
    pub period_s: f64,
    /// One entry per orbit, in time order.
    pub orbits: Vec<OrbitStats>,
}

impl PerOrbitSeries {
    /// Middle of orbit `i`, days.
    pub fn mid_time_days(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.period_s / crate::constants::SECONDS_PER_DAY
    }
}

const N_FIELDS: usize = 5;

fn fields(o: &Observables) -> [f64; N_FIELDS] {
    [o.omega_ratio, o.rho_deg, o.theta_deg, o.delta_deg, o.delta_m_deg.unwrap_or(f64::NAN)]
}

/// Accumulates the statistics of the current orbit from step-end values.
#[derive(Clone, Debug)]
pub(crate) struct OrbitAccumulator {
    t_start: f64,
    last_t: f64,
    last: [f64; N_FIELDS],
    integral: [f64; N_FIELDS],
    min: [f64; N_FIELDS],
    max: [f64; N_FIELDS],
}

impl OrbitAccumulator {
    /// Starts an orbit at time `t` (s) with the observables there.
    pub(crate) fn new(t: f64, first: &Observables) -> Self {
        let v = fields(first);
        Self { t_start: t, last_t: t, last: v, integral: [0.0; N_FIELDS], min: v, max: v }
    }

    /// Adds the step ending at `t` (s).
    #[allow(clippy::needless_range_loop)] // one index over five arrays reads best
    pub(crate) fn add(&mut self, t: f64, obs: &Observables) {
        let v = fields(obs);
        let dt = t - self.last_t;
        for i in 0..N_FIELDS {
            self.integral[i] += 0.5 * (self.last[i] + v[i]) * dt;
            self.min[i] = self.min[i].min(v[i]);
            self.max[i] = self.max[i].max(v[i]);
        }
        self.last = v;
        self.last_t = t;
    }

    /// Closes the orbit at the last added time; the returned accumulator
    /// starts the next orbit there.
    pub(crate) fn finish(&self) -> (OrbitStats, Self) {
        let span = self.last_t - self.t_start;
        let summary = |i: usize| Summary {
            mean: if span > 0.0 { (self.integral[i] / span) as f32 } else { self.last[i] as f32 },
            min: self.min[i] as f32,
            max: self.max[i] as f32,
        };
        let stats = OrbitStats {
            omega_ratio: summary(0),
            rho_deg: summary(1),
            theta_deg: summary(2),
            delta_deg: summary(3),
            delta_m_deg: summary(4),
        };
        let next = Self {
            t_start: self.last_t,
            last_t: self.last_t,
            last: self.last,
            integral: [0.0; N_FIELDS],
            min: self.last,
            max: self.last,
        };
        (stats, next)
    }

    /// Whether any step was added since the orbit started.
    pub(crate) fn is_empty(&self) -> bool {
        self.last_t == self.t_start
    }
}
