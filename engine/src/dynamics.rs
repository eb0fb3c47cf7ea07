//! The equations of motion: Euler's equations with the three torques, and the
//! quaternion kinematics, as one right-hand side `dy/dt = f(t, y)`.
//!
//! The state is `y = [omega_x, omega_y, omega_z, q_w, q_x, q_y, q_z]`: the
//! absolute angular velocity in body axes (rad/s) and the attitude quaternion
//! (body -> inertial). Time is in seconds from the start.

use nalgebra::{Matrix3, Vector3};
use thiserror::Error;

use crate::attitude::{Quat, quaternion_rate, rotation_matrix};
use crate::body::{Body, BodyError};
use crate::constants::{DIPOLE_CONSTANT, MU_EARTH};
use crate::field::{DipoleField, FieldSample};
use crate::integrator::OdeSystem;
use crate::model::ModelSwitches;
use crate::orbit::{Orbit, OrbitElements, OrbitState};
use crate::torques::{eddy_current_torque, gravity_gradient_torque, residual_dipole_torque};

/// Dimension of the state vector.
pub const STATE_DIM: usize = 7;
/// The state vector `[omega (3), q (4)]`.
pub type StateVector = [f64; STATE_DIM];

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
}

/// Everything fixed during one run: the model's parameters (SI inside).
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// The orbit and its rates.
    pub orbit: Orbit,
    /// The body.
    pub body: Body,
    /// The geomagnetic dipole.
    pub field: DipoleField,
    /// Which torques and terms are on.
    pub switches: ModelSwitches,
    inverse_inertia: Vector3<f64>,
    /// C / R_O^3, T: the field scale on the orbit.
    field_scale: f64,
    /// mu_G / R_O^3 = omega_0^2, 1/s^2.
    mu_over_r3: f64,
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
        let inverse_inertia = body.inertia.map(|j| 1.0 / j);
        let orbit = Orbit::new(elements);
        let field_scale = DIPOLE_CONSTANT / orbit.radius_m.powi(3);
        let mu_over_r3 = MU_EARTH / orbit.radius_m.powi(3);
        Ok(Self { orbit, body, field, switches, inverse_inertia, field_scale, mu_over_r3 })
    }

    /// The typical satellite of MODEL.md in the sun-synchronous orbit, full model.
    pub fn typical() -> Self {
        Self::new(
            &OrbitElements::default(),
            Body::default(),
            DipoleField::default(),
            ModelSwitches::default(),
        )
        .expect("the typical satellite is valid")
    }

    /// The total external torque in body axes, N m, at time `t` for the
    /// attitude matrix `a` and angular velocity `omega`.
    #[inline]
    pub fn torque(&self, t: f64, a: &Matrix3<f64>, omega: &Vector3<f64>) -> Vector3<f64> {
        let sw = &self.switches;
        let orbit = self.orbit.at(t);
        let at = a.transpose();
        let mut torque = Vector3::zeros();
        if sw.gravity_gradient {
            torque += gravity_gradient_torque(&(at * orbit.radial), &self.body.inertia, self.mu_over_r3);
        }
        if sw.residual_moment || sw.eddy_currents {
            let with_rate = sw.eddy_currents && sw.eddy_orbital_terms;
            let b = self.field_at(t, &orbit, with_rate);
            let field_body = at * b.field;
            if sw.residual_moment {
                torque += residual_dipole_torque(&self.body.residual_moment, &field_body);
            }
            if sw.eddy_currents {
                let rate_body = at * b.rate;
                torque += eddy_current_torque(&self.body.magnetic_tensor, omega, &field_body, &rate_body);
            }
        }
        torque
    }

    /// The field (and, if asked, its rate along the orbit) at time `t` on the
    /// orbit state `orbit`, inertial axes.
    #[inline]
    pub fn field_at(&self, t: f64, orbit: &OrbitState, with_rate: bool) -> FieldSample {
        self.field.sample(t, orbit, self.field_scale, self.orbit.radius_m, with_rate)
    }

    /// Euler's equations: `domega/dt = J^-1 (M - omega x J omega)`.
    #[inline]
    pub fn angular_acceleration(&self, torque: &Vector3<f64>, omega: &Vector3<f64>) -> Vector3<f64> {
        let momentum = self.body.inertia.component_mul(omega);
        (torque - omega.cross(&momentum)).component_mul(&self.inverse_inertia)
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

impl OdeSystem<STATE_DIM> for Params {
    #[inline]
    fn rhs(&self, t: f64, y: &StateVector, dy: &mut StateVector) {
        let omega = omega_of(y);
        let q = quaternion_of(y);
        let a = rotation_matrix(&q);
        let torque = self.torque(t, &a, &omega);
        let acc = self.angular_acceleration(&torque, &omega);
        let dq = quaternion_rate(&q, &omega);
        *dy = [acc.x, acc.y, acc.z, dq[0], dq[1], dq[2], dq[3]];
    }

    /// Renormalises the quaternion at the end of a step. Because `rhs` does
    /// not depend on `|q|` except through `dq/dt`, which is linear in q,
    /// scaling the q part of the derivative by the same factor keeps the
    /// first-same-as-last derivative exact without a new evaluation.
    /// Tolerances relative to |omega| for the angular velocity and to
    /// |q| = 1 for the quaternion, the same for every component: components
    /// pass through zero as the body turns, and Hairer's per-component
    /// `|y_i|` would tighten the tolerance a thousandfold at each crossing,
    /// making the step size jitter and one step in five fail in the slow
    /// phase. Invariant under rotations of the body frame.
    #[inline]
    fn tolerance_scale(&self, y: &StateVector, y_new: &StateVector) -> StateVector {
        let w = |v: &StateVector| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let omega = w(y).max(w(y_new));
        [omega, omega, omega, 1.0, 1.0, 1.0, 1.0]
    }

    #[inline]
    fn project(&self, y: &mut StateVector, dy: &mut StateVector) {
        let n = (y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6]).sqrt();
        let s = 1.0 / n;
        for i in 3..7 {
            y[i] *= s;
            dy[i] *= s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_body_spinning_about_a_principal_axis_with_no_torque_keeps_its_spin() {
        let mut params = Params::typical();
        params.switches = ModelSwitches {
            gravity_gradient: false,
            residual_moment: false,
            eddy_currents: false,
            eddy_orbital_terms: false,
        };
        let mut dy = [0.0; 7];
        params.rhs(0.0, &[0.0, 0.0, 0.03, 1.0, 0.0, 0.0, 0.0], &mut dy);
        assert_eq!(&dy[..3], &[0.0, 0.0, 0.0]);
        assert_eq!(dy[6], 0.015);
    }

    #[test]
    fn euler_equations_by_hand() {
        // omega = (1, 1, 0) rad/s, J = (2750, 2570, 4070): omega x J omega =
        // (1,1,0) x (2750, 2570, 0) = (0, 0, 2570 - 2750); so
        // domega_z/dt = 180 / 4070.
        let params = Params::typical();
        let acc = params.angular_acceleration(&Vector3::zeros(), &Vector3::new(1.0, 1.0, 0.0));
        assert!((acc - Vector3::new(0.0, 0.0, 180.0 / 4070.0)).norm() < 1e-15);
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
