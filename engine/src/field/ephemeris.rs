//! IGRF-14 along one run's orbit as Chebyshev segments in time.
//!
//! The field in inertial axes at the satellite depends on time alone: the
//! orbit is known in advance (a circle whose node precesses), and the
//! attitude does not enter. So instead of evaluating the spherical
//! harmonics at every stage of every step, each run fits `B(t)` on
//! segments of [`1 / SEGMENTS_PER_ORBIT`](SEGMENTS_PER_ORBIT) of its orbit
//! period by Chebyshev interpolation at [`TERMS`] nodes, and a stage
//! evaluates the polynomial. The rate `dB/dt` is the derivative of the same
//! polynomial, so the integrator sees one smooth field and its own
//! derivative.
//!
//! A segment is a pure function of the run and of its index
//! `k = floor(t / L)`, and its coefficients are sums in a fixed order.
//! They come from the run's [`Phases`]: within a five-year interval of the
//! model, each coefficient of a segment is an exact trigonometric
//! polynomial in the angle between the orbit's node and the Earth's prime
//! meridian at the segment's start, built once from exact evaluations of
//! the field (the same evaluation as `igrf_evaluation = "exact"`, value
//! and secular variation), so a segment costs a few hundred sums instead
//! of `TERMS` exact evaluations. A segment across the start of an interval
//! (once in five years) is fitted to the exact field at its nodes. Lanes
//! evaluate their own segments element by element, so every lane gives the
//! scalar path's bits whatever the width and whatever the other lanes
//! hold. Each run keeps its last two segments (a step spans at most two,
//! and stages go back and forth across a boundary).
//!
//! Chosen by measurement (a slow-phase campaign's CPU time against the
//! error, at degree 13, once the segments came from the phases): an
//! eighth of an orbit and 16 nodes, within 1e-5 nT of the exact field
//! along orbits of 300-1500 km at every inclination (the bound tested is
//! 0.001 nT). 14 nodes are 10% cheaper and 2.7e-4 nT off, too close to the
//! bound; a quarter orbit needs 24 nodes and a stage's series are then 50%
//! longer; a sixteenth of an orbit at 10 nodes spends what the shorter
//! series save on refitting.

use std::sync::Arc;

use crate::chebyshev::{Nodes, SegmentLanes, Slots, Track, series};
use crate::field::igrf::{IgrfField, to_earth, to_inertial};
use crate::lanes::{Real, V3};
use crate::orbit::OrbitLanes;

/// Segments per orbit period.
pub const SEGMENTS_PER_ORBIT: usize = 8;

/// Chebyshev terms per segment (nodes of the fit; degree `TERMS - 1`).
pub const TERMS: usize = 16;

/// The nodes of [`TERMS`] terms.
fn nodes() -> &'static Nodes<TERMS> {
    static NODES: std::sync::OnceLock<Nodes<TERMS>> = std::sync::OnceLock::new();
    NODES.get_or_init(Nodes::new)
}

/// One run's field along its orbit: the model, the orbit, and its last two
/// segments, each the field's Chebyshev coefficients (T, inertial axes) on
/// `[k L, (k + 1) L]` and then those of its rate (T/s).
#[derive(Clone, Debug, PartialEq)]
pub struct OrbitField {
    igrf: Arc<IgrfField>,
    orbit: OrbitLanes<f64>,
    length: f64,
    slots: Slots<TERMS, 6>,
    /// The segments of the five-year interval the run is in, as functions
    /// of the node's longitude over the Earth (built when the run enters
    /// the interval).
    phases: Option<Arc<Phases>>,
}

impl OrbitField {
    /// The field of `igrf` along `orbit`.
    pub fn new(igrf: Arc<IgrfField>, orbit: OrbitLanes<f64>) -> Self {
        let period = std::f64::consts::TAU / orbit.draconic_rate;
        OrbitField {
            igrf,
            orbit,
            length: period / SEGMENTS_PER_ORBIT as f64,
            slots: Slots::new(),
            phases: None,
        }
    }
}

impl Track<TERMS, 6> for OrbitField {
    fn length(&self) -> f64 {
        self.length
    }

