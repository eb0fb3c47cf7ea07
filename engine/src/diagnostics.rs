//! Which torque matters when: each torque's components over one run, for
//! `despin simulate --torques`.
//!
//! [`simulate_with_torques`] integrates a run exactly as [`crate::simulate`]
//! does (the same steps, the same bits: the torques are computed beside the
//! integration from each accepted step's state, never fed back) and records
//! at every sample time each torque's body-axis components, the attitude
//! quaternion, the direction of the Sun and the lit share of its disc; and
//! over every orbit the root mean square of each torque's magnitude, by the
//! trapezoid over every accepted step (finer than the per-orbit statistics,
//! which thin the fast phase to a few hundred observations per orbit).

use crate::constants::SECONDS_PER_DAY;
use crate::dynamics::{Params, StateVector};
use crate::integrator::reached_from;
use crate::kernel::ModelLanes;
use crate::lanes::V3;
use crate::run::{RunConfig, RunResult};

/// The torques' names, in the order of [`TorqueSample::torques`] and
/// [`OrbitTorques::rms`]: the suffixes of the output columns.
pub const TORQUE_NAMES: [&str; 4] = ["gravity_gradient", "residual_dipole", "eddy", "radiation"];

/// One sample: the torques and where the Sun is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueSample {
    /// Time, days.
    pub t_days: f64,
    /// Each torque in body axes, N m, in the order of [`TORQUE_NAMES`]
    /// (zero for a torque that is switched off); None while the run is
    /// spin-averaged (`averaging = "auto"`), which integrates K and not
    /// the attitude, so that there are no body axes to give them in.
    pub torques: Option<[[f64; 3]; 4]>,
    /// The attitude quaternion (w, x, y, z), body to inertial; None while
    /// the run is spin-averaged.
    pub q: Option<[f64; 4]>,
    /// The unit vector from the satellite to the Sun, inertial axes; None
    /// without the orbit's epoch, which places the Sun.
    pub sun: Option<[f64; 3]>,
    /// The lit share of the Sun's disc (1 in sunlight, 0 in the umbra);
    /// None without the epoch.
    pub sunlit: Option<f64>,
}

/// One orbit's torques: the root mean square of each torque's magnitude
/// over the orbit, N m, in the order of [`TORQUE_NAMES`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitTorques {
    /// sqrt of the time mean of |torque|^2 over the orbit (while the run is
    /// spin-averaged, of the averaged torque: the mean over the spin that
    /// turns and brakes K, without the part that a turn averages out).
    pub rms: [f64; 4],
}

/// The torques of a run: a sample per trajectory sample, an entry per
/// per-orbit row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TorqueRecord {
    /// At every sample time (the run's [`RunResult::samples`]' times).
    pub samples: Vec<TorqueSample>,
    /// One per orbit (the run's [`RunResult::per_orbit`]'s orbits).
    pub orbits: Vec<OrbitTorques>,
}

