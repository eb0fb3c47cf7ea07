//! Engine benchmarks (own harness: `cargo bench --bench engine [-- --quick]`).
//!
//! Reports medians over repeats, every width this CPU runs (scalar, AVX2 x4,
//! AVX-512 x8) side by side in one process, so the ratios are taken under
//! the same machine noise:
//! - one right-hand side per lane, full and with parts switched off, the
//!   orbit point alone and one observation: where a step's time goes;
//! - radiation in a campaign's lanes: the CPU time of runs with it on
//!   shapes of 8 and 32 facets against the same runs without it, in the
//!   fast phase (from 2 deg/s) and the slow one (from 2 omega_0)
//!   (`-- --radiation` stops there);
//! - steps per second per core in the fast phase (2 deg/s) and the slow
//!   phase (2 omega_0), the cost of a lane-attempt, and the share of the
//!   observations in it;
//! - a 40-year run of the typical satellite in SSO, scalar (what `despin
//!   simulate` does) and 8 directions at once in lanes (what a campaign does);
//! - the same fast-phase problem through ode_solvers' DOP853.

use std::hint::black_box;
use std::time::Instant;

use engine::bench::{Kernel, time_kernel};
use engine::field::{DipoleField, IgrfChoice, IgrfEvaluation};
use engine::integrator::Dop853Options;
use engine::{
    LaneWidth, ModelSwitches, Params, RunConfig, RunInput, RunResult, initial::flat_spin, run_batch, simulate,
};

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

/// Inputs of the typical satellite, `n` directions, at `omega_deg_s`.
fn inputs(params: &Params, n: usize, omega_deg_s: f64, config: &RunConfig) -> Vec<RunInput> {
    (0..n).map(|i| input(params.clone(), i, omega_deg_s, config)).collect()
}

/// Run `i` of [`inputs`] on `params`: its own direction of K.
fn input(params: Params, i: usize, omega_deg_s: f64, config: &RunConfig) -> RunInput {
    RunInput {
        initial_state: flat_spin(params.orbit(), 10.0 + 10.0 * i as f64, 37.0 * i as f64, omega_deg_s),
        params,
        config: config.clone(),
    }
}

/// Nanoseconds per lane of `kernel` at `width`.
fn kernel_ns(width: LaneWidth, inputs: &[RunInput], kernel: Kernel) -> f64 {
    let n = if kernel == Kernel::Attempt { 40_000u64 } else { 400_000 };
    let (secs, _) = time(5, || black_box(time_kernel(width, inputs, kernel, n)));
    secs / (n * width.lanes() as u64) as f64 * 1e9
}

/// A facet of the benchmarks' shapes (one optics for all).
fn facet(normal: [f64; 3], centroid: [f64; 3], area_m2: f64) -> engine::radiation::Facet {
    engine::radiation::Facet {
        area_m2,
        normal,
        centroid_m: centroid,
        absorbed: 0.6,
        specular: 0.2,
        diffuse: 0.2,
        emissivity: (0.8, 0.0),
    }
}

/// A 2 m cube and a 2 x 10 m panel cut into `strips` strips along its
/// length: 6 + 2 `strips` facets, which make 6 groups of one normal and
/// one optics (the panel's faces face as the cube's +z and -z do).
fn box_and_panel(strips: usize) -> Vec<engine::radiation::Facet> {
    let mut shape = Vec::new();
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut n = [0.0; 3];
            n[axis] = sign;
            shape.push(facet(n, n, 4.0));
        }
    }
    for k in 0..strips {
        let y = 3.0 + 10.0 * (k as f64 + 0.5) / strips as f64;
        let area = 20.0 / strips as f64;
        shape.push(facet([0.0, 0.0, 1.0], [0.0, y, 0.0], area));
        shape.push(facet([0.0, 0.0, -1.0], [0.0, y, 0.0], area));
    }
    shape
}

