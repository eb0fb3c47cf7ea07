//! The Sun as a satellite sees it: its direction and distance from a
//! low-precision ephemeris, the solar flux there, and the share of the
//! solar disc that the Earth leaves visible (a conical shadow with umbra
//! and penumbra).
//!
//! Runs with `[model] radiation` take the Sun and the shadow from here in
//! lanes ([`SunLanes`], fitted to [`sun_lanes`], and [`lit_fraction_lanes`])
//! at every stage.
//!
//! - The ephemeris is the Astronomical Almanac's low-precision formula for
//!   the Sun (section C, "Low precision formulas for the Sun"; about 0.01
//!   deg from 1950 to 2050): with n = JD - 2451545.0, the mean longitude
//!   L = 280.460 + 0.9856474 n deg, the mean anomaly g = 357.528 +
//!   0.9856003 n deg, the ecliptic longitude lambda = L + 1.915 sin g +
//!   0.020 sin 2g, zero latitude, the obliquity eps = 23.439 - 4e-7 n, and
//!   the distance R = 1.00014 - 0.01671 cos g - 0.00014 cos 2g AU; the
//!   direction in equatorial axes of date is (cos lambda, cos eps sin
//!   lambda, sin eps sin lambda). The engine's inertial axes are the
//!   equator of date with x to the equinox to this precision (its Earth
//!   rotation angle turns the field under them).
//! - The flux is 1361 W/m^2 (the total solar irradiance at 1 AU; Kopp and
//!   Lean 2011) times (1 AU / R)^2.
//! - The shadow is the conical model (Montenbruck and Gill, Satellite
//!   Orbits, 2000, section 3.4.2): the Sun's and the Earth's discs seen
//!   from the satellite, of apparent radii a = asin(R_sun / |s - r|) and
//!   b = asin(R_E / |r|), their centres c apart; the lit share is 1 outside
//!   contact, 0 in the umbra, 1 - b^2 / a^2 for an Earth disc inside the
//!   Sun's, and otherwise 1 minus the overlap of the two discs over the
//!   Sun's area (circles in the tangent plane; the apparent radii are below
//!   70 deg in LEO, where that is what the model takes). The share is
//!   continuous across the penumbra (about 8 s in LEO), with corners at the
//!   contacts.

use crate::chebyshev::{Nodes, SegmentLanes, Slots, Track, series};
use crate::constants::EARTH_RADIUS_M;
use crate::lanes::{Real, V3};
use crate::trig::{atan2, sin_cos};

/// The Julian date of J2000.0, from which the formula counts its days.
pub const J2000_JD: f64 = 2_451_545.0;

/// The astronomical unit, m (IAU 2012).
pub const ASTRONOMICAL_UNIT_M: f64 = 1.495_978_707e11;

/// The solar radius, m (IAU 2015 nominal).
pub const SUN_RADIUS_M: f64 = 6.957e8;

/// The total solar irradiance at 1 AU, W/m^2.
pub const SOLAR_IRRADIANCE_W_M2: f64 = 1361.0;

/// Where the Sun is: its unit direction from the Earth's centre in the
/// engine's inertial axes, and its distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunPosition {
    /// Unit vector to the Sun.
    pub direction: [f64; 3],
    /// Distance, m.
    pub distance_m: f64,
}

impl SunPosition {
    /// The Sun at the Julian date `jd` (UTC; the 69 s to TT are 3e-4 deg of
    /// the Sun's motion, below the formula's 0.01 deg): [`sun_lanes`] on
    /// one lane, the formula the runs use.
    pub fn at(jd: f64) -> Self {
        let (direction, distance_m) = sun_lanes(jd - J2000_JD);
        SunPosition { direction: [direction.x, direction.y, direction.z], distance_m }
    }

    /// The Sun's position vector from the Earth's centre, m.
    pub fn position(&self) -> [f64; 3] {
        self.direction.map(|x| x * self.distance_m)
    }

    /// The solar flux at the distance `distance_m` from the Sun, W/m^2.
    pub fn flux_at(distance_m: f64) -> f64 {
        SOLAR_IRRADIANCE_W_M2 * (ASTRONOMICAL_UNIT_M / distance_m).powi(2)
    }

