//! Physical constants of docs/model.md, in SI units.
//!
//! These are the values every despin result is computed with; changing one
//! changes every published number, so they are fixed here and nowhere else.

/// Earth's gravity parameter mu_G, m^3/s^2.
pub const MU_EARTH: f64 = 3.986e14;
/// Earth's equatorial radius R_E, m.
pub const EARTH_RADIUS_M: f64 = 6378.245e3;
/// Second zonal harmonic J2 of the geopotential.
pub const J2: f64 = 1.082626e-3;
/// Vacuum permeability mu_0, N/A^2 (docs/model.md's rounded value, not 4 pi 1e-7).
pub const MU_0: f64 = 1.257e-6;
/// Earth's magnetic dipole moment mu_E, A m^2.
pub const EARTH_DIPOLE_A_M2: f64 = 7.94e22;
/// Earth's rotation rate omega_E, rad/s (used only by the tilted dipole).
pub const EARTH_ROTATION_RAD_S: f64 = 7.2921159e-5;
/// Colatitude of the tilted dipole's axis, 11 deg 33', in degrees.
pub const DIPOLE_TILT_DEG: f64 = 11.55;
/// Seconds in a day.
pub const SECONDS_PER_DAY: f64 = 86_400.0;
/// Days in a (Julian) year, the unit of every `_years` value.
pub const DAYS_PER_YEAR: f64 = 365.25;
/// The longest horizon a run may have, years. Every angle of a run's orbit
/// then stays within despin's own sine and cosine (2e8 rad: 5,000 years
/// of the argument of latitude even at the surface), so a result is the
/// same on every platform; beyond, the standard library's would take over.
/// No satellite in a low orbit lasts longer.
pub const MAX_HORIZON_YEARS: f64 = 1000.0;

/// The highest orbit a run may have, km above the surface: the Earth's
/// Hill sphere (a (m_E / 3 M_sun)^(1/3) = 0.0100 AU = 1.50 million km),
/// beyond which no orbit about the Earth is bound (the Sun's pull wins).
pub const MAX_ALTITUDE_KM: f64 = 1.5e6;

/// The farthest from the Earth's centre that radiation may be switched
/// on, m: the lanes' shadow takes the Earth's disc to look larger than the
/// Sun's, which holds inside the umbra's tip (1.4 million km); rounded
/// down.
pub const RADIATION_MAX_RADIUS_M: f64 = 1.0e9;

/// The highest orbit radiation may be switched on for, km above the
/// surface: [`RADIATION_MAX_RADIUS_M`] less the Earth's radius, 993,621.755
/// km.
pub const RADIATION_MAX_ALTITUDE_KM: f64 = (RADIATION_MAX_RADIUS_M - EARTH_RADIUS_M) / 1e3;

/// The dipole field's constant mu_0 mu_E / (4 pi), T m^3.
pub const DIPOLE_CONSTANT: f64 = MU_0 * EARTH_DIPOLE_A_M2 / (4.0 * std::f64::consts::PI);
