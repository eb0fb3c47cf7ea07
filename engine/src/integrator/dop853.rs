//! DOP853: the explicit Runge-Kutta pair of order 8 with the 5th- and
//! 3rd-order error estimates combined as in Hairer's code, and its
//! step-size controller. Fixed size (`[R; N]`), no heap allocation: the
//! stages live in the caller's scratch and are reused every step.
//!
//! The arithmetic of a step ([`attempt`]) is written once over [`Real`], so
//! it runs on one `f64` or on lanes of independent runs with the same bits
//! per lane; the control of the step size ([`Controller`]) is per lane and
//! scalar, since every lane accepts, rejects and sizes its own steps.

use serde::{Deserialize, Serialize};

use super::tableau::{A, B, BHH, C, ER};
use super::{OdeSystem, StepError, StepStats};
use crate::lanes::Real;

/// Tolerances and controller settings of DOP853.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dop853Options {
    /// Relative tolerance. Default: 1e-7 (see [`Dop853Options::default`]
    /// for why).
    pub rtol: f64,
    /// Absolute tolerance, in the state's units. Default: 1e-11.
    pub atol: f64,
    /// Largest step, in the time unit of the system. Default: unlimited.
    pub h_max: f64,
    /// First step; `None` lets Hairer's starting-step heuristic choose. Default: None.
    pub h_initial: Option<f64>,
    /// Safety factor of the controller. Default: 0.9.
    pub safety: f64,
    /// Smallest ratio new step / old step. Default: 0.333.
    pub fac_min: f64,
    /// Largest ratio new step / old step. Default: 6.
    pub fac_max: f64,
    /// Lund stabilisation exponent (0 = plain controller). Default: 0.
    pub beta: f64,
}

impl Default for Dop853Options {
    /// despin's one default: rtol 1e-7, atol 1e-11 (in the state's units,
    /// rad/s and quaternion components), Hairer's controller constants.
    ///
    /// Chosen by two studies (README): the convergence study of
    /// `benches/convergence.rs` (in the regular fast phase a 30-day run at
    /// 1e-7 agrees with one at 1/100 of the tolerances to 4e-4 in
    /// omega/omega_0; in the chaotic slow phase single trajectories part
    /// within days at every tolerance, so only campaign statistics can
    /// converge), and the paper-sso campaign (320 runs of 40 years) at rtol
    /// 1e-7 and 1e-8, which agree within their binomial noise on the final
    /// regimes and the regimes at 5, 10, 25 and 40 years, and within 1-4% on
    /// the deceleration quantiles of each F, with 1.29x fewer steps at 1e-7.
    fn default() -> Self {
        Self {
            rtol: 1e-7,
            atol: 1e-11,
            h_max: f64::INFINITY,
            h_initial: None,
            safety: 0.9,
            fac_min: 0.333,
            fac_max: 6.0,
            beta: 0.0,
        }
    }
}

/// What one attempt computed, for every lane.
#[derive(Clone, Copy, Debug)]
pub struct Trial<R, const N: usize> {
    /// The 8th-order solution at `t + h`.
    pub y_new: [R; N],
    /// Hairer's error norm (accept when <= 1).
    pub err: R,
    /// `f(t + h, y_new)`.
    pub f_new: [R; N],
    /// `y_new` projected: the state to keep if the attempt is accepted.
    pub y_kept: [R; N],
    /// `f_new` projected with it: the next step's first stage.
    pub f_kept: [R; N],
}

/// One DOP853 attempt from `(t, y)` with step `h`, every lane at once:
/// stages 2..12 from `k[0]` (the derivative at `t`), the solution, its error
/// norm against `atol + rtol * scale`, and the derivative at the new point.
/// `k` is the caller's scratch; `k[0]` is left as it was.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // one index over several arrays reads best
pub fn attempt<R: Real, S: OdeSystem<R, N>, const N: usize>(
    system: &S,
    k: &mut [[R; N]; 12],
    t: R,
    y: &[R; N],
    h: R,
    rtol: R,
    atol: R,
) -> Trial<R, N> {
    let base = system.base(t);
    for s in 1..12 {
        let mut y_stage = *y;
        for (j, &a) in A[s].iter().enumerate().take(s) {
            if a != 0.0 {
                let ha = h * R::splat(a);
                for i in 0..N {
                    y_stage[i] = y_stage[i] + ha * k[j][i];
                }
            }
        }
        let dt = R::splat(C[s]) * h;
        k[s] = system.rhs(&base, t + dt, dt, &y_stage);
    }
    let slope = combine(k, &B);
    // A loop, not `array::from_fn`: its closure need not be inlined into
    // the caller's SIMD target features.
    let mut y_new = *y;
    for i in 0..N {
        y_new[i] = y[i] + h * slope[i];
    }
    let err = error_norm(k, &slope, &system.tolerance_scale(y, &y_new), h, rtol, atol);
    let f_new = system.rhs(&base, t + h, h, &y_new);
    let (mut y_kept, mut f_kept) = (y_new, f_new);
    system.project(&mut y_kept, &mut f_kept);
    Trial { y_new, err, f_new, y_kept, f_kept }
}

