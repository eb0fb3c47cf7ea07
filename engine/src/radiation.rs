//! Radiation force and torque on a faceted shape: solar radiation pressure
//! on flat facets that absorb, reflect specularly and reflect diffusely,
//! and optionally the recoil of the absorbed light re-emitted as heat
//! (Lambertian and instantaneous, from a front and a back of their own
//! emissivities: the YORP part).
//!
//! Runs with `[model] radiation` take the torque from [`RadiationLanes`],
//! the same law folded into per-facet coefficients, with the Sun and the
//! Earth's shadow of [`crate::sun`]. With `self_shadowing` each facet's
//! area is taken times the lit share that the rest of the body leaves it
//! ([`crate::shadow`]); without, every facet whose front faces the Sun is
//! lit whole.
//!
//! The law is the flat plate's (Montenbruck and Gill, Satellite Orbits,
//! 2000, eq. 3.73; D-SPOSE's `srp_force`): with P the radiation pressure
//! (flux / c), A the facet's area, n its outward unit normal, s the unit
//! vector to the Sun and cos(theta) = n . s > 0, the fractions absorbed
//! (rho_a), reflected specularly (rho_s) and diffusely (rho_d) summing to 1,
//!
//! `F = -P A cos(theta) [(1 - rho_s) s + 2 (rho_s cos(theta) + rho_d / 3) n]`.
//!
//! Thermal re-emission: the absorbed power P c A cos(theta) rho_a leaves
//! the plate again as heat, a share eps_f / (eps_f + eps_b) from the front
//! and the rest from the back, each Lambertian (a recoil of 2/3 of its
//! power over c along the normal), so
//!
//! `F_th = -(2/3) P A cos(theta) rho_a (eps_f - eps_b) / (eps_f + eps_b) n`.
//!
//! The torque about the centre of mass is the facet's centroid (relative to
//! the centre of mass) crossed with its force, summed over the facets.

/// The speed of light, m/s.
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;

use serde::{Deserialize, Serialize};

use crate::lanes::{M3, Real, V3};
use crate::orbit::OrbitPoint;

/// One flat facet, in body axes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Facet {
    /// Area, m^2.
    pub area_m2: f64,
    /// Outward unit normal (the front).
    pub normal: [f64; 3],
    /// Centroid relative to the centre of mass, m.
    pub centroid_m: [f64; 3],
    /// Fraction absorbed.
    pub absorbed: f64,
    /// Fraction reflected specularly.
    pub specular: f64,
    /// Fraction reflected diffusely.
    pub diffuse: f64,
    /// Emissivities of the front and the back, for the thermal part (both 0:
    /// no thermal re-emission).
    pub emissivity: (f64, f64),
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl Facet {
    /// The radiation force on the facet, N, under pressure `pressure_pa`
    /// (flux / c, times the lit share) from the unit direction `sun` to the
    /// Sun (body axes); with `thermal`, the re-emission's recoil too.
    pub fn force(&self, sun: [f64; 3], pressure_pa: f64, thermal: bool) -> [f64; 3] {
        let cos = dot(self.normal, sun);
        if cos <= 0.0 {
            return [0.0; 3];
        }
        let scale = pressure_pa * self.area_m2 * cos;
        let mut along_normal = 2.0 * (self.specular * cos + self.diffuse / 3.0);
        let (front, back) = self.emissivity;
        if thermal && front + back > 0.0 {
            along_normal += 2.0 / 3.0 * self.absorbed * (front - back) / (front + back);
        }
        std::array::from_fn(|i| -scale * ((1.0 - self.specular) * sun[i] + along_normal * self.normal[i]))
    }
}

impl Facet {
    /// Why the facet cannot exist, if it cannot: a number that is not
    /// finite, an area that is not positive, a normal that is not a unit
    /// vector (within 1e-6), fractions outside 0..1 or not summing to 1
    /// (within 1e-6), emissivities outside 0..1.
    pub fn check(&self) -> Result<(), String> {
        let numbers = [
            self.area_m2,
            self.normal[0],
            self.normal[1],
            self.normal[2],
            self.centroid_m[0],
            self.centroid_m[1],
            self.centroid_m[2],
            self.absorbed,
            self.specular,
            self.diffuse,
            self.emissivity.0,
            self.emissivity.1,
        ];
        if !numbers.iter().all(|x| x.is_finite()) {
            return Err("every value must be a finite number".into());
        }
        if self.area_m2 <= 0.0 {
            return Err(format!("the area must be positive, got {} m^2", self.area_m2));
        }
        let n = dot(self.normal, self.normal).sqrt();
        if (n - 1.0).abs() > 1e-6 {
            return Err(format!("the normal must be a unit vector, got one of length {n}"));
        }
        let fractions = [self.absorbed, self.specular, self.diffuse];
        if fractions.iter().any(|f| !(0.0..=1.0).contains(f)) {
            return Err(format!(
                "the absorbed, specular and diffuse fractions must be within 0..1, got {fractions:?}"
            ));
        }
        let sum: f64 = fractions.iter().sum();
        if (sum - 1.0).abs() > 1e-6 {
            return Err(format!("the absorbed, specular and diffuse fractions must sum to 1, got {sum}"));
        }
        let (front, back) = self.emissivity;
        if !(0.0..=1.0).contains(&front) || !(0.0..=1.0).contains(&back) {
            return Err(format!("emissivities must be within 0..1, got front {front}, back {back}"));
        }
        Ok(())
    }
}

/// The curved side of a circular cylinder, smooth (the limit of a prism of
/// ever more side facets), with the centre of mass on its axis: a rocket
/// body's shell. Lit over the half that faces the Sun, its force and torque
/// have a closed form (docs/model.md, "A smooth cylinder"): with `a` the
/// axis, `s` the unit vector to the Sun, `u = a . s`, the lit half's
/// projected width `2 R |p|`, `|p| = sqrt(1 - u^2)`, and the side's middle
/// at `gamma a` from the centre of mass,
///
/// `T = -P (a x s) [gamma R L (2 + 2 rho_s / 3) |p| + gamma R L (pi / 2) rho_d'
///      - (pi / 2) (1 - rho_s) R^2 L u]`
///
/// with `rho_d' = 2 rho_d / 3` plus the thermal recoil's `(2/3) rho_a` when
/// the side emits (its inside, facing the body, emits nothing). The caps
/// are flat facets.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CylinderSide {
    /// The axis, a unit vector in body axes.
    pub axis: [f64; 3],
    /// The side's middle from the centre of mass, along `axis`, m.
    pub offset_m: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Length, m.
    pub length_m: f64,
    /// Fraction absorbed.
    pub absorbed: f64,
    /// Fraction reflected specularly.
    pub specular: f64,
    /// Fraction reflected diffusely.
    pub diffuse: f64,
    /// The outside's emissivity, for the thermal part (0: none).
    pub emissivity: f64,
}