    #[inline(always)]
    fn segment<R: Real>(&mut self, k: f64) -> &[[f64; TERMS]; 6] {
        if !self.slots.holds(k) {
            let start = k * self.length;
            let interval = self.igrf.interval_index(start);
            let (_, end, _) = self.igrf.interval(interval);
            let segment = if end < start + self.length {
                // The coefficients' rates change inside the segment (once
                // in five years): the nodes are the exact field.
                fit::<R>(&self.igrf, &self.orbit, self.length, k)
            } else {
                if self.phases.as_ref().is_none_or(|p| p.interval != interval) {
                    self.phases =
                        Some(Arc::new(Phases::new::<R>(&self.igrf, &self.orbit, self.length, interval)));
                }
                let phases = self.phases.as_ref().expect("just built");
                phases.segment::<R>(&self.orbit, self.length, k)
            };
            self.slots.keep(k, segment);
        }
        self.slots.get(k)
    }
}

/// The most terms of a trigonometric polynomial in the node's longitude
/// over the Earth that a segment's coefficients are: `2 (degree + 2) + 1`.
const MOST_TERMS: usize = 2 * (crate::field::igrf::MAX_DEGREE + 2) + 1;

/// One five-year interval of the field along one orbit, segment by segment
/// as a function of where the Earth is under the orbit.
///
/// The orbit is a circle: at a time `tau` into segment `k` the satellite is
/// at the argument of latitude `u0 + 2 pi q / S + omega_D tau` (`q = k mod
/// S`, S segments an orbit), so the nodes of every segment of phase `q`
/// lie at the same `S * TERMS` points of the orbit plane. What changes from
/// one such segment to the next is only the angle `lambda = Omega - theta`
/// between the node and the Earth's prime meridian (theta the Earth's
/// rotation angle), and the time along the coefficients' rates. With
/// `B_I = Rz(Omega) Rz(-lambda) B_E(Rz(lambda) w(u))`, the field in
/// Earth-fixed axes at the Earth-fixed point over `w(u)`:
/// - `Rz(-lambda) B_E` at a fixed `u` is a trigonometric polynomial in
///   lambda of degree `degree + 2` (B_E's components on the orbit's sphere
///   are spherical harmonics of degree up to `degree + 1`, and the turn
///   adds one), so `2 (degree + 2) + 1` exact evaluations over a turn of
///   lambda give it exactly (a discrete Fourier transform);
/// - the coefficients are linear in the IGRF coefficients, which are linear
///   in time within the interval: the field there is the model at the
///   interval's start plus the time since times the field of the rates.
///
/// So each Chebyshev coefficient of a segment of phase `q` is a fixed
/// trigonometric polynomial in the segment's starting `lambda` plus the
/// time since the interval's start times another, then turned by the
/// node's `Omega` at the segment's start. They are computed once per run and
/// interval (`S * TERMS * (2 degree + 5)` exact evaluations), and a segment
/// costs two sums of `3 TERMS` coefficients over `2 degree + 5` terms
/// instead of `TERMS` exact evaluations.
#[derive(Debug, PartialEq)]
struct Phases {
    /// The interval's index and start (s from the epoch).
    interval: usize,
    start: f64,
    /// lambda at t = 0 (rad) and its rate, `n_Omega - omega_E` (rad/s).
    lambda0: f64,
    lambda_rate: f64,
    /// Terms of the polynomials in lambda: 1, cos lambda, sin lambda, cos
    /// 2 lambda, ...
    terms: usize,
    /// `[phase][term][component][coefficient]`, flat: the polynomials of
    /// the field at the interval's start, with the time into the segment
    /// along the rates (T), and of the field of the rates (T/s), both in
    /// axes turned by `-Omega` at the segment's start.
    value: Vec<f64>,
    rate: Vec<f64>,
}