/// `sum_j w_j k_j` over the stages with a nonzero weight.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn combine<R: Real, const N: usize>(k: &[[R; N]; 12], weights: &[f64; 12]) -> [R; N] {
    let mut sum = [R::splat(0.0); N];
    for (j, &w) in weights.iter().enumerate() {
        if w != 0.0 {
            for i in 0..N {
                sum[i] = sum[i] + R::splat(w) * k[j][i];
            }
        }
    }
    sum
}

/// Hairer's combined error norm: the 5th-order estimate, damped by the
/// 3rd-order one, each component scaled by `atol + rtol scale_i`.
#[inline(always)]
fn error_norm<R: Real, const N: usize>(
    k: &[[R; N]; 12],
    slope: &[R; N],
    scale: &[R; N],
    h: R,
    rtol: R,
    atol: R,
) -> R {
    let e5 = combine(k, &ER);
    let (mut err5, mut err3) = (R::splat(0.0), R::splat(0.0));
    for i in 0..N {
        let inv_sk = R::splat(1.0) / (atol + rtol * scale[i]);
        let e3 =
            slope[i] - R::splat(BHH[0]) * k[0][i] - R::splat(BHH[1]) * k[8][i] - R::splat(BHH[2]) * k[11][i];
        let (a, b) = (e5[i] * inv_sk, e3 * inv_sk);
        err5 = err5 + a * a;
        err3 = err3 + b * b;
    }
    let deno = (err5 + R::splat(0.01) * err3).one_where_not_positive();
    h.abs() * err5 * (R::splat(1.0) / (R::splat(N as f64) * deno)).sqrt()
}

/// Hairer's starting-step heuristic (HINIT of DOP853), for order 8, on one
/// lane: `f0` is the derivative at `(t, y)`. Evaluates the system once more
/// (at `t + h` with its own base, since the trial step may be long).
pub fn initial_step<S: OdeSystem<f64, N>, const N: usize>(
    system: &S,
    options: &Dop853Options,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
) -> f64 {
    let o = options;
    let scale = system.tolerance_scale(y, y);
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..N {
        let sk = o.atol + o.rtol * scale[i];
        dnf += (f0[i] / sk) * (f0[i] / sk);
        dny += (y[i] / sk) * (y[i] / sk);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
    h = h.min(o.h_max);
    let y1: [f64; N] = std::array::from_fn(|i| y[i] + h * f0[i]);
    let f1 = system.rhs(&system.base(t + h), t + h, 0.0, &y1);
    let mut der2 = 0.0;
    for i in 0..N {
        let sk = o.atol + o.rtol * scale[i];
        der2 += ((f1[i] - f0[i]) / sk) * ((f1[i] - f0[i]) / sk);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 { (h * 1e-3).max(1e-6) } else { (0.01 / der12).powf(1.0 / 8.0) };
    (100.0 * h).min(h1).min(o.h_max)
}

/// The step to attempt, as one lane's controller proposes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attempt {
    /// The step, s.
    pub h: f64,
    /// Whether it was cut short to land on the stop time.
    pub clamped: bool,
    /// The step the controller wanted.
    pub unclamped: f64,
    /// The stop time.
    pub t_stop: f64,
}

/// What a lane's controller made of its attempt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// Accepted: keep the trial's state and derivative; the time advanced.
    Accepted,
    /// Rejected: attempt again with the new, smaller step.
    Rejected,
    /// The run cannot go on.
    Failed(StepError),
}

/// The smallest step the controller takes from time `t`: a step no longer
/// than this is a collapse, and two stops no further apart than this are
/// one stop ([`coincides`]).
#[inline]
pub fn step_floor(t: f64) -> f64 {
    16.0 * f64::EPSILON * t.abs().max(1.0)
}

