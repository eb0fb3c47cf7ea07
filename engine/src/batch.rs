//! Batches: many runs integrated side by side in SIMD lanes, with the lane
//! width chosen at run time from the CPU, so that one portable binary uses
//! AVX-512 where the machine has it, AVX2 where it has that, and the scalar
//! path elsewhere.
//!
//! The hot loop ([`crate::run`]'s lane loop over the model of
//! [`crate::kernel`]) is generic over [`crate::lanes::Real`]; here it is
//! compiled once per instruction set, each copy inside a function with that
//! set's target features, where the element-wise loops of
//! [`crate::lanes::Lanes`] become vector instructions. Since every
//! operation is correctly rounded lane by lane and none is fused, every
//! width gives every run the same bits as the scalar path: the width is a
//! matter of speed only.

use std::fmt;
use std::str::FromStr;

use crate::dynamics::STATE_DIM;
use crate::integrator::{OdeSystem, attempt};
use crate::kernel::ModelLanes;
use crate::lanes::Real;
use crate::observables::observe_lanes;
use crate::run::{
    Abandon, NextRun, NextWork, Park, RunDone, RunInput, ShouldPark, Work, run_lanes, set_state_lane,
};

/// How many runs a batch integrates side by side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LaneWidth {
    /// One run at a time, plain `f64` (any CPU).
    Scalar,
    /// 4 lanes of AVX2 (x86-64 with AVX2).
    Avx2x4,
    /// 8 lanes of AVX-512 (x86-64 with AVX-512F, DQ and VL).
    Avx512x8,
}

impl LaneWidth {
    /// The widest batch this CPU runs well: AVX-512 with 8 lanes, else AVX2
    /// with 4, else scalar.
    pub fn detect() -> Self {
        *Self::supported().last().expect("scalar is always supported")
    }

    /// Every width this CPU can run, narrowest first: those whose every
    /// compiled feature ([`LaneWidth::features`]) the CPU has.
    pub fn supported() -> Vec<Self> {
        [LaneWidth::Scalar, LaneWidth::Avx2x4, LaneWidth::Avx512x8]
            .into_iter()
            .filter(|w| w.features().iter().all(|f| cpu_has(f)))
            .collect()
    }

    /// The CPU features its functions are compiled with (their
    /// `#[target_feature]`), all of which it needs at run time.
    pub fn features(self) -> &'static [&'static str] {
        match self {
            LaneWidth::Scalar => &[],
            LaneWidth::Avx2x4 => &["avx2"],
            LaneWidth::Avx512x8 => &["avx512f", "avx512dq", "avx512vl"],
        }
    }

    /// Runs per batch.
    pub fn lanes(self) -> usize {
        match self {
            LaneWidth::Scalar => 1,
            LaneWidth::Avx2x4 => 4,
            LaneWidth::Avx512x8 => 8,
        }
    }

    /// Whether this CPU can run it.
    pub fn is_supported(self) -> bool {
        Self::supported().contains(&self)
    }
}

/// Whether this CPU has `feature` (one of [`LaneWidth::features`]).
fn cpu_has(feature: &str) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        match feature {
            "avx2" => std::arch::is_x86_feature_detected!("avx2"),
            "avx512f" => std::arch::is_x86_feature_detected!("avx512f"),
            "avx512dq" => std::arch::is_x86_feature_detected!("avx512dq"),
            "avx512vl" => std::arch::is_x86_feature_detected!("avx512vl"),
            _ => false,
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = feature;
        false
    }
}

impl fmt::Display for LaneWidth {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LaneWidth::Scalar => "scalar",
            LaneWidth::Avx2x4 => "avx2x4",
            LaneWidth::Avx512x8 => "avx512x8",
        })
    }
}

impl FromStr for LaneWidth {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let width = match s {
            "auto" => LaneWidth::detect(),
            "1" | "scalar" => LaneWidth::Scalar,
            "4" | "avx2x4" => LaneWidth::Avx2x4,
            "8" | "avx512x8" => LaneWidth::Avx512x8,
            _ => return Err(format!("unknown lane width {s:?} (auto, 1, 4 or 8)")),
        };
        if !width.is_supported() {
            return Err(format!("this CPU cannot run {width} lanes (it runs {})", LaneWidth::detect()));
        }
        Ok(width)
    }
}

