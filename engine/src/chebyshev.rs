//! Chebyshev interpolation on segments of time, shared by the functions of
//! time alone that a run evaluates at every stage: IGRF-14 along the orbit
//! ([`crate::field::ephemeris`]) and the Sun ([`crate::sun::SunLanes`]).
//!
//! A segment's `N` coefficients are the discrete cosine transform of the
//! function at the `N` Chebyshev nodes of the first kind, sums in a fixed
//! order, so a segment is a pure function of the samples; a stage evaluates
//! the polynomials element by element, so every lane computes the scalar
//! path's bits.

use std::cell::RefCell;

use crate::lanes::Real;

/// The Chebyshev nodes on [-1, 1] (of the first kind) and the cosines of
/// the discrete cosine transform that makes coefficients of them.
pub(crate) struct Nodes<const N: usize> {
    /// The nodes, `x_j = cos(pi (j + 1/2) / N)`.
    pub(crate) x: [f64; N],
    cosines: [[f64; N]; N],
}

impl<const N: usize> Nodes<N> {
    /// The nodes and the transform's cosines (each user keeps them in a
    /// static of its own: a generic function cannot hold one).
    pub(crate) fn new() -> Self {
        let n = N as f64;
        let angle = |m: usize, j: usize| std::f64::consts::PI * m as f64 * (j as f64 + 0.5) / n;
        Nodes {
            x: std::array::from_fn(|j| angle(1, j).cos()),
            cosines: std::array::from_fn(|m| std::array::from_fn(|j| angle(m, j).cos())),
        }
    }

    /// The coefficients `c_m` of `sum c_m T_m(x)` through `samples`, the
    /// function at the nodes `x`.
    pub(crate) fn coefficients(&self, samples: &[f64; N]) -> [f64; N] {
        let scale = 2.0 / N as f64;
        let mut c = [0.0; N];
        for (m, cm) in c.iter_mut().enumerate() {
            let mut sum = 0.0;
            for (fj, cos) in samples.iter().zip(&self.cosines[m]) {
                sum += fj * cos;
            }
            *cm = scale * sum;
        }
        c[0] *= 0.5;
        c
    }
}

/// T_0(x) .. T_(N-1)(x), the Chebyshev polynomials, by doubling:
/// `T_2k = 2 T_k^2 - 1` and `T_2k+1 = 2 T_k T_k+1 - x`. The chain of
/// dependent operations is as long as log2(N) products instead of N
/// (Clenshaw's recurrence, or the three-term one): a stage waits for the
/// function, so its latency is what counts. The values are shared by every
/// component evaluated at `x`.
#[inline(always)]
pub(crate) fn values<R: Real, const N: usize>(x: R) -> [R; N] {
    let one = R::splat(1.0);
    let mut t = [one; N];
    t[1] = x;
    let mut k = 2;
    while k < N {
        let h = t[k / 2];
        t[k] = if k % 2 == 0 { (h + h) * h - one } else { (h + h) * t[k / 2 + 1] - x };
        k += 1;
    }
    t
}

/// `sum a_m T_m` from the values `t` of T_m: four partial sums (again for
/// the latency), added in a fixed order.
#[inline(always)]
pub(crate) fn series<R: Real, const N: usize>(a: &[R; N], t: &[R; N]) -> R {
    let mut partial = [R::splat(0.0); 4];
    let mut m = 0;
    while m < N {
        partial[m % 4] = partial[m % 4] + a[m] * t[m];
        m += 1;
    }
    (partial[0] + partial[1]) + (partial[2] + partial[3])
}

/// One run's function of time (`C` components) on segments
/// `[k L, (k + 1) L)` of a length `L` of its own.
pub(crate) trait Track<const N: usize, const C: usize> {
    /// The segments' length L, s.
    fn length(&self) -> f64;
    /// The coefficients of segment `k`, component by component (fitted, or
    /// kept from before); `R` is the width the fit may evaluate its nodes
    /// at, each node the scalar bits.
    fn segment<R: Real>(&mut self, k: f64) -> &[[f64; N]; C];
}

/// A track's last two segments (a step spans at most two, and stages go
/// back and forth across a boundary), by index.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Slots<const N: usize, const C: usize>([Option<(f64, [[f64; N]; C])>; 2]);

impl<const N: usize, const C: usize> Slots<N, C> {
    /// None kept.
    pub(crate) fn new() -> Self {
        Slots([None, None])
    }

    /// Whether segment `k` is one of the last two.
    #[inline(always)]
    pub(crate) fn holds(&self, k: f64) -> bool {
        self.0[k.rem_euclid(2.0) as usize].as_ref().is_some_and(|(held, _)| *held == k)
    }