    /// The lit share of the solar disc (0 to 1) seen from the inertial
    /// position `r` (m) of a satellite, with the Earth a sphere of the
    /// engine's radius: the conical shadow.
    pub fn lit_fraction(&self, r: [f64; 3]) -> f64 {
        let s = self.position();
        let to_sun = [s[0] - r[0], s[1] - r[1], s[2] - r[2]];
        let (ds, dr) = (norm(to_sun), norm(r));
        let a = (SUN_RADIUS_M / ds).asin();
        let b = (EARTH_RADIUS_M / dr).min(1.0).asin();
        // The angle between the Sun's centre and the Earth's (along -r).
        let cos_c = -(r[0] * to_sun[0] + r[1] * to_sun[1] + r[2] * to_sun[2]) / (dr * ds);
        let c = cos_c.clamp(-1.0, 1.0).acos();
        disc_visible(a, b, c)
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The share of a disc of radius `a` left visible by a disc of radius `b`
/// whose centre is `c` from its own (all as angles, in the plane).
fn disc_visible(a: f64, b: f64, c: f64) -> f64 {
    if c >= a + b {
        return 1.0;
    }
    if c <= b - a {
        return 0.0;
    }
    if c <= a - b {
        return 1.0 - (b * b) / (a * a);
    }
    let x = (c * c + a * a - b * b) / (2.0 * c);
    let y = (a * a - x * x).max(0.0).sqrt();
    let overlap =
        a * a * (x / a).clamp(-1.0, 1.0).acos() + b * b * ((c - x) / b).clamp(-1.0, 1.0).acos() - c * y;
    (1.0 - overlap / (std::f64::consts::PI * a * a)).clamp(0.0, 1.0)
}

/// The Sun's unit direction and distance (m) from the Earth's centre,
/// `days` after J2000.0 (JD 2451545.0), lane by lane: the Almanac's
/// formula of the module's documentation, with despin's own sine and
/// cosine so that every lane computes the scalar bits.
#[inline(always)]
pub(crate) fn sun_lanes<R: Real>(days: R) -> (V3<R>, R) {
    let deg = R::splat(std::f64::consts::PI / 180.0);
    let l = (R::splat(280.460) + R::splat(0.985_647_4) * days) * deg;
    let g = (R::splat(357.528) + R::splat(0.985_600_3) * days) * deg;
    let (sin_g, cos_g) = sin_cos(g);
    let sin_2g = R::splat(2.0) * sin_g * cos_g;
    let cos_2g = cos_g * cos_g - sin_g * sin_g;
    let lambda = l + R::splat(1.915f64.to_radians()) * sin_g + R::splat(0.020f64.to_radians()) * sin_2g;
    let eps = (R::splat(23.439) - R::splat(4.0e-7) * days) * deg;
    let (sin_l, cos_l) = sin_cos(lambda);
    let (sin_e, cos_e) = sin_cos(eps);
    let au = R::splat(1.000_14) - R::splat(0.016_71) * cos_g - R::splat(0.000_14) * cos_2g;
    (V3::new(cos_l, cos_e * sin_l, sin_e * sin_l), au * R::splat(ASTRONOMICAL_UNIT_M))
}

/// The days a segment of a run's Sun lasts ([`SunTrack`]).
pub const SUN_SEGMENT_DAYS: f64 = 0.25;

/// Chebyshev terms per segment of a run's Sun. A quarter day is 1/1461 of
/// the Sun's year, so four terms leave the fit within the formula's own
/// rounding (1e-13 of the distance, tested); six on a day do as well,
/// with two more terms a stage.
pub const SUN_TERMS: usize = 4;

fn sun_nodes() -> &'static Nodes<SUN_TERMS> {
    static NODES: std::sync::OnceLock<Nodes<SUN_TERMS>> = std::sync::OnceLock::new();
    NODES.get_or_init(Nodes::new)
}

/// One run's Sun: the vector from the Earth's centre to the Sun (m,
/// inertial axes) on segments of [`SUN_SEGMENT_DAYS`] from the run's
/// start, each fitted by Chebyshev interpolation at [`SUN_TERMS`] nodes
/// of [`sun_lanes`]. The Sun moves a degree a day: a stage evaluates three
/// short polynomials instead of three sines and cosines, and every lane
/// keeps the scalar bits (its segments are a function of its run alone).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SunTrack {
    /// Days from J2000.0 to the run's start.
    days0: f64,
    slots: Slots<SUN_TERMS, 3>,
}

