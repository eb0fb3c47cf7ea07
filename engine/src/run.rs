//! The run loop: integrates one satellite from its initial state to the
//! horizon, stepping exactly onto every sample time and orbit boundary (so
//! the error control is never dropped and no dense output is needed),
//! recording the samples and per-orbit statistics, and ending with an
//! [`Outcome`] that says why it stopped.

use serde::{Deserialize, Serialize};

use crate::constants::SECONDS_PER_DAY;
use crate::dynamics::{Params, STATE_DIM, StateVector};
use crate::integrator::{
    Attempt, Controller, Dop853Options, OdeSystem, StepError, StepStats, Trial, Verdict, attempt,
    reached_from,
};
use crate::kernel::ModelLanes;
use crate::lanes::Real;
use crate::observables::{Observables, ObservablesLanes, observe_lanes};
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
    /// Integrator tolerances and controller. Default: [`Dop853Options::default`], despin's one default tolerance.
    pub integrator: Dop853Options,
    /// Give up after this many accepted steps. Default: 10^9.
    pub max_steps: u64,
    /// Whether [`RunResult::samples`] keeps the samples. The run steps
    /// onto the sample times either way (so it is the same steps, and the
    /// same bits, with or without them); a campaign keeps them only for
    /// the runs whose trajectory it writes. Default: true.
    #[serde(default = "keep_samples_default")]
    pub keep_samples: bool,
    /// Spin averaging: a fast spin about a stable principal axis is
    /// integrated spin-averaged ([`crate::averaged`]) until omega / omega_0
    /// falls below the threshold, then by the full model. Default: none
    /// (the full model throughout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub averaging: Option<crate::averaged::Averaging>,
}

fn keep_samples_default() -> bool {
    true
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            horizon_days: 40.0 * crate::constants::DAYS_PER_YEAR,
            sample_interval_days: Some(1.0),
            integrator: Dop853Options::default(),
            max_steps: 1_000_000_000,
            keep_samples: true,
            averaging: None,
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
    /// Cancelled in its spin-averaged part at `t_days`: no result. Such a
    /// run is handed back (parked) at once, never to a batch's `done`;
    /// this outcome is what it ends with should it be resumed all the
    /// same.
    Interrupted {
        /// Time reached, days.
        t_days: f64,
    },
}

impl Outcome {
    /// How a run ends when the integrator cannot go on.
    fn of_step_error(e: StepError) -> Self {
        match e {
            StepError::NonFinite { t } => Outcome::NonFinite { t_days: t / SECONDS_PER_DAY },
            StepError::StepSizeCollapse { t, .. } => {
                Outcome::StepSizeCollapse { t_days: t / SECONDS_PER_DAY }
            }
        }
    }

    /// Whether the run reached its horizon.
    pub fn is_completed(&self) -> bool {
        matches!(self, Outcome::Completed)
    }

    /// The outcome a [`Outcome::reason`] text says (None for another text).
    pub fn from_reason(text: &str) -> Option<Outcome> {
        let time = |prefix: &str| -> Option<f64> {
            text.strip_prefix(prefix)?.strip_suffix(" days")?.parse::<f64>().ok().filter(|t| t.is_finite())
        };
        if let Some(t_days) = time("state became non-finite at t = ") {
            return Some(Outcome::NonFinite { t_days });
        }
        if let Some(t_days) = time("step size collapsed at t = ") {
            return Some(Outcome::StepSizeCollapse { t_days });
        }
        if let Some(t_days) = time("interrupted in its spin-averaged part at t = ") {
            return Some(Outcome::Interrupted { t_days });
        }
        time("step limit reached at t = ").map(|t_days| Outcome::StepLimit { t_days })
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
            Outcome::Interrupted { t_days } => {
                Some(format!("interrupted in its spin-averaged part at t = {t_days:.6} days"))
            }
        }
    }
}

