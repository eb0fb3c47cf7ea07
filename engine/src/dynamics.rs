//! The parameters of a run and its state vector. The equations of motion
//! (Euler's equations with the three torques, and the quaternion
//! kinematics) are the right-hand side of `kernel`;
//! [`Params::derivative`] evaluates it for one state.
//!
//! The state is `y = [omega_x, omega_y, omega_z, q_w, q_x, q_y, q_z]`: the
//! absolute angular velocity in body axes (rad/s) and the attitude quaternion
//! (body -> inertial). Time is in seconds from the start.

use nalgebra::Vector3;
use thiserror::Error;

use crate::attitude::Quat;
use crate::body::{Body, BodyError};
use crate::field::DipoleField;
use crate::integrator::OdeSystem;
use crate::kernel::ModelLanes;
use crate::model::ModelSwitches;
use crate::orbit::{Orbit, OrbitElements};

pub use crate::state::{STATE_DIM, StateVector};

/// Why the parameters of a run are not physical.
#[derive(Debug, Error, PartialEq)]
pub enum ParamsError {
    /// The body is impossible.
    #[error(transparent)]
    Body(#[from] BodyError),
    /// The orbit is impossible.
    #[error("{0}")]
    Orbit(String),
    /// The dipole is mis-specified.
    #[error("dipole sign must be -1 or +1, got {0}")]
    DipoleSign(f64),
    /// The IGRF's epoch is not a date and time.
    #[error(transparent)]
    Epoch(#[from] crate::time::EpochError),
    /// The IGRF's epoch or degree is outside the model.
    #[error(transparent)]
    Igrf(#[from] crate::field::igrf::IgrfError),
    /// Radiation is on without what it needs.
    #[error("{0}")]
    Radiation(String),
}

/// The IGRF of `field`, if it asks for one, built and checked: one model
/// per distinct epoch and degree in the process, shared by every run that
/// asks for it (a campaign of 10,000 runs at one epoch builds it once).
fn igrf_of(
    field: &DipoleField,
) -> Result<Option<std::sync::Arc<crate::field::igrf::IgrfField>>, ParamsError> {
    use std::collections::HashMap;
    use std::sync::{Arc, Mutex, OnceLock};
    type Models = Mutex<HashMap<(u64, usize), Arc<crate::field::igrf::IgrfField>>>;
    static MODELS: OnceLock<Models> = OnceLock::new();
    let Some(choice) = &field.igrf else { return Ok(None) };
    let epoch = crate::time::Epoch::parse(&choice.epoch)?;
    let key = (epoch.seconds_since_j2000.to_bits(), choice.degree);
    let models = MODELS.get_or_init(Default::default);
    if let Some(model) = models.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return Ok(Some(model.clone()));
    }
    let model = Arc::new(crate::field::igrf::IgrfField::new(&epoch, choice.degree)?);
    let mut models = models.lock().unwrap_or_else(|e| e.into_inner());
    Ok(Some(models.entry(key).or_insert(model).clone()))
}

/// Everything fixed during one run: the model's parameters (SI inside).
/// Only [`Params::new`], which validates them, makes one.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Params {
    orbit: Orbit,
    body: Body,
    field: DipoleField,
    /// The field's model when `field` asks for IGRF-14.
    igrf: Option<std::sync::Arc<crate::field::igrf::IgrfField>>,
    switches: ModelSwitches,
    /// The orbit's epoch, when it has one.
    epoch: Option<crate::time::Epoch>,
}

impl Params {
    /// Validated parameters of one run.
    pub fn new(
        elements: &OrbitElements,
        body: Body,
        field: DipoleField,
        switches: ModelSwitches,
    ) -> Result<Self, ParamsError> {
        body.validate()?;
        let finite = [elements.altitude_km, elements.inclination_deg, elements.raan0_deg, elements.u0_deg];
        if !finite.iter().all(|x| x.is_finite()) {
            return Err(ParamsError::Orbit("orbit elements must be finite numbers".into()));
        }
        if elements.altitude_km <= 0.0 {
            return Err(ParamsError::Orbit(format!(
                "altitude must be above the Earth's surface, got {} km",
                elements.altitude_km
            )));
        }
        if !(0.0..=180.0).contains(&elements.inclination_deg) {
            return Err(ParamsError::Orbit(format!(
                "inclination must be within 0..180 deg, got {}",
                elements.inclination_deg
            )));
        }
        if field.sign != 1.0 && field.sign != -1.0 {
            return Err(ParamsError::DipoleSign(field.sign));
        }
        let igrf = igrf_of(&field)?;
        let epoch = elements.epoch.as_deref().map(crate::time::Epoch::parse).transpose()?;
        let params = Self { orbit: Orbit::new(elements), body, field, igrf, switches, epoch };
        params.check_radiation()?;
        Ok(params)
    }

