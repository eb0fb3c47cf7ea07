//! Lanes as x86-64 vector registers: [`F64x4`] (AVX2, one `ymm`) and
//! [`F64x8`] (AVX-512, one `zmm`), each operation one or two instructions.
//!
//! Every operation is the IEEE-754 operation the scalar path does, lane by
//! lane: `vaddpd`, `vsubpd`, `vmulpd`, `vdivpd` and `vsqrtpd` round exactly
//! as `addsd` and friends; negation and `abs` flip or clear the sign bit as
//! Rust's `-x` and `f64::abs` do; `max` is a compare and a select; the
//! selects test the same bits the scalar code tests. No fused multiply-add
//! is ever emitted (Rust never contracts `a * b + c`).
//!
//! # Safety
//! The operations call AVX2 or AVX-512 intrinsics. A value of these types
//! must only be made on a CPU that has the instruction set
//! ([`crate::batch::LaneWidth::is_supported`]); [`crate::batch`] makes them
//! only inside functions it calls after checking. Every method is
//! `#[inline(always)]`, so inside those functions (compiled with the target
//! features) each one becomes its instructions.

use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

use super::Real;
#[cfg(test)]
use super::quadrant_f64;

/// Four `f64` lanes in an AVX2 register.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct F64x4(__m256d);

/// Eight `f64` lanes in an AVX-512 register.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct F64x8(__m512d);

macro_rules! binary {
    ($ty:ident, $trait:ident, $method:ident, $intrinsic:ident) => {
        impl $trait for $ty {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                // SAFETY: see the module's safety note.
                $ty(unsafe { $intrinsic(self.0, rhs.0) })
            }
        }
    };
}

binary!(F64x4, Add, add, _mm256_add_pd);
binary!(F64x4, Sub, sub, _mm256_sub_pd);
binary!(F64x4, Mul, mul, _mm256_mul_pd);
binary!(F64x4, Div, div, _mm256_div_pd);
binary!(F64x8, Add, add, _mm512_add_pd);
binary!(F64x8, Sub, sub, _mm512_sub_pd);
binary!(F64x8, Mul, mul, _mm512_mul_pd);
binary!(F64x8, Div, div, _mm512_div_pd);

impl Neg for F64x4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: see the module's safety note.
        F64x4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

impl Neg for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: see the module's safety note.
        F64x8(unsafe {
            _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(self.0), _mm512_set1_epi64(i64::MIN)))
        })
    }
}

impl Real for F64x4 {
    const LANES: usize = 4;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: see the module's safety note.
        F64x4(unsafe { _mm256_set1_pd(x) })
    }
    #[inline(always)]
    fn lane(&self, i: usize) -> f64 {
        // SAFETY: same size, any bits are valid f64s.
        let a = unsafe { std::mem::transmute::<__m256d, [f64; 4]>(self.0) };
        a[i]
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, x: f64) {
        // One blend, not a round trip through memory.
        *self = Self::blend(1 << i, *self, Self::splat(x));
    }
    #[inline(always)]
    fn write_lane(&mut self, i: usize, x: f64) {
        assert!(i < 4);
        // SAFETY: the vector is 4 f64s in memory, and lane i is within it.
        unsafe { (self as *mut Self).cast::<f64>().add(i).write(x) }
    }
    #[inline(always)]
    fn load(src: &[f64]) -> Self {
        assert!(src.len() >= 4);
        // SAFETY: four values are there; see the module's safety note.
        F64x4(unsafe { _mm256_loadu_pd(src.as_ptr()) })
    }
    #[inline(always)]
    fn store(self, dst: &mut [f64]) {
        assert!(dst.len() >= 4);
        // SAFETY: as above.
        unsafe { _mm256_storeu_pd(dst.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn blend(mask: u32, a: Self, b: Self) -> Self {
        // SAFETY: see the module's safety note.
        unsafe {
            let bits = _mm256_set_epi64x(8, 4, 2, 1);
            let m = _mm256_and_si256(_mm256_set1_epi64x(mask as i64), bits);
            let m = _mm256_castsi256_pd(_mm256_cmpeq_epi64(m, bits));
            F64x4(_mm256_blendv_pd(a.0, b.0, m))
        }
    }
    #[inline(always)]
    fn le_bits(self, other: Self) -> u32 {
        // SAFETY: see the module's safety note.
        unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(self.0, other.0)) as u32 }
    }
    #[inline(always)]
    fn lt_bits(self, other: Self) -> u32 {
        // SAFETY: see the module's safety note.
        unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, other.0)) as u32 }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module's safety note.
        F64x4(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: see the module's safety note.
        F64x4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        // SAFETY: see the module's safety note.
        unsafe { F64x4(_mm256_blendv_pd(self.0, other.0, _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, other.0))) }
    }
    #[inline(always)]
    fn one_where_not_positive(self) -> Self {
        // SAFETY: see the module's safety note.
        unsafe {
            let le = _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, _mm256_setzero_pd());
            F64x4(_mm256_blendv_pd(self.0, _mm256_set1_pd(1.0), le))
        }
    }
    #[inline(always)]
    fn any_abs_not_below(self, bound: f64) -> bool {
        // SAFETY: see the module's safety note.
        unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(self.abs().0, _mm256_set1_pd(bound))) != 0xF }
    }
    #[inline(always)]
    fn quadrant(shifted: Self, s: Self, c: Self) -> (Self, Self) {
        // SAFETY: see the module's safety note.
        unsafe {
            let bits = _mm256_castpd_si256(shifted.0);
            let odd =
                _mm256_cmpeq_epi64(_mm256_and_si256(bits, _mm256_set1_epi64x(1)), _mm256_set1_epi64x(1));
            let odd = _mm256_castsi256_pd(odd);
            let sign =
                _mm256_castsi256_pd(_mm256_slli_epi64::<62>(_mm256_and_si256(bits, _mm256_set1_epi64x(2))));
            let vs = _mm256_blendv_pd(s.0, c.0, odd);
            let vc = _mm256_blendv_pd(c.0, (-s).0, odd);
            (F64x4(_mm256_xor_pd(vs, sign)), F64x4(_mm256_xor_pd(vc, sign)))
        }
    }
}

