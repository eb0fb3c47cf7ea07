//! Lanes of `f64`: the number type of the right-hand side and the stepper.
//!
//! The model and DOP853 are written once, generic over [`Real`], and run
//! either on one `f64` (the scalar path, one run) or on [`Lanes<W>`] (W
//! independent runs side by side, one per SIMD lane). Every operation of
//! [`Real`] is an IEEE-754 operation that is correctly rounded lane by lane
//! (add, subtract, multiply, divide, square root, negation, and exact bit
//! manipulations), with no fused multiply-add anywhere, so lane `i` of a
//! batch computes exactly the bits that the scalar path computes for the
//! same run: the batch is the scalar path, W times over.
//!
//! Three kinds of lanes: [`Lanes<W>`], a plain array whose operations are
//! element-wise loops (portable, the reference in tests), and on x86-64
//! `x86::F64x4` (AVX2) and `x86::F64x8` (AVX-512; crate-private, made only where the CPU has them), whose operations are
//! single vector instructions. [`crate::batch`] compiles the hot loop once
//! per instruction set and picks one at run time.

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

#[cfg(target_arch = "x86_64")]
pub(crate) mod x86;

/// A number type of the hot loop: `f64` itself, or lanes of them.
pub trait Real:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// How many independent values it holds.
    const LANES: usize;
    /// Every lane's bit: a mask of [`Real::le_bits`] or [`Real::lt_bits`]
    /// equals it where the comparison holds in every lane.
    const ALL: u32 = if Self::LANES >= 32 { u32::MAX } else { (1 << Self::LANES) - 1 };
    /// Every lane set to `x`.
    fn splat(x: f64) -> Self;
    /// Lane `i`.
    fn lane(&self, i: usize) -> f64;
    /// Sets lane `i` to `x` (slow on vector types: for rare updates).
    fn set_lane(&mut self, i: usize, x: f64);
    /// Sets lane `i` of a value that lives in memory (a table's entry) to
    /// `x`: one store on vector types, where [`Real::set_lane`] blends in
    /// registers.
    #[inline(always)]
    fn write_lane(&mut self, i: usize, x: f64) {
        self.set_lane(i, x);
    }
    /// The first `LANES` values of `src`, lane `i` from `src[i]`.
    fn load(src: &[f64]) -> Self;
    /// Lane `i` set to `f(i)`, for every lane (slow: for building a batch).
    #[inline(always)]
    fn gather(f: impl Fn(usize) -> f64) -> Self {
        let mut r = Self::splat(0.0);
        for i in 0..Self::LANES {
            r.set_lane(i, f(i));
        }
        r
    }
    /// Writes lane `i` to `dst[i]`.
    fn store(self, dst: &mut [f64]);
    /// Lane `i` from `b` where bit `i` of `mask` is set, else from `a`.
    fn blend(mask: u32, a: Self, b: Self) -> Self;
    /// Bit `i` set where `self <= other` in lane `i` (false with NaN).
    fn le_bits(self, other: Self) -> u32;
    /// Bit `i` set where `self < other` in lane `i` (false with NaN).
    fn lt_bits(self, other: Self) -> u32;
    /// Correctly rounded square root, lane by lane.
    fn sqrt(self) -> Self;
    /// `|x|`, lane by lane.
    fn abs(self) -> Self;
    /// `if self < other { other } else { self }`, lane by lane (so NaN in
    /// `self` stays, and of +0 and -0 the first is kept).
    fn max(self, other: Self) -> Self;
    /// 1 where `self <= 0`, `self` elsewhere (NaN stays NaN).
    fn one_where_not_positive(self) -> Self;
    /// Whether some lane has `|x| >= bound` or is NaN.
    fn any_abs_not_below(self, bound: f64) -> bool;
    /// The sine and cosine of `x` from `s = sin r`, `c = cos r` of the
    /// reduced argument `r = x - n pi/2`, where `shifted` holds `n` exactly
    /// in its low mantissa bits (`n mod 4` is the quadrant): lane by lane,
    /// `v = (n odd ? c : s)` then negated if `n mod 4 >= 2` for the sine,
    /// `v = (n odd ? -s : c)` likewise for the cosine.
    fn quadrant(shifted: Self, s: Self, c: Self) -> (Self, Self);
}

/// [`Real::quadrant`] on one value: the reference every lane type matches.
#[inline(always)]
fn quadrant_f64(shifted: f64, s: f64, c: f64) -> (f64, f64) {
    let b = shifted.to_bits();
    let (vs, vc) = if b & 1 != 0 { (c, -s) } else { (s, c) };
    if b & 2 != 0 { (-vs, -vc) } else { (vs, vc) }
}