impl CylinderSide {
    /// Why the side cannot exist, if it cannot: the facet's checks (finite
    /// numbers, a unit axis, optics within 0..1 summing to 1), and a
    /// positive radius and length.
    pub fn check(&self) -> Result<(), String> {
        if !(self.radius_m.is_finite()
            && self.radius_m > 0.0
            && self.length_m.is_finite()
            && self.length_m > 0.0)
        {
            return Err(format!(
                "the radius and length must be positive, got {} m and {} m",
                self.radius_m, self.length_m
            ));
        }
        self.as_facet().check().map_err(|e| e.replace("normal", "axis"))
    }

    /// The side's numbers as a facet's, for the checks they share.
    fn as_facet(&self) -> Facet {
        Facet {
            area_m2: 1.0,
            normal: self.axis,
            centroid_m: [0.0, 0.0, self.offset_m],
            absorbed: self.absorbed,
            specular: self.specular,
            diffuse: self.diffuse,
            emissivity: (self.emissivity, 0.0),
        }
    }

    /// The closed form's three coefficients: `[e1, e0, eu]` with the torque
    /// `-P (a x s) (e1 |p| + e0 - eu u)` (N m per Pa).
    fn coefficients(&self, thermal: bool) -> [f64; 3] {
        let (r, l, gamma) = (self.radius_m, self.length_m, self.offset_m);
        let half_pi = std::f64::consts::FRAC_PI_2;
        let diffuse = 2.0 * self.diffuse / 3.0 + heat(&self.as_facet(), thermal);
        [
            gamma * r * l * (2.0 + 2.0 * self.specular / 3.0),
            gamma * r * l * half_pi * diffuse,
            half_pi * (1.0 - self.specular) * r * r * l,
        ]
    }

    /// The radiation torque on the side about the centre of mass (N m),
    /// in the axes of `axis` and `sun`, under pressure `pressure_pa`.
    pub fn torque(&self, sun: [f64; 3], pressure_pa: f64, thermal: bool) -> [f64; 3] {
        let turning = SideLanes::of(self, thermal).turning(V3::splat(self.axis), V3::splat(sun));
        [turning.x, turning.y, turning.z].map(|x| -pressure_pa * x)
    }
}

/// The radiation force (N) and the torque about the centre of mass (N m)
/// on `facets`, body axes, for the unit direction `sun` to the Sun (body
/// axes) and the radiation pressure `pressure_pa`.
pub fn force_and_torque(
    facets: &[Facet],
    sun: [f64; 3],
    pressure_pa: f64,
    thermal: bool,
) -> ([f64; 3], [f64; 3]) {
    let (mut force, mut torque) = ([0.0; 3], [0.0; 3]);
    for f in facets {
        let df = f.force(sun, pressure_pa, thermal);
        let dt = cross(f.centroid_m, df);
        for i in 0..3 {
            force[i] += df[i];
            torque[i] += dt[i];
        }
    }
    (force, torque)
}

/// One facet in lanes, with the law folded in: the torque of a lit facet
/// is `-P cos [incident (c x s) + (specular cos + diffuse) (c x n)]`. The
/// self-shadowing path's, which needs each facet's own share.
#[derive(Clone, Debug, PartialEq)]
struct FacetLanes<R> {
    normal: V3<R>,
    centroid: V3<R>,
    /// The centroid crossed with the normal, m.
    lever: V3<R>,
    /// A (1 - rho_s), m^2.
    incident: R,
    /// 2 A rho_s, m^2.
    specular: R,
    /// A (2 rho_d / 3 + the thermal recoil), m^2.
    diffuse: R,
}

/// The facets that face one way with the same optics, summed (without
/// self-shadowing, where every such facet is lit alike): lit, their torque
/// is `-P cos [incident x s + (specular cos + diffuse) lever]`, the sum of
/// their facets' torques. A box's faces cut into triangles, or a panel cut
/// into strips, cost a stage what one facet does.
#[derive(Clone, Debug, PartialEq)]
struct GroupLanes<R> {
    normal: V3<R>,
    /// The sum of A (1 - rho_s) c, m^3.
    incident: V3<R>,
    /// The sum of A (c x n), m^3.
    lever: V3<R>,
    /// 2 rho_s.
    specular: R,
    /// 2 rho_d / 3 + the thermal recoil.
    diffuse: R,
}

/// A smooth cylinder's side in lanes ([`CylinderSide`]): its torque is
/// `-P (a x s) (e1 |p| + e0 - eu u)`.
#[derive(Clone, Debug, PartialEq)]
struct SideLanes<R> {
    axis: V3<R>,
    e1: R,
    e0: R,
    eu: R,
}

impl<R: Real> SideLanes<R> {
    /// The side's torque over -P with its axis at `axis` (its own, or
    /// turned), for the unit vector `s` to the Sun in the same axes:
    /// `(a x s) (e1 |p| + e0 - eu u)`.
    #[inline(always)]
    fn turning(&self, axis: V3<R>, s: V3<R>) -> V3<R> {
        let u = axis.dot(s);
        let width = (R::splat(1.0) - u * u).max(R::splat(0.0)).sqrt();
        axis.cross(s).scale(self.e1 * width + self.e0 - self.eu * u)
    }
}

impl SideLanes<f64> {
    /// A side that adds nothing (a zero axis): it fills a lane whose shape
    /// has fewer sides than another's in the batch, adding +0 or -0 to
    /// sums that are never -0, so their bits stay.
    const NONE: SideLanes<f64> = SideLanes { axis: V3 { x: 0.0, y: 0.0, z: 0.0 }, e1: 0.0, e0: 0.0, eu: 0.0 };

    fn of(side: &CylinderSide, thermal: bool) -> Self {
        let [e1, e0, eu] = side.coefficients(thermal);
        SideLanes { axis: V3::splat(side.axis), e1, e0, eu }
    }
}