impl Phases {
    /// Interval `interval` of `igrf` along `orbit`, in segments of `length`.
    #[inline(always)]
    fn new<R: Real>(igrf: &IgrfField, orbit: &OrbitLanes<f64>, length: f64, interval: usize) -> Self {
        use crate::trig::sin_cos;
        use std::f64::consts::TAU;
        let (start, _, model) = igrf.interval(interval);
        let nodes = nodes();
        let half = 0.5 * length;
        let lambda0 = orbit.raan0 - igrf.rotation_angle0();
        let lambda_rate = orbit.nodal_rate - crate::constants::EARTH_ROTATION_RAD_S;
        let terms = 2 * (igrf.degree() + 2) + 1;
        let size = SEGMENTS_PER_ORBIT * terms * 3 * TERMS;
        let (mut value, mut rate) = (vec![0.0; size], vec![0.0; size]);
        // The angles lambda_l = 2 pi l / terms of the transform, and its
        // weights: 1 / terms for the constant, 2 / terms cos (m lambda_l)
        // and 2 / terms sin (m lambda_l) for the others.
        let angle = |l: usize| TAU * l as f64 / terms as f64;
        let weight = |p: usize, l: usize| {
            if p == 0 {
                return 1.0 / terms as f64;
            }
            let m = p.div_ceil(2);
            let (s, c) = sin_cos(TAU * ((m * l) % terms) as f64 / terms as f64);
            2.0 / terms as f64 * if p % 2 == 1 { c } else { s }
        };
        // Once for every phase and both tables: `weights[p][l]`.
        let weights: Vec<Vec<f64>> = (0..terms).map(|p| (0..terms).map(|l| weight(p, l)).collect()).collect();
        let mut at_value = vec![[[0.0; TERMS]; 3]; terms];
        let mut at_rate = vec![[[0.0; TERMS]; 3]; terms];
        for q in 0..SEGMENTS_PER_ORBIT {
            for (j, x) in nodes.x.iter().enumerate() {
                let tau = half * (1.0 + x);
                let u = orbit.u0 + TAU * q as f64 / SEGMENTS_PER_ORBIT as f64 + orbit.draconic_rate * tau;
                let (su, cu) = sin_cos(u);
                let (wx, wy, wz) =
                    (cu * orbit.radius, su * orbit.cos_i * orbit.radius, su * orbit.sin_i * orbit.radius);
                let (sn, cn) = sin_cos(orbit.nodal_rate * tau);
                let mut l = 0;
                while l < terms {
                    let lambda = R::gather(|i| angle((l + i).min(terms - 1)) + lambda_rate * tau);
                    let (sl, cl) = sin_cos(lambda);
                    // The Earth-fixed point Rz(lambda) w(u).
                    let r = to_inertial(V3::new(R::splat(wx), R::splat(wy), R::splat(wz)), sl, cl);
                    let (b, _, sv) = model.earth_fixed_lanes(R::splat(0.0), r, false, true);
                    for i in 0..R::LANES.min(terms - l) {
                        let (sl, cl) = (sl.lane(i), cl.lane(i));
                        // Rz(n_Omega tau) Rz(-lambda) v, nT to T.
                        let turn = |v: V3<f64>| to_inertial(to_earth(v, sl, cl), sn, cn).scale(1e-9);
                        let (b, sv) = (V3::<f64>::splat(b.lane(i)), V3::<f64>::splat(sv.lane(i)));
                        let along = turn(V3::new(b.x + tau * sv.x, b.y + tau * sv.y, b.z + tau * sv.z));
                        let of_rates = turn(sv);
                        for (c, (a, o)) in
                            [(along.x, of_rates.x), (along.y, of_rates.y), (along.z, of_rates.z)]
                                .into_iter()
                                .enumerate()
                        {
                            at_value[l + i][c][j] = a;
                            at_rate[l + i][c][j] = o;
                        }
                    }
                    l += R::LANES;
                }
            }
            // Chebyshev coefficients at each lambda_l, then the transform
            // over lambda_l.
            let coefficients = |at: &[[[f64; TERMS]; 3]]| -> Vec<[[f64; TERMS]; 3]> {
                at.iter().map(|s| std::array::from_fn(|c| nodes.coefficients(&s[c]))).collect()
            };
            for (table, at) in [(&mut value, &at_value), (&mut rate, &at_rate)] {
                let h = coefficients(at);
                for (p, weights) in weights.iter().enumerate() {
                    let row = &mut table[(q * terms + p) * 3 * TERMS..][..3 * TERMS];
                    for (hl, &w) in h.iter().zip(weights) {
                        for c in 0..3 {
                            for n in 0..TERMS {
                                row[c * TERMS + n] += w * hl[c][n];
                            }
                        }
                    }
                }
            }
        }
        Phases { interval, start, lambda0, lambda_rate, terms, value, rate }
    }

