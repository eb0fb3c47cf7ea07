//! Campaign benchmarks (`cargo bench --bench campaign [-- --quick | --paper]`):
//! - core-seconds per 40-year run in a campaign of 64 paper-sso runs (every
//!   fifth run: all 16 cells), on 1 and 2 threads, and a 40-year
//!   `despin simulate` of the typical satellite;
//! - throughput of `despin run` on 1 and 2 threads for short runs, and peak
//!   memory for 10,000 short runs;
//! - with `--igrf`, the real field's cost per run against the dipole's,
//!   per degree, within one five-year interval and across one;
//! - with `--igrf-40y`, the same over 40 years: 64 paper-sso runs under the
//!   dipole and under IGRF-14 of degrees 4, 8 and 13, with steps per run
//!   and the cost per step;
//! - with `--paper`, the wall time of the paper's four scenarios (440 runs
//!   of 40 years) on two threads;
//! - with `--averaging`, core-seconds per 40-year run of the typical
//!   satellite from 2 deg/s, a 10 s and a 1 s period, spin-averaged
//!   (`[integrator] averaging = "auto"`), against 2 deg/s without.
//!
//! Runs the real binary; CPU time and peak resident set size from `wait4`.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// The typical satellite of tests/fixtures, its tensor, moment and spin
/// drawn: `runs` Monte Carlo runs of `days`.
fn scenario(runs: u64, days: f64) -> String {
    let body = include_str!("../tests/fixtures/typical_satellite.toml")
        .replace("scale_s_m4 = 62.5e3", "scale_s_m4 = { uniform = [62.5e3, 125e3] }")
        .replace("magnitude_a_m2 = 10", "magnitude_a_m2 = { uniform = [0, 20] }")
        .replace("direction = \"x\"", "direction = \"isotropic\"");
    format!(
        "name = \"bench\"\nseed = 3\nhorizon_years = {}\nsample_interval_days = 1\n[sampling]\n\
         design = \"monte-carlo\"\nruns = {runs}\n{body}[initial]\nomega_deg_s = {{ uniform = [0.1, 2.0] }}\n\
         direction = \"isotropic\"\n[integrator]\naveraging = \"off\"\n",
        days / 365.25
    )
}

/// Runs despin, returning (wall seconds, peak RSS in MB of the child).
fn run(dir: &Path, args: &[&str]) -> (f64, f64) {
    let (wall, _, rss) = run_timed(dir, args);
    (wall, rss)
}

/// Runs despin, returning (wall seconds, CPU seconds, peak RSS in MB).
fn run_timed(dir: &Path, args: &[&str]) -> (f64, f64, f64) {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_despin")).args(args).current_dir(dir).spawn().unwrap();
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: wait4 on our own child, with valid out-pointers.
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(r, pid, "wait4");
    let _ = child.try_wait();
    assert!(libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0, "despin failed");
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    let cpu = seconds(usage.ru_utime) + seconds(usage.ru_stime);
    (start.elapsed().as_secs_f64(), cpu, usage.ru_maxrss as f64 / 1024.0)
}

/// 64 runs of paper-sso (shard 1/5: every fifth run) on 1 and 2 threads.
fn bench_paper_sso_64(dir: &Path) {
    let mut one = 0.0;
    for threads in ["1", "2"] {
        let out = format!("sso64-{threads}");
        let (wall, cpu, _) =
            run_timed(dir, &["run", "paper-sso", "-o", &out, "--shard", "1/5", "--threads", threads]);
        if threads == "1" {
            one = wall;
        }
        println!(
            "64 paper-sso runs of 40 years, {threads} thread(s): {wall:.1} s wall, {:.2} core-seconds per run (CPU time / 64), {:.2}x one thread",
            cpu / 64.0,
            one / wall
        );
    }
    let (wall, _, _) = run_timed(dir, &["simulate", "typical-sso", "--run", "0", "-o", "typical.arrow"]);
    println!("despin simulate typical-sso --run 0 (40 years, one run, scalar): {wall:.2} s");
}