/// Integrates one run as [`crate::simulate_cancellable`] does and records
/// its torques beside it ([`TorqueRecord`]); None when `cancel` was set.
/// The samples are taken when the config asks for samples. A run's
/// spin-averaged part (`averaging = "auto"`) is recorded by its averaged
/// torques: integrated once more beside the run, from the same state by
/// the same steps (it is a function of the run alone), since the run hands
/// its observer the full model's steps only.
pub fn simulate_with_torques(
    params: &Params,
    y0: &StateVector,
    config: &RunConfig,
    cancel: &std::sync::atomic::AtomicBool,
) -> Option<(RunResult, TorqueRecord)> {
    let model = ModelLanes::from_params(params);
    // The Sun without radiation: a shape of no facets still places it.
    let sunlight = params.epoch().map(|epoch| {
        crate::radiation::RadiationLanes::new(
            &[],
            &[],
            None,
            false,
            epoch.julian_date() - crate::sun::J2000_JD,
            params.orbit().radius_m,
        )
    });
    let period = params.orbit().draconic_period();
    let mut recorder = Recorder {
        model: &model,
        sunlight: sunlight.as_ref(),
        horizon: config.horizon_days * SECONDS_PER_DAY,
        sample_dt: config.sample_interval_days.map(|d| d * SECONDS_PER_DAY),
        period,
        next_sample: 0,
        next_orbit: 1,
        orbit_start: 0.0,
        last: None,
        integral: [0.0; 4],
        record: TorqueRecord::default(),
    };
    let prefix = crate::averaged::prefix_observed(
        &model,
        y0,
        config,
        period,
        Some(&mut |t, parts: &[nalgebra::Vector3<f64>; 4], step_end| {
            recorder.step(t, parts.map(|p| p.norm_squared()), None, step_end);
        }),
        &|| cancel.load(std::sync::atomic::Ordering::SeqCst),
    );
    if prefix.is_some_and(|p| p.abandoned) {
        return None;
    }
    let mut on_step = |t: f64, y: &StateVector| {
        let omega = V3::new(y[0], y[1], y[2]);
        let q = [y[3], y[4], y[5], y[6]];
        let parts = model.torque_parts(t, q, omega);
        recorder.step(t, parts.map(|p| p.dot(p)), Some((parts.map(|p| [p.x, p.y, p.z]), q)), true);
    };
    let result = crate::run::simulate_observed_cancellable(params, y0, config, &mut on_step, cancel)?;
    let record = recorder.finish(result.per_orbit.orbits.len());
    Some((result, record))
}

/// The record being taken, step by step: the sample and orbit stops of
/// the run (it steps exactly onto each) and each orbit's trapezoid of
/// |torque|^2.
struct Recorder<'a> {
    model: &'a ModelLanes<f64>,
    sunlight: Option<&'a crate::radiation::RadiationLanes<f64>>,
    horizon: f64,
    sample_dt: Option<f64>,
    period: f64,
    next_sample: u64,
    next_orbit: u64,
    /// The orbit's start, the last step's time and squares, the integral.
    orbit_start: f64,
    last: Option<(f64, [f64; 4])>,
    integral: [f64; 4],
    record: TorqueRecord,
}

impl Recorder<'_> {
    /// The run at `t`, with each torque's squared magnitude and, from the
    /// full model, the torques in body axes and the attitude; `step_end`
    /// when `t` is a step's end (which alone can reach a stop), not a point
    /// within an averaged step.
    fn step(&mut self, t: f64, squares: [f64; 4], body: Option<([[f64; 3]; 4], [f64; 4])>, step_end: bool) {
        if let Some((t_last, previous)) = self.last {
            for k in 0..4 {
                self.integral[k] += 0.5 * (previous[k] + squares[k]) * (t - t_last);
            }
        }
        self.last = Some((t, squares));
        if !step_end {
            return;
        }
        let (t_sample, t_orbit) = crate::run::next_stops(
            self.horizon,
            self.sample_dt,
            self.next_sample,
            self.period,
            self.next_orbit,
        );
        if t >= reached_from(t_sample) {
            self.next_sample += 1;
            let (sun, sunlit) = match self.sunlight {
                Some(s) => {
                    let model = self.model;
                    let p = model.orbit.point(model.orbit.node_angle(t), t);
                    let (to_sun, distance, lit) = s.sunlight(t, &p, model.orbit.radius);
                    let u = to_sun.scale(1.0 / distance);
                    (Some([u.x, u.y, u.z]), Some(lit))
                }
                None => (None, None),
            };
            self.record.samples.push(TorqueSample {
                t_days: t / SECONDS_PER_DAY,
                torques: body.map(|b| b.0),
                q: body.map(|b| b.1),
                sun,
                sunlit,
            });
        }
        if t >= reached_from(t_orbit) {
            self.next_orbit += 1;
            self.record.orbits.push(close(&mut self.integral, t - self.orbit_start));
            self.orbit_start = t;
        }
    }

    /// The record of a run of `orbits` per-orbit rows: the last orbit, cut
    /// by the horizon (or the run's end), closed as the per-orbit
    /// statistics close it.
    fn finish(mut self, orbits: usize) -> TorqueRecord {
        if self.record.orbits.len() < orbits {
            let t_last = self.last.map_or(self.orbit_start, |(t, _)| t);
            self.record.orbits.push(close(&mut self.integral, t_last - self.orbit_start));
        }
        self.record
    }
}

