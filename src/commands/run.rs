//! `despin run`: a campaign, or one shard of it.

use crate::campaign::{RunArgs, run_campaign};
use crate::{Failure, load_scenario};

/// `despin run`: prepares or resumes the campaign directory, integrates
/// every run not yet finished, and writes runs.arrow and (unsharded) the
/// aggregate tables.
pub fn run_command(args: &RunArgs) -> Result<(), Failure> {
    run_campaign(&load_scenario(&args.scenario)?, args)
}
