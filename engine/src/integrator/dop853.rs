//! DOP853: the explicit Runge-Kutta pair of order 8 with the 5th- and
//! 3rd-order error estimates combined as in Hairer's code, and its
//! step-size controller. Fixed size (`[f64; N]`), no heap allocation: the
//! stages live in the stepper and are reused every step.

use serde::{Deserialize, Serialize};

use super::tableau::{A, B, BHH, C, ER};
use super::{OdeSystem, StepError, StepStats};

/// Tolerances and controller settings of [`Dop853`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dop853Options {
    /// Relative tolerance. Default: 1e-9.
    pub rtol: f64,
    /// Absolute tolerance, in the state's units. Default: 1e-12.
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
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-12,
            h_max: f64::INFINITY,
            h_initial: None,
            safety: 0.9,
            fac_min: 0.333,
            fac_max: 6.0,
            beta: 0.0,
        }
    }
}

/// The DOP853 stepper: options (fixed), controller memory and stage scratch.
#[derive(Clone, Debug)]
pub struct Dop853<const N: usize> {
    options: Dop853Options,
    /// Stage derivatives k_1..k_12; k_1 is the derivative at the current point.
    k: [[f64; N]; 12],
    /// Step proposed for the next attempt.
    h: f64,
    /// Error of the last accepted step (for the Lund stabilisation).
    facold: f64,
    last_rejected: bool,
    initialised: bool,
    stats: StepStats,
}

