//! The Earth's shadow's edges along a run's orbit, as stops for the step
//! control, and each orbit's eclipse fraction from them
//! ([`set_eclipse_fractions`]).
//!
//! The lit share of the Sun's disc ([`crate::sun::lit_fraction_lanes`]) is
//! 1 in sunlight, falls to 0 across the penumbra and stays 0 in the umbra.
//! It is continuous, but its derivative is not at the four edges an orbit
//! crosses (where the Earth's disc first touches the Sun's, covers it, and
//! the same on the way out), and across the penumbra (ten to forty seconds
//! in low orbit) the radiation torque goes from all to nothing. A step of
//! a slow run (minutes) that meets an edge is rejected, often several
//! times, until it is short; a run of a slowly turning satellite with
//! radiation spent most of its work there. So a run whose steps are long
//! ends a step on each edge it comes to: the kink is then a step's end,
//! which the error estimate does not see, and the step across the
//! penumbra is the penumbra.
//!
//! The edges are the roots, in time, of the two tests of the lit share:
//! `cos c = cos(a + b)` (the penumbra's outer edge) and `cos c = cos(b -
//! a)` (the umbra's), with c the angle between the Sun's centre and the
//! Earth's seen from the satellite and a, b their apparent radii, computed
//! as the lanes compute them. They depend on the orbit and the Sun alone
//! (not on the attitude), so they are found ahead: a scan of the coming
//! orbit at sixteenths, then regula falsi (Illinois) to a millisecond
//! ([`EDGE_TOLERANCE_S`]). A stop placed that close to a kink leaves it in
//! a step only a millisecond from the step's start, which the error
//! control does not notice.
//!
//! Steps in the fast phase are far shorter than the penumbra, and a stop
//! there would only add a step: the stops apply when the step the
//! controller proposes is longer than [`LONG_STEP_ORBITS`] of an orbit.
//! Measured (the engine benchmark's slow phase, `-- --radiation
//! --quick`): a box and panel at twice the orbital rate on an orbit a
//! third in shadow went from 450 steps and 250 rejected attempts a day to
//! 336 and 84 (the runs without radiation take 242 and 23), and over 10
//! days its omega is nearer an rtol 1e-11 integration (3.5e-5 at worst,
//! against 1.4e-4 without the stops).
//!
//! The stops are a function of the run alone (its orbit, its Sun, its own
//! proposed step), so every lane width, thread count and resume gives the
//! same bits.

use crate::lanes::V3;
use crate::orbit::OrbitLanes;
use crate::sun::{ShadowTests, SunLanes};

/// The stops apply when the proposed step is longer than this share of the
/// orbit period (about two minutes in low orbit): far above a fast phase's
/// steps (a minute or less), below a slow phase's (several minutes).
pub const LONG_STEP_ORBITS: f64 = 1.0 / 50.0;

/// Scan points per orbit period in the search for the next edge.
const SCAN_PER_ORBIT: f64 = 16.0;

/// How close to an edge a stop is placed, s: the lit share departs from
/// 1 (or 0) as the depth to the power 3/2, so a kink this far inside a
/// step leaves (1 ms / 10 s)^2.5 = 1e-10 of the penumbra's torque unseen.
const EDGE_TOLERANCE_S: f64 = 1e-3;

/// How far an edge moves along the orbit from one orbit to the next at
/// most, s, for the search that starts where it was an orbit before: the
/// Sun moves 0.07 deg an orbit against the orbit's plane, and the shadow's
/// edges with it, a second or two.
const DRIFT_S: f64 = 5.0;

/// One run's shadow edges: what finds them and the next one found.
#[derive(Clone, Debug)]
pub(crate) struct ShadowEdges {
    orbit: OrbitLanes<f64>,
    sun: SunLanes<f64>,
    /// The Earth's disc seen from the orbit ([`crate::sun::earth_disc`]).
    earth: (f64, f64, f64, f64, f64),
    /// The orbit's draconic period, s.
    period: f64,
    /// The next edge (s from the run's start; infinite when none comes
    /// before `until`), when it counts as reached, and the time up to
    /// which it is the next.
    next: f64,
    reach: f64,
    until: f64,
    /// The last four edges found and the margin each is the root of,
    /// oldest first: an orbit's edges, from which the next is searched
    /// where it was an orbit before.
    last: [(f64, usize); 4],
}