/// Whether a stop at `stop` counts as reached at time `t`: it lies at or
/// before `t`, or so little after it that no step could reach it
/// ([`step_floor`]). The run loop uses it for every stop (samples, orbit
/// boundaries, the horizon), so stops that fall within a few ulp of each
/// other are one stop and never ask for a step the controller refuses.
#[inline]
pub fn coincides(t: f64, stop: f64) -> bool {
    t >= reached_from(stop)
}

/// The earliest time at which the stop `stop` counts as reached
/// ([`coincides`]): `stop` less its step floor, computed once per stop so
/// that the test after every step is one comparison. The floor is taken at
/// the stop (at least the floor at any earlier time), so every step the
/// controller would refuse is caught; an infinite stop is never reached.
#[inline]
pub fn reached_from(stop: f64) -> f64 {
    if stop.is_finite() { stop - step_floor(stop) } else { stop }
}

/// One lane's step-size control: Hairer's controller with its memory.
#[derive(Clone, Debug)]
pub struct Controller {
    options: Dop853Options,
    /// Step proposed for the next attempt.
    h: f64,
    /// Error of the last accepted step (for the Lund stabilisation).
    facold: f64,
    last_rejected: bool,
    /// A rejection since the last accepted step was for a non-finite error.
    non_finite: bool,
    stats: StepStats,
}

impl Controller {
    /// The controller of a run starting at `(t, y)` whose derivative there is
    /// `f0` (one evaluation, counted here with the one of the heuristic).
    pub fn start<S: OdeSystem<f64, N>, const N: usize>(
        system: &S,
        options: &Dop853Options,
        t: f64,
        y: &[f64; N],
        f0: &[f64; N],
    ) -> Self {
        let (h, evaluations) = match options.h_initial {
            Some(h) => (h.min(options.h_max), 1),
            None => (initial_step(system, options, t, y, f0), 2),
        };
        Self {
            options: options.clone(),
            h,
            facold: 1e-4,
            last_rejected: false,
            non_finite: false,
            stats: StepStats { rhs_evaluations: evaluations, ..StepStats::default() },
        }
    }

    /// Work done so far.
    pub fn stats(&self) -> StepStats {
        self.stats
    }

    /// The step the controller will try next.
    pub fn next_step(&self) -> f64 {
        self.h
    }

    /// The next attempt from `t`, never past `t_stop` (a stop reached
    /// within 1% of a step is hit exactly), or why there can be none.
    #[inline]
    pub fn propose(&self, t: f64, t_stop: f64) -> Result<Attempt, StepError> {
        let unclamped = self.h.min(self.options.h_max);
        let remaining = t_stop - t;
        let clamped = 1.01 * unclamped >= remaining;
        let h = if clamped { remaining } else { unclamped };
        if h.abs() <= step_floor(t) {
            return Err(if self.non_finite {
                StepError::NonFinite { t }
            } else {
                StepError::StepSizeCollapse { t, h }
            });
        }
        Ok(Attempt { h, clamped, unclamped, t_stop })
    }

    /// Accepts or rejects `attempt` from time `t`, whose error norm is
    /// `err` (and `root8` = err^(1/8) as three square roots, which a batch
    /// takes for all its lanes at once) and whose derivative at the new
    /// point is finite or not; on acceptance advances `t`.
    #[inline]
    pub fn conclude(
        &mut self,
        attempt: &Attempt,
        err: f64,
        root8: f64,
        f_new_finite: bool,
        t: &mut f64,
    ) -> Verdict {
        let o = &self.options;
        let h = attempt.h;
        let (facc1, facc2) = (1.0 / o.fac_min, 1.0 / o.fac_max);
        self.stats.rhs_evaluations += 11;
        if !err.is_finite() {
            self.non_finite = true;
            self.h = 0.1 * h;
            self.last_rejected = true;
            self.stats.rejected += 1;
            return Verdict::Rejected;
        }
        // err^(1/8) by three square roots when beta = 0 (pow is slow).
        let fac11 = if o.beta == 0.0 { root8 } else { err.powf(1.0 / 8.0 - o.beta * 0.2) };
        if err <= 1.0 {
            let fac = (fac11 / if o.beta == 0.0 { 1.0 } else { self.facold.powf(o.beta) } / o.safety)
                .clamp(facc2, facc1);
            let mut h_new = h / fac;
            self.facold = err.max(1e-4);
            self.stats.rhs_evaluations += 1;
            if !f_new_finite {
                return Verdict::Failed(StepError::NonFinite { t: *t });
            }
            if self.last_rejected {
                h_new = h_new.min(h);
            }
            if attempt.clamped {
                // A step cut short to hit a stop says nothing against the
                // step the controller wanted: keep the larger proposal.
                h_new = h_new.max(attempt.unclamped);
            }
            self.last_rejected = false;
            self.non_finite = false;
            self.h = h_new;
            *t = if attempt.clamped { attempt.t_stop } else { *t + h };
            self.stats.steps += 1;
            return Verdict::Accepted;
        }
        self.h = h / facc1.min(fac11 / o.safety);
        self.last_rejected = true;
        self.stats.rejected += 1;
        Verdict::Rejected
    }
}

