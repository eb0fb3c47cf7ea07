//! Campaigns that grow: `despin extend` and precision rounds keep every
//! finished run, so a grown campaign is byte for byte the campaign run at
//! its size from the start; the designs that cannot grow are refused with
//! the reason.

mod common;

use std::path::Path;

use common::{despin, temp_dir};

/// A Monte Carlo scenario of `runs` short runs of the typical satellite of
/// tests/fixtures, its tensor drawn (`extra` lines under [sampling]).
fn scenario(design: &str, runs: u64, extra: &str) -> String {
    let body = common::TYPICAL.replace("scale_s_m4 = 62.5e3", "scale_s_m4 = { uniform = [1e6, 2e6] }");
    format!(
        "name = \"mc\"\nseed = 9\nhorizon_years = 0.3\nsample_interval_days = 2\n[sampling]\n\
         design = \"{design}\"\nruns = {runs}\n{extra}\n{body}[initial]\nomega_deg_s = 1\n\
         direction = \"isotropic\"\n[analysis]\nwindow_years = 0.1\n"
    )
}

fn ok(out: &std::process::Output) -> String {
    assert!(out.status.success(), "despin failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn refused(out: &std::process::Output) -> String {
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stderr).trim().to_string()
}

/// The files `files` of `a` and `b` are the same bytes; a manifest apart
/// from its `earlier` line (the scenario hashes a grown campaign had).
fn same(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        let read = |d: &Path| {
            let bytes = std::fs::read(d.join(f)).unwrap_or_else(|e| panic!("{}: {e}", d.join(f).display()));
            if *f != "manifest.toml" {
                return bytes;
            }
            let text = String::from_utf8(bytes).unwrap();
            text.lines().filter(|l| !l.starts_with("earlier = ")).collect::<Vec<_>>().join("\n").into_bytes()
        };
        assert!(read(a) == read(b), "{f} differs between {} and {}", a.display(), b.display());
    }
}

const TABLES: &[&str] =
    &["scenario.toml", "manifest.toml", "runs.arrow", "regimes.arrow", "deceleration.arrow"];

#[test]
fn an_extended_campaign_is_the_campaign_run_at_its_size_from_the_start() {
    let dir = temp_dir("extend");
    std::fs::write(dir.join("small.toml"), scenario("monte-carlo", 20, "")).unwrap();
    std::fs::write(dir.join("large.toml"), scenario("monte-carlo", 50, "")).unwrap();
    // Chunks of 8: the small campaign's last chunk (16..19) is incomplete
    // at the larger size, and its runs must be kept, not redone.
    ok(&despin(&["run", "small.toml", "-o", "grown", "--chunk", "8"], &dir));
    let extended = ok(&despin(&["extend", "grown", "--runs", "50"], &dir));
    assert!(extended.contains("50 runs (30 computed, 20 resumed from disk)"), "{extended}");
    ok(&despin(&["run", "large.toml", "-o", "fresh", "--chunk", "8"], &dir));
    same(&dir.join("grown"), &dir.join("fresh"), TABLES);
    // The grown manifest remembers the campaign it grew from, whose chunks it keeps.
    let small_hash = despin::campaign::directory::text_hash(&scenario("monte-carlo", 20, ""));
    let manifest = std::fs::read_to_string(dir.join("grown/manifest.toml")).unwrap();
    assert!(manifest.contains(&format!("earlier = [\"{small_hash}\"]")), "{manifest}");
    // Asked again for the size it has, it resumes (nothing to do).
    let again = ok(&despin(&["extend", "grown", "--runs", "50"], &dir));
    assert!(again.contains("(0 computed, 50 resumed from disk)"), "{again}");
    assert_eq!(
        refused(&despin(&["extend", "grown", "--runs", "40"], &dir)),
        "despin: grown: a campaign only grows: 40 is not more than its 50 sampling.runs"
    );
    assert_eq!(
        refused(&despin(&["extend", "grown", "--draws-per-object", "80"], &dir)),
        "despin: grown is not a population: give --runs N (it has 50)"
    );
    // A shard of the grown campaign's scenario merges to the same bytes.
    for k in ["1/2", "2/2"] {
        let out = format!("s{}", &k[..1]);
        ok(&despin(&["run", "grown/scenario.toml", "-o", &out, "--shard", k, "--chunk", "8"], &dir));
    }
    assert!(refused(&despin(&["extend", "s1", "--runs", "60"], &dir)).contains("is shard 1/2 of a campaign"));
    ok(&despin(&["merge", "-o", "merged", "s1", "s2"], &dir));
    same(&dir.join("grown"), &dir.join("merged"), &["runs.arrow", "regimes.arrow"]);
    // Merged into the grown campaign itself, the same bytes, and the
    // manifest keeps the sizes it grew from.
    ok(&despin(&["merge", "-o", "grown", "s1", "s2"], &dir));
    same(&dir.join("grown"), &dir.join("fresh"), TABLES);
    assert_eq!(std::fs::read_to_string(dir.join("grown/manifest.toml")).unwrap(), manifest);
    // A merge never replaces another campaign: shards of the small size
    // over the grown one, over a shard, over a campaign of another scenario.
    for k in ["1/2", "2/2"] {
        let out = format!("small{}", &k[..1]);
        ok(&despin(&["run", "small.toml", "-o", &out, "--shard", k, "--chunk", "8"], &dir));
    }
    let runs = std::fs::read(dir.join("grown/runs.arrow")).unwrap();
    for (into, what) in [
        ("grown", "the campaign these shards ran, grown since by `despin extend`"),
        ("s1", "a shard"),
        ("fresh", "another campaign"),
    ] {
        let said = refused(&despin(&["merge", "-o", into, "small1", "small2"], &dir));
        assert!(said.starts_with(&format!("despin: {into}: holds {what}")), "{said}");
    }
    std::fs::write(dir.join("other.toml"), scenario("monte-carlo", 20, "").replace("seed = ", "seed = 9"))
        .unwrap();
    ok(&despin(&["run", "other.toml", "-o", "other"], &dir));
    let said = refused(&despin(&["merge", "-o", "other", "small1", "small2"], &dir));
    assert!(
        said.starts_with("despin: other: holds another campaign, which the merge would replace"),
        "{said}"
    );
    assert_eq!(std::fs::read(dir.join("grown/runs.arrow")).unwrap(), runs, "untouched");
}

