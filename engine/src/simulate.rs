//! The run loop: integrates one satellite from its initial state to the
//! horizon, stepping exactly onto every sample time and orbit boundary (so
//! the error control is never dropped and no dense output is needed),
//! recording the samples and per-orbit statistics, and ending with an
//! [`Outcome`] that says why it stopped.

use serde::{Deserialize, Serialize};

use crate::constants::SECONDS_PER_DAY;
use crate::dynamics::{Params, StateVector};
use crate::integrator::{Dop853, Dop853Options, StepError, StepStats};
use crate::observables::{Observables, observe};
use crate::stats::{OrbitAccumulator, PerOrbitSeries};

/// The per-orbit statistics use every accepted step, but no two observations
/// closer than 1/128 of an orbit: in the slow phase (tens of steps per orbit)
/// that is every step; in the fast phase it skips most of them, whose angles
/// only follow the spin.
pub const OBSERVATIONS_PER_ORBIT: f64 = 128.0;

/// How to run one simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// Simulated span, days. Default: 40 years (14610 days).
    pub horizon_days: f64,
    /// Interval of the recorded samples, days; `None` records none.
    /// Default: 1 day.
    pub sample_interval_days: Option<f64>,
    /// Integrator tolerances and controller. Default: [`default_integrator`].
    pub integrator: Dop853Options,
    /// Give up after this many accepted steps. Default: 10^9.
    pub max_steps: u64,
}

/// The default tolerances: rtol 1e-8, atol 1e-11 (in the state's units,
/// rad/s and quaternion components), chosen by the convergence study of
/// `benches/convergence.rs` (README): in the regular fast phase a 30-day run
/// agrees with one at 1/100 of the tolerances to 2e-5 in omega/omega_0 and
/// 5e-5 deg in rho, with 25% fewer steps than at 1e-9; in the chaotic slow
/// phase single trajectories part within weeks at every tolerance, and only
/// campaign statistics can converge (MODEL.md).
pub fn default_integrator() -> Dop853Options {
    Dop853Options { rtol: 1e-8, atol: 1e-11, ..Dop853Options::default() }
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            horizon_days: 40.0 * crate::constants::DAYS_PER_YEAR,
            sample_interval_days: Some(1.0),
            integrator: default_integrator(),
            max_steps: 1_000_000_000,
        }
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Outcome {
    /// The horizon was reached.
    Completed,
    /// The state became NaN or infinite after `t_days`.
    NonFinite {
        /// Last good time, days.
        t_days: f64,
    },
    /// The step size collapsed at `t_days`.
    StepSizeCollapse {
        /// Time of the collapse, days.
        t_days: f64,
    },
    /// `max_steps` accepted steps were taken before the horizon.
    StepLimit {
        /// Time reached, days.
        t_days: f64,
    },
}

impl Outcome {
    /// Whether the run reached its horizon.
    pub fn is_completed(&self) -> bool {
        matches!(self, Outcome::Completed)
    }

    /// A one-line reason for a run that did not complete.
    pub fn reason(&self) -> Option<String> {
        match self {
            Outcome::Completed => None,
            Outcome::NonFinite { t_days } => Some(format!("state became non-finite at t = {t_days:.6} days")),
            Outcome::StepSizeCollapse { t_days } => {
                Some(format!("step size collapsed at t = {t_days:.6} days"))
            }
            Outcome::StepLimit { t_days } => Some(format!("step limit reached at t = {t_days:.6} days")),
        }
    }
}

/// What one run produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Why it stopped.
    pub outcome: Outcome,
    /// Instantaneous observables at t = 0, dt, 2 dt, ... (empty if not asked).
    pub samples: Vec<Observables>,
    /// Per-orbit statistics over the whole run.
    pub per_orbit: PerOrbitSeries,
    /// Integrator work.
    pub stats: StepStats,
    /// The state at the end, and its time (s).
    pub final_state: StateVector,
    /// Time reached, s.
    pub final_t_s: f64,
}

/// Integrates one run. Pure: the same inputs give the same bits.
pub fn simulate(params: &Params, y0: &StateVector, config: &RunConfig) -> RunResult {
    simulate_observed(params, y0, config, |_, _| {})
}

/// Like [`simulate`], calling `on_step(t_s, &y)` after every accepted step
/// (and once at the start), for studies and tests.
pub fn simulate_observed(
    params: &Params,
    y0: &StateVector,
    config: &RunConfig,
    mut on_step: impl FnMut(f64, &StateVector),
) -> RunResult {
    let horizon = config.horizon_days * SECONDS_PER_DAY;
    let sample_dt = config.sample_interval_days.map(|d| d * SECONDS_PER_DAY);
    let period = params.orbit.draconic_period();

    let mut t = 0.0;
    let mut y = *y0;
    let mut stepper = Dop853::<7>::new(config.integrator.clone());
    stepper.start(params, t, &y);
    on_step(t, &y);

    let first = observe(params, t, &y);
    let mut samples = Vec::new();
    let mut next_sample = 0u64;
    if sample_dt.is_some() {
        samples.push(first);
        next_sample = 1;
    }
    // Reserve for the whole run, within reason (a huge horizon just grows).
    let capacity = ((horizon / period).ceil() as usize).saturating_add(1).min(1 << 22);
    let mut per_orbit = PerOrbitSeries { period_s: period, orbits: Vec::with_capacity(capacity) };
    let mut orbit = OrbitAccumulator::new(t, &first);
    let mut next_orbit = 1u64;
    let min_spacing = period / OBSERVATIONS_PER_ORBIT;
    let mut last_observed = t;

    let outcome = loop {
        if t >= horizon {
            break Outcome::Completed;
        }
        if stepper.stats().steps >= config.max_steps {
            break Outcome::StepLimit { t_days: t / SECONDS_PER_DAY };
        }
        let t_sample = sample_dt.map_or(f64::INFINITY, |dt| next_sample as f64 * dt);
        let t_orbit = next_orbit as f64 * period;
        let t_stop = horizon.min(t_sample).min(t_orbit);
        if let Err(e) = stepper.step(params, &mut t, &mut y, t_stop) {
            break match e {
                StepError::NonFinite { t } => Outcome::NonFinite { t_days: t / SECONDS_PER_DAY },
                StepError::StepSizeCollapse { t, .. } => {
                    Outcome::StepSizeCollapse { t_days: t / SECONDS_PER_DAY }
                }
            };
        }
        on_step(t, &y);
        let at_sample = t == t_sample;
        let at_orbit_end = t == t_orbit;
        // In the fast phase there are hundreds of steps per orbit; the
        // statistics need no more than OBSERVATIONS_PER_ORBIT of them.
        if !(at_sample || at_orbit_end || t - last_observed >= min_spacing) {
            continue;
        }
        last_observed = t;
        let obs = observe(params, t, &y);
        orbit.add(t, &obs);
        if at_sample {
            samples.push(obs);
            next_sample += 1;
        }
        if at_orbit_end {
            let (stats, next) = orbit.finish();
            per_orbit.orbits.push(stats);
            orbit = next;
            next_orbit += 1;
        }
    };
    if !orbit.is_empty() {
        per_orbit.orbits.push(orbit.finish().0);
    }
    RunResult { outcome, samples, per_orbit, stats: stepper.stats(), final_state: y, final_t_s: t }
}
