//! # despin analysis
//!
//! What turns runs into the answers users came for, and into files:
//! - [`regimes`]: a run's motion classified window by window into the
//!   final regimes of docs/model.md, from its per-orbit statistics (the rules and
//!   the reasons for every threshold are there);
//! - [`deceleration`]: when the exponential braking ends, and its e-folding
//!   time;
//! - [`tables`]: the campaign aggregates from the rows of runs.arrow alone
//!   (regime probabilities with Wilson intervals, over time, deceleration
//!   and settling summaries with Kaplan-Meier, the paper's cross tables,
//!   rank correlations), and [`report`], the same as terminal text;
//! - [`outputs`]: the per-run outputs sensitivity measures look at, and what
//!   is done with failed and censored runs;
//! - [`sensitivity`]: Sobol' indices (Saltelli 2010 first order, Jansen
//!   total) with bootstrap intervals, Spearman and PRCC;
//! - [`groups`]: a group's key taken apart, and the name a reader sees
//!   (the same in the printed tables and the figures, with units);
//! - [`stats`]: Wilson intervals, Kaplan-Meier, quantiles;
//! - [`io`] and [`runs`]: Arrow IPC files with the schema metadata that makes
//!   every file citable, written to a temporary name and renamed, and the
//!   per-run table runs.arrow, written and read back.

pub mod deceleration;
pub mod groups;
pub mod io;
pub mod outputs;
pub mod regimes;
pub mod report;
pub mod runs;
pub mod sensitivity;
pub mod stats;
pub mod tables;
