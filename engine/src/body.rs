//! The satellite's body: principal moments of inertia, the magnetic tensor
//! of the eddy currents, and the residual magnetic dipole, all in body axes.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a body is not physical.
#[derive(Debug, Error, PartialEq)]
pub enum BodyError {
    /// A value is NaN or infinite.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
    },
    /// A principal moment is zero or negative.
    #[error("principal moments must be positive, got [{0}, {1}, {2}] kg m^2")]
    NonPositiveInertia(f64, f64, f64),
    /// The principal moments break the triangle inequality (no real body has them).
    #[error(
        "principal moments [{0}, {1}, {2}] kg m^2 break the triangle inequality: each must be at most the sum of the other two"
    )]
    ImpossibleInertia(f64, f64, f64),
    /// The magnetic tensor is not symmetric.
    #[error("the magnetic tensor must be symmetric (F_ij = F_ji)")]
    AsymmetricTensor,
    /// The magnetic tensor has a negative eigenvalue.
    #[error("the magnetic tensor must be positive semi-definite; its smallest eigenvalue is {0} S m^4")]
    IndefiniteTensor(f64),
    /// The facets' outlines do not fit the shape.
    #[error("the shape's outlines: {0}")]
    Outlines(String),
    /// A smooth cylinder's side cannot exist.
    #[error("the smooth side {index} of the shape: {reason}")]
    Side {
        /// Its index, 0-based.
        index: usize,
        /// Why.
        reason: String,
    },
    /// A facet of the shape cannot exist.
    #[error("facet {index} of the shape: {reason}")]
    Facet {
        /// Its index, 0-based.
        index: usize,
        /// Why.
        reason: String,
    },
}

/// The body's fixed properties (SI, body principal axes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Principal moments of inertia about body x, y, z, kg m^2.
    /// Default: the typical satellite, [2750, 2570, 4070].
    pub inertia: Vector3<f64>,
    /// Magnetic tensor F, S m^4 (symmetric, positive semi-definite).
    /// Default: F0 I3 with F0 = 62.5e3.
    pub magnetic_tensor: Matrix3<f64>,
    /// Residual magnetic dipole m, A m^2. Default: 10 A m^2 along body x.
    pub residual_moment: Vector3<f64>,
    /// The facets that radiation pushes (body axes, centroids from the
    /// centre of mass). Default: none; only runs with radiation need them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shape: Vec<crate::radiation::Facet>,
    /// Each facet's outline (a flat polygon, counter-clockwise seen from
    /// its front, body axes, m), for self-shadowing; empty where the shape
    /// has none (a facet table). Default: none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outlines: Vec<Vec<[f64; 3]>>,
    /// Smooth cylinders' curved sides that radiation pushes besides the
    /// facets (body axes). Default: none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sides: Vec<crate::radiation::CylinderSide>,
}

/// F0 of docs/model.md, S m^4: the typical satellite's spherical magnetic tensor scale.
pub const TYPICAL_TENSOR_SCALE: f64 = 62.5e3;

impl Default for Body {
    fn default() -> Self {
        Self {
            inertia: Vector3::new(2750.0, 2570.0, 4070.0),
            magnetic_tensor: Matrix3::identity() * TYPICAL_TENSOR_SCALE,
            residual_moment: Vector3::new(10.0, 0.0, 0.0),
            shape: Vec::new(),
            outlines: Vec::new(),
            sides: Vec::new(),
        }
    }
}

/// Index (0, 1, 2 for x, y, z) of the smallest of `inertia`; the first on
/// ties.
pub(crate) fn smallest_axis_of(inertia: &Vector3<f64>) -> usize {
    let mut best = 0;
    for i in 1..3 {
        if inertia[i] < inertia[best] {
            best = i;
        }
    }
    best
}

impl Body {
    /// Index (0, 1, 2 for x, y, z) of the smallest principal moment; the
    /// first on ties. Body y for the typical satellite.
    pub fn smallest_axis(&self) -> usize {
        smallest_axis_of(&self.inertia)
    }