/// What one run produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Why it stopped.
    pub outcome: Outcome,
    /// Instantaneous observables at t = 0, dt, 2 dt, ... (empty if not
    /// asked, or not kept: [`RunConfig::keep_samples`]).
    pub samples: Vec<Observables>,
    /// Per-orbit statistics over the whole run.
    pub per_orbit: PerOrbitSeries,
    /// Integrator work.
    pub stats: StepStats,
    /// Observations taken for the per-orbit statistics and samples.
    pub observations: u64,
    /// When the full model took over from the spin-averaged one, days
    /// (None: averaging was off or did not apply, or the horizon came
    /// first).
    pub handover_days: Option<f64>,
    /// The state at the end, and its time (s).
    pub final_state: StateVector,
    /// Time reached, s.
    pub final_t_s: f64,
}

/// One run to integrate: its parameters, initial state and settings.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInput {
    /// The model's parameters.
    pub params: Params,
    /// The state at t = 0.
    pub initial_state: StateVector,
    /// How to run it.
    pub config: RunConfig,
}

/// Integrates one run on the scalar path. Pure: the same inputs give the
/// same bits, and the same bits as the run gets in any lane of a batch
/// ([`crate::run_batch`]).
pub fn simulate(params: &Params, y0: &StateVector, config: &RunConfig) -> RunResult {
    simulate_observed(params, y0, config, |_, _| {})
}

/// Like [`simulate`], calling `on_step(t_s, &y)` after every accepted step
/// of the full model and once at its start (t = 0, or where a spin-averaged
/// part handed over: that part's steps are not the full model's state),
/// for studies and tests.
pub fn simulate_observed(
    params: &Params,
    y0: &StateVector,
    config: &RunConfig,
    mut on_step: impl FnMut(f64, &StateVector),
) -> RunResult {
    let never = std::sync::atomic::AtomicBool::new(false);
    simulate_observed_cancellable(params, y0, config, &mut on_step, &never).expect("the run was integrated")
}

/// Like [`simulate`], but stops within a step once `cancel` is set: None
/// then (how an interactive caller lets Ctrl-C end a long run).
pub fn simulate_cancellable(
    params: &Params,
    y0: &StateVector,
    config: &RunConfig,
    cancel: &std::sync::atomic::AtomicBool,
) -> Option<RunResult> {
    simulate_one(params, y0, config, None, cancel)
}

/// [`simulate_observed`] and [`simulate_cancellable`] at once: `on_step`
/// after every accepted step of the full model (and at its start), None
/// once `cancel` is set.
pub(crate) fn simulate_observed_cancellable(
    params: &Params,
    y0: &StateVector,
    config: &RunConfig,
    on_step: &mut dyn FnMut(f64, &StateVector),
    cancel: &std::sync::atomic::AtomicBool,
) -> Option<RunResult> {
    let mut observer = |_: u64, t: f64, y: &StateVector| on_step(t, y);
    simulate_one(params, y0, config, Some(&mut observer), cancel)
}

/// The times (s) of sample `next_sample` (every `sample_dt` s, if any) and
/// of the end of orbit `next_orbit` (every `period` s): the stops a run
/// steps exactly onto. A stop past the horizon is none (infinite), not
/// even one an ulp past it, which the step onto the horizon would
/// otherwise count as reached.
#[inline(always)]
pub(crate) fn next_stops(
    horizon: f64,
    sample_dt: Option<f64>,
    next_sample: u64,
    period: f64,
    next_orbit: u64,
) -> (f64, f64) {
    let within = |stop: f64| if stop <= horizon { stop } else { f64::INFINITY };
    (
        within(sample_dt.map_or(f64::INFINITY, |dt| next_sample as f64 * dt)),
        within(next_orbit as f64 * period),
    )
}

