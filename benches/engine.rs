//! Engine benchmarks (own harness: `cargo bench --bench engine [-- --quick]`).
//!
//! Reports medians over repeats of: one right-hand-side evaluation; steps and
//! wall time per simulated day in the fast phase (2 deg/s) and the slow phase
//! (omega near 2 omega_0); a full 40-year run of the typical satellite in SSO;
//! and the same fast-phase problem through ode_solvers' DOP853 for comparison.

use std::hint::black_box;
use std::time::Instant;

use engine::integrator::Dop853Options;
use engine::{Params, RunConfig, initial::flat_spin, simulate};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn time<R>(repeats: usize, mut f: impl FnMut() -> R) -> (f64, R) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let start = Instant::now();
        let r = f();
        times.push(start.elapsed().as_secs_f64());
        last = Some(r);
    }
    (median(times), last.unwrap())
}

/// The cost of one right-hand side, full and with parts switched off, and
/// of the orbit alone: where the time of an evaluation goes.
fn bench_rhs(params: &Params) {
    let y0 = flat_spin(&params.orbit, 40.0, 100.0, 2.0);
    let n = 2_000_000;
    let per_call = |p: &Params| {
        let (secs, _) = time(5, || {
            let mut acc = 0.0;
            for i in 0..n {
                acc += p.derivative(black_box(i as f64 * 0.37), black_box(&y0))[0];
            }
            black_box(acc)
        });
        secs / n as f64 * 1e9
    };
    let off = engine::ModelSwitches {
        gravity_gradient: false,
        residual_moment: false,
        eddy_currents: false,
        eddy_orbital_terms: false,
    };
    let with = |switches: engine::ModelSwitches| {
        let mut p = params.clone();
        p.switches = switches;
        p
    };
    let (orbit_s, _) = time(5, || {
        let mut acc = 0.0;
        for i in 0..n {
            acc += params.orbit.at(black_box(i as f64 * 0.37)).position.x;
        }
        black_box(acc)
    });
    println!(
        "rhs evaluation: full model {:.1} ns; kinematics only {:.1} ns; + gravity gradient {:.1} ns; + eddy currents {:.1} ns; orbit position alone {:.1} ns",
        per_call(params),
        per_call(&with(off.clone())),
        per_call(&with(engine::ModelSwitches { gravity_gradient: true, ..off.clone() })),
        per_call(&with(engine::ModelSwitches { eddy_currents: true, eddy_orbital_terms: true, ..off })),
        orbit_s / n as f64 * 1e9
    );
}

fn bench_phase(name: &str, params: &Params, omega_deg_s: f64, days: f64, rtol: f64) {
    let y0 = flat_spin(&params.orbit, 40.0, 100.0, omega_deg_s);
    let config = RunConfig {
        horizon_days: days,
        sample_interval_days: Some(1.0),
        integrator: Dop853Options { rtol, ..RunConfig::default().integrator },
        ..RunConfig::default()
    };
    let (secs, run) = time(5, || simulate(params, &y0, &config));
    println!(
        "{name} phase, rtol {rtol:.0e}: {:.0} steps/day ({} rejected in all), {:.2} ms per simulated day, {:.0} ns/step",
        run.stats.steps as f64 / days,
        run.stats.rejected,
        secs / days * 1e3,
        secs / run.stats.steps as f64 * 1e9
    );
}

fn bench_full(params: &Params, rtol: f64, repeats: usize) {
    let y0 = flat_spin(&params.orbit, 40.0, 100.0, 2.0);
    let config = RunConfig {
        integrator: Dop853Options { rtol, ..RunConfig::default().integrator },
        ..RunConfig::default()
    };
    let (secs, run) = time(repeats, || simulate(params, &y0, &config));
    let last = run.per_orbit.orbits.last().unwrap();
    println!(
        "40-year SSO run, rtol {rtol:.0e}: {:.2} s (median of {repeats}), {} steps, {} rejected, {} rhs evaluations, final omega/omega_0 {:.3}",
        secs, run.stats.steps, run.stats.rejected, run.stats.rhs_evaluations, last.omega_ratio.mean
    );
}

/// The same model through ode_solvers 0.6's DOP853. Its nodes c12 and c13
/// are 0 instead of 1, so on our time-dependent right-hand side it is not
/// even correct; this compares cost only, and reports its error.
struct Wrapped<'a>(&'a Params);
impl ode_solvers::System<f64, ode_solvers::SVector<f64, 7>> for Wrapped<'_> {
    fn system(&self, t: f64, y: &ode_solvers::SVector<f64, 7>, dy: &mut ode_solvers::SVector<f64, 7>) {
        let out = self.0.derivative(t, &[y[0], y[1], y[2], y[3], y[4], y[5], y[6]]);
        dy.copy_from_slice(&out);
    }
}

fn bench_against_ode_solvers(params: &Params) {
    let days = 2.0;
    let t_end = days * 86_400.0;
    let y0 = flat_spin(&params.orbit, 40.0, 100.0, 2.0);
    let rtol = 1e-9;
    let config = RunConfig { horizon_days: days, sample_interval_days: None, ..RunConfig::default() };
    let (ours_s, ours) = time(5, || simulate(params, &y0, &config));
    let reference = simulate(
        params,
        &y0,
        &RunConfig {
            integrator: Dop853Options { rtol: 1e-12, atol: 1e-15, ..Dop853Options::default() },
            ..config.clone()
        },
    );
    let (theirs_s, (theirs_y, stats)) = time(5, || {
        // Defaults of ode_solvers but its stiffness test, which stops on
        // this (non-stiff) problem, and its step limit.
        let mut solver = ode_solvers::Dop853::from_param(
            Wrapped(params),
            0.0,
            t_end,
            t_end,
            ode_solvers::SVector::<f64, 7>::from_column_slice(&y0),
            rtol,
            1e-12,
            0.9,
            0.0,
            0.333,
            6.0,
            t_end,
            0.0,
            u32::MAX,
            u32::MAX,
            ode_solvers::OutputType::Sparse,
        );
        let stats = solver.integrate().expect("ode_solvers integrates");
        let y = *solver.results().get().1.last().unwrap();
        (y, stats)
    });
    let err = |y: &[f64]| (0..3).map(|i| (y[i] - reference.final_state[i]).abs()).fold(0.0, f64::max) / y0[2];
    println!(
        "2 fast days, rtol {rtol:.0e}: despin DOP853 {:.1} ms, {} steps, omega error {:.1e}; ode_solvers DOP853 {:.1} ms, {} steps, omega error {:.1e} (ratio {:.2})",
        ours_s * 1e3,
        ours.stats.steps,
        err(&ours.final_state),
        theirs_s * 1e3,
        stats.accepted_steps,
        err(theirs_y.as_slice()),
        theirs_s / ours_s
    );
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let params = Params::typical();
    bench_rhs(&params);
    for rtol in [1e-9, 1e-8] {
        bench_phase("fast", &params, 2.0, if quick { 1.0 } else { 5.0 }, rtol);
    }
    let two_omega0 = 2.0 * params.orbit.mean_motion.to_degrees();
    for rtol in [1e-9, 1e-8] {
        bench_phase("slow", &params, two_omega0, if quick { 5.0 } else { 30.0 }, rtol);
    }
    bench_against_ode_solvers(&params);
    if !quick {
        for rtol in [1e-9, 1e-8, 1e-7] {
            bench_full(&params, rtol, 3);
        }
    }
}