impl ShadowEdges {
    /// The edges along `orbit` of the Sun `sun` (one lane), with the
    /// Earth's disc `earth` seen from the orbit.
    pub(crate) fn new(orbit: OrbitLanes<f64>, sun: SunLanes<f64>, earth: (f64, f64, f64, f64, f64)) -> Self {
        let period = std::f64::consts::TAU / orbit.draconic_rate;
        let none = f64::NEG_INFINITY;
        let last = [(none, 0); 4];
        ShadowEdges { orbit, sun, earth, period, next: none, reach: none, until: none, last }
    }

    /// Whether a step of `h` s is long enough for the stops.
    #[inline]
    pub(crate) fn applies(&self, h: f64) -> bool {
        h > LONG_STEP_ORBITS * self.period
    }

    /// The first edge after `t` (s), infinite if none comes within the
    /// next orbit (searched again once `t` is past that), and when it
    /// counts as reached ([`crate::integrator::reached_from`]).
    pub(crate) fn after(&mut self, t: f64) -> (f64, f64) {
        if t >= self.reach || t >= self.until {
            (self.next, self.until) = self.search(t + 10.0 * EDGE_TOLERANCE_S);
            self.reach = crate::integrator::reached_from(self.next);
        }
        (self.next, self.reach)
    }

    /// The shadow's two margins at `t`: `cos c - cos(a + b)` (positive
    /// once the Earth's disc cuts the Sun's) and `cos c - cos(b - a)`
    /// (positive in the umbra), from the lit share's own tests
    /// ([`ShadowTests`]).
    pub(crate) fn margins(&self, t: f64) -> [f64; 2] {
        let (position, to_sun, ds) = self.sight(t);
        let (sin_b, cos_b, ..) = self.earth;
        let tests = ShadowTests::of(-position.dot(to_sun), self.orbit.radius * ds, ds, sin_b, cos_b);
        [tests.cos_c - tests.lit_to, tests.cos_c - tests.dark_from]
    }

    /// The satellite's position at `t` (m, inertial), the vector from it
    /// to the Sun and that vector's length, as the lanes compute them.
    fn sight(&self, t: f64) -> (V3<f64>, V3<f64>, f64) {
        let p = self.orbit.point(self.orbit.node_angle(t), t);
        let position = p.radial.scale(self.orbit.radius);
        let to_sun = self.sun.vector(t).minus(position);
        (position, to_sun, to_sun.dot(to_sun).sqrt())
    }

    /// The first edge after `t0` within an orbit and a sixteenth, and the
    /// time up to which it is the next: the edge itself, or the scan's end
    /// when there is none. First where the same edge was an orbit before
    /// (within [`DRIFT_S`], with no change of sign of either margin
    /// between `t0` and there), else by the scan.
    fn search(&mut self, t0: f64) -> (f64, f64) {
        let g0 = self.margins(t0);
        let (before, m) = self.last[0];
        let predicted = before + self.period;
        if predicted - DRIFT_S > t0 {
            let (a, b) = (predicted - DRIFT_S, predicted + DRIFT_S);
            let (ga, gb) = (self.margins(a), self.margins(b));
            let unchanged = (0..2).all(|k| (ga[k] > 0.0) == (g0[k] > 0.0));
            let other = 1 - m;
            if unchanged && (ga[m] > 0.0) != (gb[m] > 0.0) && (gb[other] > 0.0) == (ga[other] > 0.0) {
                let edge = self.root(m, (a, ga[m]), (b, gb[m]));
                return self.found(edge, m);
            }
        }
        let dt = self.period / SCAN_PER_ORBIT;
        let (mut a, mut ga) = (t0, g0);
        for _ in 0..=SCAN_PER_ORBIT as usize {
            let b = a + dt;
            let gb = self.margins(b);
            let mut first = (f64::INFINITY, 0);
            for m in 0..2 {
                if (ga[m] > 0.0) != (gb[m] > 0.0) {
                    let edge = self.root(m, (a, ga[m]), (b, gb[m]));
                    if edge < first.0 {
                        first = (edge, m);
                    }
                }
            }
            if first.0.is_finite() {
                return self.found(first.0, first.1);
            }
            (a, ga) = (b, gb);
        }
        (f64::INFINITY, a)
    }