    /// Checks that the body can exist: finite values, positive moments that
    /// satisfy the triangle inequality, a symmetric positive semi-definite tensor.
    pub fn validate(&self) -> Result<(), BodyError> {
        let j = self.inertia;
        if !j.iter().all(|x| x.is_finite()) {
            return Err(BodyError::NonFinite { what: "inertia" });
        }
        if !self.magnetic_tensor.iter().all(|x| x.is_finite()) {
            return Err(BodyError::NonFinite { what: "magnetic tensor" });
        }
        if !self.residual_moment.iter().all(|x| x.is_finite()) {
            return Err(BodyError::NonFinite { what: "residual moment" });
        }
        if j.iter().any(|&x| x <= 0.0) {
            return Err(BodyError::NonPositiveInertia(j.x, j.y, j.z));
        }
        // A tolerance of a few ulps lets a flat plate (J_z = J_x + J_y) through.
        let slack = 1e-12 * j.sum();
        if j.x > j.y + j.z + slack || j.y > j.x + j.z + slack || j.z > j.x + j.y + slack {
            return Err(BodyError::ImpossibleInertia(j.x, j.y, j.z));
        }
        let f = self.magnetic_tensor;
        let scale = f.abs().max().max(f64::MIN_POSITIVE);
        if (f - f.transpose()).abs().max() > 1e-12 * scale {
            return Err(BodyError::AsymmetricTensor);
        }
        let smallest = f.symmetric_eigenvalues().min();
        if smallest < -1e-12 * scale {
            return Err(BodyError::IndefiniteTensor(smallest));
        }
        for (index, facet) in self.shape.iter().enumerate() {
            facet.check().map_err(|reason| BodyError::Facet { index, reason })?;
        }
        for (index, side) in self.sides.iter().enumerate() {
            side.check().map_err(|reason| BodyError::Side { index, reason })?;
        }
        if !self.outlines.is_empty() && self.outlines.len() != self.shape.len() {
            return Err(BodyError::Outlines(format!(
                "{} outlines for {} facets: one per facet, or none",
                self.outlines.len(),
                self.shape.len()
            )));
        }
        for (index, o) in self.outlines.iter().enumerate() {
            if o.len() < 3 || !o.iter().flatten().all(|x| x.is_finite()) {
                return Err(BodyError::Outlines(format!(
                    "facet {index}'s outline must be at least three finite corners"
                )));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_typical_body_is_valid() {
        assert_eq!(Body::default().validate(), Ok(()));
    }

    #[test]
    fn impossible_bodies_are_refused_with_the_reason() {
        let mut body = Body { inertia: Vector3::new(1000.0, 1000.0, 2500.0), ..Body::default() };
        assert_eq!(body.validate(), Err(BodyError::ImpossibleInertia(1000.0, 1000.0, 2500.0)));
        body.inertia = Vector3::new(1000.0, -1.0, 1000.0);
        assert!(matches!(body.validate(), Err(BodyError::NonPositiveInertia(..))));
        body.inertia = Vector3::new(1000.0, f64::NAN, 1000.0);
        assert_eq!(body.validate(), Err(BodyError::NonFinite { what: "inertia" }));

        let mut tensor = Body::default().magnetic_tensor;
        tensor[(0, 1)] = 1.0e3;
        let mut body = Body { magnetic_tensor: tensor, ..Body::default() };
        assert_eq!(body.validate(), Err(BodyError::AsymmetricTensor));
        body.magnetic_tensor = Matrix3::from_diagonal(&Vector3::new(1.0e4, -2.0e3, 1.0e4));
        let err = body.validate().unwrap_err();
        assert!(err.to_string().contains("-2000"), "{err}");
    }

    #[test]
    fn a_flat_plate_and_a_zero_tensor_are_allowed() {
        let body = Body {
            inertia: Vector3::new(1.0, 2.0, 3.0),
            magnetic_tensor: Matrix3::zeros(),
            residual_moment: Vector3::zeros(),
            shape: Vec::new(),
            outlines: Vec::new(),
            sides: Vec::new(),
        };
        assert_eq!(body.validate(), Ok(()));
    }

    #[test]
    fn a_smooth_side_that_cannot_exist_is_refused_by_its_index() {
        let side = crate::radiation::CylinderSide {
            axis: [0.0, 0.0, 1.0],
            offset_m: 0.5,
            radius_m: 1.0,
            length_m: 6.0,
            absorbed: 0.5,
            specular: 0.3,
            diffuse: 0.2,
            emissivity: 0.8,
        };
        assert_eq!(Body { sides: vec![side], ..Body::default() }.validate(), Ok(()));
        for (bad, says) in [
            (crate::radiation::CylinderSide { radius_m: 0.0, ..side }, "radius and length must be positive"),
            (crate::radiation::CylinderSide { axis: [0.0, 0.0, 2.0], ..side }, "axis must be a unit vector"),
            (crate::radiation::CylinderSide { diffuse: 0.4, ..side }, "must sum to 1"),
            (crate::radiation::CylinderSide { offset_m: f64::NAN, ..side }, "finite"),
        ] {
            let err = Body { sides: vec![side, bad], ..Body::default() }.validate().unwrap_err().to_string();
            assert!(err.contains("the smooth side 1 of the shape") && err.contains(says), "{err}");
        }
    }
}
