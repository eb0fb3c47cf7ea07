//! despin's own trigonometry: a fast, portable `sin_cos` for the orbit's
//! angles and `atan2` for the observed angles, both over lanes
//! ([`crate::lanes::Real`]), without a branch, so that a lane of a batch
//! computes the scalar path's bits.
//!
//! The two sine-cosine pairs of the orbit (node and argument of latitude)
//! were a quarter of the right-hand side's time through the system libm.
//! This version reduces the argument by pi/2 in two parts (Cody-Waite; the
//! first product is exact for |x| < 2^20 pi/2 = 1.6e6 rad, which covers the
//! argument of latitude of a 45-year run) and evaluates the fdlibm minimax
//! kernels on [-pi/4, pi/4] with plain multiplications and additions: within
//! an ulp or two of libm, several times faster, and bit-identical on every
//! platform (no libm, no fused multiply-add), which the determinism contract
//! likes. Larger arguments, lane by lane, are reduced in four parts (exact
//! products up to [`OWN_LIMIT`], 2e8 rad: every angle a run of centuries
//! reaches) with the same kernels; only beyond that, the standard library.
//!
//! [`atan2`] turns the point to the nearest multiple of pi/4 with one
//! division and evaluates fdlibm's arc-tangent polynomial: within 2 ulp of
//! libm (tested), and the same bits in every lane.

#![allow(clippy::excessive_precision)] // fdlibm's digits, kept as published

use crate::lanes::Real;

// fdlibm's __kernel_sin and __kernel_cos coefficients (Sun Microsystems, 1993).
const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// 2 / pi.
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// The first 33 bits of pi/2, so that `n * PIO2_HI` is exact for |n| < 2^20.
const FAST_LIMIT: f64 = 1.6e6;
/// See `FAST_LIMIT`.
const PIO2_HI: f64 = 1.570_796_326_734_125_614_17;
/// pi/2 - PIO2_HI.
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;
/// 1.5 * 2^52: adding and subtracting it rounds to the nearest integer.
const ROUND: f64 = 6_755_399_441_055_744.0;

#[inline(always)]
fn kernel_sin<R: Real>(x: R) -> R {
    let z = x * x;
    let r = R::splat(S2) + z * (R::splat(S3) + z * (R::splat(S4) + z * (R::splat(S5) + z * R::splat(S6))));
    x + z * x * (R::splat(S1) + z * r)
}

#[inline(always)]
fn kernel_cos<R: Real>(x: R) -> R {
    let z = x * x;
    let w = z * z;
    let r = z * (R::splat(C1) + z * (R::splat(C2) + z * R::splat(C3)))
        + w * w * (R::splat(C4) + z * (R::splat(C5) + z * R::splat(C6)));
    let hz = R::splat(0.5) * z;
    let one_minus = R::splat(1.0) - hz;
    one_minus + (((R::splat(1.0) - one_minus) - hz) + z * r)
}

/// `(sin x, cos x)`, lane by lane: the same bits for a lane as for the
/// scalar `f64` (the quadrant is read from the exact integer that the
/// rounding constant leaves in the low mantissa bits; no branch but the
/// rare large-argument fallback).
#[inline(always)]
pub fn sin_cos<R: Real>(x: R) -> (R, R) {
    let shifted = x * R::splat(INV_PIO2) + R::splat(ROUND);
    let n = shifted - R::splat(ROUND);
    let r = (x - n * R::splat(PIO2_HI)) - n * R::splat(PIO2_LO);
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    // shifted = 1.5 2^52 + n exactly, so its low two bits are n mod 4.
    let (mut sin, mut cos) = R::quadrant(shifted, s, c);
    // Also catches NaN, which fails every comparison.
    if x.any_abs_not_below(FAST_LIMIT) {
        for i in 0..R::LANES {
            let xi = x.lane(i);
            if xi.is_nan() || xi.abs() >= FAST_LIMIT {
                let (a, b) = large_sin_cos(xi);
                sin.set_lane(i, a);
                cos.set_lane(i, b);
            }
        }
    }
    (sin, cos)
}

