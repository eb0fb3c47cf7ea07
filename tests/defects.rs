//! Regression tests of the defects a review found on valid input (issue
//! 24), each named after what it pins: runs of different model kinds in one
//! campaign, closed pipes, and the other things a user met.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};

use common::{TYPICAL, despin, temp_dir};

fn ok(out: &std::process::Output) {
    assert!(out.status.success(), "despin failed: {}", String::from_utf8_lossy(&out.stderr));
}

/// Three cells that cannot share lanes: two IGRF epochs, and a switched-off
/// torque; 20 runs each, a few days.
const MIXED_KINDS: &str = r#"name = "mixed"
seed = 3
horizon_years = 0.01
[orbit]
altitude_km = 770
inclination_deg = 98.3
epoch = "2013-06-01"
[body]
inertia_kg_m2 = [2750, 2570, 4070]
[body.magnetic_tensor]
kind = "spherical"
scale_s_m4 = 62.5e3
[body.residual_moment]
magnitude_a_m2 = 10
direction = "x"
[initial]
omega_deg_s = 2.0
direction = "dodecahedron"
[model]
field = "igrf"
igrf_degree = 2
[[cells]]
label = "2013"
[[cells]]
label = "2020"
orbit.epoch = "2020-01-01"
[[cells]]
label = "no-gg"
model.gravity_gradient = false
"#;

#[test]
fn runs_of_different_model_kinds_never_share_a_batch_and_print_no_panic() {
    let dir = temp_dir("mixed-kinds");
    std::fs::write(dir.join("mixed.toml"), MIXED_KINDS).unwrap();
    let lanes = despin(&["run", "mixed.toml", "-o", "lanes", "--threads", "2"], &dir);
    ok(&lanes);
    let err = String::from_utf8_lossy(&lanes.stderr);
    assert!(!err.contains("panicked") && !err.contains("internal error"), "{err}");
    // The scalar path, one run at a time, is the reference.
    ok(&despin(&["run", "mixed.toml", "-o", "scalar", "--lanes", "1", "--threads", "1"], &dir));
    let bytes = |d: &str| std::fs::read(dir.join(d).join("runs.arrow")).unwrap();
    assert_eq!(bytes("lanes"), bytes("scalar"), "lanes and the scalar path differ");
    let (rows, _) = analysis::runs::read_runs(&dir.join("lanes/runs.arrow")).unwrap();
    assert_eq!(rows.len(), 60);
    assert!(rows.iter().all(|r| r.error.is_none()), "{:?}", rows.iter().find(|r| r.error.is_some()));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs `despin args` in `dir` with its stdout and stderr pipes closed at
/// once (a pager quit, `| head`): its exit status and nothing else.
fn with_closed_pipes(args: &[&str], dir: &Path) -> std::process::ExitStatus {
    let mut child = Command::new(env!("CARGO_BIN_EXE_despin"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("despin runs");
    drop(child.stdout.take());
    drop(child.stderr.take());
    child.wait().expect("despin ends")
}

#[test]
fn a_closed_pipe_never_stops_a_campaign_or_a_printing_command() {
    let dir = temp_dir("closed-pipe");
    let text = format!(
        "name = \"pipe\"\nseed = 1\nhorizon_years = 0.02\n{TYPICAL}[initial]\nomega_deg_s = 2.0\n\
         direction = \"dodecahedron\"\n"
    );
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let status = with_closed_pipes(&["run", "s.toml", "-o", "out", "--chunk", "4"], &dir);
    assert!(status.success(), "{status:?}");
    let (rows, _) = analysis::runs::read_runs(&dir.join("out/runs.arrow")).unwrap();
    assert_eq!(rows.len(), 20, "every run to its end");
    assert!(dir.join("out/regimes.arrow").exists());
    for args in
        [&["scenarios"][..], &["scenarios", "--show", "paper-sso"], &["status", "out"], &["analyze", "out"]]
    {
        let status = with_closed_pipes(args, &dir);
        assert!(status.success(), "{args:?}: {status:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