/// The paper's four scenarios on two threads.
fn bench_paper(dir: &Path) {
    let mut total = 0.0;
    for name in ["paper-sso", "paper-prograde", "paper-polar", "paper-no-moment"] {
        let (wall, cpu, _) = run_timed(dir, &["run", name, "-o", name, "--threads", "2"]);
        println!("{name}: {wall:.1} s wall, {cpu:.1} CPU-s");
        total += wall;
    }
    println!(
        "the paper's four scenarios (440 runs of 40 years), 2 threads: {total:.1} s = {:.2} min wall",
        total / 60.0
    );
}

/// The real field's cost in a campaign (`-- --igrf`): CPU seconds per run
/// of 32 typical-satellite runs of `days` under the dipole and under
/// IGRF-14 of several degrees, from an epoch whose runs stay within one
/// five-year interval (2012-01-01) and from one whose runs cross 2015-01-01
/// a third of the way in (lanes then hold runs on both sides), on two
/// threads, evaluated exactly and by the ephemeris; each the median of
/// three, and the ratio to the dipole's.
fn bench_igrf(dir: &Path) {
    let days = 219.0;
    let base = scenario(32, days);
    let with_field = |epoch: &str, degree: Option<(usize, &str)>| {
        let field = degree.map_or(String::new(), |(d, evaluation)| {
            format!("field = \"igrf\"\nigrf_degree = {d}\nigrf_evaluation = \"{evaluation}\"\n")
        });
        base.replace("inclination_deg = 98.3\n", &format!("inclination_deg = 98.3\nepoch = \"{epoch}\"\n"))
            + &format!("[model]\n{field}")
    };
    let cpu_per_run = |name: &str, text: String| cpu_per_run(dir, name, text, 32);
    let dipole = cpu_per_run("dipole", with_field("2012-01-01", None));
    println!(
        "the real field in a campaign: 32 runs of {days} days, 2 threads, CPU-s per run (ratio to the dipole's)"
    );
    println!("  dipole: {dipole:.3}");
    for degree in [4, 8, 13] {
        for evaluation in ["exact", "ephemeris"] {
            let name = format!("igrf{degree}{evaluation}");
            let within = cpu_per_run(&name, with_field("2012-01-01", Some((degree, evaluation))));
            let across =
                cpu_per_run(&format!("{name}x"), with_field("2014-09-01", Some((degree, evaluation))));
            println!(
                "  IGRF-14 degree {degree:>2}, {evaluation:>9}: within one interval {within:.3} ({:.1}x), across 2015-01-01 {across:.3} ({:.1}x)",
                within / dipole,
                across / dipole
            );
        }
    }
}

/// The real field over 40 years (`-- --igrf-40y`): core-seconds per run of
/// 64 paper-sso runs (every fifth: all 16 cells) from 2013-06-01 under the
/// dipole and under IGRF-14 of degrees 4, 8 and 13 by the ephemeris (the
/// default evaluation), two threads, one run each (about 20 minutes on two
/// cores), and the ratio to the dipole's: the measure. Beside it,
/// the accepted steps per run (from runs.arrow) and the ratio of the cost
/// per step: the real field's harmonics make its runs take more steps than
/// the dipole's (the exact evaluation takes as many), so the first ratio
/// holds the dynamics' cost as well as the field's, and the second the
/// field's alone.
fn bench_igrf_40y(dir: &Path) {
    let base = include_str!("../scenarios/paper-sso.toml")
        .replace("inclination_deg = 98.3\n", "inclination_deg = 98.3\nepoch = \"2013-06-01\"\n");
    let cpu_and_steps = |name: &str, text: String| {
        std::fs::write(dir.join(format!("{name}.toml")), text).unwrap();
        let _ = std::fs::remove_dir_all(dir.join(name));
        let args = ["run", &format!("{name}.toml"), "-o", name, "--shard", "1/5", "--threads", "2"];
        let cpu = run_timed(dir, &args).1;
        let (rows, _, _) =
            despin::aggregates::read_campaign(&dir.join(name)).expect("the campaign's runs.arrow");
        let steps = rows.iter().map(|r| r.steps as f64).sum::<f64>() / rows.len() as f64;
        (cpu / rows.len() as f64, steps)
    };
    let (dipole, dipole_steps) = cpu_and_steps("sso-dipole", base.clone());
    println!(
        "64 paper-sso runs of 40 years from 2013-06-01, 2 threads: CPU-s per run (ratio to the dipole's), steps per run, ratio of CPU-s per step:"
    );
    println!("  dipole: {dipole:.2}, {dipole_steps:.0} steps");
    for degree in [4, 8, 13] {
        let text = format!("{base}[model]\nfield = \"igrf\"\nigrf_degree = {degree}\n");
        let (cpu, steps) = cpu_and_steps(&format!("sso-igrf{degree}"), text);
        println!(
            "  IGRF-14 degree {degree:>2}, ephemeris: {cpu:.2} ({:.2}x), {steps:.0} steps ({:.2}x), {:.2}x per step",
            cpu / dipole,
            steps / dipole_steps,
            cpu / dipole * dipole_steps / steps
        );
    }
}

