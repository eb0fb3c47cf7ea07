//! Adaptive embedded Runge-Kutta integration.
//!
//! The integrator advances a state it is handed and knows nothing of the
//! physics or of output: the run loop ([`crate::simulate`]) owns sampling,
//! observers and stopping. [`Dop853`] is Dormand and Prince's 8(5,3) pair
//! with Hairer's step-size control, fixed-size and allocation-free.

mod dop853;
pub mod tableau;

pub use dop853::{Dop853, Dop853Options};

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A first-order system `dy/dt = f(t, y)` of fixed dimension `N`.
pub trait OdeSystem<const N: usize> {
    /// Writes `f(t, y)` into `dy`.
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]);

    /// Called on every accepted step's end state `y` and its derivative `dy`
    /// (the next step's first stage), after the error control: a place to
    /// project onto a constraint (the unit quaternion), invisible to the
    /// error estimate. Default: nothing.
    #[inline]
    fn project(&self, _y: &mut [f64; N], _dy: &mut [f64; N]) {}

    /// The magnitudes the relative tolerance applies to, component by
    /// component, for a step from `y` to `y_new`: the error of component i
    /// is measured against `atol + rtol * scale_i`. Default: Hairer's
    /// `max(|y_i|, |y_new_i|)`. A system whose components are parts of
    /// vectors (which pass through zero as the vector turns) does better
    /// with the vector's norm.
    #[inline]
    fn tolerance_scale(&self, y: &[f64; N], y_new: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|i| y[i].abs().max(y_new[i].abs()))
    }
}

/// Work done by an integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
}

/// Why the integrator could not go on.
#[derive(Clone, Copy, Debug, Error, PartialEq)]
pub enum StepError {
    /// The state or its derivative became NaN or infinite.
    #[error("the state became non-finite at t = {t} s")]
    NonFinite {
        /// Time of the last good state, s.
        t: f64,
    },
    /// The step size fell below what the time's precision can resolve.
    #[error("the step size collapsed to {h} s at t = {t} s")]
    StepSizeCollapse {
        /// Time of the last good state, s.
        t: f64,
        /// The step size that was too small, s.
        h: f64,
    },
}