    /// Radiation needs the epoch (the Sun's place), a shape, and an orbit
    /// inside the Earth's umbra cone (the shadow's lanes take the Earth's
    /// disc larger than the Sun's).
    fn check_radiation(&self) -> Result<(), ParamsError> {
        if !self.switches.radiation {
            if self.switches.self_shadowing || self.switches.thermal_reemission {
                return Err(ParamsError::Radiation(
                    "thermal re-emission and self-shadowing are parts of radiation, which is off".into(),
                ));
            }
            return Ok(());
        }
        if self.epoch.is_none() {
            return Err(ParamsError::Radiation(
                "radiation needs the orbit's epoch, which places the Sun".into(),
            ));
        }
        if self.body.shape.is_empty() && self.body.sides.is_empty() {
            return Err(ParamsError::Radiation("radiation needs a shape: the body has no facets".into()));
        }
        if self.switches.self_shadowing && !self.body.sides.is_empty() {
            return Err(ParamsError::Radiation(
                "self-shadowing needs the facets' outlines, which a smooth cylinder's side does not have"
                    .into(),
            ));
        }
        if self.switches.self_shadowing && self.body.outlines.len() != self.body.shape.len() {
            return Err(ParamsError::Radiation(
                "self-shadowing needs the facets' outlines, which this shape does not have".into(),
            ));
        }
        if self.orbit.radius_m > crate::constants::RADIATION_MAX_RADIUS_M {
            return Err(ParamsError::Radiation(format!(
                "radiation's shadow model holds below 1e9 m from the Earth's centre, not at {} m",
                self.orbit.radius_m
            )));
        }
        Ok(())
    }

    /// The orbit's epoch (t = 0), when it has one.
    pub fn epoch(&self) -> Option<&crate::time::Epoch> {
        self.epoch.as_ref()
    }

    /// The orbit and its rates, derived from the elements.
    pub fn orbit(&self) -> &Orbit {
        &self.orbit
    }

    /// The body (validated).
    pub fn body(&self) -> &Body {
        &self.body
    }

    /// The geomagnetic field's model (the dipole, or the IGRF's choice).
    pub fn field(&self) -> &DipoleField {
        &self.field
    }

    /// IGRF-14 as the run samples it, when the field is the IGRF.
    pub fn igrf(&self) -> Option<&std::sync::Arc<crate::field::igrf::IgrfField>> {
        self.igrf.as_ref()
    }

    /// The field along this run's orbit, when its IGRF is evaluated by the
    /// ephemeris ([`crate::field::ephemeris`]), with no segment fitted yet.
    pub fn ephemeris(&self) -> Option<crate::field::ephemeris::EphemerisLanes<f64>> {
        use crate::field::ephemeris::{EphemerisLanes, OrbitField};
        let igrf = self.igrf.as_ref()?;
        let choice = self.field.igrf.as_ref()?;
        (choice.evaluation == crate::field::IgrfEvaluation::Ephemeris).then(|| {
            let orbit = crate::orbit::OrbitLanes::from_orbit(&self.orbit);
            EphemerisLanes::new(vec![OrbitField::new(igrf.clone(), orbit)])
        })
    }

    /// Which torques and terms are on.
    pub fn switches(&self) -> &ModelSwitches {
        &self.switches
    }

    /// The same parameters with other switches (nothing derived depends
    /// on them), checked as [`Params::new`] checks them.
    pub fn with_switches(mut self, switches: ModelSwitches) -> Result<Self, ParamsError> {
        self.switches = switches;
        self.check_radiation()?;
        Ok(self)
    }

    /// The same parameters with another body, validated.
    pub fn with_body(mut self, body: Body) -> Result<Self, ParamsError> {
        body.validate()?;
        self.body = body;
        self.check_radiation()?;
        Ok(self)
    }

    /// The same parameters with another field, validated.
    pub fn with_field(mut self, field: DipoleField) -> Result<Self, ParamsError> {
        if field.sign != 1.0 && field.sign != -1.0 {
            return Err(ParamsError::DipoleSign(field.sign));
        }
        self.igrf = igrf_of(&field)?;
        self.field = field;
        Ok(self)
    }

    /// The typical satellite of docs/model.md in the sun-synchronous orbit, full model.
    pub fn typical() -> Self {
        Self::new(
            &OrbitElements::default(),
            Body::default(),
            DipoleField::default(),
            ModelSwitches::default(),
        )
        .expect("the typical satellite is valid")
    }