impl Real for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn lane(&self, _i: usize) -> f64 {
        *self
    }
    #[inline(always)]
    fn set_lane(&mut self, _i: usize, x: f64) {
        *self = x;
    }
    #[inline(always)]
    fn load(src: &[f64]) -> Self {
        src[0]
    }
    #[inline(always)]
    fn store(self, dst: &mut [f64]) {
        dst[0] = self;
    }
    #[inline(always)]
    fn blend(mask: u32, a: Self, b: Self) -> Self {
        if mask & 1 != 0 { b } else { a }
    }
    #[inline(always)]
    fn le_bits(self, other: Self) -> u32 {
        (self <= other) as u32
    }
    #[inline(always)]
    fn lt_bits(self, other: Self) -> u32 {
        (self < other) as u32
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        if self < other { other } else { self }
    }
    #[inline(always)]
    fn one_where_not_positive(self) -> Self {
        if self <= 0.0 { 1.0 } else { self }
    }
    #[inline(always)]
    fn any_abs_not_below(self, bound: f64) -> bool {
        self.is_nan() || self.abs() >= bound
    }
    #[inline(always)]
    fn quadrant(shifted: Self, s: Self, c: Self) -> (Self, Self) {
        quadrant_f64(shifted, s, c)
    }
}

/// `W` values of `f64`, one per lane: the portable reference that the
/// tests hold the intrinsic types and the kernel to (no batch uses it).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
#[cfg_attr(not(test), allow(dead_code))]
pub struct Lanes<const W: usize>(pub [f64; W]);

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const W: usize> $trait for Lanes<W> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                let mut out = [0.0; W];
                for i in 0..W {
                    out[i] = self.0[i] $op rhs.0[i];
                }
                Lanes(out)
            }
        }
    };
}

lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const W: usize> Neg for Lanes<W> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
}

impl<const W: usize> Real for Lanes<W> {
    const LANES: usize = W;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes([x; W])
    }
    #[inline(always)]
    fn lane(&self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, x: f64) {
        self.0[i] = x;
    }
    #[inline(always)]
    fn load(src: &[f64]) -> Self {
        Lanes(std::array::from_fn(|i| src[i]))
    }
    #[inline(always)]
    fn store(self, dst: &mut [f64]) {
        dst[..W].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn blend(mask: u32, a: Self, b: Self) -> Self {
        Lanes(std::array::from_fn(|i| if mask >> i & 1 != 0 { b.0[i] } else { a.0[i] }))
    }
    #[inline(always)]
    fn le_bits(self, other: Self) -> u32 {
        (0..W).fold(0, |m, i| m | ((self.0[i] <= other.0[i]) as u32) << i)
    }
    #[inline(always)]
    fn lt_bits(self, other: Self) -> u32 {
        (0..W).fold(0, |m, i| m | ((self.0[i] < other.0[i]) as u32) << i)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        Lanes(std::array::from_fn(|i| Real::max(self.0[i], other.0[i])))
    }
    #[inline(always)]
    fn one_where_not_positive(self) -> Self {
        self.map(Real::one_where_not_positive)
    }
    #[inline(always)]
    fn any_abs_not_below(self, bound: f64) -> bool {
        self.0.iter().any(|x| x.any_abs_not_below(bound))
    }
    #[inline(always)]
    fn quadrant(shifted: Self, s: Self, c: Self) -> (Self, Self) {
        let mut out = (Lanes([0.0; W]), Lanes([0.0; W]));
        for i in 0..W {
            (out.0.0[i], out.1.0[i]) = quadrant_f64(shifted.0[i], s.0[i], c.0[i]);
        }
        out
    }
}

#[cfg_attr(not(test), allow(dead_code))]
impl<const W: usize> Lanes<W> {
    /// `f` applied lane by lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Lanes(std::array::from_fn(|i| f(self.0[i])))
    }
}

/// A 3-vector of [`Real`]s: the only vector type of the hot loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<R> {
    /// x component.
    pub x: R,
    /// y component.
    pub y: R,
    /// z component.
    pub z: R,
}

impl From<nalgebra::Vector3<f64>> for V3<f64> {
    /// A plain vector as a one-lane one.
    #[inline(always)]
    fn from(v: nalgebra::Vector3<f64>) -> Self {
        Self::new(v.x, v.y, v.z)
    }
}

impl From<V3<f64>> for nalgebra::Vector3<f64> {
    /// A one-lane vector as a plain one.
    #[inline(always)]
    fn from(v: V3<f64>) -> Self {
        Self::new(v.x, v.y, v.z)
    }
}

