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