/// A cylinder of radius 1.5 m and length 8 m along x as a prism of `sides`
/// sides and its two ends, the centre of mass 1 m toward the +x end: every
/// facet a normal of its own.
fn prism(sides: usize) -> Vec<engine::radiation::Facet> {
    let (r, half, offset) = (1.5, 4.0, 1.0);
    let side = 2.0 * r * (std::f64::consts::PI / sides as f64).sin() * 2.0 * half;
    let mut shape: Vec<_> = (0..sides)
        .map(|k| {
            let phi = std::f64::consts::TAU * (k as f64 + 0.5) / sides as f64;
            let n = [0.0, phi.cos(), phi.sin()];
            let apothem = r * (std::f64::consts::PI / sides as f64).cos();
            facet(n, [-offset, apothem * n[1], apothem * n[2]], side)
        })
        .collect();
    let end = 0.5 * sides as f64 * r * r * (std::f64::consts::TAU / sides as f64).sin();
    shape.push(facet([1.0, 0.0, 0.0], [half - offset, 0.0, 0.0], end));
    shape.push(facet([-1.0, 0.0, 0.0], [-half - offset, 0.0, 0.0], end));
    shape
}

/// The same cylinder with a smooth side: its two round ends as facets and
/// the side in closed form.
fn smooth_cylinder() -> Shape {
    let (r, half, offset) = (1.5, 4.0, 1.0);
    let end = std::f64::consts::PI * r * r;
    let ends = vec![
        facet([1.0, 0.0, 0.0], [half - offset, 0.0, 0.0], end),
        facet([-1.0, 0.0, 0.0], [-half - offset, 0.0, 0.0], end),
    ];
    let f = facet([1.0, 0.0, 0.0], [0.0; 3], 1.0);
    let side = engine::radiation::CylinderSide {
        axis: [1.0, 0.0, 0.0],
        offset_m: -offset,
        radius_m: r,
        length_m: 2.0 * half,
        absorbed: f.absorbed,
        specular: f.specular,
        diffuse: f.diffuse,
        emissivity: f.emissivity.0,
    };
    (ends, vec![side])
}

/// A shape: its facets and its smooth sides.
type Shape = (Vec<engine::radiation::Facet>, Vec<engine::radiation::CylinderSide>);

/// `facets` alone, as a shape.
fn faceted(facets: Vec<engine::radiation::Facet>) -> Shape {
    (facets, Vec::new())
}

/// Runs of `params` with radiation on `shape` beside `switches`' torques,
/// at an epoch, on the paper's orbit, from `omega_deg_s`.
fn radiating(
    params: &Params,
    config: &RunConfig,
    switches: ModelSwitches,
    (shape, sides): Shape,
    omega_deg_s: f64,
) -> Vec<RunInput> {
    let body = engine::Body { shape, sides, ..params.body().clone() };
    let switches = ModelSwitches { radiation: true, ..switches };
    along_the_orbit(
        &Params::new(&at_epoch(), body, params.field().clone(), switches).expect("valid"),
        omega_deg_s,
        config,
    )
}

/// The paper's orbit at an epoch (which radiation needs to place the Sun),
/// its ascending node at 22:00 local time as Envisat's (right ascension
/// 218.5 deg on 1 June 2013, the Sun's 68.5 plus 150): a third of each
/// orbit in the Earth's shadow. (At the paper's node, 0 deg, the orbit's
/// beta angle is beyond the shadow's reach in June, and a benchmark there
/// never meets the shadow.)
fn at_epoch() -> engine::OrbitElements {
    engine::OrbitElements {
        epoch: Some("2013-06-01T00:00:00Z".into()),
        raan0_deg: 218.5,
        ..engine::OrbitElements::default()
    }
}

/// 16 runs of `params` as [`inputs`] makes them, each started at its own
/// place on the orbit (every 22.5 deg), so that the lanes of a batch are
/// lit and in the shadow at other times, as a campaign's are (started
/// together, every lane would enter and leave the shadow at once).
fn along_the_orbit(params: &Params, omega_deg_s: f64, config: &RunConfig) -> Vec<RunInput> {
    (0..16)
        .map(|i| {
            let elements = engine::OrbitElements { u0_deg: 22.5 * i as f64, ..at_epoch() };
            let p = Params::new(
                &elements,
                params.body().clone(),
                params.field().clone(),
                params.switches().clone(),
            )
            .expect("valid");
            input(p, i, omega_deg_s, config)
        })
        .collect()
}

