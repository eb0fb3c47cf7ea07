//! Why a run failed, as data: what runs.arrow's `error` column says.

use engine::Outcome;

/// Why a run failed. Written to runs.arrow's `error` column as its
/// [`Display`](std::fmt::Display) text, and read back from it with
/// [`RunFailure::parse`], which gives every text despin writes its variant
/// again (and the same text back).
#[derive(Clone, Debug, PartialEq)]
pub enum RunFailure {
    /// Every draw of one of the run's values was impossible: the key, and
    /// why (`impossible values: KEY: WHY`).
    Impossible {
        /// The scenario key.
        key: String,
        /// Why its draws were all impossible.
        why: String,
    },
    /// The run's model could not be built (`invalid parameters: ...`).
    InvalidParameters(String),
    /// The integration stopped before the horizon: a non-finite state, a
    /// step size that collapsed, or the step limit.
    Stopped(Outcome),
    /// A defect caught while the run was integrated or classified
    /// (`internal error: ...`).
    Internal(String),
    /// The run's trajectory could not be written (`trajectory not written: ...`).
    TrajectoryNotWritten(String),
    /// A reason this version does not know (written by another), kept as
    /// written.
    Other(String),
}

const IMPOSSIBLE: &str = "impossible values: ";
const INVALID: &str = "invalid parameters: ";
const INTERNAL: &str = "internal error: ";
const TRAJECTORY: &str = "trajectory not written: ";

impl std::fmt::Display for RunFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunFailure::Impossible { key, why } => write!(f, "{IMPOSSIBLE}{key}: {why}"),
            RunFailure::InvalidParameters(e) => write!(f, "{INVALID}{e}"),
            RunFailure::Stopped(outcome) => f.write_str(&outcome.reason().unwrap_or_default()),
            RunFailure::Internal(m) => write!(f, "{INTERNAL}{m}"),
            RunFailure::TrajectoryNotWritten(e) => write!(f, "{TRAJECTORY}{e}"),
            RunFailure::Other(text) => f.write_str(text),
        }
    }
}

impl RunFailure {
    /// The failure an `error` text says.
    pub fn parse(text: &str) -> RunFailure {
        if let Some(rest) = text.strip_prefix(IMPOSSIBLE)
            && let Some((key, why)) = rest.split_once(": ")
        {
            return RunFailure::Impossible { key: key.into(), why: why.into() };
        }
        if let Some(e) = text.strip_prefix(INVALID) {
            return RunFailure::InvalidParameters(e.into());
        }
        if let Some(m) = text.strip_prefix(INTERNAL) {
            return RunFailure::Internal(m.into());
        }
        if let Some(e) = text.strip_prefix(TRAJECTORY) {
            return RunFailure::TrajectoryNotWritten(e.into());
        }
        if let Some(outcome) = Outcome::from_reason(text) {
            return RunFailure::Stopped(outcome);
        }
        RunFailure::Other(text.into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_failure_reads_back_as_itself_and_writes_the_same_text() {
        let failures = [
            RunFailure::Impossible {
                key: "body.inertia_kg_m2".into(),
                why: "1000 draws broke the triangle".into(),
            },
            RunFailure::InvalidParameters("inertia: J_x > J_y + J_z".into()),
            RunFailure::Stopped(Outcome::NonFinite { t_days: 12.5 }),
            RunFailure::Stopped(Outcome::StepSizeCollapse { t_days: 0.000125 }),
            RunFailure::Stopped(Outcome::StepLimit { t_days: 3650.0 }),
            RunFailure::Internal("the integrator fell over".into()),
            RunFailure::TrajectoryNotWritten("disk full".into()),
            RunFailure::Other("not run".into()),
        ];
        for f in failures {
            let text = f.to_string();
            assert_eq!(RunFailure::parse(&text), f, "{text}");
            assert_eq!(RunFailure::parse(&text).to_string(), text);
        }
        assert_eq!(
            RunFailure::Stopped(Outcome::NonFinite { t_days: 12.5 }).to_string(),
            "state became non-finite at t = 12.500000 days"
        );
        // A time with more digits than the text keeps still writes the same text back.
        let text = RunFailure::Stopped(Outcome::StepLimit { t_days: 1.0 / 3.0 }).to_string();
        assert_eq!(RunFailure::parse(&text).to_string(), text);
    }
}