/// One run on the scalar path, observed after every step by `on_step`,
/// dropped (None) once `cancel` is set, within a step of the full model or
/// of a spin-averaged part.
fn simulate_one(
    params: &Params,
    y0: &StateVector,
    config: &RunConfig,
    on_step: Option<&mut StepObserver<'_>>,
    cancel: &std::sync::atomic::AtomicBool,
) -> Option<RunResult> {
    let cancelled = || cancel.load(std::sync::atomic::Ordering::SeqCst);
    let mut input = Some(RunInput { params: params.clone(), initial_state: *y0, config: config.clone() });
    let mut result = None;
    run_lanes::<f64>(
        &mut || input.take().map(|i| Work::Start(0, i)),
        &mut |_, r| result = Some(r),
        on_step,
        &mut |_| cancelled(),
        // Parked only when cancelled: dropped, as no one goes on with it.
        &mut |_| {},
        &cancelled,
    );
    result
}

/// The next run for a batch: its token (returned with its result) and input.
pub type NextRun<'a> = dyn FnMut() -> Option<(u64, RunInput)> + 'a;
/// The next work for a batch: a run to start, or a parked run to go on with.
pub type NextWork<'a> = dyn FnMut() -> Option<Work> + 'a;
/// Asked after every step with the batch's number of live runs: should it
/// park them all and return?
pub type ShouldPark<'a> = dyn FnMut(usize) -> bool + 'a;
/// Where a batch puts the runs it parks.
pub type Park<'a> = dyn FnMut(Box<ParkedRun>) + 'a;
/// Asked before every step of a run's spin-averaged part (which runs where
/// the run starts, before the lanes step): true once the caller is
/// cancelling (and never before: a run stopped so is no result). The run
/// is then parked at once, marked [`Outcome::Interrupted`], and its
/// batch's next `should_park` must say true.
pub type Abandon<'a> = dyn Fn() -> bool + 'a;

/// Work for a batch.
#[allow(clippy::large_enum_variant)] // one per run handed out: its size does not matter
pub enum Work {
    /// A run from its start: its token (returned with its result) and input.
    Start(u64, RunInput),
    /// A run parked by a batch, to go on where it was.
    Resume(Box<ParkedRun>),
}

/// A run taken out of its lane mid-way to go on in another batch (of any
/// width, on any thread): every bit of its state (the run loop's, the
/// controller's, the lane's state, first stage, tolerances and per-orbit
/// accumulator), so that it goes on exactly as if it had stayed.
pub struct ParkedRun {
    run: LaneRun,
    model: ModelLanes<f64>,
    y: StateVector,
    f0: StateVector,
    rtol: f64,
    atol: f64,
    accumulator: OrbitAccumulator<f64>,
}

impl ParkedRun {
    /// The run's token.
    pub fn token(&self) -> u64 {
        self.run.token
    }

    /// A run at its start, as if parked before its first step: t = 0, its
    /// derivative, first step size and first observation in place.
    fn start(token: u64, input: RunInput, abandon: &Abandon<'_>) -> Self {
        let (rtol, atol) = (input.config.integrator.rtol, input.config.integrator.atol);
        let (run, model, y, f0, first) = LaneRun::start(token, input, abandon);
        let mut accumulator = OrbitAccumulator::new();
        accumulator.start_lane(0, run.t, &first);
        Self { run, model, y, f0, rtol, atol, accumulator }
    }
}
/// Where a batch delivers each finished run, with its token.
pub type RunDone<'a> = dyn FnMut(u64, RunResult) + 'a;
/// Called after every accepted step of every run: token, time (s), state.
pub type StepObserver<'a> = dyn FnMut(u64, f64, &StateVector) + 'a;