#[test]
fn a_sobol_campaign_grows_by_powers_of_two_and_the_fixed_designs_not_at_all() {
    let dir = temp_dir("extend-designs");
    std::fs::write(dir.join("sobol.toml"), scenario("sobol", 8, "")).unwrap();
    std::fs::write(dir.join("sobol16.toml"), scenario("sobol", 16, "")).unwrap();
    ok(&despin(&["run", "sobol.toml", "-o", "s"], &dir));
    assert_eq!(
        refused(&despin(&["extend", "s", "--runs", "12"], &dir)),
        "despin: s: a Sobol' design grows by powers of two, which keep its balance (16, 32, ... up to 65536), not to 12"
    );
    ok(&despin(&["extend", "s", "--runs", "16"], &dir));
    ok(&despin(&["run", "sobol16.toml", "-o", "s16"], &dir));
    same(&dir.join("s"), &dir.join("s16"), TABLES);
    let cases = [
        ("latin.toml", scenario("latin-hypercube", 8, ""), "a Latin hypercube's strata depend on its size"),
        (
            "factorial.toml",
            scenario("factorial", 8, ""),
            "a factorial design has one run per combination of levels",
        ),
        (
            "saltelli.toml",
            scenario("saltelli", 2, ""),
            "a saltelli design's rows come in base points of k + 2",
        ),
        (
            "cells.toml",
            scenario("monte-carlo", 4, "") + "[[cells]]\nlabel = \"a\"\n[[cells]]\nlabel = \"b\"\n",
            "its [[cells]] are numbered cell after cell",
        ),
    ];
    for (file, text, why) in cases {
        std::fs::write(dir.join(file), text).unwrap();
        let out = file.trim_end_matches(".toml");
        ok(&despin(&["run", file, "-o", out], &dir));
        let message = refused(&despin(&["extend", out, "--runs", "64"], &dir));
        assert!(message.starts_with(&format!("despin: {out} cannot grow: {why}")), "{message}");
    }
}

