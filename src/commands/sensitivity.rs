//! `despin sensitivity SCENARIO`: a Saltelli campaign run as `despin run`
//! runs it, then its Sobol' indices into DIR/sensitivity.arrow.

use sampling::scenario::Design;

use crate::campaign::{RunArgs, run_campaign};
use crate::notes::Note;
use crate::sensitivity::write_sensitivity;
use crate::{Failure, LoadedScenario, load_scenario};

/// `despin sensitivity SCENARIO [-o DIR]`.
pub fn sensitivity_command(args: &RunArgs) -> Result<(), Failure> {
    let out = &args.out;
    let text = run_sensitivity(args)?;
    args.notes.say(Note::Report(text));
    args.notes.summary(format!(
        "despin: wrote {} in {}",
        crate::aggregates::written(out, ["sensitivity.arrow"]).join(", "),
        out.display()
    ));
    Ok(())
}

/// Runs the Saltelli campaign `args` asks for (as `despin run` does), then
/// estimates its Sobol' indices into DIR/sensitivity.arrow; returns the
/// table and ranking to print.
pub fn run_sensitivity(args: &RunArgs) -> Result<String, Failure> {
    run_sensitivity_of(&load_scenario(&args.scenario)?, args)
}

/// [`run_sensitivity`] on a scenario already loaded.
pub fn run_sensitivity_of(loaded: &LoadedScenario, args: &RunArgs) -> Result<String, Failure> {
    let s = &loaded.scenario;
    if s.file().sampling.design != Design::Saltelli {
        return Err(Failure::Input(format!(
            "{}: sampling.design must be \"saltelli\" for Sobol' indices (it is \"{}\"); `despin run` writes Borgonovo's delta and the rank correlations of any design with two or more drawn inputs (sensitivity.arrow, rank_correlations.arrow)",
            loaded.source,
            s.file().sampling.design.name()
        )));
    }
    if s.group_count() > 1 {
        return Err(Failure::Input(format!(
            "{}: cells: a Saltelli design's indices are those of one population; run each cell as a scenario of its own",
            loaded.source
        )));
    }
    run_campaign(loaded, args)?;
    let (rows, info, _) = crate::aggregates::read_campaign(&args.out)?;
    let format = crate::campaign::directory::CampaignDir::at(&args.out).format(args.format);
    write_sensitivity(&args.out, &rows, &info, &loaded.text, s.file().seed, format, &args.notes)
}