/// One run in a lane: everything but the state and the stages, which live
/// in the batch's lanes.
struct LaneRun {
    token: u64,
    controller: Controller,
    t: f64,
    horizon: f64,
    sample_dt: Option<f64>,
    next_sample: u64,
    period: f64,
    next_orbit: u64,
    min_spacing: f64,
    last_observed: f64,
    max_steps: u64,
    keep_samples: bool,
    samples: Vec<Observables>,
    per_orbit: PerOrbitSeries,
    /// When the sample and orbit-boundary stops of the step being
    /// attempted count as reached ([`reached_from`]: a stop a few ulp
    /// ahead is reached), and the horizon likewise.
    reach: (f64, f64),
    horizon_reach: f64,
    observations: u64,
    /// The spin-averaged part's work, and when it handed over.
    prefix_stats: crate::integrator::StepStats,
    handover_days: Option<f64>,
    /// How the spin-averaged part failed, if it did: the run ends so.
    pending: Option<Outcome>,
    /// With radiation, the Earth's shadow's edges, where a long step ends
    /// ([`crate::eclipse`]), and when the edge the step being attempted
    /// stops at counts as reached (infinite when it stops at none): a
    /// step that ends on an edge is observed, so that the per-orbit
    /// trapezoids (the eclipse fraction among them) have a point at every
    /// corner of the lit share.
    shadow: Option<crate::eclipse::ShadowEdges>,
    edge_reach: f64,
}

impl LaneRun {
    /// The run at its start (t = 0, or where the spin-averaged part handed
    /// over), its model, state, derivative and observation there.
    fn start(
        token: u64,
        input: RunInput,
        abandon: &Abandon<'_>,
    ) -> (Self, ModelLanes<f64>, StateVector, StateVector, Observables) {
        let RunInput { params, initial_state, config } = input;
        let model = ModelLanes::from_params(&params);
        let horizon = config.horizon_days * SECONDS_PER_DAY;
        let sample_dt = config.sample_interval_days.map(|d| d * SECONDS_PER_DAY);
        let period = params.orbit().draconic_period();
        let prefix = crate::averaged::prefix(&model, &initial_state, &config, period, abandon);
        let (t, y) = prefix.as_ref().map_or((0.0, initial_state), |p| (p.t, p.y));
        let f0 = model.rhs(&model.base(t), t, 0.0, &y);
        let controller = Controller::start(&model, &config.integrator, t, &y, &f0);
        let first = observe_lanes(&model, t, &y, true).lane(0, t);
        // Reserve for the whole run, within reason (a huge horizon just grows).
        let capacity = ((horizon / period).ceil() as usize).saturating_add(1).min(1 << 22);
        let mut orbits = Vec::with_capacity(capacity);
        let (mut samples, mut next_sample, mut next_orbit, mut observations) = (Vec::new(), 0u64, 1u64, 1u64);
        let (mut prefix_stats, mut handover_days, mut pending) = (Default::default(), None, None);
        match prefix {
            Some(p) => {
                (samples, next_sample, next_orbit, observations) =
                    (p.samples, p.next_sample, p.next_orbit, p.observations);
                orbits.extend(p.orbits);
                prefix_stats = p.stats;
                handover_days = p.handed_over.then_some(t / SECONDS_PER_DAY);
                pending = p.failure.map(Outcome::of_step_error);
                if p.abandoned {
                    pending = Some(Outcome::Interrupted { t_days: t / SECONDS_PER_DAY });
                }
            }
            None => {
                // Asked for, averaging declined: the full model from the start.
                if config.averaging.is_some() {
                    handover_days = Some(0.0);
                }
                if sample_dt.is_some() {
                    if config.keep_samples {
                        samples.push(first);
                    }
                    next_sample = 1;
                }
            }
        }
        let run = Self {
            token,
            controller,
            t,
            horizon,
            sample_dt,
            next_sample,
            period,
            next_orbit,
            min_spacing: period / OBSERVATIONS_PER_ORBIT,
            last_observed: t,
            // The step limit counts the spin-averaged part's steps too.
            max_steps: config.max_steps.saturating_sub(prefix_stats.steps),
            keep_samples: config.keep_samples,
            samples,
            per_orbit: PerOrbitSeries { period_s: period, orbits },
            reach: (f64::INFINITY, f64::INFINITY),
            horizon_reach: reached_from(horizon),
            observations,
            prefix_stats,
            handover_days,
            pending,
            shadow: model.radiation.as_ref().map(|r| r.shadow_edges(&model.orbit)),
            edge_reach: f64::INFINITY,
        };
        (run, model, y, f0, first)
    }