    /// Segment `k` (in this interval) of `orbit` in segments of `length`:
    /// the polynomials at the segment's lambda, with the time since the
    /// interval's start, turned by the segment's Omega.
    #[inline(always)]
    fn segment<R: Real>(&self, orbit: &OrbitLanes<f64>, length: f64, k: f64) -> [[f64; TERMS]; 6] {
        use crate::trig::sin_cos;
        let q = k.rem_euclid(SEGMENTS_PER_ORBIT as f64) as usize;
        let start = k * length;
        let since = start - self.start;
        let (s1, c1) = sin_cos(self.lambda0 + self.lambda_rate * start);
        let mut trig = [0.0; MOST_TERMS];
        trig[0] = 1.0;
        let (mut s, mut c) = (0.0, 1.0);
        for m in 1..=self.terms / 2 {
            (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
            trig[2 * m - 1] = c;
            trig[2 * m] = s;
        }
        // The sums, R::LANES coefficients at a time in registers: each
        // coefficient's sum takes the same operations in the same order as
        // one at a time, so every width gives the scalar path's bits.
        let width = R::LANES;
        let chunks = const { 3 * TERMS } / width;
        debug_assert_eq!(chunks * width, 3 * TERMS, "the lanes divide a segment's coefficients");
        let mut sums = [R::splat(0.0); 3 * TERMS];
        for (p, &tp) in trig.iter().enumerate().take(self.terms) {
            let at = (q * self.terms + p) * 3 * TERMS;
            let (value, rate) = (&self.value[at..][..3 * TERMS], &self.rate[at..][..3 * TERMS]);
            let (tp_lanes, tr_lanes) = (R::splat(tp), R::splat(since * tp));
            for (c, s) in sums.iter_mut().enumerate().take(chunks) {
                let (v, r) = (R::load(&value[c * width..]), R::load(&rate[c * width..]));
                *s = *s + (v * tp_lanes + r * tr_lanes);
            }
        }
        let mut sum = [0.0; 3 * TERMS];
        for (c, s) in sums.iter().enumerate().take(chunks) {
            s.store(&mut sum[c * width..]);
        }
        let (so, co) = sin_cos(orbit.raan0 + orbit.nodal_rate * start);
        let mut turned = [[0.0; TERMS]; 3];
        for n in 0..TERMS {
            let v = to_inertial(V3::new(sum[n], sum[TERMS + n], sum[2 * TERMS + n]), so, co);
            (turned[0][n], turned[1][n], turned[2][n]) = (v.x, v.y, v.z);
        }
        with_derivative(turned, 0.5 * length)
    }
}

/// Fits segment `k` of the field of `igrf` along `orbit` in segments of
/// `length` s: the exact field at the nodes (evaluated `R::LANES` nodes at
/// a time, each node the scalar bits), then the discrete cosine transform,
/// then the derivative's coefficients.
#[inline(always)]
fn fit<R: Real>(igrf: &IgrfField, orbit: &OrbitLanes<f64>, length: f64, k: f64) -> [[f64; TERMS]; 6] {
    let nodes = nodes();
    let start = k * length;
    let half = 0.5 * length;
    let orbit = OrbitLanes::<R>::gather(|_| *orbit);
    let mut samples = [[0.0; TERMS]; 3];
    let mut j = 0;
    while j < TERMS {
        let t = R::gather(|i| start + half * (1.0 + nodes.x[(j + i).min(TERMS - 1)]));
        let p = orbit.point(orbit.node_angle(t), t);
        let (b, _) = igrf.sample_lanes(t, p.radial.scale(orbit.radius), p.velocity, false);
        for i in 0..R::LANES.min(TERMS - j) {
            samples[0][j + i] = b.x.lane(i);
            samples[1][j + i] = b.y.lane(i);
            samples[2][j + i] = b.z.lane(i);
        }
        j += R::LANES;
    }
    with_derivative(std::array::from_fn(|c| nodes.coefficients(&samples[c])), half)
}

/// A segment's coefficients of the field, component by component, and
/// after them those of its rate, on a segment of half-length `half` s.
#[inline(always)]
fn with_derivative(value: [[f64; TERMS]; 3], half: f64) -> [[f64; TERMS]; 6] {
    let mut segment = [[0.0; TERMS]; 6];
    for (c, value) in value.into_iter().enumerate() {
        // d/dx of sum c_m T_m: d_{m-1} = d_{m+1} + 2 m c_m, d_0 halved;
        // times dx/dt = 1 / half.
        let mut d = [0.0; TERMS];
        for m in (1..TERMS).rev() {
            let above = if m + 1 < TERMS { d[m + 1] } else { 0.0 };
            d[m - 1] = above + 2.0 * m as f64 * value[m];
        }
        d[0] *= 0.5;
        for dm in d.iter_mut() {
            *dm /= half;
        }
        segment[c] = value;
        segment[3 + c] = d;
    }
    segment
}

/// The field along the orbits of a batch's runs, one [`OrbitField`] per
/// lane, with the segments the lanes are in gathered for the SIMD lanes.
#[derive(Clone, Debug)]
pub struct EphemerisLanes<R> {
    lanes: SegmentLanes<OrbitField, R, TERMS, 6>,
}

impl<R> PartialEq for EphemerisLanes<R> {
    /// The same runs (the segments held are a cache).
    fn eq(&self, other: &Self) -> bool {
        let strip = |r: &OrbitField| (Arc::as_ptr(&r.igrf), r.orbit, r.length);
        self.lanes.runs().iter().map(strip).eq(other.lanes.runs().iter().map(strip))
    }
}

impl<R: Real> EphemerisLanes<R> {
    /// The field along `runs`' orbits, lane `i` the run `runs[i]`.
    pub fn new(runs: Vec<OrbitField>) -> Self {
        EphemerisLanes { lanes: SegmentLanes::new(runs) }
    }