impl Real for F64x8 {
    const LANES: usize = 8;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: see the module's safety note.
        F64x8(unsafe { _mm512_set1_pd(x) })
    }
    #[inline(always)]
    fn lane(&self, i: usize) -> f64 {
        // SAFETY: same size, any bits are valid f64s.
        let a = unsafe { std::mem::transmute::<__m512d, [f64; 8]>(self.0) };
        a[i]
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, x: f64) {
        // One blend, not a round trip through memory.
        *self = Self::blend(1 << i, *self, Self::splat(x));
    }
    #[inline(always)]
    fn write_lane(&mut self, i: usize, x: f64) {
        assert!(i < 8);
        // SAFETY: the vector is 8 f64s in memory, and lane i is within it.
        unsafe { (self as *mut Self).cast::<f64>().add(i).write(x) }
    }
    #[inline(always)]
    fn load(src: &[f64]) -> Self {
        assert!(src.len() >= 8);
        // SAFETY: eight values are there; see the module's safety note.
        F64x8(unsafe { _mm512_loadu_pd(src.as_ptr()) })
    }
    #[inline(always)]
    fn store(self, dst: &mut [f64]) {
        assert!(dst.len() >= 8);
        // SAFETY: as above.
        unsafe { _mm512_storeu_pd(dst.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn blend(mask: u32, a: Self, b: Self) -> Self {
        // SAFETY: see the module's safety note.
        F64x8(unsafe { _mm512_mask_blend_pd(mask as u8, a.0, b.0) })
    }
    #[inline(always)]
    fn le_bits(self, other: Self) -> u32 {
        // SAFETY: see the module's safety note.
        unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, other.0) as u32 }
    }
    #[inline(always)]
    fn lt_bits(self, other: Self) -> u32 {
        // SAFETY: see the module's safety note.
        unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, other.0) as u32 }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module's safety note.
        F64x8(unsafe { _mm512_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: see the module's safety note.
        F64x8(unsafe { _mm512_abs_pd(self.0) })
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        // SAFETY: see the module's safety note.
        unsafe {
            F64x8(_mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, other.0), self.0, other.0))
        }
    }
    #[inline(always)]
    fn one_where_not_positive(self) -> Self {
        // SAFETY: see the module's safety note.
        unsafe {
            let le = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, _mm512_setzero_pd());
            F64x8(_mm512_mask_blend_pd(le, self.0, _mm512_set1_pd(1.0)))
        }
    }
    #[inline(always)]
    fn any_abs_not_below(self, bound: f64) -> bool {
        // SAFETY: see the module's safety note.
        unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.abs().0, _mm512_set1_pd(bound)) != 0xFF }
    }
    #[inline(always)]
    fn quadrant(shifted: Self, s: Self, c: Self) -> (Self, Self) {
        // SAFETY: see the module's safety note.
        unsafe {
            let bits = _mm512_castpd_si512(shifted.0);
            let odd = _mm512_test_epi64_mask(bits, _mm512_set1_epi64(1));
            let sign = _mm512_slli_epi64::<62>(_mm512_and_si512(bits, _mm512_set1_epi64(2)));
            let vs = _mm512_castpd_si512(_mm512_mask_blend_pd(odd, s.0, c.0));
            let vc = _mm512_castpd_si512(_mm512_mask_blend_pd(odd, c.0, (-s).0));
            (
                F64x8(_mm512_castsi512_pd(_mm512_xor_si512(vs, sign))),
                F64x8(_mm512_castsi512_pd(_mm512_xor_si512(vc, sign))),
            )
        }
    }
}