impl GroupLanes<f64> {
    /// A group that adds nothing (its normal is zero): it fills a lane
    /// whose shape has fewer groups than another's in the batch, and leaves
    /// the sums' bits as they are (they start at +0, so they are never -0,
    /// and x + 0 is x).
    const NONE: GroupLanes<f64> = GroupLanes {
        normal: V3 { x: 0.0, y: 0.0, z: 0.0 },
        incident: V3 { x: 0.0, y: 0.0, z: 0.0 },
        lever: V3 { x: 0.0, y: 0.0, z: 0.0 },
        specular: 0.0,
        diffuse: 0.0,
    };

    /// `facets` summed into groups of one normal and one optics (exactly:
    /// the same bits of the normal, the specular fraction and the diffuse
    /// and thermal term), in the order of their first facets; each group's
    /// sums in the order of its facets.
    fn of(facets: &[Facet], thermal: bool) -> Vec<Self> {
        let mut groups: Vec<GroupLanes<f64>> = Vec::new();
        let mut index = std::collections::HashMap::new();
        for f in facets {
            let specular = 2.0 * f.specular;
            let diffuse = 2.0 * f.diffuse / 3.0 + heat(f, thermal);
            // (+ 0.0 makes -0 and +0 one key.)
            let key = (f.normal.map(|x| (x + 0.0).to_bits()), specular.to_bits(), diffuse.to_bits());
            let g = *index.entry(key).or_insert_with(|| {
                groups.push(GroupLanes { normal: V3::splat(f.normal), specular, diffuse, ..Self::NONE });
                groups.len() - 1
            });
            let g = &mut groups[g];
            g.incident = g.incident.plus(V3::splat(f.centroid_m).scale(f.area_m2 * (1.0 - f.specular)));
            g.lever = g.lever.plus(V3::splat(cross(f.centroid_m, f.normal)).scale(f.area_m2));
        }
        groups
    }
}

/// The thermal recoil's term of `f` (per area, along the normal, over P
/// cos): `(2/3) rho_a (eps_f - eps_b) / (eps_f + eps_b)` with `thermal`,
/// else 0.
fn heat(f: &Facet, thermal: bool) -> f64 {
    let (front, back) = f.emissivity;
    if thermal && front + back > 0.0 { 2.0 / 3.0 * f.absorbed * (front - back) / (front + back) } else { 0.0 }
}

/// The radiation model of a batch's lanes: each lane's shape (the same
/// number of facets in every lane), its Sun and its Earth's disc.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RadiationLanes<R> {
    /// How many facets each lane's shape has.
    facet_count: usize,
    /// With self-shadowing, every facet; empty without.
    facets: Vec<FacetLanes<R>>,
    /// Without self-shadowing, the facets in groups of one normal and one
    /// optics (as many in every lane: a lane with fewer is filled with
    /// groups that add nothing); empty with.
    groups: Vec<GroupLanes<R>>,
    /// Smooth cylinders' sides (as many in every lane: a lane with fewer is
    /// filled with sides that add nothing).
    sides: Vec<SideLanes<R>>,
    /// With self-shadowing, each lane's table (none for a convex shape,
    /// which shades nothing); empty without.
    shadow: Vec<Option<std::sync::Arc<crate::shadow::ShadowTable>>>,
    /// The Sun along each lane's time.
    sun: crate::sun::SunLanes<R>,
    /// The Earth's disc from the orbit ([`crate::sun::earth_disc`]).
    earth: (R, R, R, R, R),
}

/// The widest lanes a batch has (the table positions are kept on the
/// stack, one per lane).
const MAX_LANES: usize = 16;

/// P r^2 at 1 AU over the speed of light: the radiation pressure times the
/// squared distance, N.
const PRESSURE_AU2: f64 = crate::sun::SOLAR_IRRADIANCE_W_M2 / SPEED_OF_LIGHT_M_S
    * crate::sun::ASTRONOMICAL_UNIT_M
    * crate::sun::ASTRONOMICAL_UNIT_M;

impl RadiationLanes<f64> {
    /// The model of one run: its facets and smooth cylinders' sides
    /// (`thermal`: with the re-emitted heat's recoil; `outlines`: with
    /// self-shadowing, which a side has no outline for), `days0` days after
    /// J2000.0 at its start, on an orbit of radius `radius_m`.
    pub(crate) fn new(
        facets: &[Facet],
        sides: &[CylinderSide],
        outlines: Option<&[Vec<[f64; 3]>]>,
        thermal: bool,
        days0: f64,
        radius_m: f64,
    ) -> Self {
        let (shadow, each, groups) = match outlines {
            Some(o) => {
                let each = facets
                    .iter()
                    .map(|f| FacetLanes {
                        normal: V3::splat(f.normal),
                        centroid: V3::splat(f.centroid_m),
                        lever: V3::splat(cross(f.centroid_m, f.normal)),
                        incident: f.area_m2 * (1.0 - f.specular),
                        specular: 2.0 * f.area_m2 * f.specular,
                        diffuse: f.area_m2 * (2.0 * f.diffuse / 3.0 + heat(f, thermal)),
                    })
                    .collect();
                (vec![crate::shadow::ShadowTable::of(facets, o)], each, Vec::new())
            }
            None => (Vec::new(), Vec::new(), GroupLanes::of(facets, thermal)),
        };
        let earth = crate::sun::earth_disc(radius_m);
        Self {
            facet_count: facets.len(),
            facets: each,
            groups,
            sides: sides.iter().map(|side| SideLanes::of(side, thermal)).collect(),
            shadow,
            sun: crate::sun::SunLanes::new(vec![crate::sun::SunTrack::new(days0)]),
            earth,
        }
    }

    /// Whether the facets shade one another (the per-facet path).
    pub(crate) fn self_shadowing(&self) -> bool {
        !self.shadow.is_empty()
    }

    /// How many facets: the lanes of a batch must have as many.
    pub(crate) fn facet_count(&self) -> usize {
        self.facet_count
    }

    /// The Earth's shadow's edges along `orbit` under this run's Sun
    /// ([`crate::eclipse`]).
    pub(crate) fn shadow_edges(&self, orbit: &crate::orbit::OrbitLanes<f64>) -> crate::eclipse::ShadowEdges {
        let sun = crate::sun::SunLanes::new(self.sun.runs());
        crate::eclipse::ShadowEdges::new(*orbit, sun, self.earth)
    }
}

