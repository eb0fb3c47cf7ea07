//! # despin engine
//!
//! The physical model of despin and its integration: one defunct satellite
//! in a circular low Earth orbit, under the gravity-gradient, residual-dipole
//! and eddy-current torques, carried over decades by an adaptive DOP853
//! (the model is described in the repository's docs/model.md).
//!
//! ## Where to start
//!
//! Build validated [`Params`] with [`Params::new`] from [`OrbitElements`],
//! a [`Body`], a [`DipoleField`] and [`ModelSwitches`]; an initial
//! [`StateVector`] with [`initial::flat_spin`] (or
//! [`initial::state_from_attitude`]); then [`simulate()`] one run under a
//! [`RunConfig`]. It returns a [`RunResult`]: samples, per-orbit statistics,
//! step counts and an [`Outcome`] that says why the run stopped.
//!
//! For many runs, [`run_batch`] integrates them side by side in SIMD lanes
//! (8 with AVX-512, 4 with AVX2, chosen at run time: [`LaneWidth`]), each
//! lane with its own time, steps and outcome, refilled as soon as its run
//! ends; [`run_batch_parking`] can also hand its live runs back
//! ([`ParkedRun`]) for another batch to continue exactly.
//!
//! ## Guarantees
//!
//! The engine is pure computation: no I/O, no global state, no randomness.
//! The same inputs give the same bits, and every lane of a batch computes
//! exactly the bits [`simulate()`] computes for its run.
//!
//! ```
//! use engine::{Params, RunConfig, initial::flat_spin, simulate};
//! let params = Params::typical();
//! let y0 = flat_spin(params.orbit(), 30.0, 120.0, 2.0);
//! let config = RunConfig { horizon_days: 0.5, ..RunConfig::default() };
//! let run = simulate(&params, &y0, &config);
//! assert!(run.outcome.is_completed());
//! assert!((run.samples[0].omega_ratio - 33.4).abs() < 0.1);
//! ```
//!
//! ## Modules
//!
//! Public: [`constants`] (units and physical constants), [`initial`]
//! (initial states, the dodecahedron directions), [`field`] (the centred
//! dipole), [`observables`] and [`stats`] (what a run records),
//! [`integrator`] (DOP853 and its options), [`attitude`] and [`dynamics`]
//! (quaternions and the state vector). Inside, by file name: `orbit`
//! (circular orbit, J2 nodal precession), `body`, `model` (the switches),
//! `torques` (gravity gradient, residual dipole, eddy currents), `kernel`
//! (the whole right-hand side in lanes), `lanes` (the number type of the
//! hot loop: one `f64`, or lanes of them), `trig` (despin's own sine,
//! cosine and arc tangent, in lanes), `run` (the run loop) and `batch`
//! (lane widths, run-time dispatch, batches of runs).

#![deny(missing_docs)]

pub mod attitude;
pub mod averaged;
mod batch;
mod body;
mod chebyshev;
pub mod constants;
pub mod diagnostics;
pub mod dynamics;
mod eclipse;
pub mod field;

pub mod initial;
pub mod integrator;
mod kernel;
mod lanes;
mod model;
pub mod observables;
mod orbit;
pub mod radiation;
mod run;
pub mod shadow;
mod state;
pub mod stats;
pub mod sun;
pub mod time;
mod torques;
mod trig;

pub use batch::{LaneWidth, run_batch, run_batch_parking};

/// Pieces of the hot loop timed alone, for `cargo bench` (benches/engine.rs).
/// Not part of the library's API: hidden from its documentation, and free
/// to change with the benchmarks.
#[doc(hidden)]
pub mod bench {
    pub use crate::batch::{Kernel, time_kernel};
}
pub use body::{Body, BodyError, TYPICAL_TENSOR_SCALE};
pub use dynamics::{Params, ParamsError, StateVector};
pub use eclipse::set_eclipse_fractions;
pub use field::{DipoleField, DipoleKind};
pub use kernel::BatchKind;
pub use model::ModelSwitches;
pub use orbit::{Orbit, OrbitElements, OrbitState};
pub use run::{
    Outcome, ParkedRun, RunConfig, RunInput, RunResult, Work, simulate, simulate_cancellable,
    simulate_observed,
};