impl<const N: usize> Dop853<N> {
    /// A stepper with these options; call [`Dop853::start`] before stepping.
    pub fn new(options: Dop853Options) -> Self {
        Self {
            options,
            k: [[0.0; N]; 12],
            h: 0.0,
            facold: 1e-4,
            last_rejected: false,
            initialised: false,
            stats: StepStats::default(),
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

    /// The derivative at the current point (valid after `start`).
    pub fn derivative(&self) -> &[f64; N] {
        &self.k[0]
    }

    /// Evaluates the derivative at the start and chooses the first step.
    pub fn start<S: OdeSystem<N>>(&mut self, system: &S, t: f64, y: &[f64; N]) {
        system.rhs(t, y, &mut self.k[0]);
        self.stats.rhs_evaluations += 1;
        self.h = match self.options.h_initial {
            Some(h) => h.min(self.options.h_max),
            None => self.initial_step(system, t, y),
        };
        self.facold = 1e-4;
        self.last_rejected = false;
        self.initialised = true;
    }

    /// Hairer's starting-step heuristic (HINIT of DOP853), for order 8.
    fn initial_step<S: OdeSystem<N>>(&mut self, system: &S, t: f64, y: &[f64; N]) -> f64 {
        let o = &self.options;
        let f0 = self.k[0];
        let scale = system.tolerance_scale(y, y);
        let (mut dnf, mut dny) = (0.0, 0.0);
        for i in 0..N {
            let sk = o.atol + o.rtol * scale[i];
            dnf += (f0[i] / sk).powi(2);
            dny += (y[i] / sk).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
        h = h.min(o.h_max);
        let y1: [f64; N] = std::array::from_fn(|i| y[i] + h * f0[i]);
        let mut f1 = [0.0; N];
        system.rhs(t + h, &y1, &mut f1);
        self.stats.rhs_evaluations += 1;
        let mut der2 = 0.0;
        for i in 0..N {
            let sk = o.atol + o.rtol * scale[i];
            der2 += ((f1[i] - f0[i]) / sk).powi(2);
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 { (h * 1e-3).max(1e-6) } else { (0.01 / der12).powf(1.0 / 8.0) };
        (100.0 * h).min(h1).min(o.h_max)
    }

    /// Advances `(t, y)` by one accepted step, never past `t_stop` (a stop
    /// reached within 1% of a step is hit exactly). Returns the step taken.
    ///
    /// Rejected attempts are retried with smaller steps inside this call.
    pub fn step<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        t: &mut f64,
        y: &mut [f64; N],
        t_stop: f64,
    ) -> Result<f64, StepError> {
        assert!(self.initialised, "Dop853::start must be called before step");
        let o = self.options.clone();
        let expo1 = 1.0 / 8.0 - o.beta * 0.2;
        let (facc1, facc2) = (1.0 / o.fac_min, 1.0 / o.fac_max);
        let mut non_finite = false;
        loop {
            let unclamped = self.h.min(o.h_max);
            let remaining = t_stop - *t;
            let clamped = 1.01 * unclamped >= remaining;
            let h = if clamped { remaining } else { unclamped };
            if h.abs() <= 16.0 * f64::EPSILON * t.abs().max(1.0) {
                return Err(if non_finite {
                    StepError::NonFinite { t: *t }
                } else {
                    StepError::StepSizeCollapse { t: *t, h }
                });
            }

            let slope = self.stages(system, *t, y, h);
            let y_new: [f64; N] = std::array::from_fn(|i| y[i] + h * slope[i]);
            let err = self.error_norm(&slope, &system.tolerance_scale(y, &y_new), h);
            if !err.is_finite() {
                non_finite = true;
                self.h = 0.1 * h;
                self.last_rejected = true;
                self.stats.rejected += 1;
                continue;
            }
            // err^(1/8) by three square roots when beta = 0 (pow is slow).
            let fac11 = if o.beta == 0.0 { err.sqrt().sqrt().sqrt() } else { err.powf(expo1) };
            if err <= 1.0 {
                // Accepted: the derivative at the new point becomes k_1.
                let fac = (fac11 / if o.beta == 0.0 { 1.0 } else { self.facold.powf(o.beta) } / o.safety)
                    .clamp(facc2, facc1);
                let mut h_new = h / fac;
                self.facold = err.max(1e-4);
                let mut y_new = y_new;
                let mut f_new = [0.0; N];
                system.rhs(*t + h, &y_new, &mut f_new);
                self.stats.rhs_evaluations += 1;
                if !f_new.iter().all(|x| x.is_finite()) {
                    return Err(StepError::NonFinite { t: *t });
                }
                system.project(&mut y_new, &mut f_new);
                if self.last_rejected {
                    h_new = h_new.min(h);
                }
                if clamped {
                    // A step cut short to hit a stop says nothing against the
                    // step the controller wanted: keep the larger proposal.
                    h_new = h_new.max(unclamped);
                }
                self.last_rejected = false;
                self.h = h_new;
                self.k[0] = f_new;
                *y = y_new;
                *t = if clamped { t_stop } else { *t + h };
                self.stats.steps += 1;
                return Ok(h);
            }
            self.h = h / facc1.min(fac11 / o.safety);
            self.last_rejected = true;
            self.stats.rejected += 1;
        }
    }

    /// Stages 2..12; returns `sum_j b_j k_j`, the 8th-order solution's
    /// slope (`y_new = y + h * slope`, as in Hairer's code).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // one index over several arrays reads best
    fn stages<S: OdeSystem<N>>(&mut self, system: &S, t: f64, y: &[f64; N], h: f64) -> [f64; N] {
        for s in 1..12 {
            let mut y_stage = *y;
            for (j, &a) in A[s].iter().enumerate().take(s) {
                if a != 0.0 {
                    let ha = h * a;
                    for i in 0..N {
                        y_stage[i] += ha * self.k[j][i];
                    }
                }
            }
            system.rhs(t + C[s] * h, &y_stage, &mut self.k[s]);
        }
        self.stats.rhs_evaluations += 11;
        self.combine(&B)
    }

    /// `sum_j w_j k_j` over the stages with a nonzero weight.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    fn combine(&self, weights: &[f64; 12]) -> [f64; N] {
        let mut sum = [0.0; N];
        for (j, &w) in weights.iter().enumerate() {
            if w != 0.0 {
                for i in 0..N {
                    sum[i] += w * self.k[j][i];
                }
            }
        }
        sum
    }

    /// Hairer's combined error norm: the 5th-order estimate, damped by the
    /// 3rd-order one, each component scaled by `atol + rtol scale_i`.
    #[inline(always)]
    fn error_norm(&self, slope: &[f64; N], scale: &[f64; N], h: f64) -> f64 {
        let o = &self.options;
        let k = &self.k;
        let e5 = self.combine(&ER);
        let (mut err5, mut err3) = (0.0, 0.0);
        for i in 0..N {
            let inv_sk = 1.0 / (o.atol + o.rtol * scale[i]);
            let e3 = slope[i] - BHH[0] * k[0][i] - BHH[1] * k[8][i] - BHH[2] * k[11][i];
            err5 += (e5[i] * inv_sk).powi(2);
            err3 += (e3 * inv_sk).powi(2);
        }
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        h.abs() * err5 * (1.0 / (N as f64 * deno)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = cos(t) y, y(0) = 1: y = exp(sin t). The right-hand side depends on
    /// time, so wrong nodes (c12 = c13 = 0) would break the order.
    struct TimeDependent;
    impl OdeSystem<1> for TimeDependent {
        fn rhs(&self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = t.cos() * y[0];
        }
    }

    /// Harmonic oscillator y'' = -y as a first-order system.
    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            *dy = [y[1], -y[0]];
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
            stepper.h = h;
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

    #[test]
    fn a_blow_up_is_reported_as_non_finite() {
        // y' = y^2, y(0) = 1 blows up at t = 1.
        struct Blowup;
        impl OdeSystem<1> for Blowup {
            fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
                dy[0] = y[0] * y[0];
            }
        }
        let mut stepper = Dop853::<1>::new(Dop853Options::default());
        let (mut t, mut y) = (0.0, [1.0]);
        stepper.start(&Blowup, t, &y);
        let result = loop {
            match stepper.step(&Blowup, &mut t, &mut y, 2.0) {
                Ok(_) if t < 2.0 => continue,
                other => break other,
            }
        };
        let err = result.unwrap_err();
        assert!(matches!(err, StepError::StepSizeCollapse { .. } | StepError::NonFinite { .. }), "{err:?}");
        assert!((t - 1.0).abs() < 1e-3, "stopped at {t}");
    }
}