/// Integrates every run that `next` hands out, `width.lanes()` at a time,
/// and gives each result to `done` as soon as it ends (in the order runs
/// end, not the order they came in). Each run's result is bit for bit the
/// one [`crate::simulate()`] gives it. All runs must share one model kind (the
/// same switches and dipole kind); a width the CPU cannot run panics.
pub fn run_batch(width: LaneWidth, next: &mut NextRun<'_>, done: &mut RunDone<'_>) {
    let mut work = || next().map(|(token, input)| Work::Start(token, input));
    run_batch_parking(
        width,
        &mut work,
        done,
        &mut |_| false,
        &mut |_| unreachable!("nothing parks"),
        &|| false,
    );
}

/// [`run_batch`] over work that may include parked runs, and that parks
/// its own: the batch asks `should_park` (with its number of live runs)
/// after every step, and on `true` hands every live run to `park` and
/// returns. A parked run goes on, in any batch of any
/// width, exactly as it would have in its first lane. This is how a
/// campaign keeps both cores busy to its last run (an idle thread takes
/// half of another's runs) and moves its last few runs to narrower lanes.
/// `abandon` cancels: asked before every step of a new run's spin-averaged
/// part (see [`Abandon`]), it must say true only once `should_park` will.
pub fn run_batch_parking(
    width: LaneWidth,
    next: &mut NextWork<'_>,
    done: &mut RunDone<'_>,
    should_park: &mut ShouldPark<'_>,
    park: &mut Park<'_>,
    abandon: &Abandon<'_>,
) {
    assert!(width.is_supported(), "this CPU cannot run {width} lanes");
    match width {
        LaneWidth::Scalar => run_lanes::<f64>(next, done, None, should_park, park, abandon),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the CPU has the features (checked above).
        LaneWidth::Avx2x4 => unsafe { x86::run_avx2x4(next, done, should_park, park, abandon) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        LaneWidth::Avx512x8 => unsafe { x86::run_avx512x8(next, done, should_park, park, abandon) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!("only the scalar width is supported here"),
    }
}

/// A piece of the hot loop, for benchmarks ([`time_kernel`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// One right-hand side of the full model (as the runs' switches say).
    Rhs,
    /// The orbit point alone (the node and argument-of-latitude angles,
    /// the vertical and the velocity).
    OrbitPoint,
    /// One observation (the per-orbit statistics' angles, without sigma).
    Observation,
    /// One DOP853 attempt's arithmetic: 12 right-hand sides, the stage
    /// sums, the solution, the error norm and the projection (no control).
    Attempt,
    /// The field and its rate as the torques ask for them (the runs' own
    /// field: the dipole, IGRF-14 exact, or IGRF-14 by the ephemeris).
    Field,
    /// The same at times 18 s apart, about 40 to an eighth of an orbit, as
    /// a slow-phase run asks for them: with IGRF-14 by the ephemeris, the
    /// segments' cost shares the stages' (at 0.37 s apart, as the other
    /// kernels move on, a segment serves 2,000 of them).
    FieldSparse,
    /// One exact IGRF-14 value without rate or gradient at the orbit point:
    /// what one node of an ephemeris segment costs (IGRF runs only).
    FieldNode,
}

/// Evaluates `kernel` `evaluations` times on `width` lanes, lane `i` with
/// the model and initial state of `inputs[i % inputs.len()]` (at times that
/// move on each evaluation), under the instruction set of `width`, and
/// returns a checksum (so that nothing is optimised away). For
/// benchmarks: time it and divide by `evaluations * width.lanes()`.
pub fn time_kernel(width: LaneWidth, inputs: &[RunInput], kernel: Kernel, evaluations: u64) -> f64 {
    assert!(width.is_supported(), "this CPU cannot run {width} lanes");
    assert!(!inputs.is_empty());
    let lanes: Vec<&RunInput> = (0..width.lanes()).map(|i| &inputs[i % inputs.len()]).collect();
    match width {
        LaneWidth::Scalar => kernel_loop::<f64>(&lanes, kernel, evaluations),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the CPU has the features (checked above).
        LaneWidth::Avx2x4 => unsafe { x86::kernel_avx2x4(&lanes, kernel, evaluations) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        LaneWidth::Avx512x8 => unsafe { x86::kernel_avx512x8(&lanes, kernel, evaluations) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!("only the scalar width is supported here"),
    }
}

#[inline(always)]
fn kernel_loop<R: Real>(inputs: &[&RunInput], kernel: Kernel, evaluations: u64) -> f64 {
    let models: Vec<ModelLanes<f64>> = inputs.iter().map(|i| ModelLanes::from_params(&i.params)).collect();
    let model = ModelLanes::<R>::gather(&models);
    let mut y = [R::splat(0.0); STATE_DIM];
    for (i, input) in inputs.iter().enumerate() {
        set_state_lane(&mut y, i, &input.initial_state);
    }
    let (mut t, dt) = (R::splat(0.0), R::splat(if kernel == Kernel::FieldSparse { 18.0 } else { 0.37 }));
    let mut sum = R::splat(0.0);
    let mut k = [[R::splat(0.0); STATE_DIM]; 12];
    k[0] = model.rhs(&model.base(t), t, R::splat(0.0), &y);
    let (rtol, atol) = (R::splat(1e-7), R::splat(1e-11));
    for _ in 0..evaluations {
        let out = match kernel {
            Kernel::Rhs => model.rhs(&model.base(t), t + dt, dt, &y)[0],
            Kernel::OrbitPoint => model.orbit.point(model.orbit.node_angle(t), t).velocity.x,
            Kernel::Observation => observe_lanes(&model, t, &y, false).rho_deg,
            Kernel::Attempt => attempt(&model, &mut k, t, &y, R::splat(10.0), rtol, atol).err,
            Kernel::Field | Kernel::FieldSparse => {
                let p = model.orbit.point(model.orbit.node_angle(t), t);
                let (b, rate) = model.field(t, &p, true);
                b.x + rate.y
            }
            Kernel::FieldNode => {
                let igrf = model.igrf.as_ref().expect("FieldNode times IGRF-14 runs");
                let p = model.orbit.point(model.orbit.node_angle(t), t);
                igrf.sample_lanes(t, p.radial.scale(model.orbit.radius), p.velocity, false).0.x
            }
        };
        sum = sum + out;
        t = t + dt;
        y[0] = y[0] + out * R::splat(1e-30);
    }
    (0..R::LANES).map(|i| sum.lane(i)).sum()
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::*;
    use crate::lanes::x86::{F64x4, F64x8};

    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn run_avx2x4(
        next: &mut NextWork<'_>,
        done: &mut RunDone<'_>,
        should_park: &mut ShouldPark<'_>,
        park: &mut Park<'_>,
        abandon: &Abandon<'_>,
    ) {
        run_lanes::<F64x4>(next, done, None, should_park, park, abandon)
    }

    #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
    pub(super) unsafe fn run_avx512x8(
        next: &mut NextWork<'_>,
        done: &mut RunDone<'_>,
        should_park: &mut ShouldPark<'_>,
        park: &mut Park<'_>,
        abandon: &Abandon<'_>,
    ) {
        run_lanes::<F64x8>(next, done, None, should_park, park, abandon)
    }

    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn kernel_avx2x4(inputs: &[&RunInput], kernel: Kernel, n: u64) -> f64 {
        kernel_loop::<F64x4>(inputs, kernel, n)
    }

    #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
    pub(super) unsafe fn kernel_avx512x8(inputs: &[&RunInput], kernel: Kernel, n: u64) -> f64 {
        kernel_loop::<F64x8>(inputs, kernel, n)
    }
}

#[cfg(test)]
mod tests {
    use super::LaneWidth;

    #[test]
    fn every_feature_a_lane_function_is_compiled_with_is_detected_at_run_time() {
        // AVX-512 code was compiled with avx512vl while only F and DQ were
        // detected: each #[target_feature] here must be a width's features.
        let source = include_str!("batch.rs");
        let widths = [LaneWidth::Avx2x4, LaneWidth::Avx512x8];
        let mut seen = 0;
        for line in source.lines().filter(|l| l.trim_start().starts_with("#[target_feature(enable = \"")) {
            let enabled = line.split('"').nth(1).unwrap();
            assert!(
                widths.iter().any(|w| w.features().join(",") == enabled),
                "{enabled}: not the features of any lane width"
            );
            seen += 1;
        }
        assert_eq!(seen, 4, "the four lane functions");
    }
}
