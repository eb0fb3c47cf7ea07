//! `despin sensitivity`: runs a Saltelli campaign and estimates Sobol'
//! indices of its outputs, written to DIR/sensitivity.arrow and printed.
//!
//! Outputs so far: `final_omega_mean` (omega/omega_0 over the final
//! window). The regime indicators and the deceleration time join when the
//! classifier lands. A base point with any failed run (A, B or a mix) is
//! left out whole, since the estimators need all d + 2 rows of a point; the
//! number of base points used is the `n` column.

use std::collections::BTreeMap;
use std::path::Path;

use analysis::io::{Provenance, SensitivityRow, sensitivity_batch, write_arrow_file};
use analysis::runs::{RunRow, read_runs};
use analysis::sensitivity::{SaltelliOutputs, sobol_indices};
use sampling::scenario::{Design, SaltelliRow};

use crate::campaign::{DEFAULT_CHUNK, RunArgs, run_command};
use crate::{Failure, load_scenario};

/// An output of a run: its name and how to read it from the run's row.
type Output = (&'static str, fn(&RunRow) -> Option<f64>);

/// Bootstrap resamples for the intervals.
pub const RESAMPLES: usize = 1000;

/// `despin sensitivity SCENARIO [-o DIR]`.
pub fn sensitivity_command(
    scenario_arg: &str,
    out: &Path,
    threads: Option<usize>,
    resume: bool,
) -> Result<(), Failure> {
    let loaded = load_scenario(scenario_arg)?;
    let s = &loaded.scenario;
    if s.sampling.design != Design::Saltelli {
        return Err(Failure::Input(format!(
            "{}: sampling.design must be \"saltelli\" for sensitivity indices (it is {:?}); rank correlations of other designs come with `despin analyze`",
            loaded.source, s.sampling.design
        )));
    }
    run_command(&RunArgs {
        scenario: scenario_arg.to_string(),
        out: out.to_path_buf(),
        threads,
        resume,
        shard: None,
        chunk: DEFAULT_CHUNK,
    })?;
    let (rows, _) = read_runs(&out.join("runs.arrow")).map_err(Failure::Run)?;
    let specs = s.runs();
    let outputs: [Output; 1] = [("final_omega_mean", |r| r.final_omega_mean)];
    let mut table = Vec::new();
    // Group the runs of each base point: (A, B, [A_B^i]).
    let mut blocks: BTreeMap<usize, Vec<(SaltelliRow, &RunRow)>> = BTreeMap::new();
    for (spec, row) in specs.iter().zip(&rows) {
        let (base, which) = spec.saltelli.expect("a saltelli design");
        blocks.entry(base).or_default().push((which, row));
    }
    let factors: Vec<String> = specs[0].factors.iter().map(|(k, _)| k.clone()).collect();
    let d = factors.len();
    for (name, get) in outputs {
        let mut o = SaltelliOutputs { a: vec![], b: vec![], ab: vec![vec![]; d] };
        for block in blocks.values() {
            let mut a = None;
            let mut b = None;
            let mut ab = vec![None; d];
            for (which, row) in block {
                let value = if row.status == "ok" { get(row) } else { None };
                match which {
                    SaltelliRow::A => a = value,
                    SaltelliRow::B => b = value,
                    SaltelliRow::AB(i) => ab[*i] = value,
                }
            }
            if let (Some(a), Some(b), true) = (a, b, ab.iter().all(Option::is_some)) {
                o.a.push(a);
                o.b.push(b);
                for (i, v) in ab.into_iter().enumerate() {
                    o.ab[i].push(v.unwrap());
                }
            }
        }
        let n = o.a.len() as u64;
        if n < 2 {
            eprintln!("despin: {name}: fewer than two complete base points, no indices");
            continue;
        }
        for (factor, index) in factors.iter().zip(sobol_indices(&o, RESAMPLES, 0.95, s.seed)) {
            table.push(SensitivityRow { output: name.into(), factor: factor.clone(), index, n });
        }
    }
    let provenance = Provenance {
        version: env!("CARGO_PKG_VERSION").into(),
        scenario: loaded.text.clone(),
        seed: s.seed,
        extra: vec![("bootstrap_resamples".into(), RESAMPLES.to_string())],
    };
    let batch = sensitivity_batch(&table, &provenance).map_err(|e| Failure::Run(e.to_string()))?;
    write_arrow_file(&out.join("sensitivity.arrow"), &[batch]).map_err(|e| Failure::Run(e.to_string()))?;
    println!("{:<20} {:<44} {:>22} {:>22} {:>6}", "output", "factor", "S1 [95% CI]", "ST [95% CI]", "n");
    for r in &table {
        let i = &r.index;
        println!(
            "{:<20} {:<44} {:>6.3} [{:>6.3},{:>6.3}] {:>6.3} [{:>6.3},{:>6.3}] {:>6}",
            r.output, r.factor, i.s1, i.s1_low, i.s1_high, i.st, i.st_low, i.st_high, r.n
        );
    }
    eprintln!("despin: wrote {}", out.join("sensitivity.arrow").display());
    Ok(())
}