// fdlibm's atan polynomial (s_atan.c), for |t| < 7/16.
const AT: [f64; 11] = [
    3.333_333_333_333_293_180_27e-1,
    -1.999_999_999_987_648_324_76e-1,
    1.428_571_427_250_346_637_11e-1,
    -1.111_111_040_546_235_578_80e-1,
    9.090_887_133_436_506_561_96e-2,
    -7.691_876_205_044_829_994_95e-2,
    6.661_073_137_387_531_206_69e-2,
    -5.833_570_133_790_573_486_45e-2,
    4.976_877_994_615_932_360_17e-2,
    -3.653_157_274_421_691_552_70e-2,
    1.628_582_011_536_578_236_23e-2,
];
/// tan(pi/8) = sqrt 2 - 1: the octant reduction leaves |t| below it.
const TAN_PI_8: f64 = 0.414_213_562_373_095_048_80;
/// k pi/4 for k = 1..4, in high and low parts (fdlibm's).
#[allow(clippy::approx_constant)] // the high parts of a two-part constant
const QUARTER_PI: [(f64, f64); 4] = [
    (7.853_981_633_974_482_789_99e-1, 3.061_616_997_868_383_017_93e-17),
    (1.570_796_326_794_896_558_00e0, 6.123_233_995_736_766_035_87e-17),
    (2.356_194_490_192_344_836_998e0, 9.184_850_993_605_148_898_7e-17),
    (3.141_592_653_589_793_116_00e0, 1.224_646_799_147_353_177_2e-16),
];

/// `atan2(y, x)` lane by lane, within 2 ulp of the true angle, in
/// (-pi, pi]; `atan2(0, 0) = 0`.
///
/// The point (x, |y|) is turned to the nearest multiple c of pi/4 (0, pi/4,
/// pi/2, 3pi/4, pi), which leaves `t = tan(angle - c)` in [-tan(pi/8),
/// tan(pi/8)] after one division; then `angle = c + atan(t)` by fdlibm's
/// polynomial, with c in two parts. No branch: every lane computes the same
/// operations, and the scalar path is the same code on one lane.
#[inline(always)]
pub fn atan2<R: Real>(y: R, x: R) -> R {
    let zero = R::splat(0.0);
    let (u, a) = (y.abs(), x.abs());
    let tau = R::splat(TAN_PI_8);
    let near_axis = u.le_bits(tau * a);
    let near_normal = a.le_bits(tau * u) & !near_axis;
    let negative_x = x.lt_bits(zero);
    let both_zero = (u + a).le_bits(zero);
    // Middle octants: t = +-(u - a)/(u + a); the axis: +-u/a; the normal: -x/u.
    let num = R::blend(near_normal, R::blend(near_axis, u - a, u), -x);
    let den = R::blend(both_zero, R::blend(near_normal, R::blend(near_axis, u + a, a), u), R::splat(1.0));
    let t0 = num / den;
    let t = R::blend(negative_x & !near_normal, t0, -t0);
    let octants = Octants { near_axis, near_normal, negative_x };
    let (c_hi, c_lo): (R, R) = (octants.pick(0, 1, 0), octants.pick(0, 1, 1));
    let z = t * t;
    let w = z * z;
    let s1 = z
        * (R::splat(AT[0])
            + w * (R::splat(AT[2])
                + w * (R::splat(AT[4])
                    + w * (R::splat(AT[6]) + w * (R::splat(AT[8]) + w * R::splat(AT[10]))))));
    let s2 = w
        * (R::splat(AT[1])
            + w * (R::splat(AT[3]) + w * (R::splat(AT[5]) + w * (R::splat(AT[7]) + w * R::splat(AT[9])))));
    let angle = c_hi - ((t * (s1 + s2) - c_lo) - t);
    R::blend(y.lt_bits(zero), angle, -angle)
}

/// Which multiple of pi/4 each lane of [`atan2`] turns by.
struct Octants {
    near_axis: u32,
    near_normal: u32,
    negative_x: u32,
}