#[test]
fn precision_rounds_grow_until_the_widest_interval_meets_the_target() {
    let dir = temp_dir("rounds");
    let target = "target_halfwidth = 0.08\nmax_runs = 300";
    std::fs::write(dir.join("t.toml"), scenario("monte-carlo", 20, target)).unwrap();
    let log = ok(&despin(&["run", "t.toml", "-o", "r"], &dir));
    let rounds: Vec<&str> = log.lines().filter(|l| l.starts_with("despin: round")).collect();
    assert!(rounds.len() >= 2, "{log}");
    assert!(rounds[0].starts_with("despin: round 1: 20 runs, widest 95% half-width"), "{log}");
    // Every round but the last was too wide, the last is within the target.
    let widest = |l: &str| -> f64 {
        l.split("half-width ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap()
    };
    assert!(rounds[..rounds.len() - 1].iter().all(|l| widest(l) > 0.08), "{log}");
    assert!(widest(rounds.last().unwrap()) <= 0.08, "{log}");
    let (rows, _) = analysis::runs::read_runs(&dir.join("r/runs.arrow")).unwrap();
    let n = rows.len() as u64;
    assert!(n > 20 && n <= 300);
    let (width, _, _) = despin::campaign::grow::widest_halfwidth(&rows);
    assert!(width <= 0.08);
    // The grown campaign is the one run at its final size from the start.
    std::fs::write(dir.join("final.toml"), scenario("monte-carlo", n, target)).unwrap();
    let log = ok(&despin(&["run", "final.toml", "-o", "f"], &dir));
    assert_eq!(log.lines().filter(|l| l.starts_with("despin: round")).count(), 1, "{log}");
    same(&dir.join("r"), &dir.join("f"), TABLES);
    // A resume continues from the grown size (here: nothing left to do).
    let log = ok(&despin(&["run", "t.toml", "-o", "r", "--resume"], &dir));
    assert!(log.contains(&format!("despin: round 1: {n} runs")), "{log}");
    // The cap stops the rounds, and says so.
    std::fs::write(
        dir.join("cap.toml"),
        scenario("monte-carlo", 20, "target_halfwidth = 0.01\nmax_runs = 30"),
    )
    .unwrap();
    let log = ok(&despin(&["run", "cap.toml", "-o", "c"], &dir));
    assert!(log.contains("despin: round 2: 30 runs"), "{log}");
    assert!(log.contains("despin: stopped at max_runs = 30: the target 0.01 is not reached"), "{log}");
    // Extended beyond its cap, the cap is raised to the new size (it was
    // refused as "max_runs: must be at least the first round's 40 runs"),
    // and the campaign is the one of 40 runs and a cap of 40 from the
    // start: one round.
    let log = ok(&despin(&["extend", "c", "--runs", "40"], &dir));
    assert!(log.contains("precision rounds' max_runs is raised to 40"), "{log}");
    let kept = std::fs::read_to_string(dir.join("c/scenario.toml")).unwrap();
    assert!(kept.contains("runs = 40\n") && kept.contains("max_runs = 40\n"), "{kept}");
    std::fs::write(
        dir.join("forty.toml"),
        scenario("monte-carlo", 40, "target_halfwidth = 0.01\nmax_runs = 40"),
    )
    .unwrap();
    let log = ok(&despin(&["run", "forty.toml", "-o", "forty"], &dir));
    assert_eq!(log.lines().filter(|l| l.starts_with("despin: round")).count(), 1, "{log}");
    same(&dir.join("c"), &dir.join("forty"), TABLES);
    // What cannot do rounds is refused with the key.
    let bad = [
        (
            "target_halfwidth = 0.02",
            "sampling.max_runs: is required with target_halfwidth: the most runs to grow to",
        ),
        (
            "target_halfwidth = 0.7\nmax_runs = 100",
            "sampling.target_halfwidth: must be within (0, 0.5), got 0.7",
        ),
        (
            "target_halfwidth = 0.02\nmax_runs = 10",
            "sampling.max_runs: must be at least the first round's 20 runs, got 10",
        ),
        ("max_runs = 100", "sampling.max_runs: caps the growth to target_halfwidth, which is not given"),
    ];
    for (extra, message) in bad {
        std::fs::write(dir.join("bad.toml"), scenario("monte-carlo", 20, extra)).unwrap();
        let got = refused(&despin(&["run", "bad.toml", "-o", "bad"], &dir));
        assert!(got.starts_with("despin: bad.toml:") && got.ends_with(message), "{got}");
    }
    // The first round's runs count the initial directions each point is crossed with.
    let crossed = scenario("monte-carlo", 20, "target_halfwidth = 0.02\nmax_runs = 100")
        .replace("direction = \"isotropic\"", "direction = { fibonacci = 8 }");
    std::fs::write(dir.join("bad.toml"), crossed).unwrap();
    assert!(
        refused(&despin(&["run", "bad.toml", "-o", "bad"], &dir))
            .ends_with("sampling.max_runs: must be at least the first round's 160 runs, got 100")
    );
    std::fs::write(dir.join("bad.toml"), scenario("latin-hypercube", 20, target)).unwrap();
    assert!(
        refused(&despin(&["run", "bad.toml", "-o", "bad"], &dir))
            .contains("precision rounds need design = \"monte-carlo\"")
    );
    assert!(
        refused(&despin(&["run", "t.toml", "-o", "sh", "--shard", "1/2"], &dir))
            .contains("precision rounds need every run")
    );
    assert!(
        refused(&despin(&["slurm", "t.toml", "-o", "sl", "--tasks", "2"], &dir))
            .contains("precision rounds (sampling.target_halfwidth) need every run between rounds")
    );
}
