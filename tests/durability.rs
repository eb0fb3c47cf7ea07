//! A campaign loses only the runs in flight: every finished run is in the
//! journal the moment it finishes, so a `kill -9` at any moment, a torn
//! journal record, or a disk that stops taking writes costs at most the
//! runs that were running; a live campaign's directory is locked.

mod common;

use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{TYPICAL, despin, temp_dir};

/// 40 runs of 0.3 years each (about 0.1 s apiece on one lane).
fn scenario() -> String {
    format!(
        "name = \"dur\"\nseed = 11\nhorizon_years = 0.3\n{TYPICAL}[initial]\nomega_deg_s = 2.0\ndirection = {{ fibonacci = 40 }}\n"
    )
}

fn ok(out: &Output) {
    assert!(out.status.success(), "despin failed: {}", String::from_utf8_lossy(&out.stderr));
}

/// One worker on one lane: at most one run in flight.
fn start(dir: &Path, out: &str, resume: bool) -> Child {
    let mut args = vec!["run", "s.toml", "-o", out, "--threads", "1", "--lanes", "1"];
    if resume {
        args.push("--resume");
    }
    Command::new(env!("CARGO_BIN_EXE_despin"))
        .args(&args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Runs finished in `out` as `despin status` reports them.
fn finished(dir: &Path, out: &str) -> u64 {
    let status = despin(&["status", out], dir);
    let text = String::from_utf8_lossy(&status.stdout);
    text.split("runs finished")
        .next()
        .and_then(|s| s.trim().rsplit(' ').next())
        .and_then(|s| s.split('/').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

/// (computed, resumed) from the closing line of a run.
fn counts(out: &Output) -> (u64, u64) {
    let err = String::from_utf8_lossy(&out.stderr);
    let line =
        err.lines().find(|l| l.contains(" computed, ")).unwrap_or_else(|| panic!("no counts in {err}"));
    let number = |s: &str| s.trim().split(' ').next().unwrap().parse::<u64>().unwrap();
    let inside = line.split('(').nth(1).unwrap();
    let (computed, resumed) = inside.split_once(" computed, ").unwrap();
    (number(computed), number(resumed))
}

fn wait_for(what: &str, mut done: impl FnMut() -> bool) {
    let deadline = Instant::now() + Duration::from_secs(120);
    while !done() {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn a_kill_at_any_moment_loses_only_the_run_in_flight() {
    let dir = temp_dir("journal-kill");
    std::fs::write(dir.join("s.toml"), scenario()).unwrap();
    ok(&despin(&["run", "s.toml", "-o", "reference"], &dir));

    // Kill it three times, each time after a few more runs have finished;
    // every run that had finished by the kill is kept.
    let mut before = 0;
    for (round, at_least) in [3, 12, 25].into_iter().enumerate() {
        let mut child = start(&dir, "killed", round > 0);
        wait_for("runs to finish", || finished(&dir, "killed") >= at_least);
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let kept = finished(&dir, "killed");
        assert!(kept >= at_least.max(before), "round {round}: {kept} runs kept, {at_least} had finished");
        assert!(!dir.join("killed/runs.arrow").exists(), "killed before the end");
        before = kept;
    }
    // A record torn by a crash mid-write is dropped, and only its run redone.
    let journal = dir.join("killed/journal.bin");
    let bytes = std::fs::read(&journal).unwrap();
    assert!(!bytes.is_empty(), "the journal holds the finished runs");
    std::fs::write(&journal, &bytes[..bytes.len() - 100]).unwrap();
    assert_eq!(finished(&dir, "killed"), before - 1, "the torn record no longer counts");

    let out = despin(&["run", "s.toml", "-o", "killed", "--threads", "1", "--resume"], &dir);
    ok(&out);
    let (computed, resumed) = counts(&out);
    assert_eq!(
        (computed, resumed),
        (40 - (before - 1), before - 1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("torn record"));
    assert_eq!(
        std::fs::read(dir.join("reference/runs.arrow")).unwrap(),
        std::fs::read(dir.join("killed/runs.arrow")).unwrap()
    );
    assert!(!journal.exists(), "a finished campaign leaves no journal");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_second_run_into_a_live_campaign_is_refused() {
    let dir = temp_dir("journal-lock");
    std::fs::write(dir.join("s.toml"), scenario()).unwrap();
    let mut child = start(&dir, "live", false);
    wait_for("the first run to start", || finished(&dir, "live") >= 1);
    for resume in [false, true] {
        let mut args = vec!["run", "s.toml", "-o", "live"];
        if resume {
            args.push("--resume");
        }
        let out = despin(&args, &dir);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("live: another despin is writing this campaign"), "{err}");
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // The lock dies with its process: the campaign resumes.
    ok(&despin(&["run", "s.toml", "-o", "live", "--resume"], &dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_disk_that_stops_taking_writes_is_a_clear_error_and_loses_nothing_finished() {
    let dir = temp_dir("journal-full");
    std::fs::write(dir.join("s.toml"), scenario()).unwrap();
    ok(&despin(&["run", "s.toml", "-o", "reference"], &dir));
    // No file of the campaign may grow past 40 kB: the journal fills up
    // after a few runs, as on a full disk (the write fails with EFBIG
    // instead of ENOSPC, through the same path).
    let mut child = Command::new(env!("CARGO_BIN_EXE_despin"));
    child.args(["run", "s.toml", "-o", "full", "--threads", "1"]).current_dir(&dir);
    unsafe {
        child.pre_exec(|| {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let limit = libc::rlimit { rlim_cur: 40_000, rlim_max: 40_000 };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let out = child.output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("full/journal.bin: File too large"), "{err}");
    assert!(err.contains("every run finished before it is kept") && err.contains("--resume"), "{err}");
    let kept = finished(&dir, "full");
    assert!(kept >= 2, "the runs journaled before the disk filled are kept ({kept})");
    assert!(!dir.join("full/runs.arrow").exists());

    let out = despin(&["run", "s.toml", "-o", "full", "--resume"], &dir);
    ok(&out);
    assert_eq!(counts(&out), (40 - kept, kept));
    assert_eq!(
        std::fs::read(dir.join("reference/runs.arrow")).unwrap(),
        std::fs::read(dir.join("full/runs.arrow")).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_unwritable_campaign_directory_is_refused_with_its_path() {
    let dir = temp_dir("journal-unwritable");
    std::fs::write(dir.join("s.toml"), scenario()).unwrap();
    std::fs::write(dir.join("a-file"), "not a directory").unwrap();
    for (out_dir, said) in [
        ("a-file/out", "despin: a-file: is a file, not a directory (-o names a directory)"),
        ("/proc/despin-out", "despin: /proc/despin-out/chunks: "),
    ] {
        let out = despin(&["run", "s.toml", "-o", out_dir], &dir);
        assert_eq!(out.status.code(), Some(2), "{out_dir}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with(said), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_campaign_without_a_terminal_logs_a_line_every_5_percent() {
    let dir = temp_dir("progress-lines");
    std::fs::write(dir.join("s.toml"), scenario().replace("horizon_years = 0.3", "horizon_years = 0.02"))
        .unwrap();
    let out = despin(&["run", "s.toml", "-o", "c"], &dir);
    ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| l.contains(" runs (") && l.contains("runs/min")).collect();
    let done: Vec<u64> = lines
        .iter()
        .map(|l| l.trim_start_matches("despin: ").split('/').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(done, (1..=20).map(|k| 2 * k).collect::<Vec<u64>>(), "{err}");
    let last = lines.last().unwrap();
    assert!(last.contains("40/40 runs (100%)") && last.contains("done, 0 failed |"), "{last}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn status_tells_a_live_campaign_from_a_killed_one_and_a_foreign_journal_is_refused() {
    let dir = temp_dir("status-live");
    std::fs::write(dir.join("s.toml"), scenario()).unwrap();
    let mut child = start(&dir, "c", false);
    wait_for("runs to finish", || finished(&dir, "c") >= 2);
    let live = String::from_utf8_lossy(&despin(&["status", "c"], &dir).stdout).into_owned();
    assert!(live.contains("running (a despin process holds its lock)"), "{live}");
    child.kill().unwrap();
    child.wait().unwrap();
    let dead = String::from_utf8_lossy(&despin(&["status", "c"], &dir).stdout).into_owned();
    assert!(dead.contains("stopped: no despin is running it"), "{dead}");
    assert!(dead.contains("`despin run c/scenario.toml -o c --resume` continues it"), "{dead}");
    // The journal of this campaign put into another's directory (seed 12)
    // is refused by name, and the other campaign's files are left as they are.
    std::fs::write(dir.join("t.toml"), scenario().replace("seed = 11", "seed = 12")).unwrap();
    ok(&despin(&["run", "t.toml", "-o", "other", "--chunk", "64"], &dir));
    let before = std::fs::read(dir.join("other/runs.arrow")).unwrap();
    std::fs::copy(dir.join("c/journal.bin"), dir.join("other/journal.bin")).unwrap();
    let out = despin(&["run", "t.toml", "-o", "other", "--resume"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("other/journal.bin: belongs to another campaign"), "{err}");
    assert_eq!(std::fs::read(dir.join("other/runs.arrow")).unwrap(), before);
    assert!(dir.join("other/journal.bin").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
