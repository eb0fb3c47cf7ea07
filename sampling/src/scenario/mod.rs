//! The scenario file: its serde structure, its validation, and its
//! expansion into runs.
//!
//! Every error names the file, the line and the key (`file:line: key: what`).
//! Unknown keys are errors (a misspelt key silently ignored would change a
//! published result).
//!
//! ## How a scenario becomes runs
//!
//! A scenario has one or more cells (`[[cells]]`, or the base alone). In
//! each cell, every number is fixed, a factorial dimension (`levels`) or a
//! distribution. The design decides how they become runs:
//! - `factorial`: every combination of levels (the first factor slowest, in
//!   the order of [`crate::Factor::ALL`]); distributions are drawn per run;
//! - `monte-carlo`: `runs` points, every uncertain number drawn from the
//!   run's own stream (levels uniformly among them);
//! - `latin-hypercube`: `runs` points, each uncertain number's unit
//!   coordinate stratified into `runs` equal strata (one point per stratum),
//!   mapped through the distribution's quantile function;
//! - `sobol`: `runs` Owen-scrambled Sobol' points, mapped likewise;
//! - `saltelli`: the cross-design of Sobol' sensitivity, `runs` base points
//!   each giving the rows A, B and A_B^i (i = 1..k) of Saltelli (2010), one
//!   A_B^i per input of [`Plan::saltelli_inputs`]: an isotropic
//!   direction is one input (both its coordinates come from B), so a study
//!   says how much the moment's direction matters, not its polar angle and
//!   azimuth apart.
//!
//! Each design point is crossed with the initial-direction set (the 20
//! dodecahedron vertices, a Fibonacci lattice, or one fixed direction);
//! `isotropic` directions are uncertain inputs instead (two unit coordinates).
//!
//! ## Invalid draws
//!
//! Fixed values and levels are checked at parse time: an impossible body is
//! refused with its key. A random draw that gives an impossible body (an
//! inertia breaking the triangle inequality, say) is re-drawn from the run's
//! own stream, so the expansion stays a pure function of (scenario, run):
//! up to 1000 times; a scenario whose draws fail that often is refused at
//! parse time. For the Latin hypercube and Sobol' designs, the re-drawn
//! run leaves its stratum, which `RunSpec::redraws` records.
//!
//! One type per stage, each module using only those before it:
//! - [`file`](mod@file): [`ScenarioFile`], the file as written (serde only);
//! - `error`: [`ScenarioError`] and the one span-based lookup of keys;
//! - `expand`: a cell's factors, designs and runs;
//! - `checks`: what is refused, with its key;
//! - [`shape`]: `[body.shape]`, the facets radiation pushes;
//! - [`population`]: a table's rows made cells;
//! - [`plan`]: [`Plan`], the checked scenario, numbering its runs;
//! - [`growth`]: which plans can take more runs.

mod checks;
mod correlations;
mod error;
mod expand;
pub mod file;
pub mod growth;
pub mod plan;
pub mod population;
pub mod shape;

pub use plan::{MAX_RUNS, Plan, SaltelliInput};

/// The group name of the aggregate over every group in the tables
/// (analysis's `tables::ALL`): no scenario, cell or object may take it.
pub const AGGREGATE_GROUP: &str = "all";

/// Why a group may not be named [`AGGREGATE_GROUP`].
pub(crate) fn reserved_group_message() -> String {
    format!("`{AGGREGATE_GROUP}` names the aggregate of every group in the tables; choose another name")
}
pub use error::{ScenarioError, line_of_key, value_span};
pub use file::*;
pub use growth::{Size, with_count};
pub use population::ObjectInfo;
