//! A fast, portable `sin_cos` for the orbit's angles.
//!
//! The two sine-cosine pairs of the orbit (node and argument of latitude)
//! were a quarter of the right-hand side's time through the system libm.
//! This version reduces the argument by pi/2 in two parts (Cody-Waite; the
//! first product is exact for |x| < 2^20 pi/2 = 1.6e6 rad, which covers the
//! argument of latitude of a 45-year run) and evaluates the fdlibm minimax
//! kernels on [-pi/4, pi/4] with plain multiplications and additions: within
//! an ulp or two of libm, several times faster, and bit-identical on every
//! platform (no libm, no fused multiply-add), which the determinism contract
//! likes. Larger arguments fall back to the standard library.

#![allow(clippy::excessive_precision)] // fdlibm's digits, kept as published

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
fn kernel_sin(x: f64) -> f64 {
    let z = x * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x + z * x * (S1 + z * r)
}

#[inline(always)]
fn kernel_cos(x: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    one_minus + (((1.0 - one_minus) - hz) + z * r)
}

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // Also catches NaN, which fails every comparison.
    if x.abs() >= FAST_LIMIT || x.is_nan() {
        return x.sin_cos();
    }
    let n = (x * INV_PIO2 + ROUND) - ROUND;
    let r = (x - n * PIO2_HI) - n * PIO2_LO;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    match (n as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(x: f64) {
        let (s, c) = sin_cos(x);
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
        assert_eq!(sin_cos(2e6), 2e6f64.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan());
    }
}
