//! `despin`: the command line, and only that. Parses arguments (clap),
//! calls the library (`despin::...`), and maps every error to its exit
//! status in one place (`main`): 2 for bad usage or bad input, 1 for a
//! failure while running.

use std::path::PathBuf;
use std::process::ExitCode;

use analysis::io::TableFormat;
use clap::{Parser, Subcommand};
use despin::figures as plot;
use despin::{campaign, commands, slurm};
use sampling::embedded::DEFAULT_SCENARIO;

/// Predicts how defunct satellites end up rotating.
#[derive(Parser, Debug)]
#[command(name = "despin", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Integrates one run of a scenario and writes its full trajectory.
    Simulate {
        /// A scenario file, or the name of an embedded scenario (see `despin scenarios`).
        #[arg(default_value = DEFAULT_SCENARIO)]
        scenario: String,
        /// The run's index in the scenario's design (0-based).
        #[arg(long = "run", default_value_t = 0)]
        run: u64,
        /// Where to write the trajectory (an Arrow IPC file; a name ending
        /// in .parquet writes Parquet; .arrow is added to a name that ends
        /// in neither).
        #[arg(short = 'o', long = "output", default_value = "trajectory.arrow")]
        output: PathBuf,
        /// Also write the per-orbit statistics (in the trajectory's format;
        /// named as the trajectory is).
        #[arg(long = "orbits")]
        orbits: Option<PathBuf>,
        /// The files' format: arrow, parquet or both (default: as the
        /// output's extension says); the extension becomes .arrow/.parquet.
        #[arg(long, value_name = "arrow|parquet|both")]
        format: Option<TableFormat>,
        /// Also draw the run's figure (PNG and SVG beside the trajectory).
        #[arg(long)]
        plots: bool,
        /// Also record each torque at every sample (body-axis components,
        /// with the attitude quaternion, the Sun and the lit share) and its
        /// RMS over every orbit; with --plots, a figure of the torques.
        #[arg(long)]
        torques: bool,
    },
    /// Runs every run of a scenario (or of one shard) in parallel; writes DIR/runs.arrow.
    Run {
        /// A scenario file, or the name of an embedded scenario.
        #[arg(default_value = "quick")]
        scenario: String,
        /// The campaign directory.
        #[arg(short = 'o', long = "output", default_value = "despin-out")]
        output: PathBuf,
        #[command(flatten)]
        workers: Workers,
        /// Continue the campaign already in DIR (nothing finished is redone).
        #[arg(long)]
        resume: bool,
        /// Run only shard K of N: the runs whose index i has i mod N = K - 1.
        #[arg(long)]
        shard: Option<campaign::Shard>,
        /// Runs per chunk file: how finished runs are gathered on disk (a
        /// kill loses only the runs in flight, whatever the chunk: each run
        /// is journaled the moment it finishes).
        #[arg(long, default_value_t = campaign::DEFAULT_CHUNK)]
        chunk: u64,
        /// Also draw the campaign's figures into DIR/figures.
        #[arg(long)]
        plots: bool,
        #[command(flatten)]
        tables: Tables,
    },
    /// Merges finished shard directories into DIR, as an unsharded run would have written it.
    Merge {
        /// The merged campaign directory.
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
        /// The shard directories (all N of them).
        shards: Vec<PathBuf>,
        #[command(flatten)]
        tables: Tables,
    },
    /// Grows a finished Monte Carlo (or Sobol') campaign, keeping every run: as if run at the new size from the start.
    Extend {
        /// The campaign directory (unsharded, or merged).
        dir: PathBuf,
        /// The campaign's new run count (Sobol': a power of two).
        #[arg(long, conflicts_with = "draws_per_object", required_unless_present = "draws_per_object")]
        runs: Option<u64>,
        /// A population's new draws per object.
        #[arg(long)]
        draws_per_object: Option<u64>,
        #[command(flatten)]
        workers: Workers,
        #[command(flatten)]
        tables: Tables,
    },
    /// Runs a Saltelli scenario and writes Sobol' indices to DIR/sensitivity.arrow.
    Sensitivity {
        /// A scenario file or embedded name with sampling.design = "saltelli".
        scenario: String,
        /// The campaign directory.
        #[arg(short = 'o', long = "output", default_value = "despin-sensitivity")]
        output: PathBuf,
        #[command(flatten)]
        workers: Workers,
        /// Continue the campaign already in DIR.
        #[arg(long)]
        resume: bool,
        /// Also draw the indices and the campaign's figures into DIR/figures.
        #[arg(long)]
        plots: bool,
        #[command(flatten)]
        tables: Tables,
    },
    /// Recomputes the aggregate tables of a campaign from DIR/runs.arrow alone.
    Analyze {
        /// The campaign directory.
        dir: PathBuf,
        #[command(flatten)]
        tables: Tables,
    },
    /// Writes (and with --submit, submits) a campaign as a Slurm array job plus a merge job.
    Slurm(slurm::SlurmArgs),
    /// Runs finished per shard and in all, failures, and whether the shards are ready to merge.
    Status {
        /// A campaign directory (local, one shard, or written by `despin slurm`).
        dir: PathBuf,
    },
    /// Draws figures (PNG, SVG) of a trajectory file or of a campaign directory.
    Plot {
        /// A trajectory file (from simulate) or a campaign directory (with runs.arrow).
        input: PathBuf,
        /// The run's per-orbit statistics (from `simulate --orbits`): omega and
        /// the angles drawn as per-orbit envelopes rather than samples.
        #[arg(long)]
        orbits: Option<PathBuf>,
        /// Where the figures go (default: beside the trajectory, or DIR/figures).
        #[arg(short = 'o', long = "output")]
        output: Option<PathBuf>,
        /// Which files to write.
        #[arg(long, value_enum, default_value = "both")]
        format: plot::Format,
        /// A regime map of a campaign over two factor columns of its
        /// runs.arrow (or the inputs every run has: cell, moment_x, f_xx,
        /// ...), as FACTOR_X,FACTOR_Y: each regime's probability per cell
        /// (figures/regime_map) and DIR/regime_map.arrow.
        #[arg(long, value_name = "FACTOR_X,FACTOR_Y")]
        map: Option<String>,
        /// Another campaign directory: the shares of each regime over time
        /// of both in one figure (figures/regimes_against), this one solid
        /// and OTHER dashed, e.g. a scenario under the dipole against the
        /// same under IGRF-14.
        #[arg(long, value_name = "OTHER", conflicts_with_all = ["map", "orbits"])]
        against: Option<PathBuf>,
    },
    /// The geomagnetic field as the engine sees it at a point (IGRF-14 or the dipole).
    Field(despin::field::FieldArgs),
    /// Lists the embedded scenarios, or prints one's text (to copy and change).
    Scenarios {
        /// Print this embedded scenario's (or objects table's) text
        /// (`despin scenarios quick` is `despin scenarios --show quick`).
        #[arg(value_name = "NAME", conflicts_with = "show")]
        name: Option<String>,
        /// Print this embedded scenario's (or objects table's) text.
        #[arg(long, value_name = "NAME")]
        show: Option<String>,
    },
}

