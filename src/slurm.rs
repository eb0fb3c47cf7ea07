//! `despin slurm`: a campaign as a Slurm array job. One array task per
//! shard runs `despin run --shard K/N --resume` into DIR/shards/shard-K; a
//! merge job, held until every task has succeeded, merges them into DIR as
//! `despin run -o DIR` would have written it (same bytes: the merge
//! contract). Every task reads the scenario copied into DIR, so nothing
//! that happens to the original file can make two tasks disagree.
//!
//! Resubmitting is the recovery for everything (a node failure, a time
//! limit, a cancelled task): the tasks resume their shards, so nothing
//! finished is computed again, and Slurm's own requeue does the same.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::Failure;

/// What `despin slurm` was asked (its command-line arguments).
#[derive(Clone, Debug, clap::Args)]
pub struct SlurmArgs {
    /// A scenario file, or the name of an embedded scenario.
    pub scenario: String,
    /// The campaign directory (the merged result lands here).
    #[arg(short = 'o', long = "output", value_name = "OUTPUT")]
    pub out: PathBuf,
    /// Array tasks: one shard each.
    #[arg(long)]
    pub tasks: u64,
    /// Threads (CPUs) per task.
    #[arg(long, default_value_t = 1)]
    pub threads_per_task: u64,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task, in Slurm's format (e.g. 2-00:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// Slurm account to charge.
    #[arg(long)]
    pub account: Option<String>,
    /// Runs per chunk file (a killed task loses only its runs in flight:
    /// each run is journaled the moment it finishes).
    #[arg(long, default_value_t = crate::campaign::DEFAULT_CHUNK)]
    pub chunk: u64,
    /// Submit both jobs with sbatch (else print the lines to run).
    #[arg(long)]
    pub submit: bool,
    /// The merged campaign's table files: arrow, parquet or both.
    #[arg(long, default_value = "arrow", value_name = "arrow|parquet|both")]
    pub format: analysis::io::TableFormat,
}