    /// The next attempt, stepping exactly onto the next sample time, orbit
    /// boundary, the horizon or, for a long step with radiation, the
    /// Earth's shadow's next edge; or how the run ended.
    #[inline]
    fn propose(&mut self) -> Result<Attempt, Outcome> {
        if let Some(outcome) = self.pending {
            return Err(outcome);
        }
        let t = self.t;
        if t >= self.horizon_reach {
            return Err(Outcome::Completed);
        }
        if self.controller.stats().steps >= self.max_steps {
            return Err(Outcome::StepLimit { t_days: t / SECONDS_PER_DAY });
        }
        let (t_sample, t_orbit) =
            next_stops(self.horizon, self.sample_dt, self.next_sample, self.period, self.next_orbit);
        self.reach = (reached_from(t_sample), reached_from(t_orbit));
        let mut stop = self.horizon.min(t_sample).min(t_orbit);
        self.edge_reach = f64::INFINITY;
        if let Some(shadow) = self.shadow.as_mut().filter(|s| s.applies(self.controller.next_step())) {
            let edge;
            (edge, self.edge_reach) = shadow.after(t);
            stop = stop.min(edge);
        }
        self.controller.propose(t, stop).map_err(Outcome::of_step_error)
    }

    /// Whether the accepted step that ended at `self.t` is observed: at a
    /// sample time, an orbit's end, a shadow's edge it stopped at, or at
    /// least `min_spacing` after the last observation (in the fast phase
    /// there are hundreds of steps per orbit; the statistics need no more
    /// than OBSERVATIONS_PER_ORBIT).
    #[inline]
    fn observes(&self) -> bool {
        let t = self.t;
        self.at_sample()
            || self.at_orbit_end()
            || t >= self.edge_reach
            || t - self.last_observed >= self.min_spacing
    }

    /// Whether the accepted step that ended at `self.t` is at a sample time.
    #[inline]
    fn at_sample(&self) -> bool {
        self.t >= self.reach.0
    }

    /// Whether the accepted step that ended at `self.t` is at an orbit's end.
    #[inline]
    fn at_orbit_end(&self) -> bool {
        self.t >= self.reach.1
    }

    /// Records lane `i`'s observation of the accepted step that ended at
    /// `self.t` (called when [`LaneRun::observes`], after the observation
    /// went into the accumulator `acc`): a sample at a sample time, the
    /// orbit's statistics at its end.
    #[inline(always)]
    fn record<R: Real>(&mut self, i: usize, acc: &mut OrbitAccumulator<R>, obs: &ObservablesLanes<R>) {
        let t = self.t;
        self.last_observed = t;
        self.observations += 1;
        if self.at_sample() {
            if self.keep_samples {
                self.samples.push(obs.lane(i, t));
            }
            self.next_sample += 1;
        }
        if self.at_orbit_end() {
            self.per_orbit.orbits.push(acc.finish_lane(i));
            self.next_orbit += 1;
        }
    }

    #[inline(always)]
    fn finish<R: Real>(
        mut self,
        outcome: Outcome,
        y: StateVector,
        i: usize,
        acc: &mut OrbitAccumulator<R>,
    ) -> RunResult {
        if !acc.lane_is_empty(i) {
            self.per_orbit.orbits.push(acc.finish_lane(i));
        }
        RunResult {
            outcome,
            samples: self.samples,
            per_orbit: self.per_orbit,
            stats: self.prefix_stats + self.controller.stats(),
            handover_days: self.handover_days,
            observations: self.observations,
            final_state: y,
            final_t_s: self.t,
        }
    }
}

