//! The state every model and integrator step shares: omega and the
//! attitude quaternion.

/// Dimension of the state vector.
pub const STATE_DIM: usize = 7;
/// The state vector `[omega (3), q (4)]`.
pub type StateVector = [f64; STATE_DIM];