impl SunTrack {
    /// The Sun of a run that starts `days0` days after J2000.0.
    pub(crate) fn new(days0: f64) -> Self {
        SunTrack { days0, slots: Slots::new() }
    }

    /// Days from J2000.0 to the run's start.
    pub(crate) fn days0(&self) -> f64 {
        self.days0
    }
}

impl Track<SUN_TERMS, 3> for SunTrack {
    fn length(&self) -> f64 {
        SUN_SEGMENT_DAYS * crate::constants::SECONDS_PER_DAY
    }

    #[inline(always)]
    fn segment<R: Real>(&mut self, k: f64) -> &[[f64; SUN_TERMS]; 3] {
        if !self.slots.holds(k) {
            let nodes = sun_nodes();
            let half = 0.5 * self.length();
            let mut samples = [[0.0; SUN_TERMS]; 3];
            for (j, x) in nodes.x.iter().enumerate() {
                let t = (2.0 * k + 1.0 + x) * half;
                let (d, r) = sun_lanes(self.days0 + t * (1.0 / crate::constants::SECONDS_PER_DAY));
                for (c, along) in [d.x, d.y, d.z].into_iter().enumerate() {
                    samples[c][j] = along * r;
                }
            }
            self.slots.keep(k, samples.map(|f| nodes.coefficients(&f)));
        }
        self.slots.get(k)
    }
}

/// The Sun of a batch's runs, lane by lane.
#[derive(Clone, Debug)]
pub(crate) struct SunLanes<R>(SegmentLanes<SunTrack, R, SUN_TERMS, 3>);

impl<R> PartialEq for SunLanes<R> {
    /// The same starts (the segments held are a cache).
    fn eq(&self, other: &Self) -> bool {
        self.0.runs().iter().map(SunTrack::days0).eq(other.0.runs().iter().map(SunTrack::days0))
    }
}

impl<R: Real> SunLanes<R> {
    /// Lane `i` the run `runs[i]`.
    pub(crate) fn new(runs: Vec<SunTrack>) -> Self {
        SunLanes(SegmentLanes::new(runs))
    }

    /// The runs, lane by lane.
    pub(crate) fn runs(&self) -> Vec<SunTrack> {
        self.0.runs().clone()
    }

    /// The vector from the Earth's centre to the Sun, m, inertial axes, at
    /// `t` seconds from each lane's start.
    #[inline(always)]
    pub(crate) fn vector(&self, t: R) -> V3<R> {
        let (g, t) = self.0.at(t);
        let c = &g.coefficients;
        V3::new(series(&c[0], &t), series(&c[1], &t), series(&c[2], &t))
    }
}

/// The largest apparent radius of the Sun where it matters, near the
/// Earth's disc, rounded up: there the satellite is farther from the Sun
/// than the Earth's centre, so the Sun's disc is at most asin(R_sun / the
/// perihelion's 0.98329 AU) = 4.730e-3 rad; this is asin(R_sun / 0.98 AU)
/// (also the bound anywhere below 4e8 m), 1.6e-5 rad above it.
const SUN_RADIUS_MAX_RAD: f64 = 4.746e-3;

/// The Earth's apparent radius from a distance `r` (m) from its centre:
/// `(sin b, cos b, b, cos(b + a_max), cos(b - a_max))`, the constants of
/// [`lit_fraction_lanes`] for a circular orbit: the cosines of the angle
/// from the Earth's centre to the Sun's below which the Sun's disc is clear
/// of the Earth's, and above which it is hidden behind it, wherever the Sun
/// is (a_max its largest apparent radius).
pub fn earth_disc(r: f64) -> (f64, f64, f64, f64, f64) {
    let sin_b = (EARTH_RADIUS_M / r).min(1.0);
    let b = sin_b.asin();
    (sin_b, (1.0 - sin_b * sin_b).sqrt(), b, (b + SUN_RADIUS_MAX_RAD).cos(), (b - SUN_RADIUS_MAX_RAD).cos())
}

/// `acos(u)` for u in [-1, 1] (clamped), lane by lane.
#[inline(always)]
fn acos_lanes<R: Real>(u: R) -> R {
    let one = R::splat(1.0);
    let u = -(-u.max(-one)).max(-one);
    atan2((one - u * u).max(R::splat(0.0)).sqrt(), u)
}