/// The RMS of each torque over a span of `span` seconds from its
/// trapezoid `integral` (then reset for the next orbit).
fn close(integral: &mut [f64; 4], span: f64) -> OrbitTorques {
    let rms = integral.map(|i| if span > 0.0 { (i / span).sqrt() } else { 0.0 });
    *integral = [0.0; 4];
    OrbitTorques { rms }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::initial::flat_spin;

    #[test]
    fn the_record_follows_the_run_s_samples_and_orbits_and_its_torques_are_the_model_s() {
        let params = Params::typical();
        let y0 = flat_spin(params.orbit(), 30.0, 120.0, 2.0);
        let config =
            RunConfig { horizon_days: 0.75, sample_interval_days: Some(0.01), ..RunConfig::default() };
        let cancel = std::sync::atomic::AtomicBool::new(false);
        let (run, record) = simulate_with_torques(&params, &y0, &config, &cancel).unwrap();
        // The same run, bit for bit, as without the record (by its
        // printout: the NaN of an absent observable is not equal to itself).
        let plain = crate::simulate(&params, &y0, &config);
        assert!(format!("{run:?}") == format!("{plain:?}"), "the record changed the run");
        assert_eq!(record.samples.len(), run.samples.len());
        for (s, o) in record.samples.iter().zip(&run.samples) {
            assert_eq!(s.t_days.to_bits(), o.t_days.to_bits());
        }
        assert_eq!(record.orbits.len(), run.per_orbit.orbits.len());
        // No epoch in the typical orbit: no Sun; no radiation: no torque.
        assert!(record.samples.iter().all(|s| s.sun.is_none() && s.torques.unwrap()[3] == [0.0; 3]));
        // The gravity-gradient torque by hand at a sample:
        // 3 mu/R^3 (R_b x J R_b), R_b the vertical in body axes.
        let s = &record.samples[17];
        let model = ModelLanes::from_params(&params);
        let t = s.t_days * SECONDS_PER_DAY;
        let p = model.orbit.point(model.orbit.node_angle(t), t);
        let a = crate::attitude::attitude_matrix(s.q.unwrap());
        let r = a.apply_transpose(p.radial);
        let j = model.inertia;
        let expected = r.cross(j.component_mul(r)).scale(model.three_mu_over_r3);
        for (c, e) in [expected.x, expected.y, expected.z].iter().enumerate() {
            assert!(
                (s.torques.unwrap()[0][c] - e).abs() <= 1e-12 * e.abs().max(1e-9),
                "{c}: {:?} vs {e}",
                s.torques
            );
        }
        // The RMS lies between the smallest and largest magnitude sampled in
        // the first orbit, for each torque that acts.
        let period_days = run.per_orbit.period_s / SECONDS_PER_DAY;
        for (k, name) in TORQUE_NAMES.iter().enumerate().take(3) {
            let m: Vec<f64> = record
                .samples
                .iter()
                .filter(|s| s.t_days <= period_days)
                .map(|s| s.torques.unwrap()[k].iter().map(|x| x * x).sum::<f64>().sqrt())
                .collect();
            let (lo, hi) = m.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), x| (lo.min(*x), hi.max(*x)));
            let rms = record.orbits[0].rms[k];
            assert!(lo > 0.0 && lo <= rms && rms <= hi, "{name}: {lo} <= {rms} <= {hi}");
        }
    }
}