/// DOP853 for one system on one lane: [`attempt`] and [`Controller`] with
/// the stages and the state's derivative kept between steps.
#[derive(Clone, Debug)]
pub struct Dop853<const N: usize> {
    options: Dop853Options,
    /// Stage derivatives k_1..k_12; k_1 is the derivative at the current point.
    k: [[f64; N]; 12],
    controller: Option<Controller>,
}

impl<const N: usize> Dop853<N> {
    /// A stepper with these options; call [`Dop853::start`] before stepping.
    pub fn new(options: Dop853Options) -> Self {
        Self { options, k: [[0.0; N]; 12], controller: None }
    }

    fn controller(&self) -> &Controller {
        self.controller.as_ref().expect("Dop853::start must be called before step")
    }

    /// Work done so far.
    pub fn stats(&self) -> StepStats {
        self.controller.as_ref().map_or_else(StepStats::default, Controller::stats)
    }

    /// The step the controller will try next.
    pub fn next_step(&self) -> f64 {
        self.controller().next_step()
    }

    /// Sets the step the controller will try next (for fixed-step studies).
    pub fn set_next_step(&mut self, h: f64) {
        self.controller.as_mut().expect("started").h = h;
    }

    /// The derivative at the current point (valid after `start`).
    pub fn derivative(&self) -> &[f64; N] {
        &self.k[0]
    }

    /// Evaluates the derivative at the start and chooses the first step.
    pub fn start<S: OdeSystem<f64, N>>(&mut self, system: &S, t: f64, y: &[f64; N]) {
        self.k[0] = system.rhs(&system.base(t), t, 0.0, y);
        self.controller = Some(Controller::start(system, &self.options, t, y, &self.k[0]));
    }

