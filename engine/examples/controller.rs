use engine::integrator::Dop853Options;
use engine::{Params, RunConfig, initial::flat_spin, simulate};
fn main() {
    let params = Params::typical();
    for (name, omega, days) in
        [("fast", 2.0, 3.0), ("slow", 2.0 * params.orbit.mean_motion.to_degrees(), 30.0)]
    {
        let y0 = flat_spin(&params.orbit, 40.0, 100.0, omega);
        for beta in [0.0, 0.02, 0.04, 0.08] {
            for safety in [0.9, 0.8] {
                let cfg = RunConfig {
                    horizon_days: days,
                    sample_interval_days: None,
                    integrator: Dop853Options { rtol: 1e-9, atol: 1e-12, beta, safety, ..Default::default() },
                    ..Default::default()
                };
                let t = std::time::Instant::now();
                let r = simulate(&params, &y0, &cfg);
                println!(
                    "{name} beta {beta} safety {safety}: steps {} rejected {} attempts {} {:.3}s",
                    r.stats.steps,
                    r.stats.rejected,
                    r.stats.steps + r.stats.rejected,
                    t.elapsed().as_secs_f64()
                );
            }
        }
    }
}
