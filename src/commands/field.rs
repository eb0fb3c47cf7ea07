//! `despin field`: the geomagnetic field at a point, as a table or JSON.

use crate::Failure;
use crate::field::*;
use engine::field::igrf::REFERENCE_RADIUS_M;

/// `despin field ...`: prints the field as a table or one JSON object.
pub fn field_command(args: &FieldArgs) -> Result<(), Failure> {
    let f = evaluate(args)?;
    let [n, e, d] = f.ned;
    let total = (n * n + e * e + d * d).sqrt();
    let model = match args.model {
        FieldModel::Igrf if f.held => {
            format!(
                "IGRF-14 degree {} (its 2030 model: the model ends there, and runs hold it after)",
                args.degree
            )
        }
        FieldModel::Igrf => format!("IGRF-14 degree {}", args.degree),
        FieldModel::Dipole => "the centred dipole".to_string(),
    };
    if args.json {
        let g: Vec<String> =
            f.gradient.iter().map(|row| format!("[{}]", row.map(|x| format!("{x:e}")).join(", "))).collect();
        crate::outln!(
            "{{\"model\": \"{}\", \"degree\": {}, \"epoch\": \"{}\", \"held_at_model_end\": {}, \"lat_deg\": {}, \"lon_deg\": {}, \"alt_km\": {}, \"radius_km\": {}, \"north_nt\": {n}, \"east_nt\": {e}, \"down_nt\": {d}, \"total_nt\": {total}, \"gradient_nt_per_km\": [{}], \"gradient_axes\": \"[i][j] = dB_i/dx_j, i and j in (north, east, down)\"}}",
            match args.model {
                FieldModel::Igrf => "igrf",
                FieldModel::Dipole => "dipole",
            },
            if args.model == FieldModel::Igrf { args.degree.to_string() } else { "null".into() },
            args.epoch.replace('"', ""),
            f.held,
            args.lat,
            args.lon,
            args.alt_km,
            REFERENCE_RADIUS_M / 1e3 + args.alt_km,
            g.join(", ")
        );
    } else {
        crate::outln!(
            "{model} at {}, latitude {} deg, longitude {} deg, radius {} km (altitude {} km):",
            args.epoch,
            args.lat,
            args.lon,
            REFERENCE_RADIUS_M / 1e3 + args.alt_km,
            args.alt_km
        );
        for (name, v) in [("north", n), ("east", e), ("down", d), ("total", total)] {
            crate::outln!("  {name:<6} {v:>12.1} nT");
        }
        crate::outln!("  gradient, nT/km (rows: north, east, down of B; columns: along north, east, down):");
        for row in f.gradient {
            crate::outln!("    {:>10.4} {:>10.4} {:>10.4}", row[0], row[1], row[2]);
        }
    }
    Ok(())
}