    /// The geomagnetic field (T, inertial axes) at the orbit's point at time
    /// `t` (s): the one the torques see (the dipole or IGRF-14).
    pub fn field_at(&self, t: f64) -> [f64; 3] {
        let model = crate::kernel::ModelLanes::from_params(self);
        let p = model.orbit.point(model.orbit.node_angle(t), t);
        let (b, _) = model.field(t, &p, false);
        [b.x, b.y, b.z]
    }

    /// `dy/dt` at time `t` (s) and state `y`: the right-hand side of
    /// the kernel on one lane.
    pub fn derivative(&self, t: f64, y: &StateVector) -> StateVector {
        let model = ModelLanes::from_params(self);
        model.rhs(&model.base(t), t, 0.0, y)
    }
}

/// The angular velocity (body axes) of a state.
#[inline]
pub fn omega_of(y: &StateVector) -> Vector3<f64> {
    Vector3::new(y[0], y[1], y[2])
}

/// The attitude quaternion of a state.
#[inline]
pub fn quaternion_of(y: &StateVector) -> Quat {
    [y[3], y[4], y[5], y[6]]
}

/// The model of one run, lane by lane (on one lane).
impl ModelLanes<f64> {
    /// The model of one run.
    pub fn from_params(p: &Params) -> Self {
        let r = p.orbit().radius_m;
        let scale = crate::constants::DIPOLE_CONSTANT / r.powi(3);
        let b = p.body();
        let f = &b.magnetic_tensor;
        use crate::field::DipoleLanes;
        use crate::lanes::{Sym3, V3};
        use crate::orbit::OrbitLanes;
        let v = |v: &nalgebra::Vector3<f64>| V3::from(*v);
        Self {
            orbit: OrbitLanes::from_orbit(p.orbit()),
            dipole: DipoleLanes::from_field(p.field(), scale, r),
            igrf: p.igrf().cloned(),
            ephemeris: p.ephemeris(),
            three_mu_over_r3: 3.0 * (crate::constants::MU_EARTH / r.powi(3)),
            inertia: v(&b.inertia),
            inverse_inertia: v(&b.inertia.map(|j| 1.0 / j)),
            tensor: Sym3 {
                diagonal: V3::new(f[(0, 0)], f[(1, 1)], f[(2, 2)]),
                off: V3::new(f[(0, 1)], f[(0, 2)], f[(1, 2)]),
            },
            moment: v(&b.residual_moment),
            mean_motion: p.orbit().mean_motion,
            smallest_axis: v(&nalgebra::Vector3::ith(b.smallest_axis(), 1.0)),
            radiation: p.switches().radiation.then(|| {
                let epoch = p.epoch().expect("checked: radiation has an epoch");
                crate::radiation::RadiationLanes::new(
                    &b.shape,
                    &b.sides,
                    p.switches().self_shadowing.then_some(b.outlines.as_slice()),
                    p.switches().thermal_reemission,
                    epoch.julian_date() - crate::sun::J2000_JD,
                    r,
                )
            }),
            switches: p.switches().clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_body_spinning_about_a_principal_axis_with_no_torque_keeps_its_spin() {
        let params = Params::typical().with_switches(ModelSwitches::NONE).unwrap();
        let dy = params.derivative(0.0, &[0.0, 0.0, 0.03, 1.0, 0.0, 0.0, 0.0]);
        assert_eq!(&dy[..3], &[0.0, 0.0, 0.0]);
        assert_eq!(dy[6], 0.015);
    }

    #[test]
    fn euler_equations_by_hand() {
        // omega = (1, 1, 0) rad/s, J = (2750, 2570, 4070): omega x J omega =
        // (1,1,0) x (2750, 2570, 0) = (0, 0, 2570 - 2750); so
        // domega_z/dt = 180 / 4070.
        let params = Params::typical().with_switches(ModelSwitches::NONE).unwrap();
        let dy = params.derivative(0.0, &[1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        assert!((Vector3::new(dy[0], dy[1], dy[2]) - Vector3::new(0.0, 0.0, 180.0 / 4070.0)).norm() < 1e-15);
    }

    #[test]
    fn invalid_params_are_refused() {
        let bad = OrbitElements { inclination_deg: 190.0, ..Default::default() };
        let err = Params::new(&bad, Body::default(), DipoleField::default(), ModelSwitches::default());
        assert!(err.unwrap_err().to_string().contains("inclination"));
        let field = DipoleField { sign: 0.5, ..Default::default() };
        let err = Params::new(&OrbitElements::default(), Body::default(), field, ModelSwitches::default());
        assert_eq!(err.unwrap_err(), ParamsError::DipoleSign(0.5));
    }
}
