//! Compact per-orbit statistics of a run: the mean, minimum and maximum of
//! omega/omega_0 and of the angles over each draconic orbit, from every
//! accepted step. Daily samples alias the orbital oscillations of the slow
//! regimes; these statistics do not, and a 40-year run (about 210,000 orbits)
//! needs about 13 MB of them in `f32`.

use crate::lanes::Real;
use crate::observables::{Observables, ObservablesLanes};

/// The most classification windows a run may have: a million, 2700 years
/// of one-day windows. A scenario asking for more is refused where it is
/// read (`analysis.window_years`); a file holding more is damaged.
pub const MAX_WINDOWS: f64 = 1e6;

/// How many classification windows of `length_days` a run of
/// `horizon_days` has (the last one ends at the horizon), as a float: a
/// damaged file's horizon may give more than a count can hold.
pub fn window_count(horizon_days: f64, length_days: f64) -> f64 {
    (horizon_days / length_days - 1e-9).ceil().max(1.0)
}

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
    /// The share of the Sun's disc the Earth hides; its mean is the orbit's
    /// eclipse fraction (umbra 1, penumbra in part). NaN without radiation.
    pub shadow: Summary,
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

const N_FIELDS: usize = 6;

/// Accumulates the statistics of each lane's current orbit from step-end
/// observations, lane by lane (every lane has its own orbit and times).
#[derive(Clone, Debug)]
pub(crate) struct OrbitAccumulator<R> {
    t_start: R,
    last_t: R,
    last: [R; N_FIELDS],
    integral: [R; N_FIELDS],
    min: [R; N_FIELDS],
    max: [R; N_FIELDS],
}

fn fields<R: Real>(o: &ObservablesLanes<R>) -> [R; N_FIELDS] {
    [o.omega_ratio, o.rho_deg, o.theta_deg, o.delta_deg, o.delta_m_deg, o.shadow]
}

impl<R: Real> OrbitAccumulator<R> {
    /// Nothing accumulated yet (every lane is started by [`Self::start_lane`]).
    #[inline(always)]
    pub(crate) fn new() -> Self {
        let z = [R::splat(0.0); N_FIELDS];
        Self { t_start: R::splat(0.0), last_t: R::splat(0.0), last: z, integral: z, min: z, max: z }
    }

    /// Starts lane `i`'s orbit at time `t` (s) with the observation there.
    #[allow(clippy::needless_range_loop)] // one index over six arrays reads best
    #[inline(always)]
    pub(crate) fn start_lane(&mut self, i: usize, t: f64, first: &Observables) {
        let v = [
            first.omega_ratio,
            first.rho_deg,
            first.theta_deg,
            first.delta_deg,
            first.delta_m_deg.unwrap_or(f64::NAN),
            first.shadow.unwrap_or(f64::NAN),
        ];
        self.t_start.set_lane(i, t);
        self.last_t.set_lane(i, t);
        for f in 0..N_FIELDS {
            self.last[f].set_lane(i, v[f]);
            self.integral[f].set_lane(i, 0.0);
            self.min[f].set_lane(i, v[f]);
            self.max[f].set_lane(i, v[f]);
        }
    }

    /// Adds the steps ending at `t` (s) with the observations `obs` in the
    /// lanes whose bit is set in `mask`: the trapezoid since the last one,
    /// and the minimum and maximum.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // one index over six arrays reads best
    pub(crate) fn add(&mut self, mask: u32, t: R, obs: &ObservablesLanes<R>) {
        let v = fields(obs);
        let dt = t - self.last_t;
        for f in 0..N_FIELDS {
            let integral = self.integral[f] + R::splat(0.5) * (self.last[f] + v[f]) * dt;
            self.integral[f] = R::blend(mask, self.integral[f], integral);
            self.min[f] = R::blend(mask & v[f].lt_bits(self.min[f]), self.min[f], v[f]);
            self.max[f] = R::blend(mask & self.max[f].lt_bits(v[f]), self.max[f], v[f]);
            self.last[f] = R::blend(mask, self.last[f], v[f]);
        }
        self.last_t = R::blend(mask, self.last_t, t);
    }

    /// Closes lane `i`'s orbit at its last added time and starts the next
    /// one there; returns the closed orbit's statistics.
    #[inline(always)]
    pub(crate) fn finish_lane(&mut self, i: usize) -> OrbitStats {
        let span = self.last_t.lane(i) - self.t_start.lane(i);
        let summary = |f: usize| Summary {
            mean: if span > 0.0 {
                (self.integral[f].lane(i) / span) as f32
            } else {
                self.last[f].lane(i) as f32
            },
            min: self.min[f].lane(i) as f32,
            max: self.max[f].lane(i) as f32,
        };
        let stats = OrbitStats {
            omega_ratio: summary(0),
            rho_deg: summary(1),
            theta_deg: summary(2),
            delta_deg: summary(3),
            delta_m_deg: summary(4),
            shadow: summary(5),
        };
        let t = self.last_t.lane(i);
        self.t_start.set_lane(i, t);
        for f in 0..N_FIELDS {
            let last = self.last[f].lane(i);
            self.integral[f].set_lane(i, 0.0);
            self.min[f].set_lane(i, last);
            self.max[f].set_lane(i, last);
        }
        stats
    }

    /// Lane `i`'s state as a one-lane accumulator, to go on in another
    /// ([`Self::put_lane`]).
    #[inline(always)]
    pub(crate) fn take_lane(&self, i: usize) -> OrbitAccumulator<f64> {
        let f = |a: &[R; N_FIELDS]| std::array::from_fn(|k| a[k].lane(i));
        OrbitAccumulator {
            t_start: self.t_start.lane(i),
            last_t: self.last_t.lane(i),
            last: f(&self.last),
            integral: f(&self.integral),
            min: f(&self.min),
            max: f(&self.max),
        }
    }

    /// Sets lane `i` to a state taken from another accumulator.
    #[inline(always)]
    pub(crate) fn put_lane(&mut self, i: usize, s: &OrbitAccumulator<f64>) {
        self.t_start.set_lane(i, s.t_start);
        self.last_t.set_lane(i, s.last_t);
        for k in 0..N_FIELDS {
            self.last[k].set_lane(i, s.last[k]);
            self.integral[k].set_lane(i, s.integral[k]);
            self.min[k].set_lane(i, s.min[k]);
            self.max[k].set_lane(i, s.max[k]);
        }
    }

    /// Whether lane `i` added any step since its orbit started.
    #[inline(always)]
    pub(crate) fn lane_is_empty(&self, i: usize) -> bool {
        self.last_t.lane(i) == self.t_start.lane(i)
    }
}