/// The widest batch (scratch arrays are this long).
const MAX_LANES: usize = 16;

fn state_lane<R: Real>(y: &[R; STATE_DIM], i: usize) -> StateVector {
    std::array::from_fn(|c| y[c].lane(i))
}

/// Sets lane `i` of the state `y` to `v`.
pub(crate) fn set_state_lane<R: Real>(y: &mut [R; STATE_DIM], i: usize, v: &StateVector) {
    for c in 0..STATE_DIM {
        y[c].set_lane(i, v[c]);
    }
}

/// Integrates every run that `next` hands out, `R::LANES` at a time, and
/// gives each result to `done` as soon as it ends; a lane whose run ends is
/// refilled with the next run at once. Every lane steps on its own (its own
/// time, step size, acceptance, stops and outcome); the lanes only share
/// the arithmetic. All runs must share one model kind
/// ([`ModelLanes::same_kind`]). Each pass is the scheme: refill the empty
/// lanes, every live lane proposes its step, one attempt for all, each
/// lane concludes its own, and the accepted lanes observe.
#[inline(always)]
pub(crate) fn run_lanes<R: Real>(
    next: &mut NextWork<'_>,
    done: &mut RunDone<'_>,
    mut on_step: Option<&mut StepObserver<'_>>,
    should_park: &mut ShouldPark<'_>,
    park: &mut Park<'_>,
    abandon: &Abandon<'_>,
) {
    let mut batch = Batch::<R>::new();
    loop {
        let refilled = batch.refill(next, on_step.as_deref_mut(), park, abandon);
        // The caller may want the runs in flight elsewhere (when it has
        // nothing left to start and another thread is idle, or fewer lanes
        // would do).
        let live = batch.live();
        if live > 0 && should_park(live) {
            batch.park_all(park);
            return;
        }
        if refilled {
            batch.gather_model();
        }
        if batch.model.is_none() {
            return;
        }
        if !batch.propose(done) {
            if batch.exhausted && batch.live() == 0 {
                return;
            }
            continue;
        }
        let trial = batch.attempt();
        let accepted = batch.conclude(&trial, done);
        if accepted == 0 {
            continue;
        }
        batch.keep(accepted, &trial);
        batch.observe(accepted, on_step.as_deref_mut());
    }
}

/// The lanes of [`run_lanes`]: each lane's run, its model and its proposed
/// attempt, and the shared vectors (state, stages, tolerances, the orbit
/// accumulator) that hold every lane's values side by side.
struct Batch<R: Real> {
    runs: Vec<Option<LaneRun>>,
    models: Vec<Option<ModelLanes<f64>>>,
    /// The lanes' models side by side, rebuilt when a lane is refilled.
    model: Option<ModelLanes<R>>,
    attempts: Vec<Option<Attempt>>,
    y: [R; STATE_DIM],
    k: [[R; STATE_DIM]; 12],
    rtol: R,
    atol: R,
    t: [f64; MAX_LANES],
    h: [f64; MAX_LANES],
    acc: OrbitAccumulator<R>,
    /// `next` has nothing more to hand out.
    exhausted: bool,
}

// The lanes are indices into several per-lane arrays at once.
#[allow(clippy::needless_range_loop)]
impl<R: Real> Batch<R> {
    fn new() -> Self {
        let w = R::LANES;
        assert!(w <= MAX_LANES);
        Batch {
            runs: (0..w).map(|_| None).collect(),
            models: vec![None; w],
            model: None,
            attempts: vec![None; w],
            y: [R::splat(0.0); STATE_DIM],
            k: [[R::splat(0.0); STATE_DIM]; 12],
            rtol: R::splat(0.0),
            atol: R::splat(0.0),
            t: [0.0; MAX_LANES],
            h: [0.0; MAX_LANES],
            acc: OrbitAccumulator::<R>::new(),
            exhausted: false,
        }
    }

