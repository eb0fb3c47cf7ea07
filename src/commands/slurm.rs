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
