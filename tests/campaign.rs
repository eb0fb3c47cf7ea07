//! `despin run` and `despin merge` end to end: the same bytes whatever the
//! threads, shards or interruptions; failures recorded; resumes refused
//! when they would mix campaigns.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use analysis::runs::read_runs;
use common::{TYPICAL, despin, temp_dir};

/// 20 short runs, and 20 more starved of steps so that they fail mid-run.
fn scenario(days: f64) -> String {
    format!(
        r#"name = "camp"
seed = 5
horizon_years = {}
{TYPICAL}[initial]
omega_deg_s = 2.0
direction = "dodecahedron"
[integrator]
averaging = "off"

[[cells]]
label = "ok"

[[cells]]
label = "starved"
integrator.max_steps = 50
"#,
        days / 365.25
    )
}

fn ok(out: &Output) {
    assert!(out.status.success(), "despin failed: {}", String::from_utf8_lossy(&out.stderr));
}

fn bytes(path: PathBuf) -> Vec<u8> {
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_run_is_the_same_steps_with_or_without_its_trajectory_and_in_simulate() {
    let dir = temp_dir("same-steps");
    std::fs::write(dir.join("plain.toml"), scenario(3.0)).unwrap();
    let text = format!("{}\n[output]\ntrajectories = [3]\n", scenario(3.0));
    std::fs::write(dir.join("traj.toml"), text).unwrap();
    ok(&despin(&["run", "plain.toml", "-o", "plain"], &dir));
    ok(&despin(&["run", "traj.toml", "-o", "traj"], &dir));
    let (plain, _) = analysis::runs::read_runs(&dir.join("plain/runs.arrow")).unwrap();
    let (traj, _) = analysis::runs::read_runs(&dir.join("traj/runs.arrow")).unwrap();
    assert_eq!(plain, traj, "writing a trajectory changed the runs");
    let out = despin(&["simulate", "plain.toml", "--run", "3", "-o", "t.arrow"], &dir);
    ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(": {} steps (", plain[3].steps)),
        "campaign: {} steps; simulate: {err}",
        plain[3].steps
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn runs_arrow_is_identical_across_threads_and_shards_and_records_failures() {
    let dir = temp_dir("identical");
    let text = format!("{}\n[output]\ntrajectories = [3, 25]\n", scenario(3.0));
    std::fs::write(dir.join("s.toml"), text).unwrap();
    ok(&despin(&["run", "s.toml", "-o", "one", "--threads", "1", "--chunk", "7"], &dir));
    ok(&despin(&["run", "s.toml", "-o", "two", "--threads", "2", "--chunk", "7"], &dir));
    let reference = bytes(dir.join("one/runs.arrow"));
    assert_eq!(reference, bytes(dir.join("two/runs.arrow")), "threads 1 and 2 differ");
    // A thread count far beyond the cores is brought down to four a core,
    // and said (100,000 threads ran for minutes before the first run).
    let out = despin(&["run", "s.toml", "-o", "many", "--threads", "100000"], &dir);
    ok(&out);
    let cores = std::thread::available_parallelism().unwrap().get();
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(said.contains(&format!("--threads 100000: this machine has {cores} cores")), "{said}");
    assert!(said.contains(&format!("using {}", 4 * cores)), "{said}");
    assert_eq!(reference, bytes(dir.join("many/runs.arrow")));
    // The chunk size is how work is saved, not what the result is.
    ok(&despin(&["run", "s.toml", "-o", "chunked", "--threads", "2", "--chunk", "3"], &dir));
    assert_eq!(reference, bytes(dir.join("chunked/runs.arrow")), "chunks of 3 and 7 differ");
    for table in ["regimes.arrow", "regimes_over_time.arrow", "deceleration.arrow"] {
        assert_eq!(bytes(dir.join("one").join(table)), bytes(dir.join("chunked").join(table)), "{table}");
    }

    for k in 1..=3 {
        let shard = format!("{k}/3");
        ok(&despin(&["run", "s.toml", "-o", &format!("shard{k}"), "--shard", &shard, "--chunk", "7"], &dir));
    }
    ok(&despin(&["merge", "-o", "merged", "shard2", "shard1", "shard3"], &dir));
    assert_eq!(reference, bytes(dir.join("merged/runs.arrow")), "merged shards differ");
    assert_eq!(bytes(dir.join("one/regimes.arrow")), bytes(dir.join("merged/regimes.arrow")));
    // A shard writes no aggregates of its own (they would describe a part),
    // nor do analyze and plot write them for it; merge does, for the whole.
    assert!(!dir.join("shard1/regimes.arrow").exists());
    for args in [&["analyze", "shard1"][..], &["plot", "shard1"], &["plot", "merged", "--against", "shard1"]]
    {
        let out = despin(args, &dir);
        let said = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {said}");
        assert!(
            said.contains("shard1: holds shard 1/3 of its campaign") && said.contains("despin merge"),
            "{said}"
        );
    }
    assert!(!dir.join("shard1/regimes.arrow").exists() && !dir.join("shard1/figures").exists());

    // The runs the scenario's [output] names write their trajectories, the
    // same whatever the threads or shards; a failed run's stops where it failed.
    for run in ["run-000003.arrow", "run-000025.arrow"] {
        let one = bytes(dir.join("one/trajectories").join(run));
        assert_eq!(one, bytes(dir.join("two/trajectories").join(run)));
        assert_eq!(one, bytes(dir.join("merged/trajectories").join(run)));
    }
    assert_eq!(std::fs::read_dir(dir.join("one/trajectories")).unwrap().count(), 2);
    let file = std::fs::File::open(dir.join("one/trajectories/run-000003.arrow")).unwrap();
    let reader = arrow::ipc::reader::FileReader::try_new(file, None).unwrap();
    assert_eq!(reader.schema().metadata()["despin.run_id"], "3");
    let samples: usize = reader.map(|b| b.unwrap().num_rows()).sum();
    assert_eq!(samples, 4, "t = 0, 1, 2, 3 days");

    let (rows, meta) = read_runs(&dir.join("one/runs.arrow")).unwrap();
    assert_eq!(meta["despin.seed"], "5");
    assert_eq!(rows.len(), 40);
    assert!(rows.iter().enumerate().all(|(i, r)| r.run_id == i as u64), "rows in run-index order");
    for r in &rows[..20] {
        assert_eq!((r.status.name(), r.group.as_str()), ("ok", "ok"));
        let w = r.final_omega_mean.unwrap();
        assert!(w > 30.0 && w < 33.5, "three days of braking from 33.4: {w}");
        assert!(r.steps > 1000);
    }
    for r in &rows[20..] {
        assert_eq!(r.status.name(), "failed");
        // Read back as data: the step limit, at the time the text gives.
        let error = r.error.clone().unwrap();
        assert!(
            matches!(error, analysis::runs::RunFailure::Stopped(engine::Outcome::StepLimit { .. })),
            "{error:?}"
        );
        assert!(error.to_string().contains("step limit"), "{error}");
        assert_eq!(r.final_omega_mean, None);
    }
    // The summary names the failures.
    let out = despin(&["run", "s.toml", "-o", "three", "--chunk", "7"], &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("20 failed") && err.contains("run 20 failed: step limit"), "{err}");

    // Incomplete shard sets are refused.
    let out = despin(&["merge", "-o", "bad", "shard1", "shard2"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("every shard 1..3"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn runs_arrow_and_trajectories_are_identical_whatever_the_lane_width() {
    let dir = temp_dir("lanes");
    let text = format!("{}\n[output]\ntrajectories = [3, 25]\n", scenario(3.0));
    std::fs::write(dir.join("s.toml"), text).unwrap();
    ok(&despin(&["run", "s.toml", "-o", "scalar", "--lanes", "1", "--threads", "1"], &dir));
    let reference = bytes(dir.join("scalar/runs.arrow"));
    let widths = engine::LaneWidth::supported();
    for width in &widths {
        let name = width.to_string();
        let lanes = width.lanes().to_string();
        for threads in ["1", "2"] {
            let out = format!("{name}-{threads}");
            ok(&despin(&["run", "s.toml", "-o", &out, "--lanes", &lanes, "--threads", threads], &dir));
            assert_eq!(
                reference,
                bytes(dir.join(&out).join("runs.arrow")),
                "{name} lanes, {threads} threads"
            );
            for t in ["run-000003.arrow", "run-000025.arrow"] {
                let (a, b) =
                    (dir.join("scalar/trajectories").join(t), dir.join(&out).join("trajectories").join(t));
                assert_eq!(bytes(a), bytes(b), "{name}: {t}");
            }
        }
    }
    // The campaign's failures are there, whatever the width.
    let (rows, _) = read_runs(&dir.join("scalar/runs.arrow")).unwrap();
    assert_eq!(rows.iter().filter(|r| !r.is_ok()).count(), 20);
    // A width that is not one is refused before anything runs.
    let out = despin(&["run", "s.toml", "-o", "bad", "--lanes", "3"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown lane width \"3\""), "{err}");
    assert!(!dir.join("bad").exists(), "nothing is written for a bad option");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_campaign_killed_mid_way_and_resumed_equals_an_uninterrupted_one() {
    let dir = temp_dir("kill");
    std::fs::write(dir.join("s.toml"), scenario(40.0)).unwrap();
    ok(&despin(&["run", "s.toml", "-o", "reference", "--chunk", "2"], &dir));

    let mut child = Command::new(env!("CARGO_BIN_EXE_despin"))
        .args(["run", "s.toml", "-o", "killed", "--chunk", "2", "--threads", "1"])
        .current_dir(&dir)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let chunks = dir.join("killed/chunks");
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let n = std::fs::read_dir(&chunks)
            .map(|d| {
                d.filter(|e| e.as_ref().is_ok_and(|e| e.file_name().to_string_lossy().starts_with("chunk-")))
                    .count()
            })
            .unwrap_or(0);
        if n >= 3 {
            break;
        }
        assert!(Instant::now() < deadline, "no chunks appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!dir.join("killed/runs.arrow").exists(), "killed before the end");
    // Its tables are asked for: it is a campaign, not finished, and status
    // says how to go on (it was "no runs.arrow here (is it a campaign
    // directory written by `despin run`?)").
    let out = despin(&["analyze", "killed"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(
        said.contains(
            "killed: the campaign is not finished (it has no runs.arrow yet); `despin status killed`"
        ),
        "{said}"
    );

    // Resuming requires --resume, and refuses another scenario.
    let out = despin(&["run", "s.toml", "-o", "killed", "--chunk", "2"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
    std::fs::write(dir.join("other.toml"), scenario(40.0).replace("seed = 5", "seed = 6")).unwrap();
    let out = despin(&["run", "other.toml", "-o", "killed", "--chunk", "2", "--resume"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("refusing to resume") && err.contains("different scenario"), "{err}");
    // The same text expanding to another run count (a campaign of another
    // despin version) is refused and said so.
    let manifest = dir.join("killed/manifest.toml");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let runs_line = text.lines().find(|l| l.starts_with("runs = ")).unwrap().to_string();
    std::fs::write(&manifest, text.replace(&runs_line, "runs = 999")).unwrap();
    let out = despin(&["run", "s.toml", "-o", "killed", "--chunk", "2", "--resume"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("started with 999 runs") && err.contains("another version"), "{err}");
    std::fs::write(&manifest, text).unwrap();

    // A chunk damaged on disk is detected and redone.
    let first = chunks.join("chunk-000000.arrow");
    let data = std::fs::read(&first).unwrap();
    std::fs::write(&first, &data[..data.len() / 2]).unwrap();

    let out = despin(&["run", "s.toml", "-o", "killed", "--chunk", "2", "--resume"], &dir);
    ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("removed killed/chunks/chunk-000000.arrow (unreadable: ")
            && err.contains("its runs are redone"),
        "{err}"
    );
    let resumed: u64 = err
        .split(" computed, ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no resume count in {err}"));
    assert!(resumed >= 4, "finished chunks are not recomputed: {err}");
    assert_eq!(bytes(dir.join("reference/runs.arrow")), bytes(dir.join("killed/runs.arrow")));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sensitivity_runs_a_saltelli_campaign_and_ranks_the_tensor_first_for_braking() {
    let dir = temp_dir("sensitivity");
    let text = r#"name = "sens"
seed = 8
horizon_years = 0.00548
[sampling]
design = "saltelli"
runs = 32
[orbit]
altitude_km = 770
inclination_deg = { uniform = [85, 100] }
[body]
inertia_kg_m2 = [2750, 2570, 4070]
[body.magnetic_tensor]
kind = "spherical"
scale_s_m4 = { uniform = [62.5e4, 1.25e6] }
[body.residual_moment]
magnitude_a_m2 = { uniform = [0, 20] }
direction = "x"
[initial]
omega_deg_s = 2.0
direction = { rho_deg = 20, sigma_deg = 40 }
"#;
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let out = despin(&["sensitivity", "s.toml", "-o", "sens"], &dir);
    ok(&out);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("body.magnetic_tensor.scale_s_m4"), "{table}");
    let file = std::fs::File::open(dir.join("sens/sensitivity.arrow")).unwrap();
    let reader = arrow::ipc::reader::FileReader::try_new(file, None).unwrap();
    assert_eq!(reader.schema().metadata()["despin.seed"], "8");
    let batch = reader.into_iter().next().unwrap().unwrap();
    let names: Vec<String> = batch.schema().fields().iter().map(|f| f.name().clone()).collect();
    assert_eq!(
        names,
        [
            "output",
            "factor",
            "s1",
            "s1_low",
            "s1_high",
            "st",
            "st_low",
            "st_high",
            "n",
            "s1_given",
            "s1_given_low",
            "s1_given_high",
            "report_years",
            "delta",
            "delta_low",
            "delta_high"
        ]
    );
    let output = batch.column(0).as_any().downcast_ref::<arrow::array::StringArray>().unwrap().clone();
    let col =
        |i: usize| batch.column(i).as_any().downcast_ref::<arrow::array::Float64Array>().unwrap().clone();
    let factor = batch.column(1).as_any().downcast_ref::<arrow::array::StringArray>().unwrap().clone();
    let (s1, st) = (col(2), col(5));
    // Two days: every run is still braking, so the deceleration time (the
    // horizon for all) and the regime (decelerating for all) have no
    // variance and no indices; omega and the e-folding time do.
    let outputs: std::collections::BTreeSet<&str> = (0..batch.num_rows()).map(|i| output.value(i)).collect();
    assert_eq!(
        outputs.into_iter().collect::<Vec<_>>(),
        ["deceleration_efold_days", "final_omega_mean"],
        "{table}"
    );
    assert_eq!(batch.num_rows(), 6);
    for name in ["final_omega_mean", "deceleration_efold_days"] {
        let rows: Vec<usize> = (0..6).filter(|&i| output.value(i) == name).collect();
        let scale = *rows.iter().find(|&&i| factor.value(i) == "body.magnetic_tensor.scale_s_m4").unwrap();
        // The tensor decides the braking rate, so both outputs.
        for &i in &rows {
            if i != scale {
                assert!(st.value(scale) > st.value(i), "{name}: {table}");
            }
        }
        assert!(st.value(scale) > 0.8, "{name}: {table}");
        assert!(s1.value(scale) > 0.8 && s1.value(scale) < 1.1, "{name}: {table}");
        // From given data too, with an interval inside the pick-freeze one.
        let (given, low, high) = (col(9).value(scale), col(10).value(scale), col(11).value(scale));
        assert!(given > 0.8 && given < 1.05 && low <= given && given <= high, "{name}: {table}");
        assert!(high - low < col(4).value(scale) - col(3).value(scale), "{name}: {table}");
    }
    // The summary names what decides each output: the tensor, first.
    let decides = table.split("What decides each output").nth(1).expect("a ranking");
    for name in ["final_omega_mean", "deceleration_efold_days"] {
        let line = decides.lines().find(|l| l.trim_start().starts_with(name)).unwrap();
        let at = |factor: &str| line.find(factor).unwrap_or(usize::MAX);
        let tensor = at("body.magnetic_tensor.scale_s_m4 0.");
        assert!(tensor < at("orbit.") && tensor < at("body.residual"), "{line}");
    }
    // The indices are drawn, one panel per output.
    ok(&despin(&["plot", "sens", "--format", "svg"], &dir));
    let svg = std::fs::read_to_string(dir.join("sens/figures/sensitivity.svg")).unwrap();
    for text in ["final_omega_mean", "deceleration_efold_days", "body.magnetic_tensor.scale_s_m4", "Sobol"] {
        assert!(svg.contains(text), "no {text} in the sensitivity figure");
    }
    // An isotropic moment direction is one input: its two coordinates move
    // together, and the study names it as the direction.
    std::fs::write(dir.join("iso.toml"), text.replace("direction = \"x\"", "direction = \"isotropic\""))
        .unwrap();
    let out = despin(&["sensitivity", "iso.toml", "-o", "iso"], &dir);
    ok(&out);
    let file = std::fs::File::open(dir.join("iso/sensitivity.arrow")).unwrap();
    let batch = arrow::ipc::reader::FileReader::try_new(file, None).unwrap().next().unwrap().unwrap();
    let factor = batch.column(1).as_any().downcast_ref::<arrow::array::StringArray>().unwrap();
    let factors: std::collections::BTreeSet<&str> = (0..batch.num_rows()).map(|i| factor.value(i)).collect();
    assert_eq!(
        factors.into_iter().collect::<Vec<_>>(),
        [
            "body.magnetic_tensor.scale_s_m4",
            "body.residual_moment.direction",
            "body.residual_moment.magnitude_a_m2",
            "orbit.inclination_deg"
        ]
    );
    let (rows, _) = read_runs(&dir.join("iso/runs.arrow")).unwrap();
    assert_eq!(rows.len(), 32 * 6);
    // One population per study: cells are refused, before anything runs.
    std::fs::write(
        dir.join("cells.toml"),
        format!("{text}\n[[cells]]\nlabel = \"a\"\n[[cells]]\nlabel = \"b\"\norbit.altitude_km = 800\n"),
    )
    .unwrap();
    let out = despin(&["sensitivity", "cells.toml", "-o", "cells"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cells.toml") && err.contains("cells") && err.contains("one population"), "{err}");
    assert!(!dir.join("cells").exists());
    // A design that is not saltelli is refused plainly.
    std::fs::write(dir.join("mc.toml"), text.replace("saltelli", "monte-carlo")).unwrap();
    let out = despin(&["sensitivity", "mc.toml", "-o", "mc"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("saltelli"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn slurm_writes_scripts_and_status_follows_the_shards_to_the_merge() {
    let dir = temp_dir("status");
    std::fs::write(dir.join("s.toml"), scenario(1.0)).unwrap();
    let out = despin(&["slurm", "s.toml", "-o", "c", "--tasks", "3"], &dir);
    ok(&out);
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(printed.contains("sbatch --parsable") && printed.contains("--dependency=afterok:"), "{printed}");
    assert_eq!(std::fs::read_to_string(dir.join("c/scenario.toml")).unwrap(), scenario(1.0));
    let status = |dir: &Path| String::from_utf8_lossy(&despin(&["status", "c"], dir).stdout).into_owned();
    assert!(status(&dir).contains("0 of 3 shards started"), "{}", status(&dir));
    // Run the shards as the array tasks would (the scenario copy, --resume).
    for k in 1..=2 {
        let shard = format!("{k}/3");
        let out_dir = format!("c/shards/shard-{k}");
        ok(&despin(&["run", "c/scenario.toml", "-o", &out_dir, "--shard", &shard, "--resume"], &dir));
    }
    let s = status(&dir);
    assert!(
        s.contains("in 2 of 3 shards") && s.contains("shards [3] not started") && s.contains("not ready"),
        "{s}"
    );
    // The starved cell's runs fail: status counts them.
    assert!(!s.contains(", 0 failed;"), "{s}");
    ok(&despin(&["run", "c/scenario.toml", "-o", "c/shards/shard-3", "--shard", "3/3", "--resume"], &dir));
    assert!(status(&dir).contains("ready to merge"), "{}", status(&dir));
    ok(&despin(&["merge", "-o", "c", "c/shards/shard-1", "c/shards/shard-2", "c/shards/shard-3"], &dir));
    assert!(status(&dir).contains("merged into runs.arrow"), "{}", status(&dir));
    // Another scenario into the same directory is refused.
    std::fs::write(dir.join("other.toml"), scenario(2.0)).unwrap();
    let out = despin(&["slurm", "other.toml", "-o", "c", "--tasks", "3"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("holds another scenario"));
    // What sbatch would refuse at submission is refused here, before a file.
    for (option, value, expected) in [
        ("--time", "abc", "--time abc: not a Slurm time limit"),
        ("--time", "4h", "give minutes, MM:SS, HH:MM:SS"),
        ("--partition", "a b", "--partition \"a b\": a Slurm name is one word"),
    ] {
        let out = despin(&["slurm", "s.toml", "-o", "d", "--tasks", "3", option, value], &dir);
        assert_eq!(out.status.code(), Some(2));
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(expected),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!dir.join("d").exists());
    }
    ok(&despin(&["slurm", "s.toml", "-o", "d", "--tasks", "3", "--time", "1-12:00:00"], &dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Borgonovo's delta of a Monte Carlo campaign: rows in sensitivity.arrow
/// per report time and for the deceleration time's classes, the dummy
/// among them, the same bytes again from runs.arrow alone; the tensor,
/// which sets the braking rate, stands above the dummy's noise floor.
#[test]
fn a_monte_carlo_campaign_says_what_decides_the_regime_by_delta() {
    let dir = temp_dir("delta");
    let text = r#"name = "delta"
seed = 7
horizon_years = 1.0
[sampling]
design = "monte-carlo"
runs = 64
[orbit]
altitude_km = 770
inclination_deg = 98.3
[body]
inertia_kg_m2 = [2750, 2570, 4070]
[body.magnetic_tensor]
kind = "spherical"
scale_s_m4 = { uniform = [3e4, 1e6] }
[body.residual_moment]
magnitude_a_m2 = { uniform = [0, 30] }
direction = "isotropic"
[initial]
omega_deg_s = 0.5
direction = "isotropic"
"#;
    std::fs::write(dir.join("d.toml"), text).unwrap();
    // `despin sensitivity` is Sobol's; it says where this design's delta is.
    let out = despin(&["sensitivity", "d.toml", "-o", "s"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(said.contains("(it is \"monte-carlo\"); `despin run` writes Borgonovo's delta"), "{said}");
    let out = despin(&["run", "d.toml", "-o", "d"], &dir);
    ok(&out);
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(report.contains("What decides the regime (Borgonovo's delta"), "{report}");
    let path = dir.join("d/sensitivity.arrow");
    let first = bytes(path.clone());
    let file = std::fs::File::open(&path).unwrap();
    let batch = arrow::ipc::reader::FileReader::try_new(file, None).unwrap().next().unwrap().unwrap();
    let text_col = |n: &str| {
        batch.column_by_name(n).unwrap().as_any().downcast_ref::<arrow::array::StringArray>().unwrap().clone()
    };
    let real = |n: &str| {
        batch
            .column_by_name(n)
            .unwrap()
            .as_any()
            .downcast_ref::<arrow::array::Float64Array>()
            .unwrap()
            .clone()
    };
    let (output, factor) = (text_col("output"), text_col("factor"));
    let (years, delta, low, high, s1) =
        (real("report_years"), real("delta"), real("delta_low"), real("delta_high"), real("s1"));
    let inputs = [
        "body.magnetic_tensor.scale_s_m4",
        "body.residual_moment.magnitude_a_m2",
        "body.residual_moment.direction",
        "initial.direction",
        "dummy",
        "dummy_direction",
    ];
    let mut seen = std::collections::BTreeSet::new();
    for i in 0..batch.num_rows() {
        // Only delta rows here (no Sobol' indices without a Saltelli design).
        assert!(arrow::array::Array::is_null(&s1, i) && arrow::array::Array::is_valid(&delta, i), "row {i}");
        assert!(inputs.contains(&factor.value(i)), "{}", factor.value(i));
        assert!((0.0..=1.0).contains(&delta.value(i)), "row {i}");
        assert!(low.value(i) <= delta.value(i) && delta.value(i) <= high.value(i), "row {i}");
        seen.insert((
            output.value(i).to_string(),
            format!("{}", years.value(i)),
            factor.value(i).to_string(),
        ));
    }
    // Every input and the dummy at the horizon, and for the braking time.
    for input in inputs {
        assert!(seen.contains(&("regime".into(), "1".into(), input.into())), "{seen:?}");
        assert!(seen.contains(&("deceleration_days".into(), "1".into(), input.into())), "{seen:?}");
    }
    let row = |out: &str, f: &str| {
        (0..batch.num_rows()).find(|&i| output.value(i) == out && factor.value(i) == f).unwrap()
    };
    let (tensor, dummy) = (row("deceleration_days", inputs[0]), row("deceleration_days", "dummy"));
    // A direction's floor is its own dummy's: its cells hold fewer runs.
    let (numbers, directions) = (row("regime", "dummy"), row("regime", "dummy_direction"));
    assert!(delta.value(numbers) >= 0.0 && delta.value(directions) >= 0.0);
    assert!(delta.value(tensor) > high.value(dummy), "{report}");
    assert!(low.value(tensor) > delta.value(dummy), "{report}");
    // From runs.arrow alone, the same bytes.
    ok(&despin(&["analyze", "d"], &dir));
    assert_eq!(bytes(path.clone()), first);

    // The regime map over the tensor and |m|: a row per cell and regime,
    // every classified run in one cell, and the figure.
    let (x, y) = ("body.magnetic_tensor.scale_s_m4", "body.residual_moment.magnitude_a_m2");
    ok(&despin(&["plot", "d", "--map", &format!("{x},{y}")], &dir));
    assert!(dir.join("d/figures/regime_map.png").is_file() && dir.join("d/figures/regime_map.svg").is_file());
    let file = std::fs::File::open(dir.join("d/regime_map.arrow")).unwrap();
    let map = arrow::ipc::reader::FileReader::try_new(file, None).unwrap().next().unwrap().unwrap();
    let column = |n: &str| map.column_by_name(n).unwrap_or_else(|| panic!("no column {n}")).clone();
    let factor_x = column("factor_x");
    let factor_x = factor_x.as_any().downcast_ref::<arrow::array::StringArray>().unwrap();
    assert!((0..map.num_rows()).all(|i| factor_x.value(i) == x));
    let regime = column("regime");
    let regime = regime.as_any().downcast_ref::<arrow::array::StringArray>().unwrap();
    let (count, runs) = (column("count"), column("runs"));
    let count = count.as_any().downcast_ref::<arrow::array::UInt64Array>().unwrap();
    let runs = runs.as_any().downcast_ref::<arrow::array::UInt64Array>().unwrap();
    let first_regime = regime.value(0);
    let cells: Vec<usize> = (0..map.num_rows()).filter(|&i| regime.value(i) == first_regime).collect();
    assert_eq!(cells.iter().map(|&i| runs.value(i)).sum::<u64>(), 64, "every run in one cell");
    assert_eq!((0..map.num_rows()).map(|i| count.value(i)).sum::<u64>(), 64, "and in one regime");
    for (lo, hi, centre) in [("x_low", "x_high", "x"), ("y_low", "y_high", "y")] {
        let (lo, hi, c) = (column(lo), column(hi), column(centre));
        let f = |a: &arrow::array::ArrayRef| {
            a.as_any().downcast_ref::<arrow::array::Float64Array>().unwrap().clone()
        };
        let (lo, hi, c) = (f(&lo), f(&hi), f(&c));
        assert!((0..map.num_rows()).all(|i| lo.value(i) < c.value(i) && c.value(i) < hi.value(i)));
    }
    // A factor the campaign does not have is named, with the ones it has.
    let out = despin(&["plot", "d", "--map", &format!("{x},orbit.nope")], &dir);
    assert_eq!(out.status.code(), Some(2));
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(message.contains("no factor column orbit.nope") && message.contains(y), "{message}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A Morris screening of the typical satellite's tensor, moment and spin:
/// runs.arrow carries each run's trajectory, step and moved input (only
/// in a Morris campaign), morris.arrow the measures, and shards merge and
/// `despin analyze` recomputes to the same bytes.
#[test]
fn a_morris_campaign_screens_its_inputs_and_merges_to_the_same_bytes() {
    let dir = temp_dir("morris");
    let text = format!(
        "name = \"screen\"\nseed = 8\nhorizon_years = 0.04\n[sampling]\ndesign = \"morris\"\ntrajectories = 6\n{}[initial]\nomega_deg_s = {{ uniform = [1.5, 3] }}\ndirection = \"isotropic\"\n[analysis]\nwindow_years = 0.01\n",
        TYPICAL
            .replace("scale_s_m4 = 62.5e3", "scale_s_m4 = { log_uniform = [3e4, 3e5] }")
            .replace("magnitude_a_m2 = 10", "magnitude_a_m2 = { uniform = [0, 30] }")
    );
    std::fs::write(dir.join("m.toml"), &text).unwrap();
    ok(&despin(&["run", "m.toml", "-o", "whole", "--threads", "2"], &dir));
    let (runs, _) = common::read_table(&dir.join("whole/runs.arrow"));
    // Three numbers and K's direction: 6 trajectories of 5 runs.
    assert_eq!(runs.num_rows(), 30);
    let steps = common::counts(&runs, "morris_step");
    let trajectories = common::counts(&runs, "morris_trajectory");
    assert_eq!(steps[..5], [0, 1, 2, 3, 4]);
    assert_eq!(trajectories[25..], [5; 5]);
    let (table, _) = common::read_table(&dir.join("whole/morris.arrow"));
    let outputs = common::strings(&table, "output");
    let factors = common::strings(&table, "factor");
    let n = common::counts(&table, "n");
    let (mu, mu_star) = (common::reals(&table, "mu"), common::reals(&table, "mu_star"));
    let (low, high) = (common::reals(&table, "mu_star_low"), common::reals(&table, "mu_star_high"));
    assert!(outputs.contains(&"final_omega_mean".to_string()));
    let inputs: std::collections::BTreeSet<&str> = factors.iter().map(String::as_str).collect();
    assert_eq!(
        inputs.into_iter().collect::<Vec<_>>(),
        [
            "body.magnetic_tensor.scale_s_m4",
            "body.residual_moment.magnitude_a_m2",
            "initial.direction",
            "initial.omega_deg_s"
        ]
    );
    for i in 0..table.num_rows() {
        assert_eq!(n[i], 6, "{} {}", outputs[i], factors[i]);
        let m = mu_star[i].unwrap();
        assert!(low[i].unwrap() <= m && m <= high[i].unwrap());
        match mu[i] {
            Some(mu) => assert!(mu.abs() <= m + 1e-12),
            None => assert_eq!(factors[i], "initial.direction", "only a direction has no signed mean"),
        }
    }
    // The braking's pace (final omega/omega_0 after 15 days) falls with the
    // tensor, every effect of the same sign: mu = -mu*.
    let tensor = (0..table.num_rows())
        .find(|&i| outputs[i] == "final_omega_mean" && factors[i] == "body.magnetic_tensor.scale_s_m4")
        .unwrap();
    assert!(mu[tensor].unwrap() < 0.0 && (mu[tensor].unwrap() + mu_star[tensor].unwrap()).abs() < 1e-12);
    // Two shards merged, and `analyze`, give the same bytes.
    for k in ["1/2", "2/2"] {
        ok(&despin(&["run", "m.toml", "-o", &format!("shard{}", &k[..1]), "--shard", k], &dir));
    }
    ok(&despin(&["merge", "shard1", "shard2", "-o", "merged"], &dir));
    for table in ["runs.arrow", "morris.arrow"] {
        assert_eq!(bytes(dir.join("whole").join(table)), bytes(dir.join("merged").join(table)), "{table}");
    }
    let before = bytes(dir.join("whole/morris.arrow"));
    ok(&despin(&["analyze", "whole"], &dir));
    assert_eq!(bytes(dir.join("whole/morris.arrow")), before);
    // A Monte Carlo campaign's runs.arrow has no Morris columns, and no morris.arrow.
    let mc = text.replace("design = \"morris\"\ntrajectories = 6", "design = \"monte-carlo\"\nruns = 8");
    std::fs::write(dir.join("mc.toml"), mc).unwrap();
    ok(&despin(&["run", "mc.toml", "-o", "mc"], &dir));
    let (runs, _) = common::read_table(&dir.join("mc/runs.arrow"));
    assert!(runs.column_by_name("morris_step").is_none());
    assert!(!dir.join("mc/morris.arrow").exists());
}

/// The scenario `text(integrator keys)` run in `dir` twice, with `on`'s
/// keys (as on.toml into on/) and with `averaging = "off"` (off.toml into
/// off/), on `threads` threads: both campaigns' runs, in run order.
fn on_and_off(
    dir: &Path,
    text: impl Fn(&str) -> String,
    on: &str,
    threads: &str,
) -> (Vec<analysis::runs::RunRow>, Vec<analysis::runs::RunRow>) {
    std::fs::write(dir.join("on.toml"), text(on)).unwrap();
    std::fs::write(dir.join("off.toml"), text("averaging = \"off\"\n")).unwrap();
    for (scenario, out) in [("on.toml", "on"), ("off.toml", "off")] {
        ok(&despin(&["run", scenario, "-o", out, "--threads", threads], dir));
    }
    let read = |out: &str| read_runs(&dir.join(out).join("runs.arrow")).unwrap().0;
    (read("on"), read("off"))
}

#[test]
fn an_averaging_campaign_records_each_hand_over_and_its_shards_merge_to_the_same_bytes() {
    let dir = temp_dir("averaging");
    let text = |averaging: &str| {
        format!(
            "name = \"avg\"\nseed = 9\nhorizon_years = 0.05\nsample_interval_days = 1\n\
             [sampling]\ndesign = \"monte-carlo\"\nruns = 6\n[orbit]\naltitude_km = 700\ninclination_deg = 98.2\n\
             [body]\ninertia_kg_m2 = [2750, 2570, 4070]\n[body.magnetic_tensor]\nkind = \"spherical\"\nscale_s_m4 = 4e7\n\
             [initial]\nomega_deg_s = 2.0\ndirection = \"isotropic\"\n[integrator]\n{averaging}"
        )
    };
    let (on, off) = on_and_off(&dir, text, "averaging = \"auto\"\naveraging_threshold = 20\n", "1");
    let handovers: Vec<Option<f64>> = on.iter().map(|r| r.handover_days).collect();
    assert!(on.iter().all(|r| r.averaged));
    assert!(handovers.iter().all(|h| h.is_some_and(|d| d > 0.0 && d < 18.3)), "{handovers:?}");
    assert!(off.iter().all(|r| !r.averaged && r.handover_days.is_none()));
    // Averaging is cheaper and brakes alike.
    for (a, b) in on.iter().zip(&off) {
        assert!(a.steps < b.steps, "run {}: {} vs {}", a.run_id, a.steps, b.steps);
        let (x, y) = (a.deceleration_days.unwrap(), b.deceleration_days.unwrap());
        assert!((x / y - 1.0).abs() < 0.01, "run {}: deceleration {x} vs {y}", a.run_id);
    }
    // Two shards merge to the same bytes; analyze rewrites them.
    for k in 1..=2 {
        ok(&despin(&["run", "on.toml", "-o", &format!("s{k}"), "--shard", &format!("{k}/2")], &dir));
    }
    ok(&despin(&["merge", "-o", "merged", "s1", "s2"], &dir));
    assert_eq!(bytes(dir.join("merged/runs.arrow")), bytes(dir.join("on/runs.arrow")));
    let before = bytes(dir.join("on/regimes.arrow"));
    ok(&despin(&["analyze", "on"], &dir));
    assert_eq!(bytes(dir.join("on/regimes.arrow")), before);
}

#[test]
fn a_campaign_of_stages_drawn_tumbling_is_averaged_over_their_precession_and_merges_alike() {
    // Four SL-8-like stages (two equal moments, the moment along the axis)
    // from a 10 s period with body z drawn 20-80 deg from K: each run a
    // precession, averaged over both turns to the end of its two days.
    let dir = temp_dir("tumbling");
    let text = |averaging: &str| {
        format!(
            "name = \"stage\"\nseed = 5\nhorizon_years = 0.006\nsample_interval_days = 1\n\
             [sampling]\ndesign = \"monte-carlo\"\nruns = 4\n[orbit]\naltitude_km = 770\ninclination_deg = 98.3\n\
             [body]\ninertia_kg_m2 = [1008, 5433, 5433]\n[body.magnetic_tensor]\nkind = \"spherical\"\nscale_s_m4 = 2.6e5\n\
             [body.residual_moment]\nmagnitude_a_m2 = 1\ndirection = \"x\"\n\
             [initial]\nomega_deg_s = 36\ndirection = \"isotropic\"\nnutation_deg = {{ uniform = [20, 80] }}\n\
             nutation_azimuth_deg = {{ uniform = [0, 360] }}\n[integrator]\n{averaging}"
        )
    };
    let (on, off) = on_and_off(&dir, text, "averaging = \"auto\"\n", "2");
    assert!(on.iter().all(|r| r.averaged && r.handover_days.is_none()), "averaged to the end");
    for (a, b) in on.iter().zip(&off) {
        assert!(a.steps * 20 < b.steps, "run {}: {} vs {} steps", a.run_id, a.steps, b.steps);
        let (x, y) = (a.final_omega_mean.unwrap(), b.final_omega_mean.unwrap());
        assert!((x / y - 1.0).abs() < 0.01, "run {}: final omega {x} vs {y}", a.run_id);
    }
    // The drawn nutation is a factor column, the same draws both ways.
    let (table, _) = common::read_table(&dir.join("on/runs.arrow"));
    let nutation = common::reals(&table, "initial.nutation_deg");
    assert!(nutation.iter().all(|v| v.is_some_and(|d| (20.0..=80.0).contains(&d))), "{nutation:?}");
    let (table_off, _) = common::read_table(&dir.join("off/runs.arrow"));
    assert_eq!(nutation, common::reals(&table_off, "initial.nutation_deg"));
    for k in 1..=2 {
        ok(&despin(&["run", "on.toml", "-o", &format!("s{k}"), "--shard", &format!("{k}/2")], &dir));
    }
    ok(&despin(&["merge", "-o", "merged", "s1", "s2"], &dir));
    assert_eq!(bytes(dir.join("merged/runs.arrow")), bytes(dir.join("on/runs.arrow")));
}

#[test]
fn a_campaign_cancelled_in_its_runs_averaged_parts_keeps_only_finished_runs_and_resumes_to_the_same_bytes() {
    use despin::campaign::{ProgressMode, RunArgs, Snapshot, run_campaign};
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{Arc, Mutex};
    // Runs averaged from start to end (two years from 2 deg/s under F0:
    // the spin stays above ten times the orbital rate), so that a run in
    // flight is in its averaged part when the campaign is cancelled.
    let dir = temp_dir("cancel-averaged");
    let text = "name = \"spun\"\nseed = 4\nhorizon_years = 2\nsample_interval_days = 5\n\
                [sampling]\ndesign = \"monte-carlo\"\nruns = 24\n[orbit]\naltitude_km = 700\ninclination_deg = 98.2\n\
                [body]\ninertia_kg_m2 = [2750, 2570, 4070]\n[body.magnetic_tensor]\nkind = \"spherical\"\nscale_s_m4 = 6.25e4\n\
                [initial]\nomega_deg_s = 2.0\ndirection = \"isotropic\"\n";
    std::fs::write(dir.join("spun.toml"), text).unwrap();
    ok(&despin(&["run", "spun.toml", "-o", "whole"], &dir));
    let (whole, _) = read_runs(&dir.join("whole/runs.arrow")).unwrap();
    assert!(whole.iter().all(|r| r.averaged), "every run averaged");
    let to_the_end = whole.iter().filter(|r| r.handover_days.is_none()).count();
    assert!(to_the_end >= 20, "{to_the_end} of 24 averaged to the end");
    let loaded = despin::load_scenario(dir.join("spun.toml").to_str().unwrap()).unwrap();
    let cancel = Arc::new(AtomicBool::new(false));
    let shared = Arc::new(Mutex::new(Snapshot::default()));
    let args = RunArgs {
        threads: Some(1),
        progress: ProgressMode::Shared(shared.clone()),
        notes: despin::notes::Notes::kept(),
        cancel: Some(cancel.clone()),
        ..RunArgs::new("spun.toml", &dir.join("part"))
    };
    // Cancelled once the first run is done.
    let watcher = {
        let (cancel, shared) = (cancel.clone(), shared.clone());
        std::thread::spawn(move || {
            while shared.lock().unwrap().done == 0 {
                std::thread::sleep(Duration::from_millis(1));
            }
            cancel.store(true, Ordering::SeqCst);
        })
    };
    let result = run_campaign(&loaded, &args);
    watcher.join().unwrap();
    let Err(despin::Failure::Interrupted(message)) = result else { panic!("not interrupted: {result:?}") };
    assert!(message.contains("resume to continue"), "{message}");
    // What is on disk is finished runs only, each as the whole campaign
    // has it (none written as failed or cut short).
    let status = despin(&["status", "part"], &dir);
    let said =
        String::from_utf8_lossy(&status.stdout).into_owned() + &String::from_utf8_lossy(&status.stderr);
    assert!(said.contains("0 failed") && !said.contains("24/24"), "{said}");
    ok(&despin(&["run", "spun.toml", "-o", "part", "--resume"], &dir));
    assert_eq!(bytes(dir.join("part/runs.arrow")), bytes(dir.join("whole/runs.arrow")));
    std::fs::remove_dir_all(&dir).unwrap();
}