/// Radiation in a campaign's lanes (one thread, the widest lanes): CPU
/// time per run of 16 runs of the typical satellite over `days` from
/// `omega_deg_s`, the full model with radiation on each shape against the same
/// runs without it, under the paper's dipole and under IGRF-14 of degree 8
/// by its ephemeris (what the real-object scenarios use). The variants
/// take turns within each of 7 rounds (in turned orders) and each round
/// gives its ratios, so a slow drift of the machine's speed cancels; the
/// medians are printed.
fn bench_radiation(params: &Params, days: f64, omega_deg_s: f64) {
    let width = LaneWidth::detect();
    let config = RunConfig { horizon_days: days, ..RunConfig::default() };
    let igrf =
        IgrfChoice { epoch: "2013-06-01T00:00:00Z".into(), degree: 8, evaluation: IgrfEvaluation::Ephemeris };
    let fields = [
        ("the dipole", params.field().clone()),
        ("IGRF-14 degree 8, ephemeris", DipoleField { igrf: Some(igrf), ..params.field().clone() }),
    ];
    for (field_name, field) in fields {
        let params = params.clone().with_field(field).expect("a valid field");
        // Without radiation, at the same epoch (so on the same field).
        let plain =
            Params::new(&at_epoch(), params.body().clone(), params.field().clone(), ModelSwitches::default())
                .expect("a valid model");
        let shapes = [
            ("a box and a panel, 8 facets in 6 groups", faceted(box_and_panel(1))),
            ("a box and a panel in 13 strips, 32 facets in 6 groups", faceted(box_and_panel(13))),
            ("a 30-sided cylinder and its ends, 32 facets of 32 normals", faceted(prism(30))),
            ("the same cylinder smooth (its side in closed form, its ends 2 facets)", smooth_cylinder()),
        ];
        let mut variants = vec![along_the_orbit(&plain, omega_deg_s, &config)];
        variants.extend(shapes.iter().map(|(_, shape)| {
            radiating(&params, &config, ModelSwitches::default(), shape.clone(), omega_deg_s)
        }));
        let mut seconds = vec![Vec::new(); variants.len()];
        let mut steps = vec![0u64; variants.len()];
        let mut rejected = vec![0u64; variants.len()];
        for round in 0..7 {
            // Each round in another order, so that no variant always
            // follows the same one.
            for j in 0..variants.len() {
                let k = (j + round) % variants.len();
                let (secs, results) = batch(width, &variants[k]);
                seconds[k].push(secs);
                steps[k] = results.iter().map(|r| r.stats.steps).sum();
                rejected[k] = results.iter().map(|r| r.stats.rejected).sum();
            }
        }
        let ratio = |k: usize| median((0..7).map(|i| seconds[k][i] / seconds[0][i]).collect());
        println!(
            "radiation in a campaign under {field_name} ({width}, one thread, 16 runs of {days} days from {omega_deg_s:.3} deg/s, 7 rounds): without {:.2} ms a run ({:.0} steps, {:.0} rejected)",
            median(seconds[0].clone()) / 16.0 * 1e3,
            steps[0] as f64 / 16.0,
            rejected[0] as f64 / 16.0
        );
        for (k, (name, _)) in shapes.iter().enumerate() {
            let r = ratio(k + 1);
            println!(
                "  with radiation on {name}: {r:.2}x ({:.0} steps, {:.0} rejected; {:.2}x per attempt)",
                steps[k + 1] as f64 / 16.0,
                rejected[k + 1] as f64 / 16.0,
                r * (steps[0] + rejected[0]) as f64 / (steps[k + 1] + rejected[k + 1]) as f64
            );
        }
    }
}

