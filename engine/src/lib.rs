//! # despin engine
//!
//! The physical model of MODEL.md and its integration: one defunct satellite
//! in a circular low Earth orbit, under the gravity-gradient, residual-dipole
//! and eddy-current torques, carried over decades by an adaptive DOP853.
//!
//! The engine is pure computation: [`simulate()`] takes validated [`Params`]
//! (fixed), an initial [`StateVector`] and a [`RunConfig`], and returns a
//! [`RunResult`] (samples, per-orbit statistics, step counts and an
//! [`Outcome`]). No I/O, no global state, no randomness: the same inputs give
//! the same bits.
//!
//! For many runs, [`run_batch`] integrates them side by side in SIMD lanes
//! (8 with AVX-512, 4 with AVX2, chosen at run time: [`LaneWidth`]), each
//! lane with its own time, steps and outcome, refilled as soon as its run
//! ends. The model, the stepper's arithmetic and the observables are
//! written once over [`lanes::Real`], so every lane computes exactly the
//! bits [`simulate()`] computes for its run.
//!
//! Brief overview of the modules:
//! - [`orbit`]: circular orbit, J2 nodal precession, draconic rate;
//! - [`field`]: the centred dipole and its rate along the orbit;
//! - [`torques`]: gravity gradient, residual dipole, eddy currents;
//! - [`dynamics`]: Euler's equations and quaternion kinematics;
//! - [`integrator`]: DOP853 with step-size control;
//! - [`initial`]: flat-spin initial states and the dodecahedron directions;
//! - [`observables`], [`stats`]: what a run records;
//! - [`lanes`]: the number type of the hot loop (one `f64`, or lanes of them);
//! - [`kernel`]: the whole right-hand side in lanes;
//! - [`trig`]: despin's own sine, cosine and arc tangent, in lanes;
//! - [`mod@simulate`]: the run loop, over lanes;
//! - [`batch`]: lane widths, run-time dispatch, batches of runs.
//!
//! ```
//! use engine::{Params, RunConfig, initial::flat_spin, simulate};
//! let params = Params::typical();
//! let y0 = flat_spin(&params.orbit, 30.0, 120.0, 2.0);
//! let config = RunConfig { horizon_days: 0.5, ..RunConfig::default() };
//! let run = simulate(&params, &y0, &config);
//! assert!(run.outcome.is_completed());
//! assert!((run.samples[0].omega_ratio - 33.4).abs() < 0.1);
//! ```

pub mod attitude;
pub mod batch;
pub mod body;
pub mod constants;
pub mod dynamics;
pub mod field;
pub mod initial;
pub mod integrator;
pub mod kernel;
pub mod lanes;
pub mod model;
pub mod observables;
pub mod orbit;
pub mod simulate;
pub mod stats;
pub mod torques;
pub mod trig;

pub use batch::{Kernel, LaneWidth, run_batch, run_batch_parking, time_kernel};
pub use body::Body;
pub use dynamics::{Params, ParamsError, StateVector};
pub use field::{DipoleField, DipoleKind};
pub use model::ModelSwitches;
pub use orbit::{Orbit, OrbitElements};
pub use simulate::{Outcome, ParkedRun, RunConfig, RunInput, RunResult, Work, simulate, simulate_observed};