impl Octants {
    /// Part `part` (0 the high, 1 the low) of each lane's multiple of pi/4:
    /// `k_axis` quarters near the axis, `k_middle` in the middle octants,
    /// two near the normal, mirrored for negative x. (A method, not a
    /// closure: a closure is compiled without the SIMD target features, so
    /// every lane operation in it would be a call.)
    #[inline(always)]
    fn pick<R: Real>(&self, k_axis: usize, k_middle: usize, part: usize) -> R {
        let value = |k: usize| match k {
            0 => 0.0,
            _ if part == 0 => QUARTER_PI[k - 1].0,
            _ => QUARTER_PI[k - 1].1,
        };
        let (axis, middle, normal) = (R::splat(value(k_axis)), R::splat(value(k_middle)), R::splat(value(2)));
        let (axis_, middle_) = (R::splat(value(4 - k_axis)), R::splat(value(4 - k_middle)));
        let positive = R::blend(self.near_normal, R::blend(self.near_axis, middle, axis), normal);
        let negative = R::blend(self.near_normal, R::blend(self.near_axis, middle_, axis_), normal);
        R::blend(self.negative_x, positive, negative)
    }
}

/// The largest argument despin's own `sin_cos` reduces (about 2.1e8 rad:
/// the argument of latitude of 5,000 years at 200 km); beyond it the
/// standard library's.
pub const OWN_LIMIT: f64 = 2.0e8;

/// pi/2 in four parts (Cody-Waite): three of at most 26 significant bits,
/// so that `n * part` is exact for |n| < 2^27, and the rest. Together they
/// hold pi/2 to 131 bits.
const PIO2_PARTS: [f64; 4] = [
    f64::from_bits(0x3ff9_21fb_5000_0000), // 1.5707963109016418
    f64::from_bits(0x3e51_10b4_6000_0000), // 1.5893254712295857e-8
    f64::from_bits(0x3c91_a626_3000_0000), // 6.123233932053594e-17
    f64::from_bits(0x3ae8_a2e0_3707_344a), // 6.36831716351095e-25
];