/// Checks a lane type against the scalar reference on awkward values
/// (signed zeros, NaN, infinities, subnormals, every quadrant).
#[cfg(test)]
fn check_against_scalar<R: Real>(make: impl Fn(&[f64]) -> R) {
    let xs = [
        1.0 / 3.0,
        -2.5e-7,
        7.1e12,
        0.0,
        -0.0,
        f64::NAN,
        f64::INFINITY,
        1e-310,
        -3.0,
        2.0f64.sqrt(),
        -1e300,
        5.5,
        6_755_399_441_055_747.0,
        6_755_399_441_055_742.0,
        6_755_399_441_055_745.0,
        -f64::INFINITY,
    ];
    let ys = [
        0.7,
        3.0e-9,
        -1.1e3,
        -0.0,
        0.0,
        2.0,
        f64::NAN,
        -1e-310,
        -3.0,
        1.0 / 7.0,
        4.0,
        f64::NAN,
        0.1,
        0.2,
        0.3,
        1.0,
    ];
    let w = R::LANES;
    for start in (0..xs.len()).step_by(w) {
        let (x, y) = (&xs[start..start + w], &ys[start..start + w]);
        let (a, b) = (make(x), make(y));
        let same = |out: R, f: &dyn Fn(f64, f64) -> f64, what: &str| {
            for i in 0..w {
                let expected = f(x[i], y[i]);
                let got = out.lane(i);
                assert!(
                    got.to_bits() == expected.to_bits() || (got.is_nan() && expected.is_nan()),
                    "{what} lane {i}: {got:e} vs {expected:e} for ({:e}, {:e})",
                    x[i],
                    y[i]
                );
            }
        };
        same(a + b, &|x, y| x + y, "add");
        same(a - b, &|x, y| x - y, "sub");
        same(a * b, &|x, y| x * y, "mul");
        same(a / b, &|x, y| x / y, "div");
        same(-a, &|x, _| -x, "neg");
        same(a.sqrt(), &|x, _| x.sqrt(), "sqrt");
        same(a.abs(), &|x, _| x.abs(), "abs");
        same(a.max(b), &|x, y| if x < y { y } else { x }, "max");
        same(a.one_where_not_positive(), &|x, _| x.one_where_not_positive(), "one_where_not_positive");
        let (s, c) = R::quadrant(a, b, a * b);
        same(s, &|x, y| quadrant_f64(x, y, x * y).0, "quadrant sin");
        same(c, &|x, y| quadrant_f64(x, y, x * y).1, "quadrant cos");
        let bits = |f: &dyn Fn(f64, f64) -> bool| (0..w).fold(0u32, |m, i| m | (f(x[i], y[i]) as u32) << i);
        assert_eq!(a.le_bits(b), bits(&|x, y| x <= y), "le");
        assert_eq!(a.lt_bits(b), bits(&|x, y| x < y), "lt");
        let any = (0..w).any(|i| x[i].any_abs_not_below(1e3));
        assert_eq!(a.any_abs_not_below(1e3), any);
        let mut m = a;
        m.set_lane(w - 1, 42.0);
        assert_eq!(m.lane(w - 1), 42.0);
        // A write in memory changes its lane and no other.
        for i in 0..w {
            let mut table = [a; 2];
            table[1].write_lane(i, -7.5);
            for (j, xj) in x.iter().enumerate() {
                let want = if j == i { -7.5 } else { *xj };
                assert_eq!(table[1].lane(j).to_bits(), want.to_bits(), "write_lane {i}, lane {j}");
                assert_eq!(
                    table[0].lane(j).to_bits(),
                    xj.to_bits(),
                    "write_lane {i} spilt into its neighbour"
                );
            }
        }
        let mut out = [0.0; 16];
        R::load(y).store(&mut out);
        assert!((0..w).all(|i| out[i].to_bits() == y[i].to_bits()));
        for mask in [0u32, 1, 0b1010_0110, (1 << w) - 1] {
            let blended = R::blend(mask, a, b);
            for i in 0..w {
                let want = if mask >> i & 1 != 0 { y[i] } else { x[i] };
                assert_eq!(blended.lane(i).to_bits(), want.to_bits(), "blend {mask:b} lane {i}");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Says on the test's stderr, past the harness's capture, that a test
    /// did not run, so that a log shows it.
    fn skipped(test: &str, why: &str) {
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "skipped: {test}: {why}");
    }

    #[test]
    fn avx2_lanes_compute_the_scalar_bits() {
        if !crate::LaneWidth::Avx2x4.is_supported() {
            skipped("avx2_lanes_compute_the_scalar_bits", "no AVX2 on this CPU");
            return;
        }
        // SAFETY: the CPU has AVX2.
        check_against_scalar(|v| F64x4(unsafe { _mm256_loadu_pd(v.as_ptr()) }));
    }

    #[test]
    fn avx512_lanes_compute_the_scalar_bits() {
        if !crate::LaneWidth::Avx512x8.is_supported() {
            skipped("avx512_lanes_compute_the_scalar_bits", "no AVX-512 (F, DQ and VL) on this CPU");
            return;
        }
        // SAFETY: the CPU has AVX-512F, DQ and VL.
        check_against_scalar(|v| F64x8(unsafe { _mm512_loadu_pd(v.as_ptr()) }));
    }
}
