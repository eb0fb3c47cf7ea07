//! The commands, on top of the library: each reads its arguments, calls the
//! stages below and says what they did (through [`crate::notes::Notes`],
//! printing for the command line). The stages themselves print nothing.

pub mod analyze;
pub mod field;
pub mod merge;
pub mod plot;
pub mod run;
pub mod scenarios;
pub mod sensitivity;
pub mod simulate;
pub mod slurm;
pub mod status;