    /// Keeps `edge` (a root of margin `m`) as the newest of the last four,
    /// and gives it as the next edge.
    fn found(&mut self, edge: f64, m: usize) -> (f64, f64) {
        self.last.rotate_left(1);
        self.last[3] = (edge, m);
        (edge, edge)
    }

    /// The root of margin `m` between `a` and `b` (of opposite signs), by
    /// regula falsi with Illinois's halving: the end of the bracket past
    /// the sign change, once the bracket is within the tolerance.
    fn root(&self, m: usize, (mut a, mut fa): (f64, f64), (mut b, mut fb): (f64, f64)) -> f64 {
        let mut side = 0i8;
        for _ in 0..100 {
            if b - a <= EDGE_TOLERANCE_S {
                break;
            }
            // The secant's point, kept inside the bracket by a tolerance.
            let x = (a - fa * (b - a) / (fb - fa))
                .clamp(a + 0.25 * EDGE_TOLERANCE_S, b - 0.25 * EDGE_TOLERANCE_S);
            let fx = self.margins(x)[m];
            if (fx > 0.0) == (fa > 0.0) {
                (a, fa) = (x, fx);
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                (b, fb) = (x, fx);
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
            // Regula falsi moves one end only: once the bracket stops
            // shrinking toward the other, a step past the root closes it.
            if b - a <= 4.0 * EDGE_TOLERANCE_S {
                let mid = 0.5 * (a + b);
                let fm = self.margins(mid)[m];
                if (fm > 0.0) == (fa > 0.0) {
                    a = mid;
                } else {
                    b = mid;
                }
            }
        }
        b
    }
}

/// Scan points per orbit period in [`ShadowEdges::dark_mean`], which must
/// find every edge of an interval (a search for stops may miss a graze).
const FINE_SCAN_PER_ORBIT: f64 = 32.0;

/// Gauss-Legendre nodes across a penumbra in [`ShadowEdges::dark_mean`].
const PENUMBRA_NODES: usize = 16;

/// The Gauss-Legendre nodes and weights of [`PENUMBRA_NODES`] points on
/// [-1, 1] (Newton's method on the Legendre polynomial).
fn gauss_legendre() -> &'static [(f64, f64); PENUMBRA_NODES] {
    static RULE: std::sync::OnceLock<[(f64, f64); PENUMBRA_NODES]> = std::sync::OnceLock::new();
    RULE.get_or_init(|| {
        let n = PENUMBRA_NODES;
        std::array::from_fn(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut derivative = 1.0;
            for _ in 0..100 {
                // P_n(x) and P_n'(x) by the three-term recurrence.
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    (p0, p1) = (p1, ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64);
                }
                derivative = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / derivative;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * derivative * derivative))
        })
    })
}

impl ShadowEdges {
    /// The lit share of the Sun's disc at `t`, as the lanes compute it.
    fn lit(&self, t: f64) -> f64 {
        let (position, to_sun, ds) = self.sight(t);
        crate::sun::lit_fraction_lanes(position, self.orbit.radius, to_sun, ds, self.earth)
    }

