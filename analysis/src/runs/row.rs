//! One run's row: its status, its place in the design and its values.

use super::RunFailure;
use super::schema::{Get, INPUTS};
use crate::regimes::Regime;

/// Whether a run finished.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RunStatus {
    /// Integrated to the horizon and classified.
    #[default]
    Ok,
    /// Stopped early or not integrated; `error` says why.
    Failed,
}

impl RunStatus {
    /// Its name in the files: `ok` or `failed`.
    pub fn name(self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::Failed => "failed",
        }
    }

    pub(super) fn from_name(name: &str) -> Option<RunStatus> {
        [RunStatus::Ok, RunStatus::Failed].into_iter().find(|s| s.name() == name)
    }
}

/// A run's row of Saltelli's cross-design.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DesignRow {
    /// Matrix A.
    A,
    /// Matrix B.
    B,
    /// A with the input named here (a factor's dotted key) taken from B.
    AB(String),
}

/// Where a run sits in its scenario's design.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Position {
    /// The scenario cell, 0-based (`cell`).
    pub cell: u32,
    /// The design point within the cell (`design_point`).
    pub point: u64,
    /// Saltelli designs: the base point and the row (`saltelli_base`,
    /// `saltelli_row`: A, B or AB, `saltelli_input`: the input of an AB row).
    pub saltelli: Option<(u64, DesignRow)>,
    /// Morris designs: the trajectory, the step and the input that step
    /// moved (`morris_trajectory`, `morris_step`, `morris_input`, columns
    /// that only a Morris campaign's runs.arrow has).
    pub morris: Option<MorrisStep>,
}

/// A run's place in a Morris design.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MorrisStep {
    /// The trajectory, 0-based.
    pub trajectory: u64,
    /// The step within it, 0 to k.
    pub step: u64,
    /// The input (a factor's dotted key) moved from the step before; none
    /// at step 0.
    pub input: Option<String>,
}

/// One run's row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunRow {
    /// Index in the design.
    pub run_id: u64,
    /// The run's seed.
    pub seed: u64,
    /// Its group.
    pub group: String,
    /// Its place in the design.
    pub position: Position,
    /// Orbit altitude, km.
    pub altitude_km: f64,
    /// Orbit inclination, deg.
    pub inclination_deg: f64,
    /// Principal moments, kg m^2.
    pub inertia: [f64; 3],
    /// Magnetic tensor xx, yy, zz, xy, xz, yz, S m^4.
    pub tensor: [f64; 6],
    /// Residual moment, A m^2.
    pub moment: [f64; 3],
    /// Initial spin rate, deg/s.
    pub omega_initial_deg_s: f64,
    /// Initial direction of K, deg.
    pub rho0_deg: f64,
    /// Initial direction of K, deg.
    pub sigma0_deg: f64,
    /// Simulated span, days.
    pub horizon_days: f64,
    /// Whether it finished.
    pub status: RunStatus,
    /// Why a run failed.
    pub error: Option<RunFailure>,
    /// Final regime (None for failed runs).
    pub regime: Option<Regime>,
    /// End of the deceleration stage, days.
    pub deceleration_days: Option<f64>,
    /// omega/omega_0 over the final window: mean of the per-orbit means.
    pub final_omega_mean: Option<f64>,
    /// omega/omega_0 over the final window: standard deviation of the
    /// per-orbit means.
    pub final_omega_std: Option<f64>,
    /// When the final regime set in, days.
    pub final_regime_days: Option<f64>,
    /// Accepted steps.
    pub steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// The fitted e-folding time of the deceleration stage, days.
    pub deceleration_efold_days: Option<f64>,
    /// The other features of the final window that the classification used
    /// (see `analysis::regimes::WindowFeatures`).
    pub final_omega_swing: Option<f64>,
    /// See `final_omega_swing`.
    pub final_rho_cone_deg: Option<f64>,
    /// See `final_omega_swing`.
    pub final_vertical_deg: Option<f64>,
    /// See `final_omega_swing`.
    pub final_theta_range_deg: Option<f64>,
    /// See `final_omega_swing` (null without a residual moment).
    pub final_delta_m_mean_deg: Option<f64>,
    /// See `final_omega_swing` (null without a residual moment).
    pub final_delta_m_range_deg: Option<f64>,
    /// Whether the run's scenario spin-averages (`[integrator] averaging
    /// = "auto"`): its file then has `handover_days`.
    pub averaged: bool,
    /// When the full model took over from the spin-averaged one, days
    /// (null: it never did, or averaging did not apply to the run).
    pub handover_days: Option<f64>,
    /// The regime of every classification window, in time order (empty
    /// for a failed run).
    pub regime_windows: Vec<Regime>,
    /// The values of the factors the run's design varied, by column name:
    /// the dotted scenario key of a number, `KEY.x` etc. for a direction's
    /// unit vector. A factor column of the file is null in a run whose
    /// design did not vary it.
    pub factors: Vec<(String, f64)>,
}

impl RunRow {
    /// Whether the run finished.
    pub fn is_ok(&self) -> bool {
        self.status == RunStatus::Ok
    }

    /// The value of factor column `column`, if the run's design varied it.
    pub fn factor(&self, column: &str) -> Option<f64> {
        self.factors.iter().find(|(c, _)| c == column).map(|(_, v)| *v)
    }

    /// The value of a column of runs.arrow that says what the run was
    /// given: a factor column ([`Self::factor`]), or one of the inputs
    /// every run has ([`input_columns`]: its cell, orbit, inertia, tensor,
    /// moment and initial spin), which is what a design of cells varies.
    pub fn input(&self, column: &str) -> Option<f64> {
        if let Some(v) = self.factor(column) {
            return Some(v);
        }
        if column == "cell" {
            return Some(f64::from(self.position.cell));
        }
        given().find(|(name, _)| *name == column).map(|(_, get)| get(self))
    }
}

/// runs.arrow's input columns ([`INPUTS`]) but the horizon, which says how
/// long a run ran, not what it was given.
fn given() -> impl Iterator<Item = (&'static str, Get)> {
    INPUTS.iter().filter(|(name, ..)| *name != "horizon_days").map(|(name, get, _)| (*name, *get))
}

/// The columns of runs.arrow that every run has and that say what it was
/// given ([`RunRow::input`]), in the file's order: `cell`, then the orbit,
/// inertia, tensor, moment and initial spin.
pub fn input_columns() -> impl Iterator<Item = &'static str> {
    std::iter::once("cell").chain(given().map(|(name, _)| name))
}
