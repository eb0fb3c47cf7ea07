//! `runs.arrow`: one row per run, README's columns, and reading it back.

mod factor;
mod failure;
mod info;
mod read;
mod row;
mod schema;
mod write;

/// The major version of runs.arrow's format, in its metadata as
/// `despin.runs_format`. A reader refuses another major version, and a file
/// without it (format 1, despin 0.3 and earlier: no factor columns, no
/// design position), rather than guess what its rows mean.
pub const RUNS_FORMAT: u32 = 2;

pub use factor::*;
pub use failure::*;
pub use info::*;
pub use read::*;
pub use row::*;
pub use schema::*;
pub use write::*;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::Provenance;
    use crate::io::write_arrow_file;
    use crate::regimes::Regime;
    use crate::runs::RunStatus;

    #[test]
    fn rows_round_trip_through_a_file() {
        let row = RunRow {
            run_id: 3,
            seed: 99,
            group: "g".into(),
            altitude_km: 770.0,
            inclination_deg: 98.3,
            inertia: [1.0, 2.0, 3.0],
            tensor: [4.0, 5.0, 6.0, 0.1, 0.2, 0.3],
            moment: [10.0, 0.0, 0.0],
            omega_initial_deg_s: 2.0,
            rho0_deg: 30.0,
            sigma0_deg: 40.0,
            horizon_days: 5.0,
            status: RunStatus::Ok,
            error: None,
            regime: None,
            deceleration_days: None,
            final_omega_mean: Some(1.8),
            final_omega_std: Some(0.01),
            final_regime_days: None,
            steps: 1000,
            rhs_evaluations: 12001,
            deceleration_efold_days: Some(600.5),
            final_delta_m_mean_deg: None,
            final_theta_range_deg: Some(12.0),
            regime_windows: vec![Regime::Decelerating, Regime::Chaos],
            ..RunRow::default()
        };
        let failed = RunRow {
            run_id: 4,
            status: RunStatus::Failed,
            error: Some(RunFailure::Other("why".into())),
            final_omega_mean: None,
            regime_windows: vec![],
            ..row.clone()
        };
        let prov = Provenance { version: "v".into(), scenario: "s".into(), seed: 1, extra: vec![] };
        let dir = std::env::temp_dir().join(format!("despin-runs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("runs.arrow");
        write_arrow_file(&path, &runs_batches(&[row.clone(), failed.clone()], 1024, &prov).unwrap()).unwrap();
        let (back, meta) = read_runs(&path).unwrap();
        assert_eq!(back, vec![row, failed]);
        assert_eq!(meta["despin.seed"], "1");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_file_that_cannot_be_read_says_which_and_why_by_its_kind() {
        use crate::io::ReadErrorKind;
        let dir = std::env::temp_dir().join(format!("despin-runs-kinds-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let missing = dir.join("none.arrow");
        let e = read_runs(&missing).unwrap_err();
        assert_eq!(e.kind, ReadErrorKind::Unreadable);
        assert!(e.to_string().starts_with(&format!("{}: ", missing.display())), "{e}");
        // A good file, then cut short as a crash or a copy would leave it.
        let prov = Provenance { version: "v".into(), scenario: "s".into(), seed: 1, extra: vec![] };
        let row = RunRow { run_id: 0, status: RunStatus::Ok, ..RunRow::default() };
        let path = dir.join("runs.arrow");
        write_arrow_file(&path, &runs_batches(&[row], 1024, &prov).unwrap()).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
        let e = read_runs(&path).unwrap_err();
        assert_eq!(e.kind, ReadErrorKind::Damaged, "{e}");
        assert_eq!(e.path, path);
        // Another runs format, and metadata that is not despin's.
        let mut meta = std::collections::HashMap::new();
        meta.insert("despin.runs_format".to_string(), "99".to_string());
        let e = check_format(&path, &meta).unwrap_err();
        assert_eq!(e.kind, ReadErrorKind::OtherFormat);
        assert!(e.detail.contains("runs format 99"), "{e}");
        meta.insert("despin.runs_format".to_string(), RUNS_FORMAT.to_string());
        assert!(check_format(&path, &meta).is_ok());
        let e = campaign_info(&path, &meta).unwrap_err();
        assert_eq!(e.kind, ReadErrorKind::Contents);
        assert!(e.detail.starts_with("no despin."), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
