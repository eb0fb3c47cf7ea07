//! # despin sampling
//!
//! Scenario files and their expansion into fully specified runs. A scenario
//! (TOML, see DESIGN.md) says what the satellites are and how their initial
//! states are chosen; [`Scenario::runs`] expands it into [`RunSpec`]s, pure
//! data that the engine integrates one by one.
//!
//! This first version reads the fixed-value subset of the format: every
//! number a plain value, the initial direction of K fixed or the 20
//! dodecahedron directions. Factorial `levels`, distributions and the
//! random designs are refused with a message saying so.
//!
//! Brief overview: [`scenario`] (the file format and its validation),
//! [`embedded`] (the scenarios built into the binary), [`RunSpec`] (one run).

pub mod directions;
pub mod distribution;
pub mod embedded;
pub mod scenario;
pub mod seeds;

pub use scenario::{RunSpec, Scenario, ScenarioError};
