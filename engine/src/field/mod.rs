//! The geomagnetic field the torques and the observables see: the centred
//! dipole of the paper ([`dipole`]: aligned with the Earth's axis or tilted
//! and turning with it) or IGRF-14 ([`igrf`]), each with its rate of
//! change along the orbit, which the eddy-current torque needs. The engine
//! evaluates the field once per right-hand side (`ModelLanes::field`) and
//! both the torques and the observables use that one value.

mod dipole;
pub mod ephemeris;
pub mod igrf;

pub use dipole::*;
