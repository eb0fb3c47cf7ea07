//! Progress of a campaign on stderr: runs done, runs per minute, ETA,
//! failures and the running tally of final regimes. On a terminal, a bar
//! (indicatif) that moves with every finished run; otherwise (a log file,
//! a Slurm job's output) a line every 5% of the runs and at the end, so
//! logs show how a campaign went. A library caller may instead ask for
//! nothing, or for the counts in a [`Snapshot`] it shows itself (the
//! Python package's notebook bar).

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use analysis::regimes::Regime;
use analysis::runs::RunRow;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How a campaign shows its progress.
#[derive(Clone, Debug, Default)]
pub enum ProgressMode {
    /// A bar on a terminal, else a line every 5% on stderr (the command line).
    #[default]
    Auto,
    /// Nothing.
    Silent,
    /// The counts kept in a snapshot for the caller to show.
    Shared(Arc<Mutex<Snapshot>>),
}

/// The counts of a campaign as it goes, for a caller to show.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Snapshot {
    /// Runs done (computed or found on disk).
    pub done: u64,
    /// Runs of the shard.
    pub total: u64,
    /// Runs failed.
    pub failed: u64,
    /// Rate, ETA, failures and the regime tally, as the command line shows them.
    pub summary: String,
}

/// Where the progress goes.
enum Display {
    /// A bar on a terminal.
    Bar(ProgressBar),
    /// A line every `every` runs, the last one written at `logged`.
    Lines { every: u64, logged: u64 },
    /// Nowhere.
    Silent,
    /// Into the caller's snapshot.
    Shared(Arc<Mutex<Snapshot>>),
}

/// The counts behind the progress display.
pub struct Progress {
    display: Display,
    start: Instant,
    /// Runs of the shard.
    pub total: u64,
    /// Runs done (computed or found on disk).
    pub done: u64,
    /// Runs computed by this process.
    pub computed: u64,
    /// Runs failed.
    pub failed: u64,
    tally: [u64; Regime::ALL.len()],
}

impl Progress {
    /// Progress over `total` runs, shown as `mode` asks ([`ProgressMode::Auto`]:
    /// a bar if stderr is a terminal, lines if not).
    pub fn new(total: u64, mode: &ProgressMode) -> Self {
        let display = if let ProgressMode::Shared(s) = mode {
            Display::Shared(s.clone())
        } else if matches!(mode, ProgressMode::Silent) {
            Display::Silent
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("despin {bar:30.cyan/blue} {pos}/{len} runs | {msg}")
                    .expect("a valid template")
                    .progress_chars("=> "),
            );
            Display::Bar(bar)
        } else {
            Display::Lines { every: total.div_ceil(20).max(1), logged: 0 }
        };
        Progress {
            display,
            start: Instant::now(),
            total,
            done: 0,
            computed: 0,
            failed: 0,
            tally: [0; Regime::ALL.len()],
        }
    }

    /// Counts a finished run; `computed` if this process integrated it.
    pub fn add(&mut self, row: &RunRow, computed: bool) {
        self.done += 1;
        self.computed += computed as u64;
        self.failed += !row.is_ok() as u64;
        if let Some(r) = row.regime {
            self.tally[r.index()] += 1;
        }
    }

    /// Seconds since the start.
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Rate, ETA, failures and the regime tally.
    fn summary(&self) -> String {
        let minutes = self.elapsed() / 60.0;
        let rate = self.computed as f64 / minutes.max(1e-9);
        let left = self.total - self.done;
        let eta = if left == 0 {
            "done".to_string()
        } else if self.computed == 0 {
            "ETA -".to_string()
        } else {
            format!("ETA {:.1} min", left as f64 / rate)
        };
        let regimes: Vec<String> = Regime::ALL
            .iter()
            .zip(self.tally)
            .filter(|(_, n)| *n > 0)
            .map(|(r, n)| format!("{} {n}", r.short()))
            .collect();
        format!("{rate:.1} runs/min, {eta}, {} failed | {}", self.failed, regimes.join(", "))
    }

    /// Shows the counts: moves the bar, or writes a line when another 5%
    /// of the runs are done.
    pub fn show(&mut self) {
        let summary = self.summary();
        match &mut self.display {
            Display::Bar(bar) => {
                bar.set_position(self.done);
                bar.set_message(summary);
            }
            Display::Lines { every, logged } => {
                if self.done >= *logged + *every || (self.done == self.total && self.done > *logged) {
                    *logged = self.done;
                    let percent = 100 * self.done / self.total.max(1);
                    crate::errln!("despin: {}/{} runs ({percent}%), {summary}", self.done, self.total);
                }
            }
            Display::Silent => {}
            Display::Shared(shared) => {
                let snapshot = Snapshot { done: self.done, total: self.total, failed: self.failed, summary };
                *shared.lock().expect("the progress snapshot") = snapshot;
            }
        }
    }

    /// Ends the display: the bar gives way to the final line.
    pub fn finish(&mut self) {
        match &self.display {
            Display::Bar(bar) => {
                bar.finish_and_clear();
                let percent = 100 * self.done / self.total.max(1);
                crate::errln!("despin: {}/{} runs ({percent}%), {}", self.done, self.total, self.summary());
            }
            Display::Lines { .. } | Display::Silent | Display::Shared(_) => self.show(),
        }
    }
}