/// `(sin x, cos x)` past the fast range: reduced by pi/2 in four parts
/// (every product exact), then the same kernels; beyond [`OWN_LIMIT`], and
/// for NaN, the standard library's. Scalar (a lane at a time): despin's own
/// bits on every platform up to the limit.
#[cold]
#[inline(never)]
fn large_sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= OWN_LIMIT {
        return x.sin_cos();
    }
    let shifted = x * INV_PIO2 + ROUND;
    let n = shifted - ROUND;
    let r = PIO2_PARTS.iter().fold(x, |r, part| r - n * part);
    <f64 as Real>::quadrant(shifted, kernel_sin(r), kernel_cos(r))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(x: f64) {
        let (s, c) = sin_cos::<f64>(x);
        let (s0, c0) = x.sin_cos();
        // Absolute error: the argument itself carries ulp(x) of uncertainty.
        let tol = 4.5e-16;
        assert!(
            (s - s0).abs() <= tol && (c - c0).abs() <= tol,
            "x = {x:e}: ({s:e}, {c:e}) vs ({s0:e}, {c0:e})"
        );
    }

    #[test]
    fn agrees_with_the_standard_library() {
        // A deterministic spread of arguments: small, orbital, 40-year scale.
        let mut x = 0.123_456_789f64;
        for i in 0..200_000 {
            x = (x * 1.618_033_988_749_895 + 0.577_215_664_901_532_9).fract();
            let scale = [1e-8, 1.0, 10.0, 1e3, 1e5, 1.3e6, 1.6e6][i % 7];
            check((x - 0.5) * 2.0 * scale);
        }
        for k in -8..=8 {
            check(k as f64 * std::f64::consts::FRAC_PI_4);
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
        assert_eq!(sin_cos(3e8), 3e8f64.sin_cos(), "past the limit, the standard library's");
    }

    #[test]
    fn the_longest_horizon_at_the_surface_stays_in_despins_own_code() {
        // The fastest circular orbit (at the Earth's surface, on the
        // equator, where the draconic rate is largest, below 1.01 n).
        let orbit = crate::Orbit::new(&crate::OrbitElements { altitude_km: 1e-6, ..Default::default() });
        let seconds = crate::constants::MAX_HORIZON_YEARS * 365.25 * 86_400.0;
        let largest = 1.01 * orbit.mean_motion * seconds + std::f64::consts::TAU;
        assert!(largest < OWN_LIMIT / 4.0, "{largest:e}");
        // The Earth's rotation angle, in IGRF's frame: slower still.
        assert!(crate::constants::EARTH_ROTATION_RAD_S * seconds < largest);
    }

    #[test]
    fn every_angle_of_a_century_at_200_km_stays_in_despins_own_code() {
        // The argument of latitude after 100 years at 200 km, any
        // inclination (the draconic rate, largest on the equator, stays
        // below 1.01 n), plus a full turn of u0.
        let orbit = crate::Orbit::new(&crate::OrbitElements { altitude_km: 200.0, ..Default::default() });
        let largest = 1.01 * orbit.mean_motion * 100.0 * 365.25 * 86_400.0 + std::f64::consts::TAU;
        assert!(largest > 3.6e6 && largest < OWN_LIMIT, "{largest:e}");
        // Against the standard library over the range the fast path does not
        // cover, up to that angle and a little past it; and near multiples
        // of pi/2, where the reduction cancels most.
        let mut x = 0.314_159_265_358_979f64;
        for _ in 0..100_000 {
            x = (x * 1.618_033_988_749_895 + 0.577_215_664_901_532_9).fract();
            check(FAST_LIMIT + x * (1.5 * largest - FAST_LIMIT));
        }
        for k in [1_018_592i64, 1_500_000, 2_345_678, 4_000_001] {
            let near = k as f64 * std::f64::consts::FRAC_PI_2;
            for step in -3i64..=3 {
                check(f64::from_bits((near.to_bits() as i64 + step) as u64));
            }
        }
        check(largest);
        check(-largest);
    }

    #[test]
    fn atan2_agrees_with_the_standard_library_within_two_ulp_everywhere() {
        let mut x = 0.271_828_182_845_904_5f64;
        let mut worst = 0.0f64;
        for i in 0..400_000 {
            x = (x * 1.618_033_988_749_895 + 0.577_215_664_901_532_9).fract();
            let angle = (x - 0.5) * std::f64::consts::TAU;
            let r = [1e-300, 1e-9, 1.0, 3.7e4, 1e300][i % 5];
            let (s, c) = angle.sin_cos();
            let (yy, xx) = (r * s, r * c);
            let ours = atan2(yy, xx);
            let theirs = yy.atan2(xx);
            let ulp = f64::EPSILON * theirs.abs().max(f64::MIN_POSITIVE);
            worst = worst.max((ours - theirs).abs() / ulp);
            assert!((ours - theirs).abs() <= 2.0 * ulp, "atan2({yy:e}, {xx:e}) = {ours} vs {theirs}");
        }
        assert!(worst > 0.0, "the comparison ran");
        // The octant edges, the axes and signed zeros.
        for (yy, xx) in
            [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-0.0, 1.0)]
        {
            assert!((atan2(yy, xx) - f64::atan2(yy, xx)).abs() <= 4.5e-16, "atan2({yy}, {xx})");
        }
        let edge = TAN_PI_8;
        for (yy, xx) in [(edge, 1.0), (1.0, edge), (edge, -1.0), (1.0, -edge), (-1.0, -edge)] {
            assert!((atan2(yy, xx) - f64::atan2(yy, xx)).abs() <= 4.5e-16, "atan2({yy}, {xx})");
        }
        assert_eq!(atan2(0.0, 0.0), 0.0);
        assert_eq!(atan2(0.0, -0.0), 0.0);
        assert!(atan2(f64::NAN, 1.0).is_nan() && atan2(1.0, f64::NAN).is_nan());
    }

    #[test]
    fn atan2_lanes_give_the_scalar_bits() {
        use crate::lanes::Lanes;
        let ys = [0.3, -2.0, 0.0, 1e-9, 5.0, -1e4, 0.41, 3.0];
        let xs = [1.0, -0.5, -3.0, 0.0, 5.0, 2.0, -1.0, 1e-12];
        let out = atan2(Lanes(ys), Lanes(xs));
        for i in 0..8 {
            assert_eq!(out.0[i].to_bits(), atan2(ys[i], xs[i]).to_bits(), "lane {i}");
        }
    }

    #[test]
    fn lanes_give_the_scalar_bits_in_every_quadrant_and_beyond_the_fast_range() {
        use crate::lanes::Lanes;
        let xs = [-1e-9, 0.7, 2.0, -3.5, 5.0, 1.3e6, -1.59e6, 2.5e6];
        let (s, c) = sin_cos(Lanes(xs));
        for (i, &x) in xs.iter().enumerate() {
            let (s0, c0) = sin_cos(x);
            assert_eq!((s.0[i].to_bits(), c.0[i].to_bits()), (s0.to_bits(), c0.to_bits()), "x = {x}");
        }
    }
}