    /// The mean over `[t0, t1]` of the share of the Sun's disc the Earth
    /// hides (1 - the lit share): the orbit's eclipse fraction over an
    /// orbit. The interval is cut at every edge in it (a scan at 32nds of
    /// an orbit, the roots of each change of sign, and of each graze: a
    /// margin that comes nearer zero at a scan point than at both of its
    /// neighbours, and whose parabola through the three comes near zero,
    /// is followed to its extremum, which crosses zero or not),
    /// so each piece is lit, umbra or penumbra throughout; the umbra's
    /// pieces count whole and the penumbra's by Gauss-Legendre's rule of 16
    /// nodes. It depends on the orbit and the Sun alone, not on the steps.
    pub(crate) fn dark_mean(&self, t0: f64, t1: f64) -> f64 {
        self.dark_mean_scanned(t0, t1, FINE_SCAN_PER_ORBIT)
    }

    /// [`Self::dark_mean`] with `scan` points an orbit (tests give fewer,
    /// to find a graze between two).
    #[allow(clippy::needless_range_loop)] // m indexes each scan point's pair of margins
    fn dark_mean_scanned(&self, t0: f64, t1: f64, scan: f64) -> f64 {
        if t1 <= t0 {
            return 1.0 - self.lit(t0);
        }
        let n = ((t1 - t0) / (self.period / scan)).ceil().max(2.0) as usize;
        let at = |k: usize| if k == n { t1 } else { t0 + (t1 - t0) * k as f64 / n as f64 };
        let g: Vec<[f64; 2]> = (0..=n).map(|k| self.margins(at(k))).collect();
        let mut cuts = vec![t0, t1];
        for m in 0..2 {
            for k in 0..n {
                if (g[k][m] > 0.0) != (g[k + 1][m] > 0.0) {
                    cuts.push(self.root(m, (at(k), g[k][m]), (at(k + 1), g[k + 1][m])));
                }
            }
            for k in 1..n {
                let (before, here, after) = (g[k - 1][m], g[k][m], g[k + 1][m]);
                let side = if here > 0.0 { -1.0 } else { 1.0 };
                let same = (before > 0.0) == (here > 0.0) && (after > 0.0) == (here > 0.0);
                if same && side * here >= side * before && side * here >= side * after {
                    // The parabola's vertex through the three points (the
                    // margins are smooth over a sixteenth of an orbit):
                    // far from zero against the points' spread, no graze.
                    let curvature = before - 2.0 * here + after;
                    let vertex = if curvature == 0.0 {
                        here
                    } else {
                        here - (after - before) * (after - before) / (8.0 * curvature)
                    };
                    let spread = (here - before).abs() + (here - after).abs();
                    if side * vertex > -2.0 * spread {
                        cuts.extend(self.graze(m, side, (at(k - 1), before), (at(k + 1), after)));
                    }
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        let rule = gauss_legendre();
        let mut dark = 0.0;
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b - a <= 0.0 {
                continue;
            }
            let [outer, umbra] = self.margins(0.5 * (a + b));
            if outer <= 0.0 {
                continue;
            }
            if umbra > 0.0 {
                dark += b - a;
                continue;
            }
            let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
            dark += half * rule.iter().map(|&(x, w)| w * (1.0 - self.lit(mid + half * x))).sum::<f64>();
        }
        dark / (t1 - t0)
    }

    /// The two roots of margin `m` where, between `start` and `end` (with
    /// its values there, of one sign), it comes to zero and goes back (a
    /// graze, from the side `-side` of zero), if it does: the extremum by
    /// golden-section search, then a root on each side of it.
    fn graze(&self, m: usize, side: f64, (start, gs): (f64, f64), (end, ge): (f64, f64)) -> Vec<f64> {
        let (mut a, mut b) = (start, end);
        let f = |t: f64| side * self.margins(t)[m];
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
        let (mut fc, mut fd) = (f(c), f(d));
        while b - a > EDGE_TOLERANCE_S {
            if fc > fd {
                (b, d, fd) = (d, c, fc);
                c = b - ratio * (b - a);
                fc = f(c);
            } else {
                (a, c, fc) = (c, d, fd);
                d = a + ratio * (b - a);
                fd = f(d);
            }
        }
        let top = 0.5 * (a + b);
        let g = self.margins(top)[m];
        if (g > 0.0) == (gs > 0.0) {
            return Vec::new();
        }
        vec![self.root(m, (start, gs), (top, g)), self.root(m, (top, g), (end, ge))]
    }
}

/// Sets the eclipse fraction of each orbit of `series` (its shadow's mean)
/// from the orbit and the Sun alone (each orbit cut at the shadow's edges,
/// its penumbra by Gauss-Legendre: `ShadowEdges::dark_mean`), for a
/// run with radiation that ended at `end_s`: the run's own is a trapezoid
/// over its steps, which a long step across a penumbra (a slow run's, at a
/// graze) misses. Orbit `i` covers `[i P, (i + 1) P)`, the last one cut at
/// the end. Nothing changes without radiation.
pub fn set_eclipse_fractions(params: &crate::Params, series: &mut crate::stats::PerOrbitSeries, end_s: f64) {
    if !params.switches().radiation {
        return;
    }
    let Some(epoch) = params.epoch() else { return };
    // The Sun without the shape (a model of no facets), as the run's own
    // edges are made.
    let days0 = epoch.julian_date() - crate::sun::J2000_JD;
    let sunlight =
        crate::radiation::RadiationLanes::new(&[], &[], None, false, days0, params.orbit().radius_m);
    let edges = sunlight.shadow_edges(&OrbitLanes::from_orbit(params.orbit()));
    let period = series.period_s;
    for (i, o) in series.orbits.iter_mut().enumerate() {
        let (t0, t1) = (i as f64 * period, ((i + 1) as f64 * period).min(end_s));
        o.shadow.mean = edges.dark_mean(t0, t1) as f32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orbit::{Orbit, OrbitElements};
    use crate::sun::{SunPosition, SunTrack};
    use crate::time::Epoch;

    fn edges(raan_deg: f64) -> (ShadowEdges, f64) {
        let elements = OrbitElements {
            altitude_km: 765.0,
            inclination_deg: 98.4,
            raan0_deg: raan_deg,
            epoch: Some("2013-06-01T00:00:00Z".into()),
            ..OrbitElements::default()
        };
        let orbit = Orbit::new(&elements);
        let jd0 = Epoch::parse("2013-06-01T00:00:00Z").unwrap().julian_date();
        let sun = SunLanes::new(vec![SunTrack::new(jd0 - 2_451_545.0)]);
        let earth = crate::sun::earth_disc(orbit.radius_m);
        (ShadowEdges::new(OrbitLanes::from_orbit(&orbit), sun, earth), jd0)
    }

    /// The lit share at `t` as the conical model gives it (the scalar
    /// formula, the same geometry).
    fn lit(e: &ShadowEdges, jd0: f64, t: f64) -> f64 {
        let p = e.orbit.point(e.orbit.node_angle(t), t);
        let r = p.radial.scale(e.orbit.radius);
        SunPosition::at(jd0 + t / 86_400.0).lit_fraction([r.x, r.y, r.z])
    }

    #[test]
    fn the_edges_are_where_the_lit_share_leaves_one_and_reaches_zero() {
        // Nodes at 22:00 local time (as Envisat's: a third of the orbit in
        // shadow), at 03:30, and at 0 deg right ascension (the paper's,
        // whose beta angle in June is beyond the shadow's reach).
        for raan in [218.5, 300.0, 0.0] {
            let (mut e, jd0) = edges(raan);
            let mut t = 0.0;
            let mut found = Vec::new();
            while t < 3.0 * e.period {
                let (edge, _) = e.after(t);
                if !edge.is_finite() {
                    t = e.until;
                    continue;
                }
                found.push(edge);
                t = edge;
            }
            // Each edge is within a millisecond of a change of the lit
            // share between 1, a fraction and 0, and the share is
            // constant (1 or 0) or strictly between between two edges.
            for &edge in &found {
                let (before, after) = (lit(&e, jd0, edge - 1e-3), lit(&e, jd0, edge + 1e-3));
                let whole = |x: f64| x == 0.0 || x == 1.0;
                assert!(whole(before) != whole(after), "raan {raan}: at {edge} s {before} then {after}");
            }
            if raan == 0.0 {
                assert!(found.is_empty(), "{found:?}");
            } else {
                // Four edges an orbit: into the penumbra, the umbra, and out.
                assert!((found.len() as f64 - 12.0).abs() <= 1.0, "raan {raan}: {} edges", found.len());
                let penumbra = found[1] - found[0];
                assert!(penumbra > 5.0 && penumbra < 60.0, "{penumbra} s");
            }
            // Between the edges the lit share does not change kind.
            for w in found.windows(2) {
                let kinds: std::collections::BTreeSet<u8> = (1..20)
                    .map(|i| w[0] + (w[1] - w[0]) * i as f64 / 20.0)
                    .map(|t| {
                        let x = lit(&e, jd0, t);
                        if x == 1.0 {
                            0
                        } else if x == 0.0 {
                            2
                        } else {
                            1
                        }
                    })
                    .collect();
                assert_eq!(kinds.len(), 1, "raan {raan}: between {} and {}", w[0], w[1]);
            }
        }
    }

    /// The mean hidden share over the first orbit, by the midpoint rule at
    /// 0.2 s (30,000 points) of the scalar conical model.
    fn brute_dark(e: &ShadowEdges, jd0: f64) -> f64 {
        let n = (e.period / 0.2).ceil() as usize;
        let dt = e.period / n as f64;
        (0..n).map(|k| 1.0 - lit(e, jd0, (k as f64 + 0.5) * dt)).sum::<f64>() / n as f64
    }

    #[test]
    fn an_orbit_s_dark_share_is_the_conical_model_s_mean_at_a_graze_too() {
        // Nodes with a long eclipse, none, and between them (by bisection
        // on the brute mean) an orbit that only grazes the shadow, where the
        // run's trapezoid over long steps was 15-30% off.
        for raan in [218.5, 300.0, 0.0, 90.0, 180.0] {
            let (e, jd0) = edges(raan);
            let (exact, brute) = (e.dark_mean(0.0, e.period), brute_dark(&e, jd0));
            assert!((exact - brute).abs() < 2e-6, "raan {raan}: {exact} vs {brute}");
        }
        let (mut lit_raan, mut dark_raan) = (0.0, 300.0);
        let mut graze = None;
        for _ in 0..30 {
            let mid = 0.5 * (lit_raan + dark_raan);
            let (e, jd0) = edges(mid);
            let brute = brute_dark(&e, jd0);
            if brute == 0.0 {
                lit_raan = mid;
            } else {
                dark_raan = mid;
                if brute < 2e-3 {
                    graze = Some((e, brute));
                    break;
                }
            }
        }
        let (e, brute) = graze.expect("an orbit that grazes the shadow");
        let exact = e.dark_mean(0.0, e.period);
        assert!((exact - brute).abs() < 2e-6 + 1e-3 * brute, "a graze: {exact} vs {brute}");
        // Scanned at quarters, the graze lies between two scan points with
        // no change of sign at them: the margin's extremum finds it.
        let coarse = e.dark_mean_scanned(0.0, e.period, 4.0);
        assert!(
            (coarse - brute).abs() < 2e-6 + 1e-3 * brute,
            "a graze, scanned at quarters: {coarse} vs {brute}"
        );
        // Part of an orbit, and an empty interval (the share there).
        let (e, jd0) = edges(218.5);
        let (t0, t1) = (0.3 * e.period, 0.9 * e.period);
        let n = 20_000;
        let dt = (t1 - t0) / n as f64;
        let brute = (0..n).map(|k| 1.0 - lit(&e, jd0, t0 + (k as f64 + 0.5) * dt)).sum::<f64>() / n as f64;
        assert!((e.dark_mean(t0, t1) - brute).abs() < 2e-6, "{} vs {brute}", e.dark_mean(t0, t1));
        assert!((e.dark_mean(t0, t0) - (1.0 - lit(&e, jd0, t0))).abs() < 1e-12);
    }
}
