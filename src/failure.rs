//! The runner's error: every failure says whether it was the input (exit
//! status 2) or the run (exit status 1); the command line maps it to its
//! exit status in one place.

/// An error with its kind.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Failure {
    /// Bad usage or bad input (a scenario, a file, an option): exit status 2.
    Input(String),
    /// A failure while running (a full disk, say): exit status 1.
    Run(String),
    /// Stopped on request (the Python package's KeyboardInterrupt): every
    /// finished run is on disk, and a resume continues. Exit status 130.
    Interrupted(String),
}

impl Failure {
    /// The exit status of the command line: 2 for input, 1 for a run.
    pub fn exit_status(&self) -> u8 {
        match self {
            Failure::Input(_) => 2,
            Failure::Run(_) => 1,
            Failure::Interrupted(_) => 130,
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        match self {
            Failure::Input(m) | Failure::Run(m) | Failure::Interrupted(m) => m,
        }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.message())
    }
}

impl std::error::Error for Failure {}

/// A file that cannot be read is bad input (exit status 2), with its path.
impl From<analysis::io::ReadError> for Failure {
    fn from(e: analysis::io::ReadError) -> Failure {
        Failure::Input(e.to_string())
    }
}

/// Makes the output directory `path` (and its parents), or says why not:
/// a file in the way is named as such (the system's "Not a directory" or
/// "File exists" would name a path below it, or no reason).
pub fn make_dir(path: &std::path::Path) -> Result<(), Failure> {
    if let Some(file) = path.ancestors().find(|p| !p.as_os_str().is_empty() && p.exists() && !p.is_dir()) {
        return Err(Failure::Input(not_a_directory(file)));
    }
    std::fs::create_dir_all(path).map_err(|e| Failure::Input(format!("{}: {e}", path.display())))
}

/// What is said of an output directory that is a file.
pub fn not_a_directory(path: &std::path::Path) -> String {
    format!("{}: is a file, not a directory (-o names a directory)", path.display())
}