/// How many runs at once: the worker threads and the SIMD lanes of each,
/// as every command that integrates a campaign takes them.
#[derive(clap::Args, Debug)]
struct Workers {
    /// Worker threads, at least 1 (default: all cores; more than four a
    /// core are brought down to four a core, with a warning).
    #[arg(long, value_parser = at_least_one)]
    threads: Option<usize>,
    /// Runs integrated side by side in SIMD lanes per thread: auto (the
    /// widest this CPU has), 1, 4 (AVX2) or 8 (AVX-512). Speed only:
    /// every width writes the same bytes.
    #[arg(long, default_value = "auto")]
    lanes: engine::LaneWidth,
}

/// The table files' format, as every command that writes tables takes it.
#[derive(clap::Args, Debug)]
struct Tables {
    /// Table files: arrow (Arrow IPC), parquet, or both (the same columns
    /// and provenance). runs.arrow is always written. Default: the format
    /// the campaign remembers (arrow for a new one); a format given is
    /// remembered, and the files of a format dropped are removed (and
    /// named).
    #[arg(long, value_name = "arrow|parquet|both")]
    format: Option<TableFormat>,
}

/// A count of at least 1 (`--threads 0` would mean "all cores" to the
/// thread pool; leaving the option out says that).
fn at_least_one(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1 (leave --threads out for all cores)".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}

fn main() -> ExitCode {
    // A panic is a defect; the user sees one line that says so, never a
    // backtrace (RUST_BACKTRACE asks for one, for a developer).
    if std::env::var_os("RUST_BACKTRACE").is_none() {
        std::panic::set_hook(Box::new(|info| {
            if analysis::io::reading_untrusted() {
                // A reader of a malformed file fell over; the caller refuses
                // the file by name.
                return;
            }
            let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
            let what = despin::campaign::pipeline::panic_message(info.payload());
            despin::errln!("despin: internal error{at}: {what} (a defect in despin: please report it)");
        }));
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate { scenario, run, output, orbits, format, plots, torques } => {
            commands::simulate::simulate_command(&scenario, run, &output, orbits.as_deref(), format, torques)
                .and_then(|(written, per_orbit)| {
                    if plots {
                        let figures =
                            plot::plot_run(&written[0], Some(&[per_orbit]), None, plot::Format::Both)?;
                        commands::plot::say_written(&figures);
                    }
                    Ok(())
                })
        }
        Command::Run { scenario, output, workers, resume, shard, chunk, plots, tables } => {
            let sharded = shard.is_some_and(|s| s.n > 1);
            commands::run::run_command(&campaign::RunArgs {
                threads: workers.threads,
                resume,
                shard,
                chunk,
                lanes: workers.lanes,
                format: tables.format,
                ..campaign::RunArgs::new(&scenario, &output)
            })
            .and_then(|_| {
                if plots && !sharded {
                    commands::plot::plot_command(&output, None, None, plot::Format::Both, None, None)
                } else {
                    Ok(())
                }
            })
        }
        Command::Extend { dir, runs, draws_per_object, workers, tables } => {
            let extent = match (runs, draws_per_object) {
                (Some(n), _) => campaign::grow::Extent::Runs(n),
                (None, Some(n)) => campaign::grow::Extent::DrawsPerObject(n),
                (None, None) => unreachable!("clap requires one"),
            };
            let args = campaign::RunArgs {
                threads: workers.threads,
                lanes: workers.lanes,
                format: tables.format,
                ..campaign::RunArgs::new("", &dir)
            };
            campaign::grow::extend_command(extent, &args)
        }
        Command::Merge { output, shards, tables } => {
            commands::merge::merge_command(&output, &shards, tables.format)
        }
        Command::Sensitivity { scenario, output, workers, resume, plots, tables } => {
            let args = campaign::RunArgs {
                threads: workers.threads,
                lanes: workers.lanes,
                resume,
                format: tables.format,
                ..campaign::RunArgs::new(&scenario, &output)
            };
            commands::sensitivity::sensitivity_command(&args).and_then(|_| {
                if plots {
                    commands::plot::plot_command(&output, None, None, plot::Format::Both, None, None)
                } else {
                    Ok(())
                }
            })
        }
        Command::Analyze { dir, tables } => commands::analyze::analyze_command(&dir, tables.format),
        Command::Slurm(args) => commands::slurm::slurm_command(&args),
        Command::Field(args) => commands::field::field_command(&args),
        Command::Status { dir } => commands::status::status_command(&dir),
        Command::Plot { input, orbits, output, format, map, against } => commands::plot::plot_command(
            &input,
            orbits.as_deref(),
            output.as_deref(),
            format,
            map.as_deref(),
            against.as_deref(),
        ),
        Command::Scenarios { name, show } => match name.or(show) {
            None => {
                commands::scenarios::list();
                Ok(())
            }
            Some(name) => commands::scenarios::show(&name),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            despin::errln!("despin: {}", failure.message());
            ExitCode::from(failure.exit_status())
        }
    }
}
