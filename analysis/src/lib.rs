//! # despin analysis
//!
//! What turns runs into files and answers. This first version holds
//! [`io`]: the Arrow IPC files despin writes (the trajectory of one run),
//! with the schema metadata that makes every file citable, written to a
//! temporary name and renamed so that nothing half-written is ever left.
//! Classification and statistics come with the analysis issue.

pub mod io;
pub mod runs;