/// Spin averaging's cost (`-- --averaging`): CPU seconds per 40-year run
/// of 8 typical-satellite runs (the fixture's body, K's direction drawn) on
/// two threads, from 2 deg/s without averaging and from 2 deg/s, a 10 s
/// and a 1 s period with it; the median of three, and the ratio to the
/// first.
fn bench_averaging(dir: &Path) {
    let body = include_str!("../tests/fixtures/typical_satellite.toml");
    let text = |omega_deg_s: f64, averaging: bool| {
        format!(
            "name = \"avg\"\nseed = 3\nhorizon_years = 40\nsample_interval_days = 5\n[sampling]\n\
             design = \"monte-carlo\"\nruns = 8\n{body}[initial]\nomega_deg_s = {omega_deg_s}\n\
             direction = \"isotropic\"\n[integrator]\naveraging = \"{}\"\n",
            if averaging { "auto" } else { "off" }
        )
    };
    let cpu_per_run = |name: &str, text: String| cpu_per_run(dir, name, text, 8);
    let base = cpu_per_run("full", text(2.0, false));
    println!(
        "spin averaging: 8 runs of 40 years, 2 threads, CPU-s per run (ratio to 2 deg/s without averaging)"
    );
    println!("  2 deg/s, full model: {base:.2}");
    for (label, omega) in [("2 deg/s", 2.0), ("10 s period", 36.0), ("1 s period", 360.0)] {
        let cpu = cpu_per_run(&format!("avg{omega}"), text(omega, true));
        println!("  {label}, averaged: {cpu:.2} ({:.2}x)", cpu / base);
    }
    // An axisymmetric stage tumbling off its axes (K at 71 deg from its
    // axis, a 10 s period), a year, averaged over both turns against the
    // full model at its default tolerance and at 1e-10 (its reference).
    let stage = |integrator: &str| {
        format!(
            "name = \"stage\"\nseed = 5\nhorizon_years = 1\nsample_interval_days = 5\n[sampling]\n\
             design = \"monte-carlo\"\nruns = 4\n[orbit]\naltitude_km = 770\ninclination_deg = 98.3\n\
             [body]\ninertia_kg_m2 = [1008, 5433, 5433]\n[body.magnetic_tensor]\nkind = \"spherical\"\n\
             scale_s_m4 = {{ lognormal = {{ median = 2.6e5, sigma = 0.5 }} }}\n[body.residual_moment]\n\
             magnitude_a_m2 = 1\ndirection = \"x\"\n[initial]\nomega_body_deg_s = [31.5, 17.2, 0.0]\n\
             attitude_quaternion = [1, 0, 0, 0]\n[integrator]\n{integrator}"
        )
    };
    let omega_of = |name: &str| {
        let (rows, _, _) =
            despin::aggregates::read_campaign(&dir.join(format!("{name}-0"))).expect("runs.arrow");
        rows.iter().map(|r| r.final_omega_mean.expect("a finished run")).collect::<Vec<_>>()
    };
    let stage_cpu = |name: &str, integrator: &str| crate::cpu_per_run(dir, name, stage(integrator), 4);
    let full = stage_cpu("stage-full", "averaging = \"off\"\n");
    let averaged = stage_cpu("stage-avg", "averaging = \"auto\"\n");
    let tight = stage_cpu("stage-tight", "rtol = 1e-10\natol = 1e-14\naveraging = \"off\"\n");
    let gap = |name: &str| {
        let (a, r) = (omega_of(name), omega_of("stage-tight"));
        a.iter().zip(&r).map(|(a, r)| (a / r - 1.0).abs()).fold(0.0, f64::max)
    };
    println!("  a stage tumbling off its axes from a 10 s period, 1 year, 4 runs:");
    println!(
        "    full model {full:.2} CPU-s per run (final omega within {:.1e} of rtol 1e-10's), averaged {averaged:.2} ({:.2}x; within {:.1e}), rtol 1e-10 {tight:.2}",
        gap("stage-full"),
        averaged / full,
        gap("stage-avg")
    );
}

