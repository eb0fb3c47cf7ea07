//! The checks of a scenario: structural ones at parse time, and the
//! physical validity of each run's values.

use nalgebra::Vector3;

use super::error::{ScenarioError, at_key};
use super::expand::Resolved;
use super::file::*;
use super::shape::ShapeNumbers;

/// The fastest initial spin taken, deg/s: 100,000 (278 turns a second).
/// A body two metres across spinning so would have its rim at 1.7 km/s, past
/// what any structure holds; the fastest tracked objects turn a few times
/// a second. (Far past it the spin's square overflowed, and the run failed
/// at its first step.)
pub const MAX_SPIN_DEG_S: f64 = 1e5;

/// The most samples a run takes (each a stop of the integrator and a row
/// of its trajectory, held in memory): ten million, a sample every 3.2 s
/// over a year, or every two minutes over forty.
pub const MAX_SAMPLES: f64 = 1e7;

/// The message for an initial spin past [`MAX_SPIN_DEG_S`].
fn too_fast(w: f64) -> String {
    format!(
        "must be at most {MAX_SPIN_DEG_S} deg/s (278 turns a second: no structure holds together faster), got {w}"
    )
}

impl ScenarioFile {
    /// `[[sampling.correlations]]`: on a Monte Carlo or Latin hypercube
    /// design, each of two distinct drawn numbers by their keys, each pair
    /// once, a Spearman correlation in (-1, 1), and all of them together a
    /// correlation matrix (positive definite), else refused naming the
    /// pairs.
    fn check_correlations(&self, text: &str, file: &str) -> Result<(), ScenarioError> {
        let list = &self.sampling.correlations;
        if list.is_empty() {
            return Ok(());
        }
        let key = "sampling.correlations";
        let e = |msg: String| Err(at_key(text, file, key, msg));
        if !matches!(self.sampling.design, Design::MonteCarlo | Design::LatinHypercube) {
            return e(format!(
                "correlations are imposed on monte-carlo and latin-hypercube samples (by rank reordering), not on a {} design: {}",
                self.sampling.design.name(),
                if self.sampling.design == Design::Factorial {
                    "its levels are crossed, not drawn"
                } else {
                    "its estimators assume independent inputs"
                }
            ));
        }
        if self.population.is_some() {
            return e("a population draws within each object from its own values; correlations across its inputs are not supported".into());
        }
        let drawn = self.drawn_numbers();
        let mut seen: Vec<(String, String)> = Vec::new();
        for (i, c) in list.iter().enumerate() {
            let which = format!("correlation {} ({})", i + 1, c.factors.join(", "));
            if c.factors.len() != 2 {
                return e(format!("{which}: factors must name two numbers, got {}", c.factors.len()));
            }
            if c.factors[0] == c.factors[1] {
                return e(format!("{which}: a number is not correlated with itself"));
            }
            for f in &c.factors {
                if !drawn.contains(&f.as_str()) {
                    return e(format!(
                        "{which}: {f} is not a number this scenario draws from a distribution (drawn: {})",
                        if drawn.is_empty() { "none".to_string() } else { drawn.join(", ") }
                    ));
                }
            }
            if !(c.spearman.is_finite() && c.spearman.abs() < 1.0) {
                return e(format!("{which}: spearman must be within (-1, 1), got {}", c.spearman));
            }
            let mut pair = (c.factors[0].clone(), c.factors[1].clone());
            if pair.0 > pair.1 {
                std::mem::swap(&mut pair.0, &mut pair.1);
            }
            if seen.contains(&pair) {
                return e(format!("{which}: this pair is given twice"));
            }
            seen.push(pair);
        }
        if !super::correlations::is_positive_definite(&self.correlation_pairs()) {
            let pairs: Vec<String> =
                list.iter().map(|c| format!("{} ~ {} {}", c.factors[0], c.factors[1], c.spearman)).collect();
            return e(format!(
                "these correlations cannot hold together (their matrix, with 0 for every pair not given, is not positive definite): {}",
                pairs.join("; ")
            ));
        }
        Ok(())
    }

