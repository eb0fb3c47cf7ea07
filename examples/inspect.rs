//! Development aid: summarises per-orbit files window by window.
use arrow::array::{Array, Float32Array, Float64Array};
use arrow::ipc::reader::FileReader;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let window_days: f64 = args[1].parse().unwrap();
    for path in &args[2..] {
        let reader = FileReader::try_new(std::fs::File::open(path).unwrap(), None).unwrap();
        let mut cols: std::collections::HashMap<String, Vec<f64>> = Default::default();
        for b in reader {
            let b = b.unwrap();
            for (i, f) in b.schema().fields().iter().enumerate() {
                let c = b.column(i);
                let v: Vec<f64> = if let Some(a) = c.as_any().downcast_ref::<Float32Array>() {
                    a.values().iter().map(|x| *x as f64).collect()
                } else if let Some(a) = c.as_any().downcast_ref::<Float64Array>() {
                    a.values().to_vec()
                } else {
                    continue;
                };
                cols.entry(f.name().clone()).or_default().extend(v);
            }
        }
        let t = &cols["t_mid_days"];
        let w = &cols["omega_ratio_mean"];
        let cross = |lvl: f64| t.iter().zip(w).find(|(_, w)| **w < lvl).map(|(t, _)| *t).unwrap_or(f64::NAN);
        println!(
            "== {path}: omega<10 at {:.0} d, <5 at {:.0}, <3 at {:.0}, <2.5 at {:.0}",
            cross(10.0),
            cross(5.0),
            cross(3.0),
            cross(2.5)
        );
        println!(
            "   t_d  w_mean w_std  w_swing | rho mean min max | vdev mean max | dm mean min max | th min max"
        );
        let n = t.len();
        let mut i = 0;
        while i < n {
            let t0 = t[i];
            let j = (i..n).find(|&j| t[j] >= t0 + window_days).unwrap_or(n);
            let r = i..j;
            let m = |c: &str| r.clone().map(|k| cols[c][k]).sum::<f64>() / (j - i) as f64;
            let mn = |c: &str| r.clone().map(|k| cols[c][k]).fold(f64::INFINITY, f64::min);
            let mx = |c: &str| r.clone().map(|k| cols[c][k]).fold(f64::NEG_INFINITY, f64::max);
            let wm = m("omega_ratio_mean");
            let ws = (r.clone().map(|k| (w[k] - wm).powi(2)).sum::<f64>() / (j - i) as f64).sqrt();
            let swing =
                r.clone().map(|k| cols["omega_ratio_max"][k] - cols["omega_ratio_min"][k]).sum::<f64>()
                    / (j - i) as f64;
            let vdev: Vec<f64> =
                r.clone().map(|k| cols["delta_deg_max"][k].min(180.0 - cols["delta_deg_min"][k])).collect();
            println!(
                "{:6.0} {:6.3} {:6.3} {:6.3} | {:5.1} {:5.1} {:5.1} | {:5.1} {:5.1} | {:5.1} {:5.1} {:5.1} | {:5.1} {:5.1}",
                t0,
                wm,
                ws,
                swing,
                m("rho_deg_mean"),
                mn("rho_deg_min"),
                mx("rho_deg_max"),
                vdev.iter().sum::<f64>() / vdev.len() as f64,
                vdev.iter().cloned().fold(0.0, f64::max),
                m("delta_m_deg_mean"),
                mn("delta_m_deg_min"),
                mx("delta_m_deg_max"),
                mn("theta_deg_min"),
                mx("theta_deg_max"),
            );
            i = j;
        }
    }
}