/// The median over three campaigns of scenario `text` (written as
/// NAME.toml) on two threads of the CPU seconds per run, `runs` runs each.
fn cpu_per_run(dir: &Path, name: &str, text: String, runs: u64) -> f64 {
    std::fs::write(dir.join(format!("{name}.toml")), text).unwrap();
    let cpu: Vec<f64> = (0..3)
        .map(|i| {
            let out = format!("{name}-{i}");
            let _ = std::fs::remove_dir_all(dir.join(&out));
            run_timed(dir, &["run", &format!("{name}.toml"), "-o", &out, "--threads", "2"]).1 / runs as f64
        })
        .collect();
    median(cpu)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let dir = std::env::temp_dir().join(format!("despin-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    if std::env::args().any(|a| a == "--igrf-40y") {
        bench_igrf_40y(&dir);
        std::fs::remove_dir_all(&dir).unwrap();
        return;
    }
    if std::env::args().any(|a| a == "--igrf") {
        bench_igrf(&dir);
        std::fs::remove_dir_all(&dir).unwrap();
        return;
    }
    if std::env::args().any(|a| a == "--averaging") {
        bench_averaging(&dir);
        std::fs::remove_dir_all(&dir).unwrap();
        return;
    }
    if std::env::args().any(|a| a == "--paper") {
        bench_paper(&dir);
        std::fs::remove_dir_all(&dir).unwrap();
        return;
    }
    if !quick {
        bench_paper_sso_64(&dir);
    }
    let (runs, days) = if quick { (16, 20.0) } else { (64, 60.0) };
    std::fs::write(dir.join("t.toml"), scenario(runs, days)).unwrap();
    let repeats = if quick { 1 } else { 3 };
    let mut walls = [Vec::new(), Vec::new()];
    for i in 0..repeats {
        for (t, w) in [1usize, 2].iter().zip(walls.iter_mut()) {
            let out = format!("t{t}-{i}");
            let _ = std::fs::remove_dir_all(dir.join(&out));
            w.push(run(&dir, &["run", "t.toml", "-o", &out, "--threads", &t.to_string(), "--chunk", "16"]).0);
        }
    }
    let (one, two) = (median(walls[0].clone()), median(walls[1].clone()));
    println!(
        "throughput, {runs} runs of {days} days: 1 thread {:.1} runs/min ({one:.2} s), 2 threads {:.1} runs/min ({two:.2} s): speed-up {:.2}x",
        runs as f64 / one * 60.0,
        runs as f64 / two * 60.0,
        one / two
    );
    let n = if quick { 1000 } else { 10_000 };
    std::fs::write(dir.join("m.toml"), scenario(n, 0.5)).unwrap();
    let (wall, rss) = run(&dir, &["run", "m.toml", "-o", "mem", "--threads", "2"]);
    println!("memory, {n} runs of half a day: peak RSS {rss:.0} MB, {wall:.1} s");
    let (wall, rss) = run(&dir, &["run", "m.toml", "-o", "mem", "--threads", "2", "--resume"]);
    println!("resume of the finished {n}-run campaign: peak RSS {rss:.0} MB, {wall:.1} s");
    std::fs::remove_dir_all(&dir).unwrap();
}