    /// The runs, lane by lane.
    pub fn runs(&self) -> Vec<OrbitField> {
        self.lanes.runs().clone()
    }

    /// `B` (T) and, when `with_rate`, `dB/dt` (T/s, else zero), inertial
    /// axes, at `t` seconds from the epoch on each lane's orbit.
    #[inline(always)]
    pub fn sample(&self, t: R, with_rate: bool) -> (V3<R>, V3<R>) {
        let (g, t) = self.lanes.at(t);
        let c = &g.coefficients;
        let b = V3::new(series(&c[0], &t), series(&c[1], &t), series(&c[2], &t));
        if !with_rate {
            return (b, V3::new(R::splat(0.0), R::splat(0.0), R::splat(0.0)));
        }
        (b, V3::new(series(&c[3], &t), series(&c[4], &t), series(&c[5], &t)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orbit::{Orbit, OrbitElements};
    use crate::time::Epoch;

    fn field(degree: usize) -> Arc<IgrfField> {
        Arc::new(IgrfField::new(&Epoch::parse("2013-06-01T00:00:00Z").unwrap(), degree).unwrap())
    }

    fn orbit(altitude_km: f64, inclination_deg: f64) -> OrbitLanes<f64> {
        let e = OrbitElements { altitude_km, inclination_deg, raan0_deg: 40.0, u0_deg: 10.0, epoch: None };
        OrbitLanes::from_orbit(&Orbit::new(&e))
    }

    /// The exact field and its rate at `t` on `o`.
    fn exact(igrf: &IgrfField, o: &OrbitLanes<f64>, t: f64) -> ([f64; 3], [f64; 3]) {
        let p = o.point(o.node_angle(t), t);
        igrf.sample(
            t,
            [p.radial.x * o.radius, p.radial.y * o.radius, p.radial.z * o.radius],
            [p.velocity.x, p.velocity.y, p.velocity.z],
            true,
        )
    }

    #[test]
    fn the_fit_is_within_a_thousandth_of_a_nanotesla_of_the_exact_field_and_its_rate_its_derivative() {
        let igrf = field(13);
        let mut worst: f64 = 0.0;
        let mut worst_rate: f64 = 0.0;
        for (altitude, inclination) in
            [(300.0, 98.0), (770.0, 98.3), (770.0, 0.0), (1500.0, 63.4), (500.0, 180.0)]
        {
            let o = orbit(altitude, inclination);
            let lanes = EphemerisLanes::<f64>::new(vec![OrbitField::new(igrf.clone(), o)]);
            // Two days, at times that are not the nodes, across segments:
            // from the epoch, a year and a half on, and across 2015-01-01
            // (where the coefficients' rates change).
            for start in [0.0, 86_400.0 * 365.25 * 1.5 + 7.0, 86_400.0 * 578.0] {
                for i in 0..2000 {
                    let t = start + i as f64 * 86.4 + 0.123;
                    let (b, rate) = lanes.sample(t, true);
                    let (e, e_rate) = exact(&igrf, &o, t);
                    for c in 0..3 {
                        worst = worst.max((b.lane(0)[c] - e[c]).abs());
                        worst_rate = worst_rate.max((rate.lane(0)[c] - e_rate[c]).abs());
                    }
                }
            }
        }
        // T: 0.001 nT = 1e-12 T.
        assert!(worst < 1e-12, "field error {worst:e} T");
        // The rate is the derivative of the fit, not the exact rate; they
        // differ by what the fit's error does to a derivative.
        assert!(worst_rate < 1e-13, "rate error {worst_rate:e} T/s");
    }

    #[test]
    fn a_segment_from_the_phases_is_the_fit_to_the_exact_field_at_its_nodes() {
        let igrf = field(13);
        // The worst difference of the coefficients (T) and of the rate's
        // (T/s) near the epoch and later on.
        let mut worst = [[0.0f64; 2]; 2];
        for (altitude, inclination) in [(770.0, 98.3), (400.0, 51.6), (1500.0, 0.0), (600.0, 180.0)] {
            let o = orbit(altitude, inclination);
            let length = std::f64::consts::TAU / o.draconic_rate / SEGMENTS_PER_ORBIT as f64;
            // Every phase, segments half a year and a year and a half on,
            // and segments in the next five-year interval (2015-2020).
            for k in [0.0, 1.0, 2.0, 3.0, 4.0, 9.0, 10_443.0, 34_000.0, 40_001.0, 50_002.0] {
                let interval = igrf.interval_index(k * length);
                let phases = Phases::new::<f64>(&igrf, &o, length, interval);
                let from_phases = phases.segment::<f64>(&o, length, k);
                // Summed four and eight coefficients at a time: the same bits.
                assert_eq!(phases.segment::<crate::lanes::Lanes<4>>(&o, length, k), from_phases);
                assert_eq!(phases.segment::<crate::lanes::Lanes<8>>(&o, length, k), from_phases);
                let exact = fit::<f64>(&igrf, &o, length, k);
                let late = usize::from(k > 100.0);
                for c in 0..6 {
                    for n in 0..TERMS {
                        let w = &mut worst[late][c / 3];
                        *w = w.max((from_phases[c][n] - exact[c][n]).abs());
                    }
                }
            }
        }
        // Near the epoch the two are the same to the last bits of 5e-5 T:
        // the polynomials in lambda are exact.
        assert!(
            worst[0][0] < 2e-19 && worst[0][1] < 1e-20,
            "near the epoch: {:e} T, {:e} T/s",
            worst[0][0],
            worst[0][1]
        );
        // Later they differ by the rounding of the exact path's angles,
        // u0 + omega_D t with t near 1e8 s (a few 1e-12 rad): under 1e-6 nT,
        // and the rate (near 1e-7 T/s) to 1e-9 of itself.
        assert!(
            worst[1][0] < 1e-15 && worst[1][1] < 1e-16,
            "later: {:e} T, {:e} T/s",
            worst[1][0],
            worst[1][1]
        );
    }

    #[test]
    fn lanes_give_each_runs_scalar_bits_whatever_the_others_hold() {
        let igrf = field(13);
        let orbits: Vec<OrbitLanes<f64>> =
            (0..8).map(|i| orbit(400.0 + 90.0 * i as f64, 10.0 + 20.0 * i as f64)).collect();
        let lanes = EphemerisLanes::<crate::lanes::Lanes<8>>::new(
            orbits.iter().map(|o| OrbitField::new(igrf.clone(), *o)).collect(),
        );
        let scalars: Vec<EphemerisLanes<f64>> =
            orbits.iter().map(|o| EphemerisLanes::new(vec![OrbitField::new(igrf.clone(), *o)])).collect();
        for step in 0..300 {
            // Lanes at scattered times, going back and forth.
            let t = crate::lanes::Lanes::<8>(std::array::from_fn(|i| {
                (step as f64 * 37.0 * (i + 1) as f64 + 1e4 * i as f64) * if step % 7 == 3 { 0.5 } else { 1.0 }
            }));
            let (b, rate) = lanes.sample(t, true);
            for (i, s) in scalars.iter().enumerate() {
                let (bs, rs) = s.sample(t.lane(i), true);
                assert_eq!(b.lane(i).map(f64::to_bits), bs.lane(0).map(f64::to_bits), "lane {i} step {step}");
                assert_eq!(
                    rate.lane(i).map(f64::to_bits),
                    rs.lane(0).map(f64::to_bits),
                    "lane {i} step {step}"
                );
            }
        }
    }
}