/// The conical shadow's tests ([`lit_fraction_lanes`]): the Sun's apparent
/// radius a (`sin_a`, `cos_a`), the cosine of the angle c between the
/// Sun's centre and the Earth's, and the cosines `cos(a + b)` at or below
/// which `cos c` is full light and `cos(b - a)` from which it is the umbra.
/// The shadow's edges ([`crate::eclipse`]) are the roots of the same two.
pub(crate) struct ShadowTests<R> {
    pub(crate) sin_a: R,
    pub(crate) cos_a: R,
    pub(crate) cos_c: R,
    pub(crate) lit_to: R,
    pub(crate) dark_from: R,
}

impl<R: Real> ShadowTests<R> {
    /// The tests for `toward` = -r . s (the satellite at r, the Sun at s
    /// from it), `r_ds` = |r| |s|, `ds` = |s| and the Earth's disc
    /// `(sin b, cos b)`.
    #[inline(always)]
    pub(crate) fn of(toward: R, r_ds: R, ds: R, sin_b: R, cos_b: R) -> Self {
        let sin_a = R::splat(SUN_RADIUS_M) / ds;
        let cos_a = (R::splat(1.0) - sin_a * sin_a).sqrt();
        ShadowTests {
            sin_a,
            cos_a,
            cos_c: toward / r_ds,
            lit_to: cos_a * cos_b - sin_a * sin_b,
            dark_from: cos_a * cos_b + sin_a * sin_b,
        }
    }
}