fn bench_kernels(params: &Params, widths: &[LaneWidth]) {
    let config = RunConfig::default();
    let with = |switches: ModelSwitches| {
        let p = params.clone().with_switches(switches).expect("valid switches");
        inputs(&p, 8, 2.0, &config)
    };
    let off = ModelSwitches::NONE;
    let cases = [
        ("rhs, full model", with(ModelSwitches::default()), Kernel::Rhs),
        ("rhs, kinematics and orbit only", with(off.clone()), Kernel::Rhs),
        (
            "rhs, + gravity gradient",
            with(ModelSwitches { gravity_gradient: true, ..off.clone() }),
            Kernel::Rhs,
        ),
        ("rhs, + residual moment", with(ModelSwitches { residual_moment: true, ..off.clone() }), Kernel::Rhs),
        (
            "rhs, + eddy currents with dB/dt",
            with(ModelSwitches { eddy_currents: true, eddy_orbital_terms: true, ..off.clone() }),
            Kernel::Rhs,
        ),
        (
            "rhs, + radiation (8 facets, the Sun, the shadow)",
            radiating(params, &config, off.clone(), faceted(box_and_panel(1)), 2.0),
            Kernel::Rhs,
        ),
        (
            "rhs, full + radiation (32 facets in 6 groups)",
            radiating(params, &config, ModelSwitches::default(), faceted(box_and_panel(13)), 2.0),
            Kernel::Rhs,
        ),
        (
            "rhs, full + radiation (32 facets, 32 normals)",
            radiating(params, &config, ModelSwitches::default(), faceted(prism(30)), 2.0),
            Kernel::Rhs,
        ),
        (
            "rhs, full + radiation (a smooth cylinder)",
            radiating(params, &config, ModelSwitches::default(), smooth_cylinder(), 2.0),
            Kernel::Rhs,
        ),
        ("orbit point alone", with(ModelSwitches::default()), Kernel::OrbitPoint),
        ("one observation", with(ModelSwitches::default()), Kernel::Observation),
        ("one attempt's arithmetic (13 rhs, sums, error)", with(ModelSwitches::default()), Kernel::Attempt),
        ("field and rate, the paper's dipole", with(ModelSwitches::default()), Kernel::Field),
    ];
    println!("ns per lane (median of 5):");
    println!("  {:<48}{}", "", widths.iter().map(|w| format!("{w:>12}")).collect::<String>());
    for (name, inputs, kernel) in cases {
        let ns: Vec<f64> = widths.iter().map(|&w| kernel_ns(w, &inputs, kernel)).collect();
        println!(
            "  {name:<48}{}   ({:.1}x scalar at the widest)",
            ns.iter().map(|x| format!("{x:>12.2}")).collect::<String>(),
            ns[0] / ns[ns.len() - 1]
        );
    }
    // The real field, as the torques ask for it and as a fit's node costs.
    for degree in [4, 8, 13] {
        for evaluation in [IgrfEvaluation::Exact, IgrfEvaluation::Ephemeris] {
            let choice = IgrfChoice { epoch: "2013-06-01T00:00:00Z".into(), degree, evaluation };
            let field = DipoleField { igrf: Some(choice), ..params.field().clone() };
            let p = params.clone().with_field(field).expect("IGRF-14 at 2013");
            let runs = inputs(&p, 8, 2.0, &config);
            let mut cases =
                vec![(format!("field and rate, IGRF-14 degree {degree}, {evaluation:?}"), Kernel::Field)];
            if evaluation == IgrfEvaluation::Exact {
                cases.push((format!("one fit node (value only), degree {degree}"), Kernel::FieldNode));
            } else {
                cases.push(("  the same 18 s apart (segments included)".to_string(), Kernel::FieldSparse));
            }
            for (name, kernel) in cases {
                let ns: Vec<f64> = widths.iter().map(|&w| kernel_ns(w, &runs, kernel)).collect();
                println!(
                    "  {name:<48}{}   ({:.1}x scalar at the widest)",
                    ns.iter().map(|x| format!("{x:>12.2}")).collect::<String>(),
                    ns[0] / ns[ns.len() - 1]
                );
            }
        }
    }
}