    /// The lanes with a run.
    fn live(&self) -> usize {
        self.runs.iter().filter(|r| r.is_some()).count()
    }

    /// Fills the empty lanes with the work `next` hands out (a new run, or
    /// a parked one with every bit it had); whether any lane was filled. A
    /// new run whose spin-averaged part `abandon` stopped goes to `park`
    /// at once, and no more work is taken.
    #[inline(always)]
    fn refill(
        &mut self,
        next: &mut NextWork<'_>,
        mut on_step: Option<&mut StepObserver<'_>>,
        park: &mut Park<'_>,
        abandon: &Abandon<'_>,
    ) -> bool {
        let mut refilled = false;
        for i in 0..R::LANES {
            if self.runs[i].is_some() || self.exhausted {
                continue;
            }
            let Some(work) = next() else {
                self.exhausted = true;
                break;
            };
            let parked = match work {
                Work::Start(token, input) => {
                    let parked = ParkedRun::start(token, input, abandon);
                    if matches!(parked.run.pending, Some(Outcome::Interrupted { .. })) {
                        park(Box::new(parked));
                        break;
                    }
                    if let Some(observer) = on_step.as_deref_mut() {
                        // At the run's start: t = 0, or where its
                        // spin-averaged part handed over.
                        observer(token, parked.run.t, &parked.y);
                    }
                    parked
                }
                Work::Resume(parked) => *parked,
            };
            let ParkedRun { run, model, y, f0, rtol, atol, accumulator } = parked;
            self.acc.put_lane(i, &accumulator);
            set_state_lane(&mut self.y, i, &y);
            set_state_lane(&mut self.k[0], i, &f0);
            self.rtol.set_lane(i, rtol);
            self.atol.set_lane(i, atol);
            self.models[i] = Some(model);
            self.runs[i] = Some(run);
            refilled = true;
        }
        refilled
    }

    /// Hands every run in flight to `park`, every bit kept.
    fn park_all(&mut self, park: &mut Park<'_>) {
        for i in 0..R::LANES {
            if let Some(run) = self.runs[i].take() {
                park(Box::new(ParkedRun {
                    run,
                    model: self.models[i].clone().expect("a live lane has its model"),
                    y: state_lane(&self.y, i),
                    f0: state_lane(&self.k[0], i),
                    rtol: self.rtol.lane(i),
                    atol: self.atol.lane(i),
                    accumulator: self.acc.take_lane(i),
                }));
            }
        }
    }

    /// The lanes' models side by side (a lane that has never had a run
    /// computes a copy of a live one).
    fn gather_model(&mut self) {
        let live = self.models.iter().flatten().next().expect("a lane was just filled").clone();
        let all: Vec<ModelLanes<f64>> =
            self.models.iter().map(|m| m.clone().unwrap_or_else(|| live.clone())).collect();
        self.model = Some(ModelLanes::gather(&all));
    }

    /// Every live lane proposes its attempt, or ends (its result to
    /// `done`); whether any lane proposed one.
    #[inline(always)]
    fn propose(&mut self, done: &mut RunDone<'_>) -> bool {
        let mut any = false;
        for i in 0..R::LANES {
            self.attempts[i] = None;
            let Some(run) = self.runs[i].as_mut() else { continue };
            match run.propose() {
                Ok(a) => {
                    self.t[i] = run.t;
                    self.h[i] = a.h;
                    self.attempts[i] = Some(a);
                    any = true;
                }
                Err(outcome) => {
                    let run = self.runs[i].take().expect("live");
                    done(run.token, run.finish(outcome, state_lane(&self.y, i), i, &mut self.acc));
                }
            }
        }
        any
    }

    /// One DOP853 attempt for every lane at once, each from its own time
    /// with its own step.
    #[inline(always)]
    fn attempt(&mut self) -> Trial<R, STATE_DIM> {
        let model = self.model.as_ref().expect("a model for the live lanes");
        attempt(model, &mut self.k, R::load(&self.t), &self.y, R::load(&self.h), self.rtol, self.atol)
    }