impl<R: Real> V3<R> {
    /// The vector (x, y, z).
    #[inline(always)]
    pub fn new(x: R, y: R, z: R) -> Self {
        Self { x, y, z }
    }
    /// Lane `i` of every component from `f(i)` (for building a batch).
    #[inline(always)]
    pub fn gather(f: impl Fn(usize) -> V3<f64>) -> Self {
        Self::new(R::gather(|i| f(i).x), R::gather(|i| f(i).y), R::gather(|i| f(i).z))
    }
    /// Every lane of every component set from the scalar vector `v`.
    #[inline(always)]
    pub fn splat(v: [f64; 3]) -> Self {
        Self::new(R::splat(v[0]), R::splat(v[1]), R::splat(v[2]))
    }
    /// Lane `i` as a plain array.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> [f64; 3] {
        [self.x.lane(i), self.y.lane(i), self.z.lane(i)]
    }
    /// Sets lane `i`.
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, v: [f64; 3]) {
        self.x.set_lane(i, v[0]);
        self.y.set_lane(i, v[1]);
        self.z.set_lane(i, v[2]);
    }
    /// `s * self`.
    #[inline(always)]
    pub fn scale(self, s: R) -> Self {
        Self::new(s * self.x, s * self.y, s * self.z)
    }
    /// `self + other`, component by component.
    #[inline(always)]
    pub fn plus(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
    /// `self - other`, component by component.
    #[inline(always)]
    pub fn minus(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
    /// Component-wise product.
    #[inline(always)]
    pub fn component_mul(self, o: Self) -> Self {
        Self::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }
    /// Dot product, summed x, y, z in that order.
    #[inline(always)]
    pub fn dot(self, o: Self) -> R {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product.
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        Self::new(self.y * o.z - self.z * o.y, self.z * o.x - self.x * o.z, self.x * o.y - self.y * o.x)
    }
}

/// A symmetric 3x3 matrix of [`Real`]s (the magnetic tensor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sym3<R> {
    /// Diagonal (xx, yy, zz).
    pub diagonal: V3<R>,
    /// Off-diagonal (xy, xz, yz).
    pub off: V3<R>,
}

impl<R: Real> Sym3<R> {
    /// `self * v`.
    #[inline(always)]
    pub fn apply(&self, v: V3<R>) -> V3<R> {
        let (d, o) = (&self.diagonal, &self.off);
        V3::new(
            d.x * v.x + o.x * v.y + o.y * v.z,
            o.x * v.x + d.y * v.y + o.z * v.z,
            o.y * v.x + o.z * v.y + d.z * v.z,
        )
    }
}

/// A 3x3 matrix of [`Real`]s, by rows (the attitude matrix).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct M3<R> {
    /// Rows.
    pub rows: [V3<R>; 3],
}

impl From<nalgebra::Matrix3<f64>> for M3<f64> {
    /// A plain matrix as a one-lane one.
    #[inline(always)]
    fn from(a: nalgebra::Matrix3<f64>) -> Self {
        let row = |r: usize| V3::new(a[(r, 0)], a[(r, 1)], a[(r, 2)]);
        Self { rows: [row(0), row(1), row(2)] }
    }
}

impl<R: Real> M3<R> {
    /// `self * v`.
    #[inline(always)]
    pub fn apply(&self, v: V3<R>) -> V3<R> {
        V3::new(self.rows[0].dot(v), self.rows[1].dot(v), self.rows[2].dot(v))
    }
    /// `self^T * v`, summed over the rows in order.
    #[inline(always)]
    pub fn apply_transpose(&self, v: V3<R>) -> V3<R> {
        let [a, b, c] = &self.rows;
        V3::new(
            a.x * v.x + b.x * v.y + c.x * v.z,
            a.y * v.x + b.y * v.y + c.y * v.z,
            a.z * v.x + b.z * v.y + c.z * v.z,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_compute_the_scalar_bits_lane_by_lane() {
        let xs = [1.0 / 3.0, -2.5e-7, 7.1e12, 0.1, 1e-300, -0.0, 3.0, 2.0f64.sqrt()];
        let ys = [0.7, 3.0e-9, -1.1e3, 0.2, 1e-10, 5.0, -0.0, 1.0 / 7.0];
        let (a, b) = (Lanes(xs), Lanes(ys));
        let ops: [fn(f64, f64) -> f64; 5] =
            [|x, y| x + y, |x, y| x - y, |x, y| x * y, |x, y| x / y, |x, _| Real::sqrt(x.abs())];
        let lane_ops: [fn(Lanes<8>, Lanes<8>) -> Lanes<8>; 5] =
            [|x, y| x + y, |x, y| x - y, |x, y| x * y, |x, y| x / y, |x, _| x.abs().sqrt()];
        for (op, lane_op) in ops.iter().zip(lane_ops) {
            let out = lane_op(a, b);
            for i in 0..8 {
                assert_eq!(out.lane(i).to_bits(), op(xs[i], ys[i]).to_bits(), "lane {i}");
            }
        }
    }

    #[test]
    fn vectors_and_matrices_by_hand() {
        let a = V3::<f64>::splat([1.0, 2.0, 3.0]);
        let b = V3::<f64>::splat([-2.0, 0.5, 4.0]);
        assert_eq!(a.dot(b), 11.0);
        assert_eq!(a.cross(b), V3::splat([6.5, -10.0, 4.5]));
        let m = M3 { rows: [a, b, V3::splat([0.0, 0.0, 1.0])] };
        assert_eq!(m.apply(V3::splat([1.0, 1.0, 1.0])), V3::splat([6.0, 2.5, 1.0]));
        assert_eq!(m.apply_transpose(V3::splat([1.0, 1.0, 1.0])), V3::splat([-1.0, 2.5, 8.0]));
        let f = Sym3 { diagonal: V3::<f64>::splat([1.0, 2.0, 3.0]), off: V3::splat([0.5, 0.25, -1.0]) };
        assert_eq!(f.apply(V3::splat([1.0, 0.0, 2.0])), V3::splat([1.5, -1.5, 6.25]));
    }
}
