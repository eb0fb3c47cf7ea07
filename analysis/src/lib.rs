//! # despin analysis
//!
//! What turns runs into files and answers. So far:
//! - [`io`]: Arrow IPC files with the schema metadata that makes every file
//!   citable (trajectory and per-orbit tables), written to a temporary name
//!   and renamed so that nothing half-written is ever left;
//! - [`runs`]: the per-run table `runs.arrow`, written and read back;
//! - [`stats`]: Wilson intervals, Kaplan-Meier, quantiles, for the
//!   campaign tables;
//! - [`sensitivity`]: Sobol' indices (Saltelli 2010 first order, Jansen
//!   total) with bootstrap intervals, Spearman and PRCC.
//!
//! Regime classification and the aggregate tables come with the analysis
//! issue.

pub mod deceleration;
pub mod io;
pub mod outputs;
pub mod regimes;
pub mod report;
pub mod runs;
pub mod sensitivity;
pub mod stats;
pub mod tables;