impl<R: Real> RadiationLanes<R> {
    /// Lane `i` from `models[i]` (one per lane, all with as many facets).
    pub(crate) fn gather(models: &[&RadiationLanes<f64>]) -> Self {
        assert_eq!(models.len(), R::LANES, "one model per lane");
        let s = |f: &dyn Fn(&RadiationLanes<f64>) -> f64| R::gather(|i| f(models[i]));
        let v = |f: &dyn Fn(&RadiationLanes<f64>) -> V3<f64>| V3::gather(|i| f(models[i]));
        let facet_count = models[0].facet_count;
        assert!(
            models.iter().all(|m| m.facet_count == facet_count),
            "the lanes of a batch have as many facets"
        );
        assert!(
            models.iter().all(|m| m.shadow.is_empty() == models[0].shadow.is_empty()),
            "the lanes of a batch all shade themselves or none does"
        );
        let facets = (0..models[0].facets.len())
            .map(|k| FacetLanes {
                normal: v(&|m| m.facets[k].normal),
                centroid: v(&|m| m.facets[k].centroid),
                lever: v(&|m| m.facets[k].lever),
                incident: s(&|m| m.facets[k].incident),
                specular: s(&|m| m.facets[k].specular),
                diffuse: s(&|m| m.facets[k].diffuse),
            })
            .collect();
        let most = models.iter().map(|m| m.groups.len()).max().unwrap_or(0);
        let group = |m: &RadiationLanes<f64>, k: usize| m.groups.get(k).unwrap_or(&GroupLanes::NONE).clone();
        let groups = (0..most)
            .map(|k| GroupLanes {
                normal: v(&|m| group(m, k).normal),
                incident: v(&|m| group(m, k).incident),
                lever: v(&|m| group(m, k).lever),
                specular: s(&|m| group(m, k).specular),
                diffuse: s(&|m| group(m, k).diffuse),
            })
            .collect();
        let most = models.iter().map(|m| m.sides.len()).max().unwrap_or(0);
        let side = |m: &RadiationLanes<f64>, k: usize| m.sides.get(k).unwrap_or(&SideLanes::NONE).clone();
        let sides = (0..most)
            .map(|k| SideLanes {
                axis: v(&|m| side(m, k).axis),
                e1: s(&|m| side(m, k).e1),
                e0: s(&|m| side(m, k).e0),
                eu: s(&|m| side(m, k).eu),
            })
            .collect();
        let shadow = if models[0].shadow.is_empty() {
            Vec::new()
        } else {
            models.iter().map(|m| m.shadow[0].clone()).collect()
        };
        Self {
            facet_count,
            facets,
            groups,
            sides,
            shadow,
            sun: crate::sun::SunLanes::new(models.iter().flat_map(|m| m.sun.runs()).collect()),
            earth: (
                s(&|m| m.earth.0),
                s(&|m| m.earth.1),
                s(&|m| m.earth.2),
                s(&|m| m.earth.3),
                s(&|m| m.earth.4),
            ),
        }
    }

    /// The Sun seen from the orbit point `p` at time `t` (s from the start):
    /// the vector to it (m, inertial), its distance, and the lit share of
    /// its disc.
    #[inline(always)]
    pub(crate) fn sunlight(&self, t: R, p: &OrbitPoint<R>, radius: R) -> (V3<R>, R, R) {
        let position = p.radial.scale(radius);
        let to_sun = self.sun.vector(t).minus(position);
        let ds = to_sun.dot(to_sun).sqrt();
        let lit = crate::sun::lit_fraction_lanes(position, radius, to_sun, ds, self.earth);
        (to_sun, ds, lit)
    }

    /// The radiation torque about the centre of mass, body axes (N m), at
    /// time `t` and orbit point `p` for the attitude matrix `a` (body to
    /// inertial). Zero, with a positive sign, in the umbra.
    #[inline(always)]
    pub(crate) fn torque(&self, t: R, p: &OrbitPoint<R>, radius: R, a: &M3<R>) -> V3<R> {
        self.torque_in(self.sunlight(t, p, radius), a)
    }

    /// [`Self::torque`] for the sunlight `(to_sun, distance, lit)` of
    /// [`Self::sunlight`] (computed once for several attitudes).
    #[inline(always)]
    pub(crate) fn torque_in(&self, sunlight: (V3<R>, R, R), a: &M3<R>) -> V3<R> {
        let zero = R::splat(0.0);
        let (to_sun, ds, lit) = sunlight;
        let dark = lit.le_bits(zero);
        if dark == R::ALL {
            return V3::splat([0.0; 3]);
        }
        let inverse = R::splat(1.0) / ds;
        let s = a.apply_transpose(to_sun.scale(inverse));
        let (mut incident, mut along) = (V3::splat([0.0; 3]), V3::splat([0.0; 3]));
        if !self.shadow.is_empty() {
            // Each facet's lit share from its lane's table, at the lane's
            // place in the grid (the same scalar arithmetic in every lane,
            // so every width gives the scalar bits): the projected area
            // seen is cos times the share (a convex shape's, 1).
            debug_assert!(R::LANES <= MAX_LANES);
            let mut grid = [None; MAX_LANES];
            for (i, g) in grid.iter_mut().enumerate().take(R::LANES) {
                *g = self.shadow[i]
                    .as_ref()
                    .map(|_| crate::shadow::GridPoint::of([s.x.lane(i), s.y.lane(i), s.z.lane(i)]));
            }
            for (k, f) in self.facets.iter().enumerate() {
                let cos = f.normal.dot(s).max(zero);
                let seen = cos
                    * R::gather(|i| match (&self.shadow[i], &grid[i]) {
                        (Some(t), Some(g)) => t.share(k, g),
                        _ => 1.0,
                    });
                incident = incident.plus(f.centroid.scale(seen * f.incident));
                along = along.plus(f.lever.scale(seen * (f.specular * cos + f.diffuse)));
            }
        } else {
            // The same sums by groups, without the shares: a loop of its
            // own, since a match on the grid in one loop costs a 32-facet
            // stage about 20% at x8 (38 against 32 ns per lane, measured).
            for g in &self.groups {
                let cos = g.normal.dot(s).max(zero);
                incident = incident.plus(g.incident.scale(cos));
                along = along.plus(g.lever.scale(cos * (g.specular * cos + g.diffuse)));
            }
        }
        // Smooth sides: their torque is along a x s, into `along` (which
        // the sum below turns by -P as it does the facets').
        for side in &self.sides {
            along = along.plus(side.turning(side.axis, s));
        }
        let pressure = R::splat(PRESSURE_AU2) * inverse * inverse * lit;
        let torque = incident.cross(s).plus(along).scale(-pressure);
        V3::new(
            R::blend(dark, torque.x, zero),
            R::blend(dark, torque.y, zero),
            R::blend(dark, torque.z, zero),
        )
    }
}