    /// Advances `(t, y)` by one accepted step, never past `t_stop` (a stop
    /// reached within 1% of a step is hit exactly). Returns the step taken.
    ///
    /// Rejected attempts are retried with smaller steps inside this call.
    pub fn step<S: OdeSystem<f64, N>>(
        &mut self,
        system: &S,
        t: &mut f64,
        y: &mut [f64; N],
        t_stop: f64,
    ) -> Result<f64, StepError> {
        let (rtol, atol) = (self.options.rtol, self.options.atol);
        loop {
            let proposal = self.controller().propose(*t, t_stop)?;
            let trial = attempt(system, &mut self.k, *t, y, proposal.h, rtol, atol);
            let finite = trial.f_new.iter().all(|x| x.is_finite());
            let controller = self.controller.as_mut().expect("started");
            let root8 = trial.err.sqrt().sqrt().sqrt();
            match controller.conclude(&proposal, trial.err, root8, finite, t) {
                Verdict::Accepted => {
                    *y = trial.y_kept;
                    self.k[0] = trial.f_kept;
                    return Ok(proposal.h);
                }
                Verdict::Rejected => continue,
                Verdict::Failed(e) => return Err(e),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = cos(t) y, y(0) = 1: y = exp(sin t). The right-hand side depends on
    /// time, so wrong nodes (c12 = c13 = 0) would break the order.
    struct TimeDependent;
    impl OdeSystem<f64, 1> for TimeDependent {
        type Base = ();
        fn base(&self, _t: f64) {}
        fn rhs(&self, _: &(), t: f64, _dt: f64, y: &[f64; 1]) -> [f64; 1] {
            [t.cos() * y[0]]
        }
    }

    /// Harmonic oscillator y'' = -y as a first-order system.
    struct Oscillator;
    impl OdeSystem<f64, 2> for Oscillator {
        type Base = ();
        fn base(&self, _t: f64) {}
        fn rhs(&self, _: &(), _t: f64, _dt: f64, y: &[f64; 2]) -> [f64; 2] {
            [y[1], -y[0]]
        }
    }

    fn fixed_step_error(n: usize) -> f64 {
        // Huge tolerances: every step is accepted, at the clamp to t_stop.
        let options = Dop853Options { rtol: 1e3, atol: 1e3, ..Default::default() };
        let mut stepper = Dop853::<1>::new(options);
        let (mut t, mut y) = (0.0, [1.0]);
        stepper.start(&TimeDependent, t, &y);
        let h = 2.0 / n as f64;
        for i in 1..=n {
            stepper.set_next_step(h);
            stepper.step(&TimeDependent, &mut t, &mut y, i as f64 * h).unwrap();
        }
        (y[0] - 2f64.sin().exp()).abs()
    }

    #[test]
    fn fixed_steps_converge_at_order_8_on_a_time_dependent_problem() {
        let (e1, e2) = (fixed_step_error(8), fixed_step_error(16));
        let order = (e1 / e2).log2();
        assert!((7.5..9.0).contains(&order), "observed order {order} ({e1:e}, {e2:e})");
    }

    #[test]
    fn adaptive_steps_meet_the_tolerance() {
        for rtol in [1e-6, 1e-9, 1e-12] {
            let options = Dop853Options { rtol, atol: rtol, ..Default::default() };
            let mut stepper = Dop853::<2>::new(options);
            let (mut t, mut y) = (0.0, [0.0, 1.0]);
            stepper.start(&Oscillator, t, &y);
            let t_end = 20.0 * std::f64::consts::PI + 0.5;
            while t < t_end {
                stepper.step(&Oscillator, &mut t, &mut y, t_end).unwrap();
            }
            assert_eq!(t, t_end);
            let err = (y[0] - t_end.sin()).abs().max((y[1] - t_end.cos()).abs());
            // Global error over 10 periods within a modest multiple of the tolerance.
            assert!(err < 50.0 * rtol, "rtol {rtol}: error {err:e}");
            let stats = stepper.stats();
            assert_eq!(stats.rhs_evaluations, 2 + 12 * (stats.steps + stats.rejected));
        }
    }

    /// Steps `system` from 0 towards `t_end` until it fails (or ends).
    fn run_until_failure<S: OdeSystem<f64, 1>>(system: &S, t_end: f64) -> (f64, Result<(), StepError>) {
        let mut stepper = Dop853::<1>::new(Dop853Options::default());
        let (mut t, mut y) = (0.0, [1.0]);
        stepper.start(system, t, &y);
        loop {
            match stepper.step(system, &mut t, &mut y, t_end) {
                Ok(_) if t < t_end => continue,
                Ok(_) => return (t, Ok(())),
                Err(e) => return (t, Err(e)),
            }
        }
    }

    #[test]
    fn a_blow_up_ends_in_a_step_size_collapse_at_the_singularity() {
        // y' = y^2, y(0) = 1: y = 1/(1 - t), finite until t = 1, where the
        // steps shrink to nothing.
        struct Blowup;
        impl OdeSystem<f64, 1> for Blowup {
            type Base = ();
            fn base(&self, _t: f64) {}
            fn rhs(&self, _: &(), _t: f64, _dt: f64, y: &[f64; 1]) -> [f64; 1] {
                [y[0] * y[0]]
            }
        }
        let (t, result) = run_until_failure(&Blowup, 2.0);
        assert!(matches!(result, Err(StepError::StepSizeCollapse { .. })), "{result:?}");
        assert!((t - 1.0).abs() < 1e-3, "stopped at {t}");
    }

    #[test]
    fn a_right_hand_side_that_turns_nan_is_reported_as_non_finite_where_it_does() {
        // y' = 1 until t = 0.5, NaN after: every step across 0.5 fails its
        // error test with a NaN, and the run stops there as non-finite.
        struct Poisoned;
        impl OdeSystem<f64, 1> for Poisoned {
            type Base = ();
            fn base(&self, _t: f64) {}
            fn rhs(&self, _: &(), t_stage: f64, _dt: f64, _y: &[f64; 1]) -> [f64; 1] {
                [if t_stage > 0.5 { f64::NAN } else { 1.0 }]
            }
        }
        let (t, result) = run_until_failure(&Poisoned, 2.0);
        match result {
            Err(StepError::NonFinite { t: at }) => {
                assert!((at - 0.5).abs() < 1e-9 && at == t, "at {at}, t {t}")
            }
            other => panic!("expected NonFinite, got {other:?} at t = {t}"),
        }
    }
}