/// Runs `inputs` in batches of `width`; returns (seconds, results in order).
fn batch(width: LaneWidth, inputs: &[RunInput]) -> (f64, Vec<RunResult>) {
    let start = Instant::now();
    let mut queue = inputs.iter().cloned().enumerate();
    let mut results: Vec<Option<RunResult>> = vec![None; inputs.len()];
    run_batch(width, &mut || queue.next().map(|(i, r)| (i as u64, r)), &mut |i, r| {
        results[i as usize] = Some(r)
    });
    (start.elapsed().as_secs_f64(), results.into_iter().map(|r| r.expect("delivered")).collect())
}

fn bench_phase(name: &str, params: &Params, omega_deg_s: f64, days: f64, widths: &[LaneWidth]) {
    let config = RunConfig { horizon_days: days, ..RunConfig::default() };
    let runs = inputs(params, 16, omega_deg_s, &config);
    let observation_ns: Vec<f64> = widths.iter().map(|&w| kernel_ns(w, &runs, Kernel::Observation)).collect();
    let mut scalar_rate = 0.0;
    for (&width, obs_ns) in widths.iter().zip(observation_ns) {
        let (secs, (_, results)) = time(5, || batch(width, &runs));
        let steps: u64 = results.iter().map(|r| r.stats.steps).sum();
        let attempts: u64 = results.iter().map(|r| r.stats.steps + r.stats.rejected).sum();
        let observations: u64 = results.iter().map(|r| r.observations).sum();
        let rate = steps as f64 / secs;
        if width == LaneWidth::Scalar {
            scalar_rate = rate;
        }
        println!(
            "{name} phase, {width}: {:.2} M steps/s per core ({:.1}x scalar), {:.0} ns per lane-attempt, {:.0} steps/day, observations {:.1}% of the time",
            rate / 1e6,
            rate / scalar_rate,
            secs / attempts as f64 * 1e9,
            steps as f64 / runs.len() as f64 / days,
            100.0 * observations as f64 * obs_ns * 1e-9 / secs
        );
    }
}

fn bench_full(params: &Params, rtol: f64, widths: &[LaneWidth]) {
    let config = RunConfig {
        integrator: Dop853Options { rtol, ..RunConfig::default().integrator },
        ..RunConfig::default()
    };
    let y0 = flat_spin(params.orbit(), 40.0, 100.0, 2.0);
    let (secs, run) = time(1, || simulate(params, &y0, &config));
    println!(
        "40-year SSO run, rtol {rtol:.0e}, scalar (despin simulate): {secs:.2} s, {} steps, {} rejected, final omega/omega_0 {:.3}",
        run.stats.steps,
        run.stats.rejected,
        run.per_orbit.orbits.last().unwrap().omega_ratio.mean
    );
    let widest = *widths.last().unwrap();
    if widest != LaneWidth::Scalar {
        let runs = inputs(params, widest.lanes(), 2.0, &config);
        let (secs, (_, results)) = time(1, || batch(widest, &runs));
        let steps: u64 = results.iter().map(|r| r.stats.steps).sum();
        println!(
            "40-year SSO runs, rtol {rtol:.0e}, {} directions in {widest} lanes: {:.2} core-seconds per run, {:.1} M steps per run",
            runs.len(),
            secs / runs.len() as f64,
            steps as f64 / runs.len() as f64 / 1e6
        );
    }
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
    let y0 = flat_spin(params.orbit(), 40.0, 100.0, 2.0);
    let rtol = 1e-9;
    let config = RunConfig {
        horizon_days: days,
        sample_interval_days: None,
        integrator: Dop853Options { rtol, atol: 1e-12, ..Dop853Options::default() },
        ..RunConfig::default()
    };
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
        "2 fast days, rtol {rtol:.0e}: despin DOP853 (scalar) {:.1} ms, {} steps, omega error {:.1e}; ode_solvers DOP853 {:.1} ms, {} steps, omega error {:.1e} (ratio {:.1})",
        ours_s * 1e3,
        ours.stats.steps,
        err(&ours.final_state),
        theirs_s * 1e3,
        stats.accepted_steps,
        err(theirs_y.as_slice()),
        theirs_s / ours_s
    );
}