    /// `[model] radiation` needs `orbit.epoch` and `[body.shape]`,
    /// `thermal_reemission` needs radiation, and a shape is read only with
    /// radiation; the shape's own keys are checked by its kind.
    fn check_radiation(&self, text: &str, file: &str) -> Result<(), ScenarioError> {
        let e = |key: &str, msg: String| Err(at_key(text, file, key, msg));
        let m = &self.model;
        if m.thermal_reemission && !m.radiation {
            return e("model.thermal_reemission", "is part of radiation: set radiation = true too".into());
        }
        if m.self_shadowing && !m.radiation {
            return e("model.self_shadowing", "is part of radiation: set radiation = true too".into());
        }
        if m.self_shadowing
            && let Some(Err(why)) = self.body.shape.as_ref().map(|s| s.outlines(&ShapeNumbers::of(|_| 0.0)))
        {
            return e("model.self_shadowing", why.into());
        }
        match (&self.body.shape, m.radiation) {
            (None, true) => {
                return e("model.radiation", "needs a shape for the light to push: give [body.shape]".into());
            }
            // A shape with radiation off is checked and unused, as a tensor is
            // with eddy currents off: one switch compares the two.
            (Some(shape), _) => shape.check().map_err(|(key, why)| {
                // A plate's key has its own line; a key the shape lacks
                // has none: the section's; a facet keeps its index, which
                // the loader turns into its table's line.
                let base = key.split('[').next().unwrap_or(&key);
                let line = super::error::line_of_key(text, &key)
                    .or_else(|| super::error::line_of_key(text, base))
                    .or_else(|| super::error::line_of_key(text, "body.shape"));
                ScenarioError { file: file.into(), line, key: key.clone(), message: why }
            })?,
            (None, false) => {}
        }
        if m.radiation && self.orbit.epoch.is_none() {
            return e("model.radiation", "needs orbit.epoch, which places the Sun".into());
        }
        Ok(())
    }

    /// `design = "grid"`: `grid` names two distinct numbers the scenario
    /// draws from distributions, `levels` is 2 to 1000; and neither key
    /// without that design.
    fn check_grid(&self, text: &str, file: &str) -> Result<(), ScenarioError> {
        let s = &self.sampling;
        let e = |key: &str, msg: String| Err(at_key(text, file, key, msg));
        if s.design != Design::Grid {
            if !s.grid.is_empty() {
                return e("sampling.grid", "is the grid design's: give design = \"grid\"".into());
            }
            if s.levels.is_some() && s.design != Design::Morris {
                return e(
                    "sampling.levels",
                    "is the grid or morris design's: give design = \"grid\" or \"morris\"".into(),
                );
            }
            return Ok(());
        }
        if self.population.is_some() {
            return e(
                "sampling.design",
                "a population draws within each object: monte-carlo, latin-hypercube or sobol".into(),
            );
        }
        let drawn = self.drawn_numbers();
        if s.grid.len() != 2 || s.grid[0] == s.grid[1] {
            return e(
                "sampling.grid",
                format!("must name two distinct numbers the scenario draws (drawn: {})", drawn.join(", ")),
            );
        }
        for k in &s.grid {
            if !drawn.contains(&k.as_str()) {
                return e(
                    "sampling.grid",
                    format!(
                        "{k} is not a number this scenario draws from a distribution (drawn: {})",
                        drawn.join(", ")
                    ),
                );
            }
        }
        match s.levels {
            Some(n) if (2..=1000).contains(&n) => Ok(()),
            Some(n) => e("sampling.levels", format!("must be 2 to 1000 levels per number, got {n}")),
            None => {
                e("sampling.levels", "is required for a grid: the levels of each of its two numbers".into())
            }
        }
    }

    /// `design = "morris"`: `trajectories` 2 to 100,000, `levels` even, 2
    /// to 1000, at least one drawn input, and no population; and
    /// `trajectories` without that design is refused.
    fn check_morris(&self, text: &str, file: &str) -> Result<(), ScenarioError> {
        let s = &self.sampling;
        let e = |key: &str, msg: String| Err(at_key(text, file, key, msg));
        if self.population.is_some() {
            return e(
                "sampling.design",
                "a population draws within each object: monte-carlo, latin-hypercube or sobol".into(),
            );
        }
        match s.trajectories {
            None => {
                return e(
                    "sampling.trajectories",
                    "is required for a morris design: its trajectories, r".into(),
                );
            }
            Some(r) if !(2..=100_000).contains(&r) => {
                return e(
                    "sampling.trajectories",
                    format!("must be 2 to 100000 (sigma needs two elementary effects per input), got {r}"),
                );
            }
            _ => {}
        }
        let p = s.levels.unwrap_or(MORRIS_LEVELS);
        if !(2..=1000).contains(&p) || p % 2 == 1 {
            return e(
                "sampling.levels",
                format!(
                    "a morris grid takes an even number of levels, 2 to 1000 (a step moves an input by half of them), got {p}"
                ),
            );
        }
        if self.inputs().is_empty() {
            return e(
                "sampling.design",
                "a morris design screens the drawn inputs, and this scenario draws none".into(),
            );
        }
        Ok(())
    }

