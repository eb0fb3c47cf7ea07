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
//! `k = floor(t / L)`: its nodes are the exact field (the same evaluation
//! as `igrf_evaluation = "exact"`, value only) at fixed times, and its
//! coefficients are sums in a fixed order. Lanes evaluate their own
//! segments element by element, so every lane gives the scalar path's bits
//! whatever the width and whatever the other lanes hold. Each run keeps its
//! last two segments (a step spans at most two, and stages go back and
//! forth across a boundary).
//!
//! Chosen by measurement (a campaign's CPU time against the error, at
//! degree 13): a quarter orbit and 24 nodes, which is within 7e-6 nT of the
//! exact field along orbits of 300-1500 km at every inclination (the bound
//! tested is 0.001 nT). Half an orbit needs 36 nodes for the same bound and
//! costs 40% more; a sixth of an orbit at 16 nodes is 10% cheaper and only
//! twice inside the bound. The exact evaluations at the nodes (96 per orbit)
//! are most of the cost.

use std::sync::Arc;

use crate::chebyshev::{Nodes, SegmentLanes, Slots, Track, series};
use crate::field::igrf::IgrfField;
use crate::lanes::{Real, V3};
use crate::orbit::OrbitLanes;

/// Segments per orbit period.
pub const SEGMENTS_PER_ORBIT: f64 = 4.0;

/// Chebyshev terms per segment (nodes of the fit; degree `TERMS - 1`).
pub const TERMS: usize = 24;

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
}

impl OrbitField {
    /// The field of `igrf` along `orbit`.
    pub fn new(igrf: Arc<IgrfField>, orbit: OrbitLanes<f64>) -> Self {
        let period = std::f64::consts::TAU / orbit.draconic_rate;
        OrbitField { igrf, orbit, length: period / SEGMENTS_PER_ORBIT, slots: Slots::new() }
    }
}

impl Track<TERMS, 6> for OrbitField {
    fn length(&self) -> f64 {
        self.length
    }

    #[inline(always)]
    fn segment<R: Real>(&mut self, k: f64) -> &[[f64; TERMS]; 6] {
        if !self.slots.holds(k) {
            let segment = fit::<R>(&self.igrf, &self.orbit, self.length, k);
            self.slots.keep(k, segment);
        }
        self.slots.get(k)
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
    let mut segment = [[0.0; TERMS]; 6];
    for c in 0..3 {
        let value = nodes.coefficients(&samples[c]);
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
            // Two days, at times that are not the nodes, across segments
            // and a five-year interval of the model far later.
            for start in [0.0, 86_400.0 * 365.25 * 1.5 + 7.0] {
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
