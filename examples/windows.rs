//! Prints the classification of per-orbit files (`despin simulate --orbits
//! FILE`), one line per run with its windows' letters (the cross tables'
//! G M T E R C D: gravitational, magnetic rotation, magnetic tumbling, 9:5,
//! 19:10, chaos, decelerating) and the final window's features; with WINDOWS=1 in
//! the environment, every window's features too. This is how the
//! classifier's thresholds were chosen; run it as
//! `cargo run --release --example windows -- run-*.orb.arrow`.
use analysis::regimes::{Settings, WindowFeatures, classify_run, orbits_in, window_ends};

fn main() {
    let settings = Settings::default();
    for path in std::env::args().skip(1) {
        let series = analysis::io::read_per_orbit(std::path::Path::new(&path)).unwrap();
        let horizon = series.orbits.len() as f64 * series.period_s / 86400.0;
        let c = classify_run(&series, horizon.floor(), &settings);
        let f = c.features;
        let codes: String = c.windows.iter().map(|r| r.letter()).collect();
        println!(
            "{:<40} {:<28} {codes} dec {:>6.0} tau {:>6.0} set {:>6.0} | {}",
            path.rsplit('/').next().unwrap(),
            c.regime.name(),
            c.deceleration.end_days.unwrap_or(f64::NAN),
            c.deceleration.efold_days.unwrap_or(f64::NAN),
            c.final_regime_days.unwrap_or(f64::NAN),
            features(&f)
        );
        if std::env::var("WINDOWS").is_ok() {
            for (k, end) in window_ends(horizon.floor(), settings.window_days).iter().enumerate() {
                let f = WindowFeatures::of(orbits_in(&series, end - settings.window_days, *end));
                println!("   {:>5.0} {:<10} {}", end, c.windows[k].short(), features(&f));
            }
        }
    }
}

/// A window's features in one line.
fn features(f: &WindowFeatures) -> String {
    format!(
        "w {:.3} sd {:.3} drift {:+.3} sw {:.3} cone {:5.1} vert {:5.1} dm {:5.1}/{:5.1} th {:5.1}",
        f.omega_mean,
        f.omega_std,
        f.omega_drift,
        f.omega_swing,
        f.rho_cone,
        f.vertical_max,
        f.delta_m_mean,
        f.delta_m_range,
        f.theta_range
    )
}