/// IGRF-14 per degree: the cost of one evaluation of the field with its
/// rate along the orbit (scalar, as the right-hand side makes it), and the field's difference from degree 13 along a
/// 770 km polar orbit (one orbit, the Earth turning under it) at the 2013
/// epoch, RMS and largest, in nT and relative to the field.
fn bench_igrf() {
    use engine::field::igrf::{Igrf, REFERENCE_RADIUS_M};
    let epoch = engine::time::Epoch::parse("2013-06-01T00:00:00Z").unwrap();
    let r = REFERENCE_RADIUS_M + 770e3;
    let period = std::f64::consts::TAU * (r.powi(3) / engine::constants::MU_EARTH).sqrt();
    let points: Vec<[f64; 3]> = (0..720)
        .map(|k| {
            let t = period * k as f64 / 720.0;
            let u = std::f64::consts::TAU * k as f64 / 720.0;
            let lon = -engine::constants::EARTH_ROTATION_RAD_S * t;
            [r * u.cos() * lon.cos(), r * u.cos() * lon.sin(), r * u.sin()]
        })
        .collect();
    let full = Igrf::at(&epoch, 13).unwrap();
    let reference: Vec<[f64; 3]> = points.iter().map(|p| full.earth_fixed(*p)).collect();
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    println!(
        "IGRF-14 at 2013-06-01, 770 km polar orbit: degree, ns per field and its rate along the orbit (as the right-hand side asks), |B - B13| RMS and max (nT, % of |B|)"
    );
    for degree in [1, 2, 3, 4, 6, 8, 10, 13] {
        let igrf = Igrf::at(&epoch, degree).unwrap();
        // What the right-hand side calls: the field and its rate along the
        // orbit, in inertial axes.
        let sampled = engine::field::igrf::IgrfField::new(&epoch, degree).unwrap();
        let v = [0.0, 7.4e3, 0.0];
        let (secs, _) = time(5, || {
            let mut acc = 0.0;
            for (k, p) in points.iter().enumerate() {
                let (b, rate) = sampled.sample(k as f64, *p, v, true);
                acc += b[0] + rate[0];
            }
            acc
        });
        let (mut sq, mut max, mut rel) = (0.0, 0.0f64, 0.0f64);
        for (p, b13) in points.iter().zip(&reference) {
            let b = igrf.earth_fixed(*p);
            let d = norm([b[0] - b13[0], b[1] - b13[1], b[2] - b13[2]]);
            sq += d * d;
            max = max.max(d);
            rel = rel.max(d / norm(*b13));
        }
        println!(
            "  degree {degree:>2}: {:>7.0} ns, RMS {:>8.1} nT, max {:>8.1} nT ({:.2}%)",
            secs / points.len() as f64 * 1e9,
            (sq / points.len() as f64).sqrt(),
            max,
            100.0 * rel
        );
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    bench_igrf();
    if std::env::args().any(|a| a == "--igrf") {
        return;
    }
    let params = Params::typical();
    let widths = LaneWidth::supported();
    println!("lane widths on this CPU: {:?} (campaigns use {})", widths, LaneWidth::detect());
    bench_kernels(&params, &widths);
    if std::env::args().any(|a| a == "--kernels") {
        return;
    }
    bench_radiation(&params, if quick { 2.0 } else { 5.0 }, 2.0);
    // The slow phase: from twice the orbital rate.
    bench_radiation(&params, if quick { 1.0 } else { 2.0 }, 2.0 * params.orbit().mean_motion.to_degrees());
    if std::env::args().any(|a| a == "--radiation") {
        return;
    }
    bench_phase("fast", &params, 2.0, if quick { 0.5 } else { 3.0 }, &widths);
    let two_omega0 = 2.0 * params.orbit().mean_motion.to_degrees();
    bench_phase("slow", &params, two_omega0, if quick { 5.0 } else { 30.0 }, &widths);
    bench_against_ode_solvers(&params);
    if !quick {
        for rtol in [1e-8, 1e-7] {
            bench_full(&params, rtol, &widths);
        }
    }
}