    /// Keeps `coefficients` as segment `k`, in place of the older one.
    #[inline(always)]
    pub(crate) fn keep(&mut self, k: f64, coefficients: [[f64; N]; C]) {
        self.0[k.rem_euclid(2.0) as usize] = Some((k, coefficients));
    }

    /// Segment `k`, which must be held.
    #[inline(always)]
    pub(crate) fn get(&self, k: f64) -> &[[f64; N]; C] {
        match &self.0[k.rem_euclid(2.0) as usize] {
            Some((held, c)) if *held == k => c,
            _ => panic!("segment {k} is not held"),
        }
    }
}

/// The segments the lanes are in now, lane by lane.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Gathered<R, const N: usize, const C: usize> {
    start: R,
    end: R,
    /// 2 / L.
    scale: R,
    /// The coefficients, component by component.
    pub(crate) coefficients: [[R; N]; C],
}

/// A batch's tracks, one per lane, with the segments the lanes are in
/// gathered for the SIMD lanes.
#[derive(Clone, Debug)]
pub(crate) struct SegmentLanes<T, R, const N: usize, const C: usize> {
    runs: RefCell<Vec<T>>,
    gathered: RefCell<Gathered<R, N, C>>,
}

impl<T, R, const N: usize, const C: usize> SegmentLanes<T, R, N, C> {
    /// The tracks, lane by lane.
    pub(crate) fn runs(&self) -> std::cell::Ref<'_, Vec<T>> {
        self.runs.borrow()
    }
}

impl<T: Track<N, C>, R: Real, const N: usize, const C: usize> SegmentLanes<T, R, N, C> {
    /// Lane `i` the track `runs[i]`.
    pub(crate) fn new(runs: Vec<T>) -> Self {
        assert_eq!(runs.len(), R::LANES, "one run per lane");
        let zero = R::splat(0.0);
        // Empty segments ([0, 0)): the first evaluation fits.
        let gathered = Gathered { start: zero, end: zero, scale: zero, coefficients: [[zero; N]; C] };
        SegmentLanes { runs: RefCell::new(runs), gathered: RefCell::new(gathered) }
    }

    /// The coefficients of each lane's segment at `t` (s), and the
    /// Chebyshev polynomials' values there. (No closure takes them: a
    /// closure is compiled without the caller's SIMD target features, so
    /// every lane operation in it would be a call.)
    #[inline(always)]
    pub(crate) fn at(&self, t: R) -> (std::cell::RefMut<'_, Gathered<R, N, C>>, [R; N]) {
        let mut g = self.gathered.borrow_mut();
        if g.start.le_bits(t) & t.lt_bits(g.end) != R::ALL {
            self.refresh(&mut g, t);
        }
        let x = (t - g.start) * g.scale - R::splat(1.0);
        (g, values(x))
    }

    /// Brings into `g` the segment of `t` of every lane outside its own.
    /// Inlined like everything over lanes: out of line, outside the
    /// caller's SIMD target features, every lane operation would be a call.
    #[inline(always)]
    fn refresh(&self, g: &mut Gathered<R, N, C>, t: R) {
        let mut runs = self.runs.borrow_mut();
        for (i, run) in runs.iter_mut().enumerate() {
            let ti = t.lane(i);
            if g.start.lane(i) <= ti && ti < g.end.lane(i) {
                continue;
            }
            let length = run.length();
            let k = (ti / length).floor();
            let segment = run.segment::<R>(k);
            g.start.set_lane(i, k * length);
            g.end.set_lane(i, (k + 1.0) * length);
            g.scale.set_lane(i, 2.0 / length);
            for (lanes, c) in g.coefficients.iter_mut().zip(segment) {
                for (lane, cm) in lanes.iter_mut().zip(c) {
                    lane.write_lane(i, *cm);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_reproduces_a_polynomial_of_its_degree_and_the_values_are_the_polynomials() {
        // cos(m acos x) is T_m.
        for x in [-0.9, -0.3, 0.0, 0.45, 1.0] {
            let t: [f64; 7] = values(x);
            for (m, tm) in t.iter().enumerate() {
                assert!((tm - (m as f64 * f64::acos(x)).cos()).abs() < 1e-14, "T_{m}({x})");
            }
        }
        // A cubic through six nodes is itself: its coefficients beyond 3
        // vanish and the series gives it back anywhere.
        let nodes = Nodes::<6>::new();
        let f = |x: f64| 2.0 - x + 0.5 * x * x - 3.0 * x * x * x;
        let c = nodes.coefficients(&nodes.x.map(f));
        assert!(c[4].abs() < 1e-14 && c[5].abs() < 1e-14, "{c:?}");
        for x in [-1.0, -0.77, 0.1, 0.93] {
            assert!((series(&c, &values(x)) - f(x)).abs() < 1e-13, "{x}");
        }
    }
}
