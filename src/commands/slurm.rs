//! `despin slurm`: a campaign as a Slurm array job and a merge job.

use crate::slurm::*;
use crate::{Failure, load_scenario};

/// `despin slurm`.
pub fn slurm_command(args: &SlurmArgs) -> Result<(), Failure> {
    if args.tasks == 0 {
        return Err(input("--tasks must be at least 1".into()));
    }
    if args.threads_per_task == 0 {
        return Err(input("--threads-per-task must be at least 1".into()));
    }
    if args.chunk == 0 {
        return Err(input("--chunk must be at least 1".into()));
    }
    if let Some(time) = args.time.as_deref().filter(|t| !is_slurm_time(t)) {
        return Err(input(format!(
            "--time {time}: not a Slurm time limit; give minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS (such as 4:00:00), or UNLIMITED"
        )));
    }
    for (option, value) in [("--partition", &args.partition), ("--account", &args.account)] {
        if let Some(v) = value.as_deref().filter(|v| v.is_empty() || v.contains(char::is_whitespace)) {
            return Err(input(format!(
                "{option} {v:?}: a Slurm name is one word (several partitions go as a,b)"
            )));
        }
    }
    let loaded = load_scenario(&args.scenario)?;
    if loaded.scenario.file().sampling.target_halfwidth.is_some() {
        return Err(input(format!(
            "{}: precision rounds (sampling.target_halfwidth) need every run between rounds, which an array job does not have: run a fixed size here, merge, and `despin extend` the merged campaign",
            loaded.source
        )));
    }
    let runs = loaded.scenario.run_count();
    if args.tasks > runs {
        return Err(input(format!("--tasks {}: the scenario has only {runs} runs", args.tasks)));
    }
    crate::failure::make_dir(&args.out.join("logs"))?;
    crate::failure::make_dir(&args.out.join("shards"))?;
    let dir = std::fs::canonicalize(&args.out).map_err(|e| input(format!("{}: {e}", args.out.display())))?;
    let scenario_path = dir.join("scenario.toml");
    match std::fs::read_to_string(&scenario_path) {
        Ok(existing) if existing != loaded.text => {
            return Err(input(format!(
                "{} holds another scenario: choose another -o, or remove it",
                scenario_path.display()
            )));
        }
        Ok(_) => {}
        Err(_) => crate::campaign::directory::write_text(&scenario_path, &loaded.text, false)?,
    }
    let exe = std::env::current_exe()
        .and_then(std::fs::canonicalize)
        .map_err(|e| Failure::Run(format!("where is this despin binary? {e}")))?;
    let scripts = scripts(args, &dir, &exe, &loaded.scenario.file().name);
    crate::campaign::directory::write_text(&dir.join("array.sbatch"), &scripts.array, true)?;
    crate::campaign::directory::write_text(&dir.join("merge.sbatch"), &scripts.merge, true)?;
    crate::errln!(
        "despin: {runs} runs of {} in {} array task{} of {} thread{}: wrote {} and {}",
        loaded.source,
        args.tasks,
        if args.tasks == 1 { "" } else { "s" },
        args.threads_per_task,
        if args.threads_per_task == 1 { "" } else { "s" },
        dir.join("array.sbatch").display(),
        dir.join("merge.sbatch").display()
    );
    if !args.submit {
        crate::outln!("# submit the campaign (the merge waits for every task to succeed):");
        for line in submit_lines(&dir) {
            crate::outln!("{line}");
        }
        return Ok(());
    }
    let array_id = sbatch(&["--parsable".into(), dir.join("array.sbatch").to_string_lossy().into_owned()])?;
    let merge_id = sbatch(&[
        "--parsable".into(),
        format!("--dependency=afterok:{array_id}"),
        dir.join("merge.sbatch").to_string_lossy().into_owned(),
    ])?;
    crate::outln!("array job {array_id} ({} tasks), merge job {merge_id}", args.tasks);
    crate::outln!(
        "watch: squeue -j {array_id},{merge_id}   and   despin status {}",
        shell_quote(&dir.to_string_lossy())
    );
    crate::outln!(
        "if a task fails or is cancelled: scancel {merge_id}, then run this command again (finished shards resume at once)"
    );
    Ok(())
}

/// Whether `t` is a time limit sbatch takes: minutes, MM:SS, HH:MM:SS,
/// D-HH, D-HH:MM, D-HH:MM:SS, or UNLIMITED (INFINITE).
fn is_slurm_time(t: &str) -> bool {
    if t.eq_ignore_ascii_case("unlimited") || t.eq_ignore_ascii_case("infinite") {
        return true;
    }
    let number = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let (days, clock) = match t.split_once('-') {
        Some((d, c)) => (Some(d), c),
        None => (None, t),
    };
    let parts: Vec<&str> = clock.split(':').collect();
    days.is_none_or(number) && (1..=3).contains(&parts.len()) && parts.iter().all(|p| number(p))
}

#[cfg(test)]
mod tests {
    #[test]
    fn slurm_time_limits_are_the_forms_sbatch_takes() {
        for ok in ["30", "30:00", "4:00:00", "1-00", "1-12:30", "2-00:00:00", "UNLIMITED", "infinite"] {
            assert!(super::is_slurm_time(ok), "{ok}");
        }
        for bad in ["", "abc", "4h", "1:2:3:4", "-4:00", "1-", "4:00:", "1.5", "1-2-3"] {
            assert!(!super::is_slurm_time(bad), "{bad}");
        }
    }
}
