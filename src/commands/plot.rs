//! `despin plot`: the figures of a trajectory file or a campaign directory.

use crate::Failure;
use crate::figures::*;
use std::path::{Path, PathBuf};

/// `path`, or where it is missing the table file `simulate -o path` wrote
/// ([`crate::commands::simulate::table_name`], Arrow or Parquet) if one
/// exists.
fn as_written(path: &Path) -> PathBuf {
    if path.exists() {
        return path.to_path_buf();
    }
    let arrow = crate::commands::simulate::table_name(path);
    [arrow.with_extension("parquet"), arrow]
        .into_iter()
        .rfind(|p| p.is_file())
        .unwrap_or_else(|| path.to_path_buf())
}

/// `despin plot INPUT [--orbits FILE] [--map X,Y] [--against OTHER]`: a
/// trajectory file (with its per-orbit statistics), a campaign directory, a
/// campaign's regime map over two factors, or two campaigns' regimes over
/// time in one figure.
pub fn plot_command(
    input: &Path,
    orbits: Option<&Path>,
    out: Option<&Path>,
    format: Format,
    map: Option<&str>,
    against: Option<&Path>,
) -> Result<(), Failure> {
    if let Some(other) = against {
        for dir in [input, other] {
            campaign_dir("--against", dir, "two campaigns are compared from their runs.arrow")?;
        }
        let written = plot_against(input, other, out, format)?;
        say_written(&written);
        return Ok(());
    }
    if let Some(factors) = map {
        campaign_dir("--map", input, "a map is drawn from a campaign's runs.arrow")?;
        let written = plot_map(input, factors, out, format)?;
        say_written(&written);
        return Ok(());
    }
    if orbits.is_some() && input.is_dir() {
        return Err(Failure::Input(format!(
            "--orbits: {} is a campaign; --orbits goes with a trajectory file",
            input.display()
        )));
    }
    // A trajectory named as `simulate -o` was given it (`-o run_0.5`
    // writes run_0.5.arrow).
    let (input, orbits) = (as_written(input), orbits.map(as_written));
    let (input, orbits) = (input.as_path(), orbits.as_deref());
    let per_orbit = match orbits {
        Some(path) => Some(analysis::io::read_table(path)?.1),
        None => None,
    };
    let written = if input.is_dir() {
        plot_campaign(input, out, format)?
    } else if input.is_file() && input.file_name().is_some_and(|n| n == "runs.arrow" || n == "runs.parquet") {
        // Not a trajectory: the campaign it belongs to.
        let dir = input.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        return Err(Failure::Input(format!(
            "{}: a campaign's runs, not a trajectory: `despin plot {}` draws the campaign",
            input.display(),
            dir.display()
        )));
    } else if input.is_file() {
        plot_run(input, per_orbit.as_deref(), out, format)?
    } else {
        return Err(Failure::Input(format!("{}: no such file or directory", input.display())));
    };
    say_written(&written);
    Ok(())
}

/// Refuses `dir` for `flag` unless it is a directory, saying `why` a
/// campaign is needed.
fn campaign_dir(flag: &str, dir: &Path, why: &str) -> Result<(), Failure> {
    if dir.is_dir() {
        return Ok(());
    }
    Err(Failure::Input(format!("{flag}: {} is not a campaign directory; {why}", dir.display())))
}

/// One line on stderr per figure file written.
pub fn say_written(written: &[PathBuf]) {
    for p in written {
        crate::errln!("despin: wrote {}", p.display());
    }
}