    /// The structural checks, independent of the drawn values.
    pub(super) fn check_static(&self, text: &str, file: &str) -> Result<(), ScenarioError> {
        let e = |key: &str, msg: String| Err(at_key(text, file, key, msg));
        if !(self.horizon_years.is_finite() && self.horizon_years > 0.0) {
            return e("horizon_years", format!("must be a positive number, got {}", self.horizon_years));
        }
        let most = engine::constants::MAX_HORIZON_YEARS;
        if self.horizon_years > most {
            return e(
                "horizon_years",
                format!(
                    "at most {most} years, got {} (the orbit's angles then stay within despin's own \
                     trigonometry, the same bits on every platform; no satellite in a low orbit lasts longer)",
                    self.horizon_years
                ),
            );
        }
        if !(self.sample_interval_days.is_finite() && self.sample_interval_days > 0.0) {
            return e(
                "sample_interval_days",
                format!("must be a positive number, got {}", self.sample_interval_days),
            );
        }
        // Every run steps onto each sample time, and a trajectory holds its
        // samples in memory: 1e-5 days over a year ran for minutes, a
        // gigabyte and a half and growing.
        let samples = self.horizon_years * engine::constants::DAYS_PER_YEAR / self.sample_interval_days;
        if samples > MAX_SAMPLES {
            return e(
                "sample_interval_days",
                format!(
                    "{} days make {samples:.3e} samples over the {}-year horizon; a run takes at most {MAX_SAMPLES:e} (sample_interval_days >= {:.3e})",
                    self.sample_interval_days,
                    self.horizon_years,
                    self.horizon_years * engine::constants::DAYS_PER_YEAR / MAX_SAMPLES
                ),
            );
        }
        let design = self.sampling.design;
        if self.sampling.trajectories.is_some() && design != Design::Morris {
            return e("sampling.trajectories", "is the morris design's: give design = \"morris\"".into());
        }
        match (design, self.sampling.runs) {
            (Design::Factorial, _) => {}
            (Design::Morris, Some(_)) => {
                return e(
                    "sampling.runs",
                    "a morris design's size is its trajectories (k + 1 runs each for k inputs): give sampling.trajectories instead".into(),
                );
            }
            (Design::Morris, None) => self.check_morris(text, file)?,
            (_, None | Some(0)) => return e("sampling.runs", "is required (> 0) for a random design".into()),
            (Design::Sobol | Design::Saltelli, Some(n)) if n > 1 << 16 => {
                return e("sampling.runs", format!("the Sobol' designs take at most 65536 points, got {n}"));
            }
            // Its strata are permutations held whole: 8 bytes a point and input.
            (Design::LatinHypercube, Some(n)) if n > 1_000_000 => {
                return e(
                    "sampling.runs",
                    format!("a Latin hypercube takes at most 1000000 points, got {n}"),
                );
            }
            _ => {}
        }
        self.check_correlations(text, file)?;
        self.check_grid(text, file)?;
        for (factor, n) in self.numbers() {
            let Some(n) = n else { continue };
            let key = factor.entry();
            if let Some((kind, _)) = n.relative() {
                return e(
                    key,
                    format!("{kind} is relative to an object's value, which a [population] row must give"),
                );
            }
            match n {
                Number::Levels { levels } if levels.is_empty() => {
                    return e(key, "levels must not be empty".into());
                }
                Number::Levels { levels } if levels.iter().any(|x| !x.is_finite()) => {
                    return e(key, "levels must be finite numbers".into());
                }
                Number::Fixed(x) if !x.is_finite() => {
                    return e(key, format!("must be a finite number, got {x}"));
                }
                _ => {}
            }
            if let Some(d) = n.distribution() {
                d.check().or_else(|m| e(key, m))?;
            }
        }
        let d = self.dimension();
        if matches!(design, Design::Sobol | Design::Saltelli) && 2 * d > sobol_burley::NUM_DIMENSIONS as usize
        {
            return e("sampling.design", format!("too many uncertain inputs ({d}) for the Sobol' generator"));
        }
        if matches!(design, Design::Saltelli | Design::Morris) && self.direction_count() > 1 {
            return e(
                "initial.direction",
                format!(
                    "a {} design needs every input in the design: use a fixed or \"isotropic\" direction",
                    design.name()
                ),
            );
        }
        self.check_radiation(text, file)?;
        let t = &self.body.magnetic_tensor;
        match t.kind {
            TensorKind::Spherical if t.scale_s_m4.is_none() => {
                return e("body.magnetic_tensor.scale_s_m4", "is required for kind = \"spherical\"".into());
            }
            TensorKind::Diagonal if t.diagonal_s_m4.is_none() => {
                return e("body.magnetic_tensor.diagonal_s_m4", "is required for kind = \"diagonal\"".into());
            }
            TensorKind::Full if t.full_s_m4.is_none() => {
                return e("body.magnetic_tensor.full_s_m4", "is required for kind = \"full\"".into());
            }
            _ => {}
        }
        if t.orientation == TensorOrientation::Random && t.kind != TensorKind::Diagonal {
            return e(
                "body.magnetic_tensor.orientation",
                "\"random\" needs kind = \"diagonal\" (a spherical tensor has no axes to turn)".into(),
            );
        }
        if let Some(m) = &self.body.residual_moment {
            let dirs: Vec<&BodyDirection> = match &m.direction {
                Choice::Fixed(d) => vec![d],
                Choice::Levels { levels } if levels.is_empty() => {
                    return e("body.residual_moment.direction", "levels must not be empty".into());
                }
                Choice::Levels { levels } => levels.iter().collect(),
            };
            for d in dirs {
                match d {
                    BodyDirection::Isotropic if matches!(m.direction, Choice::Levels { .. }) => {
                        return e("body.residual_moment.direction", "isotropic cannot be a level".into());
                    }
                    BodyDirection::Vector(v)
                        if !(v.iter().all(|x| x.is_finite()) && Vector3::from(*v).norm() > 0.0) =>
                    {
                        return e(
                            "body.residual_moment.direction",
                            "must be a finite, nonzero vector".into(),
                        );
                    }
                    _ => {}
                }
            }
        }
        let i = &self.initial;
        if i.nutation_azimuth_deg.is_some() && i.nutation_deg.is_none() {
            return e("initial.nutation_azimuth_deg", "needs nutation_deg (body z's angle from K)".into());
        }
        match (i.omega_body_deg_s, i.attitude_quaternion) {
            (Some(w), Some(q)) => {
                if i.omega_deg_s.is_some() || i.direction.is_some() || i.nutation_deg.is_some() {
                    return e(
                        "initial",
                        "give either omega_deg_s with direction (and nutation_deg), or omega_body_deg_s with attitude_quaternion".into(),
                    );
                }
                if !w.iter().all(|x| x.is_finite()) {
                    return e("initial.omega_body_deg_s", "must be finite numbers".into());
                }
                let rate = w.iter().map(|x| x * x).sum::<f64>().sqrt();
                if rate > MAX_SPIN_DEG_S {
                    return e("initial.omega_body_deg_s", too_fast(rate));
                }
                let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                if !n.is_finite() || (n - 1.0).abs() > 1e-6 {
                    return e(
                        "initial.attitude_quaternion",
                        format!("must be a unit quaternion, its norm is {n}"),
                    );
                }
            }
            (Some(_), None) => {
                return e("initial.attitude_quaternion", "is required with omega_body_deg_s".into());
            }
            (None, Some(_)) => {
                return e("initial.omega_body_deg_s", "is required with attitude_quaternion".into());
            }
            (None, None) => {
                if i.omega_deg_s.is_none() {
                    return e("initial.omega_deg_s", "is required (the flat-spin rate, deg/s)".into());
                }
                match &i.direction {
                    None => return e("initial.direction", "is required".into()),
                    Some(InitialDirection::Vector { vector: v })
                        if !(v.iter().all(|x| x.is_finite()) && Vector3::from(*v).norm() > 0.0) =>
                    {
                        return e("initial.direction", "vector must be finite and nonzero".into());
                    }
                    Some(InitialDirection::Cone { vector: v, half_angle_deg: a })
                        if !(v.iter().all(|x| x.is_finite())
                            && Vector3::from(*v).norm() > 0.0
                            && a.is_finite()
                            && *a > 0.0
                            && *a <= 180.0) =>
                    {
                        return e(
                            "initial.direction",
                            "cone: the vector must be finite and nonzero, the half-angle in (0, 180] deg"
                                .into(),
                        );
                    }
                    Some(InitialDirection::Inertial { ra_deg, dec_deg })
                        if !(ra_deg.is_finite()
                            && dec_deg.is_finite()
                            && (-90.0..=90.0).contains(dec_deg)) =>
                    {
                        return e(
                            "initial.direction",
                            format!(
                                "ra_dec_deg: the right ascension must be finite and the declination within -90..90 deg, got [{ra_deg}, {dec_deg}]"
                            ),
                        );
                    }
                    Some(InitialDirection::Fibonacci { fibonacci: 0 }) => {
                        return e("initial.direction", "fibonacci needs at least one point".into());
                    }
                    Some(InitialDirection::Angles { rho_deg, sigma_deg })
                        if !(rho_deg.is_finite()
                            && sigma_deg.is_finite()
                            && (0.0..=180.0).contains(rho_deg)) =>
                    {
                        return e(
                            "initial.direction",
                            format!("rho_deg must be within 0..180, got {rho_deg}"),
                        );
                    }
                    _ => {}
                }
            }
        }
        let a = &self.analysis;
        if !(a.window_years.is_finite() && a.window_years > 0.0) {
            return e(
                "analysis.window_years",
                format!("must be a positive number of years, got {}", a.window_years),
            );
        }
        // In days, as the runs and their reader count them.
        let days = engine::constants::DAYS_PER_YEAR;
        let windows = engine::stats::window_count(self.horizon_years * days, a.window_years * days);
        if windows > engine::stats::MAX_WINDOWS {
            return e(
                "analysis.window_years",
                format!(
                    "{} years make {windows:e} windows over the {}-year horizon; at most {:e} are \
                     classified (window_years >= {:e})",
                    a.window_years,
                    self.horizon_years,
                    engine::stats::MAX_WINDOWS,
                    self.horizon_years / engine::stats::MAX_WINDOWS
                ),
            );
        }
        if let Some(t) = a.report_years.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
            return e("analysis.report_years", format!("must be positive numbers of years, got {t}"));
        }
        // A time before the first window ends has no classified window:
        // its row would count no run. (Times at or past the horizon are
        // left out, as the format says.)
        let first_end = a.window_years.min(self.horizon_years);
        if let Some(t) =
            a.report_years.iter().find(|t| **t < first_end * (1.0 - 1e-9) && **t < self.horizon_years)
        {
            return e(
                "analysis.report_years",
                format!(
                    "{t} years is before the first classification window ends, at {first_end} years (window_years {}): no run has a regime then; give times from {first_end} years on, or a shorter window_years",
                    a.window_years
                ),
            );
        }
        if !(a.deceleration_end_omega.is_finite() && a.deceleration_end_omega > 0.0) {
            return e(
                "analysis.deceleration_end_omega",
                format!("must be a positive omega/omega_0, got {}", a.deceleration_end_omega),
            );
        }
        if self.model.dipole_sign != 1.0 && self.model.dipole_sign != -1.0 {
            return e("model.dipole_sign", format!("must be -1 or +1, got {}", self.model.dipole_sign));
        }
        if !self.model.dipole_longitude_deg.is_finite() {
            return e("model.dipole_longitude_deg", "must be a finite number".into());
        }
        if let Some(epoch) = &self.orbit.epoch
            && let Err(m) = engine::time::Epoch::parse(epoch)
        {
            return e("orbit.epoch", m.to_string());
        }
        if let Some(ltan) = self.orbit.ltan_hours {
            if !(ltan.is_finite() && (0.0..=24.0).contains(&ltan)) {
                return e("orbit.ltan_hours", format!("must be a local time within 0..24 hours, got {ltan}"));
            }
            if self.orbit.epoch.is_none() {
                return e(
                    "orbit.ltan_hours",
                    "places the node by the Sun at t = 0, so it needs [orbit] epoch = \"2013-06-01T00:00:00Z\" (UTC)"
                        .into(),
                );
            }
            if super::error::line_of_key(text, "orbit.raan_deg").is_some() {
                return e("orbit.ltan_hours", "give the node by raan_deg or by ltan_hours, not both".into());
            }
        }
        if self.model.igrf_evaluation.is_some() && self.model.field != FieldKind::Igrf {
            return e("model.igrf_evaluation", "applies to field = \"igrf\" only".into());
        }
        if self.model.field == FieldKind::Igrf {
            let Some(epoch) = &self.orbit.epoch else {
                return e(
                    "model.field",
                    "the IGRF needs the date of t = 0: set [orbit] epoch = \"2013-06-01T00:00:00Z\" (UTC)"
                        .into(),
                );
            };
            if !(1..=engine::field::igrf::MAX_DEGREE).contains(&self.model.igrf_degree) {
                return e(
                    "model.igrf_degree",
                    format!("IGRF-14 has degrees 1 to 13, got {}", self.model.igrf_degree),
                );
            }
            let epoch = engine::time::Epoch::parse(epoch).expect("checked above");
            if let Err(m) = engine::field::igrf::Igrf::at(&epoch, 1) {
                return e("orbit.epoch", m.to_string());
            }
        }
        for (key, v) in [("integrator.rtol", self.integrator.rtol), ("integrator.atol", self.integrator.atol)]
        {
            if let Some(x) = v
                && !(x.is_finite() && x > 0.0 && x < 1.0)
            {
                return e(key, format!("must be within (0, 1), got {x}"));
            }
        }
        if let Some(x) = self.integrator.averaging_threshold {
            if self.integrator.averaging == Some(super::file::AveragingMode::Off) {
                return e(
                    "integrator.averaging_threshold",
                    "is the hand-over of averaging = \"auto\", and averaging is \"off\"".into(),
                );
            }
            let end = self.analysis.deceleration_end_omega;
            if !(x.is_finite() && x > end && x <= 1e6) {
                return e(
                    "integrator.averaging_threshold",
                    format!(
                        "must be above analysis.deceleration_end_omega ({end}: where the deceleration stage ends, so that every regime is the full model's) and at most 1e6, got {x}"
                    ),
                );
            }
        }
        Ok(())
    }

    /// The checks of precision on demand (`target_halfwidth`, `max_runs`),
    /// on the scenario as a whole.
    pub(super) fn check_precision(&self, text: &str, file: &str) -> Result<(), ScenarioError> {
        let e = |key: &str, msg: String| Err(at_key(text, file, key, msg));
        let s = &self.sampling;
        let Some(target) = s.target_halfwidth else {
            if s.max_runs.is_some() {
                return e(
                    "sampling.max_runs",
                    "caps the growth to target_halfwidth, which is not given".into(),
                );
            }
            return Ok(());
        };
        if !(target.is_finite() && target > 0.0 && target < 0.5) {
            return e("sampling.target_halfwidth", format!("must be within (0, 0.5), got {target}"));
        }
        if s.design != Design::MonteCarlo {
            return e(
                "sampling.target_halfwidth",
                "precision rounds need design = \"monte-carlo\" (Wilson intervals are those of independent draws, and only its runs stay the same as it grows)".into(),
            );
        }
        if !self.cells.is_empty() {
            return e(
                "sampling.target_halfwidth",
                "precision rounds cannot grow [[cells]] (their runs are numbered cell after cell): give each cell its own scenario, or make them a [population]".into(),
            );
        }
        // Each design point is crossed with the initial directions, as the
        // rounds count it (Size::runs_per_count).
        let points = match &self.population {
            Some(p) => match &p.objects {
                Objects::Inline(rows) => p.draws_per_object * rows.len() as u64,
                Objects::File(_) => p.draws_per_object,
            },
            None => s.runs.unwrap_or(0),
        };
        let first = points.saturating_mul(self.direction_count());
        match s.max_runs {
            None => {
                e("sampling.max_runs", "is required with target_halfwidth: the most runs to grow to".into())
            }
            Some(m) if m < first => {
                e("sampling.max_runs", format!("must be at least the first round's {first} runs, got {m}"))
            }
            _ => Ok(()),
        }
    }

    /// The key whose line a refusal of `key` points at: the tensor's own
    /// value (`scale_s_m4`, `diagonal_s_m4` or `full_s_m4`) for a tensor
    /// that is not positive semi-definite, where no `scale_factor` shares
    /// the blame; `key` itself otherwise.
    pub(super) fn written_key(&self, key: &str) -> String {
        let t = &self.body.magnetic_tensor;
        if key != "body.magnetic_tensor" || t.scale_factor.is_some() {
            return key.to_string();
        }
        let value = match t.kind {
            TensorKind::Spherical => "scale_s_m4",
            TensorKind::Diagonal => "diagonal_s_m4",
            TensorKind::Full => "full_s_m4",
        };
        format!("{key}.{value}")
    }

    /// The physical checks of one run's values: `Err((key, why))`.
    pub(super) fn validate(&self, r: &Resolved) -> Result<(), (String, String)> {
        let e = |key: &str, msg: String| Err((key.to_string(), msg));
        let checks = [
            ("orbit.altitude_km", r.altitude_km),
            ("orbit.inclination_deg", r.inclination_deg),
            ("orbit.raan_deg", r.raan_deg),
            ("orbit.u0_deg", r.u0_deg),
        ];
        for (key, x) in checks {
            if !x.is_finite() {
                return e(key, format!("must be a finite number, got {x}"));
            }
        }
        if r.altitude_km <= 0.0 {
            return e("orbit.altitude_km", format!("must be above the surface, got {} km", r.altitude_km));
        }
        if r.altitude_km > engine::constants::MAX_ALTITUDE_KM {
            let message = format!(
                "must be at most 1500000 km, got {} km: beyond the Earth's Hill sphere (1.5 million km) no orbit about the Earth is bound",
                r.altitude_km
            );
            return e("orbit.altitude_km", message);
        }
        if self.model.radiation && r.altitude_km > engine::constants::RADIATION_MAX_ALTITUDE_KM {
            let message = format!(
                "must be at most {:.0} km with [model] radiation, got {} km: the Earth's shadow is modelled within 1e9 m of its centre (inside the umbra's tip, 1.4 million km)",
                engine::constants::RADIATION_MAX_ALTITUDE_KM.floor(),
                r.altitude_km
            );
            return e("orbit.altitude_km", message);
        }
        if !(0.0..=180.0).contains(&r.inclination_deg) {
            return e("orbit.inclination_deg", format!("must be within 0..180, got {}", r.inclination_deg));
        }
        if let Some(m) = r.moment
            && !m.iter().all(|x| x.is_finite())
        {
            return e("body.residual_moment.magnitude_a_m2", "must be a finite number".into());
        }
        if let Some(mag) = r.moment_magnitude
            && mag < 0.0
        {
            return e("body.residual_moment.magnitude_a_m2", format!("must be >= 0, got {mag}"));
        }
        if let Some(w) = r.omega_deg_s
            && !(w.is_finite() && w >= 0.0)
        {
            return e("initial.omega_deg_s", format!("must be >= 0, got {w}"));
        }
        if let Some(w) = r.omega_deg_s
            && w > MAX_SPIN_DEG_S
        {
            return e("initial.omega_deg_s", too_fast(w));
        }
        if let Some((nu, psi)) = r.nutation {
            if !(0.0..=180.0).contains(&nu) {
                return e("initial.nutation_deg", format!("must be within 0..180, got {nu}"));
            }
            if !psi.is_finite() {
                return e("initial.nutation_azimuth_deg", format!("must be a finite number, got {psi}"));
            }
        }
        if let Some(shape) = &self.body.shape {
            r.shape.check_optics()?;
            // A cylinder is the whole body (a rocket stage): its centre of
            // mass lies inside it.
            let offset = r.shape.com_offset_m;
            if let Some(length) = shape.length_m
                && offset.abs() > 0.5 * length
            {
                return e(
                    "body.shape.com_offset_m",
                    format!(
                        "must be within -{half}..{half} m, half the cylinder's length_m of {length} m (the centre of mass lies inside the cylinder), got {offset} m",
                        half = 0.5 * length
                    ),
                );
            }
        }
        self.body(r).validate().map_err(|err| {
            let key = match err {
                engine::BodyError::NonFinite { what: "magnetic tensor" }
                | engine::BodyError::AsymmetricTensor
                | engine::BodyError::IndefiniteTensor(_) => "body.magnetic_tensor",
                engine::BodyError::NonFinite { what: "residual moment" } => "body.residual_moment",
                engine::BodyError::Facet { .. } | engine::BodyError::Side { .. } => "body.shape",
                _ => "body.inertia_kg_m2",
            };
            (key.to_string(), err.to_string())
        })
    }
}