/// The lit share of the solar disc, lane by lane, for a satellite at
/// `position` (m, inertial, `r` from the Earth's centre) with the Sun at
/// `to_sun` from it (m, `ds` its length): the conical model of
/// [`SunPosition::lit_fraction`], with the Earth's disc from
/// [`earth_disc`].
///
/// A Sun clear of the Earth's disc whatever its apparent size is told
/// without a division (`-r . s <= cos(b + a_max) |r| |s|`), and so is one
/// hidden behind it whatever its size (`-r . s >= cos(b - a_max) |r| |s|`):
/// a batch whose lanes are each one or the other needs no more. Then full
/// light and the umbra are told apart by cosines alone (`c >= a + b` is
/// `cos c <= cos(a + b)`), and a batch all lit or all dark needs no angle;
/// only a batch with a lane in the penumbra, or within a_max's margin of
/// it, computes the discs' overlap. The lanes take the Earth's disc larger
/// than the Sun's (b > a: any orbit below the umbra's tip, 1.4 million km),
/// so the annular case is not theirs.
#[inline(always)]
pub(crate) fn lit_fraction_lanes<R: Real>(
    position: V3<R>,
    r: R,
    to_sun: V3<R>,
    ds: R,
    earth: (R, R, R, R, R),
) -> R {
    let (sin_b, cos_b, b, clear, hidden) = earth;
    let one = R::splat(1.0);
    let zero = R::splat(0.0);
    let toward = -position.dot(to_sun);
    let r_ds = r * ds;
    let surely_lit = toward.le_bits(clear * r_ds);
    if surely_lit == R::ALL {
        return one;
    }
    // Some lanes lit and the rest in the umbra, whatever the Sun's size
    // (the common case of lanes at other places on their orbits): the
    // umbra's test below would say the same, with margins far above
    // rounding (a_max is above the Sun's apparent radius by 1.6e-5 rad or
    // more near the Earth's disc).
    let surely_dark = (hidden * r_ds).le_bits(toward);
    if surely_lit | surely_dark == R::ALL {
        return R::blend(surely_lit, zero, one);
    }
    let ShadowTests { sin_a, cos_a, cos_c, lit_to, dark_from } =
        ShadowTests::of(toward, r_ds, ds, sin_b, cos_b);
    let lit = cos_c.le_bits(lit_to);
    if lit == R::ALL {
        return one;
    }
    let dark = dark_from.le_bits(cos_c) & !lit;
    if dark == R::ALL {
        return zero;
    }
    let a = atan2(sin_a, cos_a);
    let c = acos_lanes(cos_c);
    let x = (c * c + a * a - b * b) / (R::splat(2.0) * c);
    let y = (a * a - x * x).max(zero).sqrt();
    let overlap = a * a * acos_lanes(x / a) + b * b * acos_lanes((c - x) / b) - c * y;
    let share = (one - overlap / (R::splat(std::f64::consts::PI) * a * a)).max(zero);
    let share = -(-share).max(-one);
    R::blend(lit, R::blend(dark, share, zero), one)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::time::Epoch;

    fn sun(utc: &str) -> SunPosition {
        SunPosition::at(Epoch::parse(utc).unwrap().julian_date())
    }

    /// Declination and right ascension, deg.
    fn dec_ra(s: &SunPosition) -> (f64, f64) {
        let [x, y, z] = s.direction;
        (z.asin().to_degrees(), y.atan2(x).to_degrees().rem_euclid(360.0))
    }

    #[test]
    fn the_ephemeris_gives_the_published_equinox_solstices_and_apsides() {
        // USNO's 2013 seasons: March equinox 20 March 11:02 UT, June
        // solstice 21 June 05:04 UT, December solstice 21 December 17:11 UT.
        let (dec, ra) = dec_ra(&sun("2013-03-20T11:02:00Z"));
        assert!(dec.abs() < 0.01 && (ra.min(360.0 - ra)) < 0.02, "equinox: dec {dec}, ra {ra}");
        // At a solstice the declination is the obliquity (23.4375 deg in
        // 2013) and the right ascension 90 or 270 deg.
        let (dec, ra) = dec_ra(&sun("2013-06-21T05:04:00Z"));
        assert!((dec - 23.4375).abs() < 0.01 && (ra - 90.0).abs() < 0.02, "June: dec {dec}, ra {ra}");
        let (dec, ra) = dec_ra(&sun("2013-12-21T17:11:00Z"));
        assert!((dec + 23.4375).abs() < 0.01 && (ra - 270.0).abs() < 0.02, "December: dec {dec}, ra {ra}");
        // Perihelion 2 January 2013 (0.983293 AU), aphelion 5 July 2013
        // (1.016717 AU).
        let au = |s: SunPosition| s.distance_m / ASTRONOMICAL_UNIT_M;
        assert!((au(sun("2013-01-02T04:38:00Z")) - 0.983_293).abs() < 1e-4);
        assert!((au(sun("2013-07-05T14:44:00Z")) - 1.016_717).abs() < 1e-4);
        // The flux there: 1361 W/m^2 at 1 AU, 3.4% more at perihelion.
        let flux = SunPosition::flux_at(0.983_293 * ASTRONOMICAL_UNIT_M);
        assert!((flux / 1361.0 - 1.0 / 0.983_293f64.powi(2)).abs() < 1e-12 && (flux - 1407.6).abs() < 0.1);
    }

    #[test]
    fn the_shadow_is_full_light_umbra_and_a_continuous_penumbra() {
        let s = sun("2013-03-20T11:02:00Z");
        let d = s.direction;
        let r0 = EARTH_RADIUS_M + 700e3;
        // Toward the Sun: lit; straight behind the Earth: umbra.
        assert_eq!(s.lit_fraction(d.map(|x| x * r0)), 1.0);
        assert_eq!(s.lit_fraction(d.map(|x| -x * r0)), 0.0);
        // Along a circle in the plane of the Sun and the z axis, through
        // shadow entry: the share falls from 1 to 0 monotonically, over
        // the penumbra's few seconds of a 700 km orbit.
        let (n, period) =
            (20_000, 2.0 * std::f64::consts::PI * (r0.powi(3) / crate::constants::MU_EARTH).sqrt());
        let perpendicular = {
            let z = [0.0, 0.0, 1.0];
            let dz = d[2];
            let v = [z[0] - dz * d[0], z[1] - dz * d[1], z[2] - dz * d[2]];
            let m = norm(v);
            v.map(|x| x / m)
        };
        let mut last = 1.0;
        let (mut first_partial, mut first_dark) = (None, None);
        for k in 0..n {
            // From the subsolar point over the pole to the antisolar point.
            let u = std::f64::consts::PI * k as f64 / n as f64;
            let r: [f64; 3] = std::array::from_fn(|i| r0 * (u.cos() * d[i] + u.sin() * perpendicular[i]));
            let lit = s.lit_fraction(r);
            assert!((0.0..=1.0).contains(&lit) && lit <= last + 1e-12, "at {u}: {lit} after {last}");
            if lit < 1.0 && first_partial.is_none() {
                first_partial = Some(u);
            }
            if lit == 0.0 && first_dark.is_none() {
                first_dark = Some(u);
            }
            last = lit;
        }
        let seconds = (first_dark.unwrap() - first_partial.unwrap()) / std::f64::consts::TAU * period;
        assert!((5.0..15.0).contains(&seconds), "penumbra {seconds} s");
    }

    #[test]
    fn the_lanes_shadow_is_the_conical_model_and_every_lane_gives_the_scalar_bits() {
        use crate::lanes::Lanes;
        let s = sun("2013-03-20T11:02:00Z");
        let d = s.direction;
        let r0 = EARTH_RADIUS_M + 700e3;
        let earth = earth_disc(r0);
        // A circle of radius r0 through the Sun's direction and the pole.
        let e = {
            let v = [-d[2] * d[0], -d[2] * d[1], 1.0 - d[2] * d[2]];
            let m = norm(v);
            v.map(|x| x / m)
        };
        let point = |u: f64| -> [f64; 3] { std::array::from_fn(|i| r0 * (u.cos() * d[i] + u.sin() * e[i])) };
        let (mut partial, mut points) = (0, Vec::new());
        // Across shadow entry, finely, and a few points lit and dark.
        for k in 0..4000 {
            points.push(1.9 + 0.0004 * k as f64 / 4.0);
        }
        points.extend([0.0, 1.0, 3.1, 4.0]);
        for &u in &points {
            let r = point(u);
            let position = V3::new(r[0], r[1], r[2]);
            let sp = s.position();
            let to_sun = V3::new(sp[0] - r[0], sp[1] - r[1], sp[2] - r[2]);
            let lanes = lit_fraction_lanes(position, r0, to_sun, to_sun.dot(to_sun).sqrt(), earth);
            let exact = s.lit_fraction(r);
            // The two evaluations differ by up to 2e-8 of the Sun's light
            // at the umbra's edge (the overlap there is the difference of
            // terms 100 times larger, from other arc functions): a torque
            // wrong by 2e-8 of itself for about a second an orbit.
            assert!((lanes - exact).abs() < 1e-7, "at {u}: {lanes} vs {exact}");
            partial += (lanes > 0.0 && lanes < 1.0) as usize;
        }
        assert!(partial > 10, "the points cross the penumbra: {partial}");
        // Eight lanes at once (lit, dark and penumbra side by side), and
        // lanes lit and dark with none in the penumbra (told apart without
        // the overlap).
        let mixed = [0.0, 3.1, 1.0, 4.0, 0.5, 3.0, 1.5, 3.5];
        for chunk in points.chunks_exact(8).step_by(37).chain([&mixed[..]]) {
            let rs: Vec<[f64; 3]> = chunk.iter().map(|&u| point(u)).collect();
            let sp = s.position();
            let l = |f: &dyn Fn(usize) -> f64| Lanes::<8>(std::array::from_fn(f));
            let position = V3::new(l(&|i| rs[i][0]), l(&|i| rs[i][1]), l(&|i| rs[i][2]));
            let to_sun =
                V3::new(l(&|i| sp[0] - rs[i][0]), l(&|i| sp[1] - rs[i][1]), l(&|i| sp[2] - rs[i][2]));
            let disc = (
                Lanes::<8>::splat(earth.0),
                Lanes::<8>::splat(earth.1),
                Lanes::<8>::splat(earth.2),
                Lanes::<8>::splat(earth.3),
                Lanes::<8>::splat(earth.4),
            );
            let lit =
                lit_fraction_lanes(position, Lanes::<8>::splat(r0), to_sun, to_sun.dot(to_sun).sqrt(), disc);
            for (i, r) in rs.iter().enumerate() {
                let to_sun = V3::new(sp[0] - r[0], sp[1] - r[1], sp[2] - r[2]);
                let one = lit_fraction_lanes(
                    V3::new(r[0], r[1], r[2]),
                    r0,
                    to_sun,
                    to_sun.dot(to_sun).sqrt(),
                    earth,
                );
                assert_eq!(lit.0[i].to_bits(), one.to_bits(), "lane {i}");
            }
            if chunk == mixed {
                assert_eq!(
                    lit.0.map(|x| x.to_bits()),
                    [1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0].map(f64::to_bits)
                );
            }
        }
    }

    #[test]
    fn the_overlap_is_the_discs_area_and_an_earth_inside_the_sun_is_annular() {
        // Against counting points of the Sun's disc outside the Earth's.
        let (a, b) = (0.3, 0.5);
        for c in [0.25, 0.4, 0.55, 0.7] {
            let m = 800;
            let (mut inside, mut visible) = (0, 0);
            for i in 0..m {
                for j in 0..m {
                    let (x, y) = (
                        a * (2.0 * (i as f64 + 0.5) / m as f64 - 1.0),
                        a * (2.0 * (j as f64 + 0.5) / m as f64 - 1.0),
                    );
                    if x * x + y * y <= a * a {
                        inside += 1;
                        visible += (((x - c).powi(2) + y * y) > b * b) as usize;
                    }
                }
            }
            let counted = visible as f64 / inside as f64;
            assert!(
                (disc_visible(a, b, c) - counted).abs() < 2e-3,
                "c {c}: {} vs {counted}",
                disc_visible(a, b, c)
            );
        }
        assert_eq!(disc_visible(0.5, 0.2, 0.1), 1.0 - 0.04 / 0.25);
        assert_eq!(disc_visible(0.5, 0.2, 0.8), 1.0);
        assert_eq!(disc_visible(0.2, 0.5, 0.1), 0.0);
        // Far behind the Earth (1e10 m, past the umbra's tip at 1.4e9 m),
        // the Earth's disc is inside the Sun's: an annular eclipse.
        let s = sun("2013-03-20T11:02:00Z");
        let lit = s.lit_fraction(s.direction.map(|x| -x * 1e10));
        let (a, b) = ((SUN_RADIUS_M / (s.distance_m + 1e10)).asin(), (EARTH_RADIUS_M / 1e10).asin());
        assert!((lit - (1.0 - b * b / (a * a))).abs() < 1e-9, "{lit}");
    }

    #[test]
    fn a_run_s_sun_is_the_formula_to_rounding_across_its_segments_and_in_lanes() {
        use crate::lanes::Lanes;
        // Runs starting at three epochs (one before J2000), sampled over
        // 40 days at times that are not nodes, going back across segment
        // boundaries as a step's stages do.
        let mut worst: f64 = 0.0;
        for days0 in [-3652.5 + 0.37, 4900.25, 9130.75] {
            let sun = SunLanes::<f64>::new(vec![SunTrack::new(days0)]);
            for i in 0..4000 {
                let t = (i as f64 * 863.3 + 0.51) * if i % 7 == 3 { 0.999 } else { 1.0 };
                let v = sun.vector(t);
                let (d, r) = sun_lanes(days0 + t * (1.0 / crate::constants::SECONDS_PER_DAY));
                for (got, want) in [v.x, v.y, v.z].into_iter().zip([d.x * r, d.y * r, d.z * r]) {
                    worst = worst.max((got - want).abs());
                }
            }
        }
        // 1.5e11 m to within 5 cm, 3e-13 of it: the formula's own
        // rounding, whose angles reach hundreds of radians (its mean
        // longitude at 9130 days is 162 rad, known to 3e-14 rad).
        assert!(worst < 0.05, "{worst} m");
        // Eight runs in lanes, each its own scalar bits.
        let days: [f64; 8] = std::array::from_fn(|i| 5000.0 + 37.3 * i as f64);
        let lanes = SunLanes::<Lanes<8>>::new(days.iter().map(|&d| SunTrack::new(d)).collect());
        let single: Vec<SunLanes<f64>> =
            days.iter().map(|&d| SunLanes::new(vec![SunTrack::new(d)])).collect();
        for k in 0..300 {
            let t: [f64; 8] =
                std::array::from_fn(|i| (k as f64 * 3600.0 + 100.0 * i as f64) * (1.0 + 0.01 * i as f64));
            let v = lanes.vector(Lanes(t));
            for (i, s) in single.iter().enumerate() {
                let one = s.vector(t[i]);
                assert_eq!(
                    [v.x.0[i], v.y.0[i], v.z.0[i]].map(f64::to_bits),
                    [one.x, one.y, one.z].map(f64::to_bits)
                );
            }
        }
    }
}