impl RadiationLanes<f64> {
    /// The radiation torque averaged over a uniform turn about the unit
    /// inertial axis `k` (N m, inertial axes), for the sunlight of
    /// [`Self::sunlight`] and `reference`, the attitude (body to inertial)
    /// at one phase of the turn; None with self-shadowing, whose shares
    /// follow the Sun around the body (average those numerically).
    ///
    /// In closed form, group by group. Turned by phi about k, a group's
    /// normal meets the Sun at cos(theta) = a + b cos(phi - phi0), with a =
    /// (n.k)(s.k) and b = |n_perp| |s_perp|; it is lit over |phi - phi0| <
    /// alpha, cos(alpha) = -a / b. A vector v of the body turns as v_par +
    /// v_perp cos(phi) + (k x v_perp) sin(phi), so over the turn only its
    /// part along k and its part across k turned to phi0 (v_0) stay, and
    ///
    /// `<max(cos, 0)^m v> = v_par <max(u, 0)^m> + v_0 <max(u, 0)^m cos psi>`
    ///
    /// with u = a + b cos psi, m = 1, 2, whose averages over psi are
    /// `(a alpha + b sin alpha) / pi`, `(a sin alpha + b (alpha + sin alpha
    /// cos alpha) / 2) / pi`, `(a^2 alpha + 2 a b sin alpha + b^2 (alpha +
    /// sin alpha cos alpha) / 2) / pi` and `(a^2 sin alpha + a b (alpha + sin
    /// alpha cos alpha) + b^2 (sin alpha - sin^3 alpha / 3)) / pi`. The
    /// group's torque, `-nu P [<cos C> x s + specular <cos^2 L> + diffuse
    /// <cos L>]`, then needs no samples of the turn.
    pub(crate) fn spin_averaged_torque(
        &self,
        sunlight: (V3<f64>, f64, f64),
        k: &nalgebra::Vector3<f64>,
        reference: &nalgebra::Matrix3<f64>,
    ) -> Option<nalgebra::Vector3<f64>> {
        use nalgebra::Vector3;
        if !self.shadow.is_empty() {
            return None;
        }
        let (to_sun, ds, lit) = sunlight;
        if lit <= 0.0 {
            return Some(Vector3::zeros());
        }
        let s = Vector3::from(to_sun) / ds;
        let across = |v: Vector3<f64>| v - k * k.dot(&v);
        let (sk, s_perp) = (s.dot(k), across(s));
        let (mut incident, mut along) = (Vector3::zeros(), Vector3::zeros());
        for g in &self.groups {
            let n = reference * Vector3::from(g.normal);
            let (c, l) = (reference * Vector3::from(g.incident), reference * Vector3::from(g.lever));
            let n_perp = across(n);
            let a = n.dot(k) * sk;
            // b cos(phi0) and b sin(phi0).
            let (bc, bs) = (n_perp.dot(&s_perp), k.cross(&n_perp).dot(&s_perp));
            let b = (bc * bc + bs * bs).sqrt();
            let ((i0, i1), (j0, j1)) = if b == 0.0 {
                let u = a.max(0.0);
                ((u, 0.0), (u * u, 0.0))
            } else {
                let x = (-a / b).clamp(-1.0, 1.0);
                let sin = (1.0 - x * x).max(0.0).sqrt();
                let alpha = crate::trig::atan2(sin, x);
                let half = 0.5 * (alpha + sin * x);
                let pi = std::f64::consts::PI;
                (
                    ((a * alpha + b * sin) / pi, (a * sin + b * half) / pi),
                    (
                        (a * a * alpha + 2.0 * a * b * sin + b * b * half) / pi,
                        (a * a * sin + 2.0 * a * b * half + b * b * (sin - sin * sin * sin / 3.0)) / pi,
                    ),
                )
            };
            // v's part along k, and its part across k turned to phi0.
            let parts = |v: Vector3<f64>| {
                let v_perp = across(v);
                let turned =
                    if b > 0.0 { (v_perp * bc + k.cross(&v_perp) * bs) / b } else { Vector3::zeros() };
                (v - v_perp, turned)
            };
            let ((c_par, c0), (l_par, l0)) = (parts(c), parts(l));
            incident += c_par * i0 + c0 * i1;
            along += (l_par * j0 + l0 * j1) * g.specular + (l_par * i0 + l0 * i1) * g.diffuse;
        }
        // Smooth sides: their width on the Sun, |p| = sqrt(1 - u^2), has no
        // closed-form mean over the turn (an elliptic integral), so the
        // turn is sampled at [`crate::averaged::RADIATION_PHASES`] equal
        // steps: exact for the side's other terms (trigonometric
        // polynomials of degree 2), and for |p| to rounding while the axis
        // stays clear of the Sun; where it turns through the Sun (a kink
        // of |p|) the error falls as the square of the steps (7e-7 of the
        // torque in the test). A side along the turn's axis does not move:
        // one sample.
        let mut turned = Vector3::zeros();
        for side in &self.sides {
            let a = reference * Vector3::from(side.axis);
            let torque = |a: Vector3<f64>| Vector3::from(side.turning(a.into(), s.into()));
            let a_perp = across(a);
            if a_perp.norm_squared() <= 1e-24 {
                turned += torque(a);
                continue;
            }
            let (a_par, b) = (a - a_perp, k.cross(&a_perp));
            let phases = crate::averaged::radiation_phases();
            let mut sum = Vector3::zeros();
            for &(sin, cos) in phases {
                sum += torque(a_par + a_perp * cos + b * sin);
            }
            turned += sum / phases.len() as f64;
        }
        let pressure = PRESSURE_AU2 / (ds * ds) * lit;
        Some((incident.cross(&s) + along + turned) * -pressure)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plate(normal: [f64; 3], centroid: [f64; 3], optics: (f64, f64, f64)) -> Facet {
        Facet {
            area_m2: 2.0,
            normal,
            centroid_m: centroid,
            absorbed: optics.0,
            specular: optics.1,
            diffuse: optics.2,
            emissivity: (0.0, 0.0),
        }
    }

    /// The six unit normals along the axes, with their axis: a cube's faces.
    fn unit_normals() -> impl Iterator<Item = (usize, [f64; 3])> {
        (0..3).flat_map(|axis| {
            [1.0, -1.0].map(|sign| {
                let mut n = [0.0; 3];
                n[axis] = sign;
                (axis, n)
            })
        })
    }

    fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() <= tol)
    }

    #[test]
    fn a_plate_facing_the_sun_is_pushed_by_one_two_or_five_thirds_of_p_a() {
        let (p, z) = (4.5e-6, [0.0, 0.0, 1.0]);
        // Black: P A along the light; a mirror: twice that; a diffuser:
        // 1 + 2/3 times, all away from the Sun.
        for (optics, factor) in [((1.0, 0.0, 0.0), 1.0), ((0.0, 1.0, 0.0), 2.0), ((0.0, 0.0, 1.0), 5.0 / 3.0)]
        {
            let f = plate(z, [0.0; 3], optics).force(z, p, false);
            assert!(close(f, [0.0, 0.0, -factor * p * 2.0], 1e-20), "{optics:?}: {f:?}");
        }
        // Lit from behind: nothing.
        assert_eq!(plate(z, [0.0; 3], (1.0, 0.0, 0.0)).force([0.0, 0.0, -1.0], p, false), [0.0; 3]);
        // At 60 deg a mirror is pushed along its normal only, by 2 P A cos^2.
        let s = [60f64.to_radians().sin(), 0.0, 0.5];
        let f = plate(z, [0.0; 3], (0.0, 1.0, 0.0)).force(s, p, false);
        assert!(close(f, [0.0, 0.0, -2.0 * p * 2.0 * 0.25], 1e-20), "{f:?}");
    }

    #[test]
    fn a_faceted_sphere_has_the_known_radiation_coefficients_and_no_torque() {
        // A sphere of radius 1 m in 200 x 400 latitude-longitude facets:
        // its force is P pi R^2 (1 + 4/9 rho_d) (absorbing and specular
        // spheres 1, a diffuse one 13/9), and its torque about its centre 0.
        let (p, sun) = (1.0, [0.0, 0.0, 1.0]);
        let facets = |optics: (f64, f64, f64)| {
            let (nt, np) = (200, 400);
            let mut v = Vec::new();
            for i in 0..nt {
                let (t0, t1) = (
                    std::f64::consts::PI * i as f64 / nt as f64,
                    std::f64::consts::PI * (i + 1) as f64 / nt as f64,
                );
                for j in 0..np {
                    let phi = std::f64::consts::TAU * (j as f64 + 0.5) / np as f64;
                    let theta = 0.5 * (t0 + t1);
                    let n = [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()];
                    let area = (t0.cos() - t1.cos()) * std::f64::consts::TAU / np as f64;
                    v.push(plate(n, n, optics));
                    v.last_mut().unwrap().area_m2 = area;
                }
            }
            v
        };
        for (optics, coefficient) in
            [((1.0, 0.0, 0.0), 1.0), ((0.0, 1.0, 0.0), 1.0), ((0.0, 0.0, 1.0), 13.0 / 9.0)]
        {
            let (f, t) = force_and_torque(&facets(optics), sun, p, false);
            let expected = -p * std::f64::consts::PI * coefficient;
            assert!((f[2] - expected).abs() < 2e-4 * expected.abs(), "{optics:?}: {f:?} vs {expected}");
            assert!(f[0].abs() < 1e-9 && f[1].abs() < 1e-9 && t.iter().all(|x| x.abs() < 1e-9), "{t:?}");
        }
    }

    #[test]
    fn an_offset_panel_turns_the_body_and_heat_from_a_hotter_front_pushes_it() {
        // A black panel 10 m out along x, facing the Sun along z: the torque
        // is the arm crossed with the force, (10, 0, 0) x (0, 0, -P A) =
        // (0, 10 P A, 0).
        let p = 4.5e-6;
        let facet = plate([0.0, 0.0, 1.0], [10.0, 0.0, 0.0], (1.0, 0.0, 0.0));
        let (f, t) = force_and_torque(&[facet], [0.0, 0.0, 1.0], p, false);
        assert!(close(f, [0.0, 0.0, -2.0 * p], 1e-20));
        assert!(close(t, [0.0, 2.0 * p * 10.0, 0.0], 1e-18), "{t:?}");
        // Re-emitted heat: equal emissivities cancel; a front that emits
        // all of it adds 2/3 of the absorbed push along -n.
        let equal = Facet { emissivity: (0.8, 0.8), ..facet };
        assert_eq!(equal.force([0.0, 0.0, 1.0], p, true), facet.force([0.0, 0.0, 1.0], p, false));
        let front = Facet { emissivity: (0.9, 0.0), ..facet };
        let f = front.force([0.0, 0.0, 1.0], p, true);
        assert!(close(f, [0.0, 0.0, -2.0 * p * (1.0 + 2.0 / 3.0)], 1e-20), "{f:?}");
        // Without `thermal`, emissivities change nothing.
        assert_eq!(front.force([0.0, 0.0, 1.0], p, false), facet.force([0.0, 0.0, 1.0], p, false));
    }

    #[test]
    fn facets_of_one_normal_and_optics_are_summed_into_one_group_with_the_same_torque() {
        // A 2 m cube's faces as two triangles each (their centroids a third
        // of the way in), and a panel cut into 13 strips with another
        // optics behind: 12 + 26 facets in 6 + 2 groups.
        let mut shape = Vec::new();
        for (axis, n) in unit_normals() {
            for side in [1.0, -1.0] {
                let mut c = n;
                c[(axis + 1) % 3] = side / 3.0;
                c[(axis + 2) % 3] = -side / 3.0;
                shape.push(Facet { area_m2: 2.0, emissivity: (0.8, 0.3), ..plate(n, c, (0.5, 0.3, 0.2)) });
            }
        }
        for k in 0..13 {
            let c = [0.2, 1.5 + 10.0 * (k as f64 + 0.5) / 13.0, 0.0];
            shape.push(Facet { area_m2: 50.0 / 13.0, ..plate([0.0, 0.0, 1.0], c, (0.8, 0.1, 0.1)) });
            shape.push(Facet { area_m2: 50.0 / 13.0, ..plate([0.0, 0.0, -1.0], c, (0.4, 0.0, 0.6)) });
        }
        for thermal in [false, true] {
            assert_eq!(GroupLanes::of(&shape, thermal).len(), 8);
            // The torque the kernel takes from the groups at several Sun
            // directions (1 AU away, in full light, body axes as inertial
            // ones) against the facet law at that pressure.
            let model = RadiationLanes::new(&shape, &[], None, thermal, 5000.0, 7.1e6);
            let ds = crate::sun::ASTRONOMICAL_UNIT_M;
            let pressure = PRESSURE_AU2 / (ds * ds);
            let identity = M3::from(nalgebra::Matrix3::identity());
            for sun in [[0.6, 0.0, 0.8], [-0.48, 0.6, -0.64], [0.0, -0.8, -0.6], [0.36, 0.48, 0.8]] {
                let torque = model.torque_in((V3::splat(sun).scale(ds), ds, 1.0), &identity);
                let (_, expected) = force_and_torque(&shape, sun, pressure, thermal);
                let size = expected.iter().map(|x| x.abs()).fold(0.0, f64::max);
                assert!(size > 1.0 * pressure, "the panel's arm turns the body: {expected:?}");
                for (got, want) in [torque.x, torque.y, torque.z].into_iter().zip(expected) {
                    assert!(
                        (got - want).abs() < 1e-13 * size,
                        "sun {sun:?}, thermal {thermal}: {got} vs {want}"
                    );
                }
            }
        }
        // Another specular fraction, or -0 against +0 in a normal.
        let mut other = shape[0];
        other.specular = 0.25;
        other.diffuse = 0.25;
        let mut zero = shape[0];
        zero.normal = [1.0, -0.0, 0.0];
        assert_eq!(GroupLanes::of(&[shape[0], other], false).len(), 2);
        assert_eq!(GroupLanes::of(&[shape[0], zero], false).len(), 1);
    }

    /// A cylinder's side as a prism of `n` flat facets (their centroids at
    /// the flats' middles), along `side.axis` = z.
    fn prism(side: &CylinderSide, n: usize) -> Vec<Facet> {
        let half = std::f64::consts::PI / n as f64;
        (0..n)
            .map(|k| {
                let phi = 2.0 * half * k as f64;
                let normal = [phi.cos(), phi.sin(), 0.0];
                let d = side.radius_m * half.cos();
                Facet {
                    area_m2: 2.0 * side.radius_m * half.sin() * side.length_m,
                    normal,
                    centroid_m: [d * normal[0], d * normal[1], side.offset_m],
                    absorbed: side.absorbed,
                    specular: side.specular,
                    diffuse: side.diffuse,
                    emissivity: (side.emissivity, 0.0),
                }
            })
            .collect()
    }

    fn side(offset_m: f64, optics: (f64, f64, f64), emissivity: f64) -> CylinderSide {
        CylinderSide {
            axis: [0.0, 0.0, 1.0],
            offset_m,
            radius_m: 1.5,
            length_m: 8.0,
            absorbed: optics.0,
            specular: optics.1,
            diffuse: optics.2,
            emissivity,
        }
    }

    #[test]
    fn a_smooth_side_is_the_limit_of_prisms_of_ever_more_facets() {
        // The closed form against prisms of 1000 and 2000 facets, at Sun
        // directions all round, for black, mirror, diffuse and mixed sides
        // off and on their middle, with heat: the prisms' error falls as
        // 1/n^2, within 2e-5 of the torque's scale (P R L (R + |offset|))
        // at 1000 facets and 5e-6 at 2000.
        let p = 4.56e-6;
        let sides = [
            side(0.0, (1.0, 0.0, 0.0), 0.0),
            side(1.3, (1.0, 0.0, 0.0), 0.0),
            side(-2.0, (0.0, 1.0, 0.0), 0.0),
            side(0.7, (0.0, 0.0, 1.0), 0.0),
            side(-0.9, (0.5, 0.2, 0.3), 0.85),
        ];
        for (i, side) in sides.iter().enumerate() {
            let (coarse, fine) = (prism(side, 1000), prism(side, 2000));
            for k in 0..12 {
                let (polar, azimuth) = (0.1 + 0.25 * k as f64, 0.7 * k as f64);
                let sun = [polar.sin() * azimuth.cos(), polar.sin() * azimuth.sin(), polar.cos()];
                for thermal in [false, true] {
                    let smooth = side.torque(sun, p, thermal);
                    // The scale of the terms, which cancel in places.
                    let size = p * side.radius_m * side.length_m * (side.radius_m + side.offset_m.abs());
                    let error = |facets: &[Facet]| {
                        let t = force_and_torque(facets, sun, p, thermal).1;
                        (0..3).map(|j| (t[j] - smooth[j]).abs()).fold(0.0, f64::max)
                    };
                    let (e1000, e2000) = (error(&coarse), error(&fine));
                    assert!(e1000 <= 2e-5 * size, "side {i}, sun {sun:?}: {e1000} of {size}");
                    assert!(e2000 <= 5e-6 * size, "side {i}, sun {sun:?}: {e2000} of {size}");
                }
            }
        }
        // Centred, with heat, along the axis or across it: no torque.
        let centred = side(0.0, (0.5, 0.2, 0.3), 0.9);
        for sun in [[0.0, 0.0, 1.0], [0.6, 0.8, 0.0]] {
            assert!(centred.torque(sun, p, true).iter().all(|x| x.abs() < 1e-20), "{sun:?}");
        }
        // A black side's middle 1 m off the centre of mass, lit across its
        // axis: its force P 2 R L at the arm, (0, 0, 1) x (-P 2 R L, 0, 0).
        let arm = side(1.0, (1.0, 0.0, 0.0), 0.0).torque([1.0, 0.0, 0.0], p, false);
        assert!(close(arm, [0.0, -p * 2.0 * 1.5 * 8.0, 0.0], 1e-18), "{arm:?}");
    }

    #[test]
    fn smooth_sides_in_lanes_are_the_closed_form_and_their_turn_s_average_is_sampled() {
        let sides = [
            side(1.1, (0.5, 0.2, 0.3), 0.85),
            CylinderSide { axis: [0.0, 0.6, 0.8], ..side(-0.4, (0.3, 0.3, 0.4), 0.0) },
        ];
        let caps = [
            Facet { area_m2: 7.0, ..plate([0.0, 0.0, 1.0], [0.0, 0.0, 5.1], (0.6, 0.3, 0.1)) },
            Facet { area_m2: 7.0, ..plate([0.0, 0.0, -1.0], [0.0, 0.0, -2.9], (0.6, 0.3, 0.1)) },
        ];
        let model = RadiationLanes::new(&caps, &sides, None, true, 5000.0, 7.1e6);
        let ds = crate::sun::ASTRONOMICAL_UNIT_M;
        let pressure = PRESSURE_AU2 / (ds * ds);
        let identity = M3::from(nalgebra::Matrix3::identity());
        for sun in [[0.6, 0.0, 0.8], [-0.48, 0.6, -0.64], [0.0, -0.8, -0.6], [0.36, 0.48, 0.8]] {
            let got = model.torque_in((V3::splat(sun).scale(ds), ds, 1.0), &identity);
            let (_, mut want) = force_and_torque(&caps, sun, pressure, true);
            for side in &sides {
                let t = side.torque(sun, pressure, true);
                (0..3).for_each(|j| want[j] += t[j]);
            }
            let size = want.iter().map(|x| x.abs()).fold(0.0, f64::max);
            for (got, want) in [got.x, got.y, got.z].into_iter().zip(want) {
                assert!((got - want).abs() < 1e-13 * size, "sun {sun:?}: {got} vs {want}");
            }
        }
        // The turn's average against 20,000 phases: sampled at 32, within
        // 5e-8 where the axes stay clear of the Sun (the 20,000 phases' own
        // error from the caps' terminators), and within 1e-5 where one
        // turns through it (|p|'s kink: 7e-7 here).
        let rotation = |axis: nalgebra::Vector3<f64>, angle: f64| {
            *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix()
        };
        for (axis, sun, tolerance) in [
            ((0.0, 0.0, 1.0), (0.3, -0.5, 1.2), 5e-8),
            ((0.2, 0.1, 1.0), (-0.7, 0.2, 0.4), 5e-8),
            ((0.0, 0.0, 1.0), (0.6, 0.0, 0.8), 1e-5),
        ] {
            let to_sun = V3::new(sun.0, sun.1, sun.2).scale(1.5e11);
            let ds = to_sun.dot(to_sun).sqrt();
            let sunlight = (to_sun, ds, 1.0);
            let k = nalgebra::Vector3::new(axis.0, axis.1, axis.2).normalize();
            let reference = nalgebra::Matrix3::identity();
            let averaged = model.spin_averaged_torque(sunlight, &k, &reference).expect("no self-shadowing");
            let n = 20_000;
            let mut sum = nalgebra::Vector3::zeros();
            for i in 0..n {
                let a = rotation(k, std::f64::consts::TAU * (i as f64 + 0.5) / n as f64) * reference;
                sum += a * nalgebra::Vector3::from(model.torque_in(sunlight, &a.into()));
            }
            let numeric = sum / n as f64;
            let size = numeric.norm();
            assert!(size > 1e-7, "a torque to compare: {numeric:?}");
            let error = (averaged - numeric).norm() / size;
            assert!(error < tolerance, "axis {axis:?}: {averaged:?} vs {numeric:?}");
        }
    }

    #[test]
    fn the_spin_averaged_torque_in_closed_form_is_the_turn_s_average() {
        // A cube in triangles and a tilted panel with another optics behind
        // (heat on), turned about axes at several angles to the Sun: the
        // closed form against the kernel's torque at 20,000 phases of the
        // turn, in inertial axes.
        let mut shape: Vec<Facet> = unit_normals()
            .map(|(_, n)| Facet { emissivity: (0.8, 0.3), ..plate(n, n, (0.5, 0.3, 0.2)) })
            .collect();
        let (st, ct) = 0.3f64.sin_cos();
        shape.push(Facet { area_m2: 20.0, ..plate([0.0, -st, ct], [0.5, 6.0, 0.2], (0.8, 0.1, 0.1)) });
        shape.push(Facet { area_m2: 20.0, ..plate([0.0, st, -ct], [0.5, 6.0, 0.2], (0.4, 0.0, 0.6)) });
        let model = RadiationLanes::new(&shape, &[], None, true, 5000.0, 7.1e6);
        let rotation = |axis: nalgebra::Vector3<f64>, angle: f64| {
            *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix()
        };
        let to_sun = V3::new(1.2e11, -0.8e11, 0.3e11);
        let ds = to_sun.dot(to_sun).sqrt();
        let sunlight = (to_sun, ds, 0.9);
        let s = nalgebra::Vector3::new(to_sun.x, to_sun.y, to_sun.z) / ds;
        for (axis, angle) in [
            ((0.3, 0.4, 0.8), 0.7),
            ((1.0, -0.2, 0.1), 2.0),
            ((-0.5, 0.5, 0.2), -1.1),
            ((s.x, s.y, s.z), 0.4),
        ] {
            let k = nalgebra::Vector3::new(axis.0, axis.1, axis.2).normalize();
            let reference = rotation(nalgebra::Vector3::new(0.2, -0.9, 0.4), angle);
            let closed = model.spin_averaged_torque(sunlight, &k, &reference).expect("no self-shadowing");
            let n = 20_000;
            let mut sum = nalgebra::Vector3::zeros();
            for i in 0..n {
                let a = rotation(k, std::f64::consts::TAU * (i as f64 + 0.5) / n as f64) * reference;
                let body = model.torque_in(sunlight, &a.into());
                sum += a * nalgebra::Vector3::from(body);
            }
            let numeric = sum / n as f64;
            let size = numeric.norm();
            assert!(size > 1e-6, "a torque to compare: {numeric:?}");
            assert!((closed - numeric).norm() < 1e-6 * size, "axis {axis:?}: {closed:?} vs {numeric:?}");
        }
        // Self-shadowing's shares move with the Sun in body axes: no closed form.
        let outlines: Vec<Vec<[f64; 3]>> = vec![Vec::new(); shape.len()];
        let shaded = RadiationLanes::new(&shape, &[], Some(&outlines), true, 5000.0, 7.1e6);
        assert!(shaded.spin_averaged_torque(sunlight, &s, &nalgebra::Matrix3::identity()).is_none());
    }
}