    /// Every lane accepts or rejects its own attempt (a failed one ends,
    /// its result to `done`); the mask of the lanes that accepted. The
    /// derivative is finite where f - f is 0 in every component (NaN
    /// otherwise).
    #[inline(always)]
    fn conclude(&mut self, trial: &Trial<R, STATE_DIM>, done: &mut RunDone<'_>) -> u32 {
        let (mut err, mut root8) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
        trial.err.store(&mut err);
        trial.err.sqrt().sqrt().sqrt().store(&mut root8);
        let mut probe = R::splat(0.0);
        #[allow(clippy::eq_op)] // f - f is the finiteness test
        for c in 0..STATE_DIM {
            probe = probe + (trial.f_new[c] - trial.f_new[c]);
        }
        let mut finite = [0.0; MAX_LANES];
        probe.store(&mut finite);
        let mut accepted = 0u32;
        for i in 0..R::LANES {
            let Some(a) = self.attempts[i] else { continue };
            let run = self.runs[i].as_mut().expect("live");
            match run.controller.conclude(&a, err[i], root8[i], finite[i] == 0.0, &mut run.t) {
                Verdict::Accepted => accepted |= 1 << i,
                Verdict::Rejected => {}
                Verdict::Failed(e) => {
                    let run = self.runs[i].take().expect("live");
                    let y = state_lane(&self.y, i);
                    done(run.token, run.finish(Outcome::of_step_error(e), y, i, &mut self.acc));
                }
            }
        }
        accepted
    }

    /// The accepted lanes take the attempt's state and first stage.
    #[inline(always)]
    fn keep(&mut self, accepted: u32, trial: &Trial<R, STATE_DIM>) {
        for c in 0..STATE_DIM {
            self.y[c] = R::blend(accepted, self.y[c], trial.y_kept[c]);
            self.k[0][c] = R::blend(accepted, self.k[0][c], trial.f_kept[c]);
        }
    }

    /// The observations of the accepted lanes that need one, all lanes at
    /// once, into their per-orbit statistics and samples; and the step to
    /// `on_step`.
    #[inline(always)]
    fn observe(&mut self, accepted: u32, mut on_step: Option<&mut StepObserver<'_>>) {
        let mut observing = 0u32;
        let mut with_sigma = false;
        for i in 0..R::LANES {
            if accepted >> i & 1 != 0 {
                let run = self.runs[i].as_ref().expect("live");
                if run.observes() {
                    observing |= 1 << i;
                    with_sigma |= run.at_sample();
                }
                self.t[i] = run.t;
            }
        }
        if observing == 0 && on_step.is_none() {
            return;
        }
        let model = self.model.as_ref().expect("a model for the live lanes");
        let t_now = R::load(&self.t);
        // Not `then(|| ..)`: a closure is compiled without the SIMD target
        // features, so every lane operation in it would be a call.
        let observed =
            if observing != 0 { Some(observe_lanes(model, t_now, &self.y, with_sigma)) } else { None };
        if let Some(o) = observed.as_ref() {
            self.acc.add(observing, t_now, o);
        }
        let mut states = [[0.0; MAX_LANES]; STATE_DIM];
        if on_step.is_some() {
            for c in 0..STATE_DIM {
                self.y[c].store(&mut states[c]);
            }
        }
        for i in 0..R::LANES {
            if accepted >> i & 1 == 0 {
                continue;
            }
            let run = self.runs[i].as_mut().expect("live");
            if let Some(observer) = on_step.as_deref_mut() {
                observer(run.token, run.t, &std::array::from_fn(|c| states[c][i]));
            }
            if let Some(o) = observed.as_ref().filter(|_| observing >> i & 1 != 0) {
                run.record(i, &mut self.acc, o);
            }
        }
    }
}