/// A word for a POSIX shell: single-quoted, with `'` as `'\''`.
pub fn shell_quote(s: &str) -> String {
    if !s.is_empty() && s.bytes().all(|b| b.is_ascii_alphanumeric() || b"/._-+=:,@%".contains(&b)) {
        return s.to_string();
    }
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// A value on an `#SBATCH` line: sbatch splits those lines at whitespace
/// and groups with double quotes (escaped inside as `\"`), not like a shell.
pub fn sbatch_quote(s: &str) -> String {
    if s.is_empty() || s.chars().any(|c| c.is_whitespace() || c == '"' || c == '\'') {
        format!("\"{}\"", s.replace('"', "\\\""))
    } else {
        s.to_string()
    }
}

/// The two job scripts.
#[derive(Clone, Debug, PartialEq)]
pub struct Scripts {
    /// The array job: one task per shard.
    pub array: String,
    /// The merge job.
    pub merge: String,
}

fn header(name: &str, args: &SlurmArgs, log: &str, cpus: u64) -> String {
    let mut h = format!(
        "#!/bin/bash\n# Written by despin {} (`despin slurm`). Submitting it again resumes what is unfinished.\n#SBATCH --job-name={}\n#SBATCH --cpus-per-task={cpus}\n#SBATCH --output={log}\n",
        env!("CARGO_PKG_VERSION"),
        sbatch_quote(name)
    );
    for (key, value) in [("partition", &args.partition), ("time", &args.time), ("account", &args.account)] {
        if let Some(v) = value {
            h.push_str(&format!("#SBATCH --{key}={}\n", sbatch_quote(v)));
        }
    }
    h
}

/// The scripts for a campaign in the absolute directory `dir`, run by the
/// despin binary at `exe`, with `name` as the job name's stem.
pub fn scripts(args: &SlurmArgs, dir: &Path, exe: &Path, name: &str) -> Scripts {
    let q = |p: &Path| shell_quote(&p.to_string_lossy());
    let n = args.tasks;
    let shards = dir.join("shards");
    let logs = dir.join("logs");
    let mut array = header(
        &format!("despin-{name}"),
        args,
        &sbatch_quote(&logs.join("shard-%a.out").to_string_lossy()),
        args.threads_per_task,
    );
    array.push_str(&format!("#SBATCH --array=1-{n}\n#SBATCH --requeue\n"));
    array.push_str(&format!(
        "set -euo pipefail\nexec {} run {} -o {}/shard-\"${{SLURM_ARRAY_TASK_ID}}\" --shard \"${{SLURM_ARRAY_TASK_ID}}/{n}\" --resume --threads {} --chunk {}\n",
        q(exe),
        q(&dir.join("scenario.toml")),
        q(&shards),
        args.threads_per_task,
        args.chunk
    ));
    let log = sbatch_quote(&logs.join("merge.out").to_string_lossy());
    let mut merge = header(&format!("despin-{}-merge", name), args, &log, 1);
    let shard_dirs: Vec<String> = (1..=n).map(|k| q(&shards.join(format!("shard-{k}")))).collect();
    let format = match args.format {
        analysis::io::TableFormat::Arrow => String::new(),
        other => format!(" --format {other}"),
    };
    merge.push_str(&format!(
        "set -euo pipefail\nexec {} merge -o {} {}{format}\n",
        q(exe),
        q(dir),
        shard_dirs.join(" ")
    ));
    Scripts { array, merge }
}

/// The sbatch command lines (as shell text) that submit the two scripts.
pub fn submit_lines(dir: &Path) -> [String; 2] {
    let q = |p: PathBuf| shell_quote(&p.to_string_lossy());
    [
        format!("jobid=$(sbatch --parsable {})", q(dir.join("array.sbatch"))),
        format!("sbatch --dependency=afterok:${{jobid%%;*}} {}", q(dir.join("merge.sbatch"))),
    ]
}

pub(crate) fn input(msg: String) -> Failure {
    Failure::Input(msg)
}

/// Runs sbatch with `args`; its job id (the --parsable output, without a
/// cluster name).
pub(crate) fn sbatch(args: &[String]) -> Result<String, Failure> {
    let out = Command::new("sbatch").args(args).output().map_err(|e| {
        Failure::Run(format!(
            "sbatch: {e} (is Slurm installed here? without --submit, despin prints the lines to run)"
        ))
    })?;
    if !out.status.success() {
        return Err(Failure::Run(format!(
            "sbatch {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    Ok(text.trim().split(';').next().unwrap_or_default().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(tasks: u64) -> SlurmArgs {
        SlurmArgs {
            scenario: "quick".into(),
            out: "x".into(),
            tasks,
            threads_per_task: 4,
            partition: Some("short".into()),
            time: Some("02:00:00".into()),
            account: None,
            chunk: 16,
            submit: false,
            format: analysis::io::TableFormat::Arrow,
        }
    }

    #[test]
    fn the_array_script_runs_one_resumable_shard_per_task() {
        let s =
            scripts(&args(12), Path::new("/data/my runs/c1"), Path::new("/opt/despin/bin/despin"), "quick");
        let lines: Vec<&str> = s.array.lines().collect();
        assert_eq!(lines[0], "#!/bin/bash");
        assert!(lines[1].contains(env!("CARGO_PKG_VERSION")), "{}", lines[1]);
        for expected in [
            "#SBATCH --array=1-12",
            "#SBATCH --cpus-per-task=4",
            "#SBATCH --partition=short",
            "#SBATCH --time=02:00:00",
            "#SBATCH --output=\"/data/my runs/c1/logs/shard-%a.out\"",
            "#SBATCH --requeue",
            "#SBATCH --job-name=despin-quick",
        ] {
            assert!(lines.contains(&expected), "no {expected:?} in\n{}", s.array);
        }
        assert!(!s.array.contains("--account"));
        let exec = lines.last().unwrap();
        assert_eq!(
            *exec,
            "exec /opt/despin/bin/despin run '/data/my runs/c1/scenario.toml' -o '/data/my runs/c1/shards'/shard-\"${SLURM_ARRAY_TASK_ID}\" --shard \"${SLURM_ARRAY_TASK_ID}/12\" --resume --threads 4 --chunk 16"
        );
    }

    #[test]
    fn the_merge_script_names_every_shard_into_the_campaign_directory() {
        let s = scripts(&args(3), Path::new("/c"), Path::new("/bin/despin"), "q");
        assert_eq!(
            s.merge.lines().last().unwrap(),
            "exec /bin/despin merge -o /c /c/shards/shard-1 /c/shards/shard-2 /c/shards/shard-3"
        );
        assert!(s.merge.contains("#SBATCH --job-name=despin-q-merge\n"));
        let parquet = SlurmArgs { format: analysis::io::TableFormat::Both, ..args(3) };
        let s = scripts(&parquet, Path::new("/c"), Path::new("/bin/despin"), "q");
        assert!(s.merge.ends_with("/c/shards/shard-3 --format both\n"), "{}", s.merge);
        assert!(s.merge.contains("#SBATCH --cpus-per-task=1\n"));
        assert!(!s.merge.contains("--array"));
    }

    #[test]
    fn the_merge_waits_for_the_array_to_succeed() {
        let [a, m] = submit_lines(Path::new("/it's here"));
        assert_eq!(a, "jobid=$(sbatch --parsable '/it'\\''s here/array.sbatch')");
        assert_eq!(m, "sbatch --dependency=afterok:${jobid%%;*} '/it'\\''s here/merge.sbatch'");
    }

    #[test]
    fn sbatch_lines_group_with_double_quotes() {
        assert_eq!(sbatch_quote("/a/b-%a.out"), "/a/b-%a.out");
        assert_eq!(sbatch_quote("/my runs/x"), "\"/my runs/x\"");
        assert_eq!(sbatch_quote("say \"hi\""), "\"say \\\"hi\\\"\"");
    }

    #[test]
    fn shell_quoting_survives_spaces_quotes_and_dollars() {
        assert_eq!(shell_quote("/plain/path-1.toml"), "/plain/path-1.toml");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
        assert_eq!(shell_quote("$HOME"), "'$HOME'");
        assert_eq!(shell_quote(""), "''");
        // And a real shell reads them back as one word each.
        for word in ["a b", "it's", "$HOME `x`", "tab\there", "/ok"] {
            let out = std::process::Command::new("sh")
                .arg("-c")
                .arg(format!("printf %s {}", shell_quote(word)))
                .output()
                .unwrap();
            assert_eq!(String::from_utf8_lossy(&out.stdout), word);
        }
    }
}
