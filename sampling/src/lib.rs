//! # despin sampling
//!
//! Scenario files and their expansion into fully specified runs. A scenario
//! (TOML, every key in docs/scenario-format.md) says what the satellites are and how their initial
//! states are chosen; [`Scenario::runs`] expands it into [`RunSpec`]s, pure
//! data that the engine integrates one by one.
//!
//! The data flows one way, one type per stage:
//! - [`scenario::format`]: the file as parsed (serde only; every kind,
//!   direction and selection an enum);
//! - the checks (`scenario::checks`, in one place): what [`Scenario::parse`]
//!   refuses, with file, line and key;
//! - the designs (`scenario::expand`): cells, factorial crossing, Monte
//!   Carlo, Latin hypercube, Sobol' and Saltelli points, each uncertain
//!   quantity a [`Factor`];
//! - the plan: [`Scenario::runs`] and [`Scenario::run`], giving [`RunSpec`]s,
//!   plain serialisable data (orbit, body, field, switches, initial state,
//!   integrator settings, group, seed, factor values and design position)
//!   that the runner validates once through the engine's constructor.
//!
//! Brief overview: [`scenario`] (the format, its checks, its expansion),
//! [`factor`] (the factors and their values), [`spec`] (one run),
//! [`distribution`], [`directions`], [`seeds`] (the per-run streams),
//! [`embedded`] (the scenarios built into the binary).

pub mod directions;
pub mod distribution;
pub mod embedded;
pub mod factor;
pub mod scenario;
pub mod seeds;
pub mod spec;

pub use factor::{Factor, FactorValue, Value};
pub use scenario::{AGGREGATE_GROUP, MAX_RUNS, Scenario, ScenarioError, Size, with_count};
pub use spec::{DesignPosition, RunSpec, SaltelliPosition, SaltelliRow};
