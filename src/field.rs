//! `despin field`: the geomagnetic field as the engine sees it at one
//! point, to check the model against the tools users trust. The point is
//! in geocentric spherical coordinates on the engine's spherical Earth:
//! latitude, east longitude, and radius 6371.2 km (the IGRF reference
//! radius) plus the altitude.

use engine::constants::DIPOLE_CONSTANT;
use engine::field::igrf::{Igrf, REFERENCE_RADIUS_M, end_epoch};
use engine::time::Epoch;

use crate::Failure;

/// The field models `despin field` evaluates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FieldModel {
    /// IGRF-14, to `--degree`.
    Igrf,
    /// The engine's default centred dipole, along the rotation axis
    /// (pointing south), of the paper's strength (mu_E = 7.94e22 A m^2).
    Dipole,
}

/// What `despin field` was asked.
#[derive(Clone, Debug, clap::Args)]
pub struct FieldArgs {
    /// The field model.
    #[arg(long, value_enum, default_value = "igrf")]
    pub model: FieldModel,
    /// The IGRF's degree and order (1 to 13).
    #[arg(long, default_value_t = 13)]
    pub degree: usize,
    /// The UTC epoch, e.g. 2013-06-01T00:00:00Z (IGRF: from 1900; after
    /// 2030, where IGRF-14 ends, the 2030 model, as runs hold it).
    #[arg(long)]
    pub epoch: String,
    /// Geocentric latitude, degrees (-90 to 90).
    #[arg(long, allow_hyphen_values = true)]
    pub lat: f64,
    /// East longitude, degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub lon: f64,
    /// Altitude above the 6371.2 km sphere, km.
    #[arg(long = "alt-km", allow_hyphen_values = true)]
    pub alt_km: f64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// The field at a point: local north, east and down components (nT), and
/// the gradient in those axes (nT/km, `[i][j] = dB_i/dx_j`).
#[derive(Clone, Debug, PartialEq)]
pub struct FieldAt {
    /// (north, east, down), nT.
    pub ned: [f64; 3],
    /// The gradient in the local axes, nT/km.
    pub gradient: [[f64; 3]; 3],
    /// Whether the epoch is after the model's end (2030), so that the field
    /// is the model at its end, held there as a run holds it.
    pub held: bool,
}

/// The unit vectors north, east and down, in Earth-fixed axes.
fn local_axes(lat: f64, lon: f64) -> [[f64; 3]; 3] {
    let (sl, cl) = lat.sin_cos();
    let (so, co) = lon.sin_cos();
    [[-sl * co, -sl * so, cl], [-so, co, 0.0], [-cl * co, -cl * so, -sl]]
}

enum Model {
    Igrf(Box<Igrf>),
    Dipole,
}

/// The field of `model` at the Earth-fixed point `r` (m), nT, and its
/// gradient `[i][j] = dB_i/dx_j`, nT/m (both analytic).
fn earth_fixed(model: &Model, r: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    match model {
        Model::Igrf(igrf) => {
            let (b, g, _) = igrf.earth_fixed_all(0.0, r, true, false);
            (b, g)
        }
        Model::Dipole => {
            // The engine's dipole, k = -Z, in nT; its gradient from
            // B = C [3 R (k . R)/|R|^5 - k/|R|^3].
            let k = nalgebra::Vector3::new(0.0, 0.0, -1.0);
            let b = engine::field::dipole_field(&k, &nalgebra::Vector3::from(r)) * 1e9;
            let c = DIPOLE_CONSTANT * 1e9;
            let rr = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            let kr = -r[2];
            let b = [b.x, b.y, b.z];
            let g = std::array::from_fn(|i| {
                std::array::from_fn(|j| {
                    let delta = if i == j { 1.0 } else { 0.0 };
                    c * (3.0 * (delta * kr + r[i] * k[j] + k[i] * r[j]) / rr.powi(5)
                        - 15.0 * r[i] * r[j] * kr / rr.powi(7))
                })
            });
            (b, g)
        }
    }
}

/// The field of `model` at geocentric `lat_deg`, `lon_deg` and radius `r_m`.
fn field_at(model: &Model, lat_deg: f64, lon_deg: f64, r_m: f64) -> FieldAt {
    let (lat, lon) = (lat_deg.to_radians(), lon_deg.to_radians());
    let r = [r_m * lat.cos() * lon.cos(), r_m * lat.cos() * lon.sin(), r_m * lat.sin()];
    let axes = local_axes(lat, lon);
    let (b, g) = earth_fixed(model, r);
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let ned = axes.map(|u| dot(&u, &b));
    // In the local axes: A G A^T, per km.
    let gradient = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let gu: [f64; 3] = std::array::from_fn(|k| dot(&g[k], &axes[j]));
            dot(&axes[i], &gu) * 1e3
        })
    });
    FieldAt { ned, gradient, held: false }
}

/// Evaluates the field `args` asks for.
pub fn evaluate(args: &FieldArgs) -> Result<FieldAt, Failure> {
    let input = Failure::Input;
    let epoch = Epoch::parse(&args.epoch).map_err(|e| input(format!("--epoch {e}")))?;
    if !(args.lat.is_finite() && (-90.0..=90.0).contains(&args.lat)) {
        return Err(input(format!("--lat {}: a latitude is between -90 and 90 degrees", args.lat)));
    }
    if !args.lon.is_finite() {
        return Err(input(format!("--lon {}: not a longitude", args.lon)));
    }
    if !(args.alt_km.is_finite()
        && args.alt_km > -REFERENCE_RADIUS_M / 1e3 / 2.0
        && args.alt_km <= engine::constants::MAX_ALTITUDE_KM)
    {
        return Err(input(format!(
            "--alt-km {:?}: not an altitude the model holds at (above {} km and at most {} km, the Earth's Hill sphere)",
            args.alt_km,
            -REFERENCE_RADIUS_M / 1e3 / 2.0,
            engine::constants::MAX_ALTITUDE_KM
        )));
    }
    // After the model's last epoch a run's field stays at it (docs/model.md),
    // and so does this one's.
    let end = end_epoch();
    let held = args.model == FieldModel::Igrf && epoch > end;
    let model = match args.model {
        FieldModel::Igrf => Model::Igrf(Box::new(
            Igrf::at(if held { &end } else { &epoch }, args.degree)
                .map_err(|e| input(format!("--epoch/--degree: {e}")))?,
        )),
        FieldModel::Dipole => Model::Dipole,
    };
    Ok(FieldAt { held, ..field_at(&model, args.lat, args.lon, REFERENCE_RADIUS_M + args.alt_km * 1e3) })
}
