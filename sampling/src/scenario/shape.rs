//! `[body.shape]`: the facets that radiation pushes, from a table or built
//! from a few numbers (a box bus with a flat panel, a cylinder, a sphere).
//!
//! Every builder's facets are in body axes and metres, centroids relative
//! to the centre of mass, fronts outward. A body surface's optics are its
//! `specular` and `diffuse` fractions (numbers like any other, so they can
//! be drawn), the absorbed fraction being the rest; a panel's front has its
//! own (`panel_specular`, `panel_diffuse`) and its back fixed ones
//! (`panel_back`). Without `[model] self_shadowing` a facet facing the Sun is
//! lit even where another part of the body stands in the way.

use serde::Deserialize;

use super::file::{FileOrRows, Number, Rows};
use engine::radiation::{CylinderSide, Facet};

/// `segments`: how many facets a cylinder's side (or a sphere) is cut
/// into, or `"smooth"`: a cylinder's curved side in closed form, the limit
/// of ever more facets, with none of their terminators' kinks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Segments {
    /// This many side facets (a sphere: facets around).
    Count(usize),
    /// A cylinder's side smooth.
    Smooth,
}

impl<'de> Deserialize<'de> for Segments {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Segments;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a count of facets or \"smooth\"")
            }
            fn visit_i64<E: serde::de::Error>(self, n: i64) -> Result<Segments, E> {
                usize::try_from(n)
                    .map(Segments::Count)
                    .map_err(|_| E::custom(format!("must be a count of facets or \"smooth\", got {n}")))
            }
            fn visit_u64<E: serde::de::Error>(self, n: u64) -> Result<Segments, E> {
                usize::try_from(n)
                    .map(Segments::Count)
                    .map_err(|_| E::custom(format!("{n} is too many facets")))
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<Segments, E> {
                match s {
                    "smooth" => Ok(Segments::Smooth),
                    _ => Err(E::custom(format!("must be a count of facets or \"smooth\", got \"{s}\""))),
                }
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

/// The kind of shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKind {
    /// A facet table (`facets`).
    Facets,
    /// A box bus with one flat panel.
    BoxPanel,
    /// A closed cylinder along body z (a rocket body).
    Cylinder,
    /// A sphere.
    Sphere,
    /// A Wavefront OBJ file's triangles (`obj`), optics per group.
    Obj,
}

/// The body axis a cylinder lies along.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BodyAxis {
    /// Body x.
    X,
    /// Body y.
    Y,
    /// Body z (the default).
    #[default]
    Z,
}

impl BodyAxis {
    /// A point or direction built about z, turned onto this axis by a
    /// cyclic permutation of the coordinates (so handedness is kept).
    fn place(self, v: [f64; 3]) -> [f64; 3] {
        match self {
            BodyAxis::Z => v,
            BodyAxis::X => [v[2], v[0], v[1]],
            BodyAxis::Y => [v[1], v[2], v[0]],
        }
    }
}

/// One row of a facet table: the CSV columns of docs/scenario-format.md.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FacetRow {
    /// Area, m^2.
    pub area_m2: f64,
    /// Outward unit normal, body axes.
    pub normal_x: f64,
    /// See `normal_x`.
    pub normal_y: f64,
    /// See `normal_x`.
    pub normal_z: f64,
    /// Centroid from the centre of mass, m.
    pub centroid_x: f64,
    /// See `centroid_x`.
    pub centroid_y: f64,
    /// See `centroid_x`.
    pub centroid_z: f64,
    /// Absorbed fraction.
    pub absorbed: f64,
    /// Specular fraction.
    pub specular: f64,
    /// Diffuse fraction.
    pub diffuse: f64,
    /// Emissivity of the front (thermal re-emission). Default: 0.
    #[serde(default)]
    pub emissivity_front: f64,
    /// Emissivity of the back. Default: 0.
    #[serde(default)]
    pub emissivity_back: f64,
}

/// The columns of a facet table that every row gives, in the header's
/// order of docs/scenario-format.md (a [`FacetRow`]'s fields).
pub const FACET_COLUMNS: &[&str] = &[
    "area_m2",
    "normal_x",
    "normal_y",
    "normal_z",
    "centroid_x",
    "centroid_y",
    "centroid_z",
    "absorbed",
    "specular",
    "diffuse",
];

/// The columns a facet table may add (0 where absent or empty).
pub const FACET_OPTIONAL_COLUMNS: &[&str] = &["emissivity_front", "emissivity_back"];

impl FacetRow {
    fn facet(&self) -> Facet {
        Facet {
            area_m2: self.area_m2,
            normal: [self.normal_x, self.normal_y, self.normal_z],
            centroid_m: [self.centroid_x, self.centroid_y, self.centroid_z],
            absorbed: self.absorbed,
            specular: self.specular,
            diffuse: self.diffuse,
            emissivity: (self.emissivity_front, self.emissivity_back),
        }
    }
}

/// `facets`: a table file not yet read, or its rows written in.
pub type FacetTable = FileOrRows<FacetRow>;

impl Rows for FacetRow {
    const EXPECTED: &'static str =
        "a facet table's name (\"shape.csv\") or its rows, [{ area_m2 = .., normal_x = .., ... }, ...]";
}

/// `obj`: an OBJ file not yet read, or its triangles written in.
pub type ObjTable = FileOrRows<Triangle>;

impl Rows for Triangle {
    const EXPECTED: &'static str = "an OBJ file's name (\"shape.obj\") or its triangles, [{ group = \"bus\", v = [[x, y, z], [x, y, z], [x, y, z]] }, ...]";
}

/// One triangle of an OBJ file, as the loader writes it in: its group and
/// its corners in the file's units and axes, counter-clockwise seen from
/// outside (the OBJ convention), so that the front faces outward.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Triangle {
    /// The group (`g` or `o` before the face; `default` before any).
    pub group: String,
    /// The three corners.
    pub v: [[f64; 3]; 3],
}

/// The optics of an OBJ group: its front's, and for a thin plate (a
/// panel modelled by one sheet of triangles) its back's, which makes each
/// triangle two facets.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupOptics {
    /// Specular fraction.
    pub specular: f64,
    /// Diffuse fraction.
    pub diffuse: f64,
    /// Emissivity of the front. Default: 0.
    #[serde(default)]
    pub emissivity: f64,
    /// The back's optics, for a two-sided sheet. Default: one-sided.
    pub back: Option<Optics>,
}

impl GroupOptics {
    /// Its front's optics.
    fn front(&self) -> Optics {
        Optics { specular: self.specular, diffuse: self.diffuse, emissivity: self.emissivity }
    }
}

/// Fixed optics of one side: specular and diffuse fractions (the rest is
/// absorbed) and the emissivity.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Optics {
    /// Specular fraction.
    pub specular: f64,
    /// Diffuse fraction.
    pub diffuse: f64,
    /// Emissivity (thermal re-emission). Default: 0.
    #[serde(default)]
    pub emissivity: f64,
}

impl Optics {
    /// A black side: everything absorbed, nothing re-emitted.
    const BLACK: Optics = Optics { specular: 0.0, diffuse: 0.0, emissivity: 0.0 };

    fn check(&self) -> Result<(), String> {
        let ok = [self.specular, self.diffuse, self.emissivity].iter().all(|x| (0.0..=1.0).contains(x))
            && self.specular + self.diffuse <= 1.0;
        if ok {
            Ok(())
        } else {
            Err(format!(
                "specular and diffuse must be within 0..1 and sum to at most 1, emissivity within 0..1; got specular = {}, diffuse = {}, emissivity = {}",
                self.specular, self.diffuse, self.emissivity
            ))
        }
    }
}

/// A flat plate added to a built shape (`[[body.shape.plates]]`): an
/// antenna, a radiator, a second panel. Two facets, its front and its back,
/// at its centre.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plate {
    /// What it is: a label for the reader (messages name the plate by its
    /// place, `plates[i]`).
    pub name: Option<String>,
    /// Its length along `axis` and its width across, m.
    pub size_m: [f64; 2],
    /// Its centre from the centre of mass, m.
    pub center_m: [f64; 3],
    /// Its front's normal (body axes).
    pub normal: [f64; 3],
    /// The direction of its length, at right angles to `normal`.
    pub axis: [f64; 3],
    /// Its front's specular fraction. Default: 0.
    #[serde(default)]
    pub specular: f64,
    /// Its front's diffuse fraction. Default: 0.
    #[serde(default)]
    pub diffuse: f64,
    /// Its front's emissivity. Default: 0.
    #[serde(default)]
    pub emissivity: f64,
    /// Its back's optics. Default: black, emissivity 0.
    pub back: Option<Optics>,
}

impl Plate {
    /// Its front's optics.
    fn front(&self) -> Optics {
        Optics { specular: self.specular, diffuse: self.diffuse, emissivity: self.emissivity }
    }

    /// Its front's and back's facets.
    fn facets(&self) -> [Facet; 2] {
        let n = unit(self.normal);
        let area = self.size_m[0] * self.size_m[1];
        let front = self.front();
        two_sided(area, n, self.center_m, &front, self.back.as_ref().unwrap_or(&Optics::BLACK))
    }

    /// Its front's and back's outlines.
    fn outlines(&self) -> [Vec<[f64; 3]>; 2] {
        let (n, a) = (unit(self.normal), unit(self.axis));
        let b = cross(n, a);
        let [length, width] = self.size_m;
        let c = self.center_m;
        let p = |along: f64, across: f64| -> [f64; 3] {
            std::array::from_fn(|i| c[i] + a[i] * along * length / 2.0 + b[i] * across * width / 2.0)
        };
        front_and_back(vec![p(-1.0, -1.0), p(1.0, -1.0), p(1.0, 1.0), p(-1.0, 1.0)])
    }

    /// Its checks, `Err((key under the plate, why))`.
    fn check(&self) -> Result<(), (&'static str, String)> {
        if !self.size_m.iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(("size_m", format!("must be positive finite numbers, got {:?}", self.size_m)));
        }
        if !self.center_m.iter().all(|x| x.is_finite()) {
            return Err(("center_m", format!("must be finite numbers, got {:?}", self.center_m)));
        }
        let length = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        for (key, v) in [("normal", self.normal), ("axis", self.axis)] {
            if !(v.iter().all(|x| x.is_finite()) && length(v) > 0.0) {
                return Err((key, format!("must be a finite, nonzero vector, got {v:?}")));
            }
        }
        let (a, n) = (unit(self.axis), unit(self.normal));
        let cos = a[0] * n[0] + a[1] * n[1] + a[2] * n[2];
        if cos.abs() > 1e-6 {
            return Err(("axis", format!("must be at right angles to normal (their cosine is {cos})")));
        }
        let front = self.front();
        front.check().map_err(|why| ("specular", why))?;
        if let Some(b) = &self.back {
            b.check().map_err(|why| ("back", why))?;
        }
        Ok(())
    }
}

impl ShapeKind {
    /// The name a scenario gives the kind.
    pub fn name(self) -> &'static str {
        match self {
            ShapeKind::Facets => "facets",
            ShapeKind::BoxPanel => "box_panel",
            ShapeKind::Cylinder => "cylinder",
            ShapeKind::Sphere => "sphere",
            ShapeKind::Obj => "obj",
        }
    }
}

/// `[body.shape]`, as written.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeSection {
    /// `facets`, `box_panel`, `cylinder` or `sphere`.
    pub kind: ShapeKind,
    /// facets: the table (a CSV file beside the scenario, written in by
    /// the loader).
    pub facets: Option<FacetTable>,
    /// box_panel: the bus's edges along body x, y, z, m.
    pub bus_m: Option<[f64; 3]>,
    /// box_panel: the bus's centre from the centre of mass, m. Default: 0.
    pub bus_center_m: Option<[f64; 3]>,
    /// box_panel: the panel's length (along `panel_axis`) and width, m.
    pub panel_m: Option<[f64; 2]>,
    /// box_panel: the middle of the panel's root edge from the centre of
    /// mass, m.
    pub panel_root_m: Option<[f64; 3]>,
    /// box_panel: the direction the panel runs from its root (body axes).
    pub panel_axis: Option<[f64; 3]>,
    /// box_panel: the panel front's normal at zero tilt (at right angles to
    /// `panel_axis`).
    pub panel_normal: Option<[f64; 3]>,
    /// box_panel: the panel turned about `panel_axis` (right-handed), deg.
    /// Default: 0.
    pub panel_tilt_deg: Option<Number>,
    /// box_panel: the panel front's specular fraction. Default: 0.
    pub panel_specular: Option<Number>,
    /// box_panel: the panel front's diffuse fraction. Default: 0.
    pub panel_diffuse: Option<Number>,
    /// box_panel: the panel front's emissivity. Default: 0.
    pub panel_emissivity: Option<f64>,
    /// box_panel: the panel back's optics. Default: black, emissivity 0.
    pub panel_back: Option<Optics>,
    /// box_panel, cylinder: flat plates added to the shape (an antenna, a
    /// radiator), two facets each.
    pub plates: Option<Vec<Plate>>,
    /// cylinder, sphere: the radius, m.
    pub radius_m: Option<f64>,
    /// cylinder: the length, m.
    pub length_m: Option<f64>,
    /// cylinder: the body axis it lies along, `"x"`, `"y"` or `"z"`.
    /// Default: z.
    pub axis: Option<BodyAxis>,
    /// cylinder: the centre of mass along the cylinder's axis (+z, or +x
    /// or +y with `axis`) from its middle, m. Default: 0.
    pub com_offset_m: Option<Number>,
    /// cylinder: side facets (default 24), or `"smooth"` (the side in
    /// closed form); sphere: facets around (default 24, in 12 bands).
    pub segments: Option<Segments>,
    /// The body surface's specular fraction (bus, cylinder, sphere). Default: 0.
    pub specular: Option<Number>,
    /// The body surface's diffuse fraction. Default: 0.
    pub diffuse: Option<Number>,
    /// The body surface's emissivity. Default: 0.
    pub emissivity: Option<f64>,
    /// obj: the triangles (an OBJ file beside the scenario, written in by
    /// the loader).
    pub obj: Option<ObjTable>,
    /// obj: the optics of named groups; the others take the body
    /// surface's (`specular`, `diffuse`, `emissivity`).
    pub groups: Option<std::collections::BTreeMap<String, GroupOptics>>,
    /// obj: metres per unit of the file. Default: 1.
    pub scale: Option<f64>,
    /// obj: the centre of mass in the file's axes, in metres (after
    /// `scale`). Default: the origin.
    pub com_m: Option<[f64; 3]>,
}

/// The per-run numbers of a shape (NaN where the shape has none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct ShapeNumbers {
    pub(super) panel_tilt_deg: f64,
    pub(super) com_offset_m: f64,
    pub(super) specular: f64,
    pub(super) diffuse: f64,
    pub(super) panel_specular: f64,
    pub(super) panel_diffuse: f64,
}

impl ShapeNumbers {
    /// Each number from `value` of its factor (NaN for one not given).
    pub(super) fn of(value: impl Fn(crate::Factor) -> f64) -> Self {
        use crate::Factor;
        ShapeNumbers {
            panel_tilt_deg: value(Factor::PanelTilt),
            com_offset_m: value(Factor::ComOffset),
            specular: value(Factor::Specular),
            diffuse: value(Factor::Diffuse),
            panel_specular: value(Factor::PanelSpecular),
            panel_diffuse: value(Factor::PanelDiffuse),
        }
    }

    /// The drawn (or fixed) optics of a surface, each within 0..1 and
    /// leaving a share to absorb (absorbed = 1 - specular - diffuse, as
    /// the facets take it): `Err((key, why))` naming the shape's own key,
    /// where the facets' own check could name only a facet's number.
    pub(super) fn check_optics(&self) -> Result<(), (String, String)> {
        let or0 = |x: f64| if x.is_nan() { 0.0 } else { x };
        for (prefix, s, d) in
            [("", self.specular, self.diffuse), ("panel_", self.panel_specular, self.panel_diffuse)]
        {
            let (s, d) = (or0(s), or0(d));
            for (name, x) in [("specular", s), ("diffuse", d)] {
                if !(0.0..=1.0).contains(&x) {
                    return Err((
                        format!("body.shape.{prefix}{name}"),
                        format!("must be within 0..1, got {x}"),
                    ));
                }
            }
            if 1.0 - s - d < 0.0 {
                let why = format!(
                    "{prefix}specular + {prefix}diffuse = {} is more than 1, which leaves a negative share to absorb (absorbed = 1 - specular - diffuse)",
                    s + d
                );
                return Err((format!("body.shape.{prefix}specular"), why));
            }
        }
        Ok(())
    }
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / n)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// A triangle's area, unit normal (by the right-hand rule over its
/// corners) and centroid from the centre of mass `com`, in metres: corners
/// scaled by `scale`.
fn triangle(v: &[[f64; 3]; 3], scale: f64, com: [f64; 3]) -> (f64, [f64; 3], [f64; 3]) {
    let edge = |k: usize| -> [f64; 3] { std::array::from_fn(|i| (v[k][i] - v[0][i]) * scale) };
    let n = cross(edge(1), edge(2));
    let twice = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let centroid = std::array::from_fn(|i| scale * (v[0][i] + v[1][i] + v[2][i]) / 3.0 - com[i]);
    (0.5 * twice, n.map(|x| x / twice), centroid)
}

fn facet(
    area: f64,
    normal: [f64; 3],
    centroid: [f64; 3],
    optics: (f64, f64),
    emissivity: (f64, f64),
) -> Facet {
    let (specular, diffuse) = optics;
    Facet {
        area_m2: area,
        normal,
        centroid_m: centroid,
        absorbed: 1.0 - specular - diffuse,
        specular,
        diffuse,
        emissivity,
    }
}

/// A thin sheet's two facets at `centroid`: its front (unit normal `n`)
/// with `front`'s optics and its back (-n) with `back`'s, each side's heat
/// shared with the other side's emissivity.
fn two_sided(area: f64, n: [f64; 3], centroid: [f64; 3], front: &Optics, back: &Optics) -> [Facet; 2] {
    [
        facet(area, n, centroid, (front.specular, front.diffuse), (front.emissivity, back.emissivity)),
        facet(
            area,
            n.map(|x| -x),
            centroid,
            (back.specular, back.diffuse),
            (back.emissivity, front.emissivity),
        ),
    ]
}

/// A thin sheet's two outlines: `front` as given (counter-clockwise seen
/// from its front) and reversed for the back.
fn front_and_back(front: Vec<[f64; 3]>) -> [Vec<[f64; 3]>; 2] {
    let mut back = front.clone();
    back.reverse();
    [front, back]
}

/// A box_panel's panel for a run: its size, the unit direction it runs
/// from its root, its front's unit normal (tilted), and its root.
struct Panel {
    length: f64,
    width: f64,
    axis: [f64; 3],
    normal: [f64; 3],
    root: [f64; 3],
}

impl ShapeSection {
    /// The panel of a box_panel shape for the numbers `v`.
    fn panel(&self, v: &ShapeNumbers) -> Panel {
        let [length, width] = self.panel_m.unwrap_or_default();
        let axis = unit(self.panel_axis.unwrap_or([1.0, 0.0, 0.0]));
        let n0 = unit(self.panel_normal.unwrap_or([0.0, 0.0, 1.0]));
        let tilt = if v.panel_tilt_deg.is_nan() { 0.0 } else { v.panel_tilt_deg };
        let (s, c) = tilt.to_radians().sin_cos();
        let an = cross(axis, n0);
        let normal = std::array::from_fn(|i| n0[i] * c + an[i] * s);
        Panel { length, width, axis, normal, root: self.panel_root_m.unwrap_or_default() }
    }

    /// The number under `key` (one of the keys a factor can draw).
    ///
    /// # Panics
    /// If `key` is not one of them.
    pub(super) fn number_mut(&mut self, key: &str) -> &mut Option<Number> {
        match key {
            "panel_tilt_deg" => &mut self.panel_tilt_deg,
            "com_offset_m" => &mut self.com_offset_m,
            "specular" => &mut self.specular,
            "diffuse" => &mut self.diffuse,
            "panel_specular" => &mut self.panel_specular,
            "panel_diffuse" => &mut self.panel_diffuse,
            _ => panic!("`{key}` is not a number of a shape"),
        }
    }

    /// How many facets every run of this shape has (the lanes of a batch
    /// must have as many); 0 for a table not yet read.
    pub fn facet_count(&self) -> usize {
        match self.kind {
            ShapeKind::Facets => match &self.facets {
                Some(FacetTable::Inline(rows)) => rows.len(),
                _ => 0,
            },
            ShapeKind::BoxPanel => 8 + self.plate_facets(),
            ShapeKind::Cylinder if self.smooth() => 2 + self.plate_facets(),
            ShapeKind::Cylinder => self.segment_count() + 2 + self.plate_facets(),
            ShapeKind::Sphere => {
                let n = self.segment_count();
                n * (n / 2)
            }
            ShapeKind::Obj => match &self.obj {
                Some(ObjTable::Inline(triangles)) => triangles
                    .iter()
                    .map(|t| 1 + usize::from(self.group(&t.group).is_some_and(|g| g.back.is_some())))
                    .sum(),
                _ => 0,
            },
        }
    }

    /// The facets a cylinder's side or a sphere is cut into: `segments`'
    /// count, 24 by default (and for a smooth side, which has none).
    fn segment_count(&self) -> usize {
        match self.segments {
            Some(Segments::Count(n)) => n,
            _ => 24,
        }
    }

    /// Whether the shape is a cylinder with a smooth side.
    pub fn smooth(&self) -> bool {
        self.kind == ShapeKind::Cylinder && self.segments == Some(Segments::Smooth)
    }

    /// A smooth cylinder's side, for a run with the numbers `v` (none for
    /// any other shape). Unchecked, as the facets are.
    pub(super) fn sides(&self, v: &ShapeNumbers) -> Vec<CylinderSide> {
        if !self.smooth() {
            return Vec::new();
        }
        let or0 = |x: f64| if x.is_nan() { 0.0 } else { x };
        let (specular, diffuse) = (or0(v.specular), or0(v.diffuse));
        vec![CylinderSide {
            axis: self.axis.unwrap_or_default().place([0.0, 0.0, 1.0]),
            offset_m: -or0(v.com_offset_m),
            radius_m: self.radius_m.unwrap_or(0.0),
            length_m: self.length_m.unwrap_or(0.0),
            absorbed: 1.0 - specular - diffuse,
            specular,
            diffuse,
            emissivity: self.emissivity.unwrap_or(0.0),
        }]
    }

    /// How many facets the added plates have (two each).
    fn plate_facets(&self) -> usize {
        2 * self.plates.as_ref().map_or(0, Vec::len)
    }

    /// The optics that `groups` gives the group `name`, if any.
    fn group(&self, name: &str) -> Option<&GroupOptics> {
        self.groups.as_ref().and_then(|g| g.get(name))
    }

    /// The facets of a run with the numbers `v`. Unchecked: the body's
    /// validation refuses a facet that cannot exist.
    pub(super) fn facets(&self, v: &ShapeNumbers) -> Vec<Facet> {
        let or0 = |x: f64| if x.is_nan() { 0.0 } else { x };
        let surface = (or0(v.specular), or0(v.diffuse));
        let e = self.emissivity.unwrap_or(0.0);
        match self.kind {
            ShapeKind::Facets => match &self.facets {
                Some(FacetTable::Inline(rows)) => rows.iter().map(FacetRow::facet).collect(),
                _ => Vec::new(),
            },
            ShapeKind::BoxPanel => {
                let [lx, ly, lz] = self.bus_m.unwrap_or_default();
                let c = self.bus_center_m.unwrap_or_default();
                let mut out = Vec::with_capacity(8);
                for (axis, area, half) in
                    [(0, ly * lz, lx / 2.0), (1, lx * lz, ly / 2.0), (2, lx * ly, lz / 2.0)]
                {
                    for sign in [1.0, -1.0] {
                        let mut n = [0.0; 3];
                        n[axis] = sign;
                        let mut centroid = c;
                        centroid[axis] += sign * half;
                        out.push(facet(area, n, centroid, surface, (e, 0.0)));
                    }
                }
                let Panel { length, width, axis: a, normal: n, root } = self.panel(v);
                let centroid: [f64; 3] = std::array::from_fn(|i| root[i] + a[i] * length / 2.0);
                let front = Optics {
                    specular: or0(v.panel_specular),
                    diffuse: or0(v.panel_diffuse),
                    emissivity: self.panel_emissivity.unwrap_or(0.0),
                };
                let back = self.panel_back.as_ref().unwrap_or(&Optics::BLACK);
                out.extend(two_sided(length * width, n, centroid, &front, back));
                out.extend(self.plates.iter().flatten().flat_map(Plate::facets));
                out
            }
            ShapeKind::Cylinder => {
                let (r, l) = (self.radius_m.unwrap_or(0.0), self.length_m.unwrap_or(0.0));
                let z0 = -or0(v.com_offset_m);
                // A smooth side is no facets ([`Self::sides`]) and its caps
                // are circles.
                let n = if self.smooth() { 0 } else { self.segment_count() };
                let half = std::f64::consts::PI / n as f64;
                let mut out = Vec::with_capacity(n + 2);
                for k in 0..n {
                    let phi = 2.0 * half * k as f64;
                    let normal = [phi.cos(), phi.sin(), 0.0];
                    let d = r * half.cos();
                    let centroid = [d * normal[0], d * normal[1], z0];
                    out.push(facet(2.0 * r * half.sin() * l, normal, centroid, surface, (e, 0.0)));
                }
                let cap = if n == 0 {
                    std::f64::consts::PI * r * r
                } else {
                    0.5 * n as f64 * r * r * (2.0 * half).sin()
                };
                out.push(facet(cap, [0.0, 0.0, 1.0], [0.0, 0.0, z0 + l / 2.0], surface, (e, 0.0)));
                out.push(facet(cap, [0.0, 0.0, -1.0], [0.0, 0.0, z0 - l / 2.0], surface, (e, 0.0)));
                let axis = self.axis.unwrap_or_default();
                for f in &mut out {
                    (f.normal, f.centroid_m) = (axis.place(f.normal), axis.place(f.centroid_m));
                }
                out.extend(self.plates.iter().flatten().flat_map(Plate::facets));
                out
            }
            ShapeKind::Sphere => {
                let r = self.radius_m.unwrap_or(0.0);
                let np = self.segment_count();
                let nt = np / 2;
                let pi = std::f64::consts::PI;
                let mut out = Vec::with_capacity(np * nt);
                for i in 0..nt {
                    let (t0, t1) = (pi * i as f64 / nt as f64, pi * (i + 1) as f64 / nt as f64);
                    let theta = 0.5 * (t0 + t1);
                    for j in 0..np {
                        let phi = 2.0 * pi * (j as f64 + 0.5) / np as f64;
                        let n = [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()];
                        let area = r * r * (t0.cos() - t1.cos()) * 2.0 * pi / np as f64;
                        out.push(facet(area, n, n.map(|x| r * x), surface, (e, 0.0)));
                    }
                }
                out
            }
            ShapeKind::Obj => {
                let Some(ObjTable::Inline(triangles)) = &self.obj else { return Vec::new() };
                let scale = self.scale.unwrap_or(1.0);
                let com = self.com_m.unwrap_or_default();
                let mut out = Vec::with_capacity(triangles.len());
                for t in triangles {
                    let (area, normal, centroid) = triangle(&t.v, scale, com);
                    match self.group(&t.group) {
                        None => out.push(facet(area, normal, centroid, surface, (e, 0.0))),
                        Some(g) => {
                            let front = g.front();
                            match &g.back {
                                Some(b) => out.extend(two_sided(area, normal, centroid, &front, b)),
                                None => out.push(facet(
                                    area,
                                    normal,
                                    centroid,
                                    (g.specular, g.diffuse),
                                    (g.emissivity, 0.0),
                                )),
                            }
                        }
                    }
                }
                out
            }
        }
    }

    /// Each facet's outline, in the order of [`ShapeSection::facets`] (a
    /// flat polygon counter-clockwise seen from the facet's front, body
    /// axes, m), for self-shadowing; or why the shape has none.
    pub(super) fn outlines(&self, v: &ShapeNumbers) -> Result<Vec<Vec<[f64; 3]>>, &'static str> {
        let or0 = |x: f64| if x.is_nan() { 0.0 } else { x };
        match self.kind {
            ShapeKind::Facets => Err(
                "needs the facets' outlines, which a facet table does not give: build the shape (box_panel, cylinder) or give an OBJ file",
            ),
            ShapeKind::Sphere => Err("a sphere cannot shade itself: leave self_shadowing off"),
            ShapeKind::BoxPanel => {
                let [lx, ly, lz] = self.bus_m.unwrap_or_default();
                let c = self.bus_center_m.unwrap_or_default();
                let half = [lx / 2.0, ly / 2.0, lz / 2.0];
                let mut out = Vec::with_capacity(8);
                for axis in 0..3 {
                    for sign in [1.0, -1.0] {
                        let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
                        let corner = |a: f64, b: f64| {
                            let mut p = c;
                            p[axis] += sign * half[axis];
                            p[u] += a * half[u];
                            p[w] += b * half[w];
                            p
                        };
                        let mut o =
                            vec![corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
                        if sign < 0.0 {
                            o.reverse();
                        }
                        out.push(o);
                    }
                }
                let Panel { length, width, axis: a, normal: n, root } = self.panel(v);
                let b = cross(n, a);
                let p = |along: f64, across: f64| -> [f64; 3] {
                    std::array::from_fn(|i| root[i] + a[i] * along + b[i] * across)
                };
                out.extend(front_and_back(vec![
                    p(0.0, -width / 2.0),
                    p(length, -width / 2.0),
                    p(length, width / 2.0),
                    p(0.0, width / 2.0),
                ]));
                out.extend(self.plates.iter().flatten().flat_map(Plate::outlines));
                Ok(out)
            }
            ShapeKind::Cylinder if self.smooth() => Err(
                "needs the facets' outlines, which a smooth cylinder's side does not have: give segments = N (a count of side facets)",
            ),
            ShapeKind::Cylinder => {
                let (r, l) = (self.radius_m.unwrap_or(0.0), self.length_m.unwrap_or(0.0));
                let z0 = -or0(v.com_offset_m);
                let n = self.segment_count();
                let half = std::f64::consts::PI / n as f64;
                let rim = |phi: f64, z: f64| [r * phi.cos(), r * phi.sin(), z];
                let (low, high) = (z0 - l / 2.0, z0 + l / 2.0);
                let mut out: Vec<Vec<[f64; 3]>> = (0..n)
                    .map(|k| {
                        let phi = 2.0 * half * k as f64;
                        vec![
                            rim(phi - half, low),
                            rim(phi + half, low),
                            rim(phi + half, high),
                            rim(phi - half, high),
                        ]
                    })
                    .collect();
                let edge = |k: usize, z: f64| rim(2.0 * half * k as f64 + half, z);
                out.push((0..n).map(|k| edge(k, high)).collect());
                out.push((0..n).rev().map(|k| edge(k, low)).collect());
                let axis = self.axis.unwrap_or_default();
                for o in &mut out {
                    o.iter_mut().for_each(|p| *p = axis.place(*p));
                }
                out.extend(self.plates.iter().flatten().flat_map(Plate::outlines));
                Ok(out)
            }
            ShapeKind::Obj => {
                let Some(ObjTable::Inline(triangles)) = &self.obj else { return Ok(Vec::new()) };
                let scale = self.scale.unwrap_or(1.0);
                let com = self.com_m.unwrap_or_default();
                let place = |p: &[f64; 3]| -> [f64; 3] { std::array::from_fn(|i| scale * p[i] - com[i]) };
                let mut out = Vec::with_capacity(triangles.len());
                for t in triangles {
                    let o: Vec<[f64; 3]> = t.v.iter().map(place).collect();
                    if self.group(&t.group).is_some_and(|g| g.back.is_some()) {
                        out.extend(front_and_back(o));
                    } else {
                        out.push(o);
                    }
                }
                Ok(out)
            }
        }
    }

    /// The structural checks: the keys each kind needs and takes, sizes
    /// that are positive and finite, directions that are unit-able and at
    /// right angles. `Err((key, why))`, the key under `body.shape`.
    pub(super) fn check(&self) -> Result<(), (String, String)> {
        let e = |key: &str, msg: String| Err((format!("body.shape.{key}"), msg));
        let given: Vec<(&str, bool)> = vec![
            ("facets", self.facets.is_some()),
            ("bus_m", self.bus_m.is_some()),
            ("bus_center_m", self.bus_center_m.is_some()),
            ("panel_m", self.panel_m.is_some()),
            ("panel_root_m", self.panel_root_m.is_some()),
            ("panel_axis", self.panel_axis.is_some()),
            ("panel_normal", self.panel_normal.is_some()),
            ("panel_tilt_deg", self.panel_tilt_deg.is_some()),
            ("panel_specular", self.panel_specular.is_some()),
            ("panel_diffuse", self.panel_diffuse.is_some()),
            ("panel_emissivity", self.panel_emissivity.is_some()),
            ("panel_back", self.panel_back.is_some()),
            ("plates", self.plates.is_some()),
            ("radius_m", self.radius_m.is_some()),
            ("length_m", self.length_m.is_some()),
            ("axis", self.axis.is_some()),
            ("com_offset_m", self.com_offset_m.is_some()),
            ("segments", self.segments.is_some()),
            ("specular", self.specular.is_some()),
            ("diffuse", self.diffuse.is_some()),
            ("emissivity", self.emissivity.is_some()),
            ("obj", self.obj.is_some()),
            ("groups", self.groups.is_some()),
            ("scale", self.scale.is_some()),
            ("com_m", self.com_m.is_some()),
        ];
        let (required, allowed): (&[&str], &[&str]) = match self.kind {
            ShapeKind::Facets => (&["facets"], &[]),
            ShapeKind::BoxPanel => (
                &["bus_m", "panel_m", "panel_root_m", "panel_axis", "panel_normal"],
                &[
                    "bus_center_m",
                    "panel_tilt_deg",
                    "panel_specular",
                    "panel_diffuse",
                    "panel_emissivity",
                    "panel_back",
                    "plates",
                    "specular",
                    "diffuse",
                    "emissivity",
                ],
            ),
            ShapeKind::Cylinder => (
                &["radius_m", "length_m"],
                &["axis", "com_offset_m", "segments", "plates", "specular", "diffuse", "emissivity"],
            ),
            ShapeKind::Sphere => (&["radius_m"], &["segments", "specular", "diffuse", "emissivity"]),
            ShapeKind::Obj => (&["obj"], &["groups", "scale", "com_m", "specular", "diffuse", "emissivity"]),
        };
        let kind = self.kind.name();
        for (key, is_given) in &given {
            if required.contains(key) && !is_given {
                return e(key, format!("is required for this shape ({kind})"));
            }
            if *is_given && !required.contains(key) && !allowed.contains(key) {
                return e(key, format!("is not a key of this shape ({kind})"));
            }
        }
        let positive = |key: &str, values: &[f64]| {
            if values.iter().all(|x| x.is_finite() && *x > 0.0) {
                Ok(())
            } else {
                e(key, format!("must be positive finite numbers, got {values:?}"))
            }
        };
        if let Some(b) = self.bus_m {
            positive("bus_m", &b)?;
        }
        if let Some(p) = self.panel_m {
            positive("panel_m", &p)?;
        }
        if let Some(r) = self.radius_m {
            positive("radius_m", &[r])?;
        }
        if let Some(x) = self.scale {
            positive("scale", &[x])?;
        }
        if let Some(l) = self.length_m {
            positive("length_m", &[l])?;
        }
        for (key, v) in
            [("bus_center_m", self.bus_center_m), ("panel_root_m", self.panel_root_m), ("com_m", self.com_m)]
        {
            if let Some(v) = v
                && !v.iter().all(|x| x.is_finite())
            {
                return e(key, format!("must be finite numbers, got {v:?}"));
            }
        }
        let length = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        for (key, v) in [("panel_axis", self.panel_axis), ("panel_normal", self.panel_normal)] {
            if let Some(v) = v
                && !(v.iter().all(|x| x.is_finite()) && length(v) > 0.0)
            {
                return e(key, format!("must be a finite, nonzero vector, got {v:?}"));
            }
        }
        if let (Some(a), Some(n)) = (self.panel_axis, self.panel_normal) {
            let (a, n) = (unit(a), unit(n));
            let cos = a[0] * n[0] + a[1] * n[1] + a[2] * n[2];
            if cos.abs() > 1e-6 {
                return e(
                    "panel_normal",
                    format!("must be at right angles to panel_axis (their cosine is {cos})"),
                );
            }
        }
        match self.segments {
            Some(Segments::Count(n)) => {
                let least = if self.kind == ShapeKind::Sphere { 4 } else { 3 };
                if !(least..=1000).contains(&n) {
                    return e("segments", format!("must be {least} to 1000 or \"smooth\", got {n}"));
                }
            }
            Some(Segments::Smooth) if self.kind != ShapeKind::Cylinder => {
                return e(
                    "segments",
                    "\"smooth\" is a cylinder's side in closed form; a sphere's segments are a count, 4 to 1000"
                        .into(),
                );
            }
            _ => {}
        }
        for (key, x) in [("emissivity", self.emissivity), ("panel_emissivity", self.panel_emissivity)] {
            if let Some(x) = x
                && !(0.0..=1.0).contains(&x)
            {
                return e(key, format!("must be within 0..1, got {x}"));
            }
        }
        if let Some(b) = &self.panel_back {
            b.check().or_else(|why| e("panel_back", why))?;
        }
        for (i, plate) in self.plates.iter().flatten().enumerate() {
            plate.check().or_else(|(key, why)| e(&format!("plates[{i}].{key}"), why))?;
        }
        for (name, g) in self.groups.iter().flatten() {
            let front = g.front();
            front
                .check()
                .and(g.back.as_ref().map_or(Ok(()), Optics::check))
                .or_else(|why| e(&format!("groups.{name}"), why))?;
            if let Some(ObjTable::Inline(triangles)) = &self.obj
                && !triangles.iter().any(|t| &t.group == name)
            {
                let mut names: Vec<&str> = triangles.iter().map(|t| t.group.as_str()).collect();
                names.dedup();
                names.sort_unstable();
                names.dedup();
                return e(
                    &format!("groups.{name}"),
                    format!(
                        "no triangle of the OBJ file is in this group; its groups are {}",
                        names.join(", ")
                    ),
                );
            }
        }
        match (self.kind, &self.facets, &self.obj) {
            (ShapeKind::Facets, Some(FacetTable::File(name)), _) => e(
                "facets",
                format!(
                    "the table `{name}` is read by despin's loader (`despin run`, `Scenario.from_file`), which writes its rows into the scenario"
                ),
            ),
            (ShapeKind::Facets, Some(FacetTable::Inline(rows)), _) if rows.is_empty() => {
                e("facets", "has no facets".into())
            }
            (ShapeKind::Facets, Some(FacetTable::Inline(rows)), _) => {
                for (i, row) in rows.iter().enumerate() {
                    row.facet()
                        .check()
                        .or_else(|why| e(&format!("facets[{i}]"), format!("facet {}: {why}", i + 1)))?;
                }
                Ok(())
            }
            (ShapeKind::Obj, _, Some(ObjTable::File(name))) => e(
                "obj",
                format!(
                    "the OBJ file `{name}` is read by despin's loader (`despin run`, `Scenario.from_file`), which writes its triangles into the scenario"
                ),
            ),
            (ShapeKind::Obj, _, Some(ObjTable::Inline(triangles))) if triangles.is_empty() => {
                e("obj", "has no triangles".into())
            }
            (ShapeKind::Obj, _, Some(ObjTable::Inline(triangles))) => {
                let (scale, com) = (self.scale.unwrap_or(1.0), self.com_m.unwrap_or_default());
                for (i, t) in triangles.iter().enumerate() {
                    if !t.v.iter().flatten().all(|x| x.is_finite()) {
                        return e(
                            &format!("obj[{i}].f"),
                            format!("triangle {}: a corner is not finite", i + 1),
                        );
                    }
                    let (area, ..) = triangle(&t.v, scale, com);
                    if !area.is_finite() {
                        return e(
                            &format!("obj[{i}].f"),
                            format!(
                                "triangle {}: its area overflows (corners of metres in body axes)",
                                i + 1
                            ),
                        );
                    }
                    if area == 0.0 {
                        return e(
                            &format!("obj[{i}].f"),
                            format!("triangle {}: its corners are in a line (no area)", i + 1),
                        );
                    }
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numbers() -> ShapeNumbers {
        ShapeNumbers { specular: 0.2, diffuse: 0.3, ..ShapeNumbers::of(|_| f64::NAN) }
    }

    fn shape(text: &str) -> ShapeSection {
        toml::from_str(text).unwrap()
    }

    fn total_area(f: &[Facet]) -> f64 {
        f.iter().map(|f| f.area_m2).sum()
    }

    /// The projected area along `s`: the facets facing it.
    fn projected(f: &[Facet], s: [f64; 3]) -> f64 {
        f.iter()
            .map(|f| f.area_m2 * (f.normal[0] * s[0] + f.normal[1] * s[1] + f.normal[2] * s[2]).max(0.0))
            .sum()
    }

    #[test]
    fn a_box_and_panel_has_its_areas_and_its_panel_turns_about_its_axis() {
        let s = shape(
            r#"kind = "box_panel"
               bus_m = [10.0, 2.6, 2.8]
               panel_m = [14.0, 5.0]
               panel_root_m = [-5.0, 0.0, 0.0]
               panel_axis = [-1.0, 0.0, 0.0]
               panel_normal = [0.0, 0.0, 1.0]"#,
        );
        assert_eq!(s.check(), Ok(()));
        let f = s.facets(&ShapeNumbers { panel_tilt_deg: 90.0, ..numbers() });
        assert_eq!(f.len(), s.facet_count());
        let bus = 2.0 * (10.0 * 2.6 + 10.0 * 2.8 + 2.6 * 2.8);
        assert!((total_area(&f) - bus - 2.0 * 70.0).abs() < 1e-9);
        // Tilted 90 deg about -x, the front's normal +z turns to +y.
        let front = f[6];
        assert!((front.normal[1] - 1.0).abs() < 1e-12 && front.normal[2].abs() < 1e-12, "{:?}", front.normal);
        assert_eq!(front.centroid_m, [-12.0, 0.0, 0.0]);
        assert!((f[0].absorbed - 0.5).abs() < 1e-15 && f[6].absorbed == 1.0);
        assert_eq!(f.iter().map(|x| x.check()).find(Result::is_err), None);
    }

    #[test]
    fn a_cylinder_and_a_sphere_have_their_projected_areas() {
        let c = shape("kind = \"cylinder\"\nradius_m = 2.0\nlength_m = 8.0\nsegments = 96");
        assert_eq!(c.check(), Ok(()));
        let f = c.facets(&ShapeNumbers { com_offset_m: 1.5, ..numbers() });
        assert_eq!(f.len(), 98);
        // Side on: 2 r l; end on: pi r^2 (a 96-gon inscribed in the
        // circle, within 0.1%).
        assert!((projected(&f, [1.0, 0.0, 0.0]) / 32.0 - 1.0).abs() < 1e-3);
        assert!((projected(&f, [0.0, 0.0, 1.0]) / (std::f64::consts::PI * 4.0) - 1.0).abs() < 1e-3);
        // The centre of mass 1.5 m along +z from the middle: the top cap at 2.5 m.
        assert!((f[96].centroid_m[2] - 2.5).abs() < 1e-12 && (f[97].centroid_m[2] + 5.5).abs() < 1e-12);
        // Along body x: end on along x, side on along y and z; the caps on x.
        let along_x =
            shape("kind = \"cylinder\"\nradius_m = 2.0\nlength_m = 8.0\nsegments = 96\naxis = \"x\"");
        assert_eq!(along_x.check(), Ok(()));
        let f = along_x.facets(&ShapeNumbers { com_offset_m: 1.5, ..numbers() });
        assert!((projected(&f, [1.0, 0.0, 0.0]) / (std::f64::consts::PI * 4.0) - 1.0).abs() < 1e-3);
        assert!((projected(&f, [0.0, 1.0, 0.0]) / 32.0 - 1.0).abs() < 1e-3);
        assert!((projected(&f, [0.0, 0.0, 1.0]) / 32.0 - 1.0).abs() < 1e-3);
        assert_eq!((f[96].normal, f[96].centroid_m), ([1.0, 0.0, 0.0], [2.5, 0.0, 0.0]));
        let bad = toml::from_str::<ShapeSection>(
            "kind = \"cylinder\"\nradius_m = 1.0\nlength_m = 1.0\naxis = \"w\"",
        );
        assert!(bad.is_err());
        let s = shape("kind = \"sphere\"\nradius_m = 1.0\nsegments = 48");
        let f = s.facets(&numbers());
        assert_eq!(f.len(), s.facet_count());
        for dir in [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.6, 0.0, 0.8]] {
            assert!((projected(&f, dir) / std::f64::consts::PI - 1.0).abs() < 5e-3, "{dir:?}");
        }
    }

    /// A flat polygon's area, unit normal (Newell's) and centroid.
    fn polygon(o: &[[f64; 3]]) -> (f64, [f64; 3], [f64; 3]) {
        let (mut twice, mut weighted, mut total) = ([0.0; 3], [0.0; 3], 0.0);
        for j in 1..o.len() - 1 {
            let (e1, e2) =
                (std::array::from_fn(|i| o[j][i] - o[0][i]), std::array::from_fn(|i| o[j + 1][i] - o[0][i]));
            let n = cross(e1, e2);
            let area = 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            for i in 0..3 {
                twice[i] += n[i];
                weighted[i] += area * (o[0][i] + o[j][i] + o[j + 1][i]) / 3.0;
            }
            total += area;
        }
        (total, unit(twice), weighted.map(|x| x / total))
    }

    #[test]
    fn every_outline_has_its_facets_area_normal_and_centroid() {
        let box_panel = shape(
            r#"kind = "box_panel"
               bus_m = [10.0, 2.6, 2.8]
               bus_center_m = [0.5, 0.0, 0.0]
               panel_m = [14.0, 5.0]
               panel_root_m = [-4.5, 0.0, 0.0]
               panel_axis = [-0.927184, 0.0, 0.374607]
               panel_normal = [0.374607, 0.0, 0.927184]
               [[plates]]
               size_m = [10.0, 1.3]
               center_m = [0.5, 0.0, -1.6]
               normal = [0.0, 0.0, -1.0]
               axis = [1.0, 0.0, 0.0]"#,
        );
        let cylinder = shape(
            "kind = \"cylinder\"\nradius_m = 2.0\nlength_m = 8.0\nsegments = 12\n\
             [[plates]]\nsize_m = [3.0, 1.0]\ncenter_m = [2.5, 0, 1]\nnormal = [0.6, 0.8, 0]\naxis = [0, 0, 1]",
        );
        let along_y =
            shape("kind = \"cylinder\"\nradius_m = 2.0\nlength_m = 8.0\nsegments = 12\naxis = \"y\"");
        for (s, v) in [
            (&box_panel, ShapeNumbers { panel_tilt_deg: 17.0, ..numbers() }),
            (&cylinder, ShapeNumbers { com_offset_m: 1.5, ..numbers() }),
            (&along_y, ShapeNumbers { com_offset_m: 1.5, ..numbers() }),
        ] {
            let (facets, outlines) = (s.facets(&v), s.outlines(&v).unwrap());
            assert_eq!(facets.len(), outlines.len());
            for (f, o) in facets.iter().zip(&outlines) {
                let (area, normal, centroid) = polygon(o);
                assert!((area - f.area_m2).abs() < 1e-9 * f.area_m2, "{f:?}: {area}");
                assert!((0..3).all(|i| (normal[i] - f.normal[i]).abs() < 1e-6), "{f:?}: {normal:?}");
                assert!((0..3).all(|i| (centroid[i] - f.centroid_m[i]).abs() < 1e-9), "{f:?}: {centroid:?}");
            }
        }
        assert!(shape("kind = \"sphere\"\nradius_m = 1.0").outlines(&numbers()).is_err());
    }

    #[test]
    fn a_plate_adds_its_front_and_back_and_is_checked() {
        let s = shape(
            r#"kind = "cylinder"
               radius_m = 1.0
               length_m = 4.0
               [[plates]]
               name = "antenna"
               size_m = [10.0, 1.3]
               center_m = [0.5, 0.0, -1.6]
               normal = [0.0, 0.0, -2.0]
               axis = [1.0, 0.0, 0.0]
               specular = 0.3
               diffuse = 0.2
               emissivity = 0.8
               back = { specular = 0.1, diffuse = 0.1, emissivity = 0.5 }"#,
        );
        assert_eq!(s.check(), Ok(()));
        let f = s.facets(&numbers());
        assert_eq!(f.len(), s.facet_count());
        assert_eq!(f.len(), 24 + 2 + 2);
        let (front, back) = (f[26], f[27]);
        assert_eq!(
            (front.area_m2, front.normal, front.centroid_m),
            (13.0, [0.0, 0.0, -1.0], [0.5, 0.0, -1.6])
        );
        assert_eq!((front.specular, front.diffuse, front.emissivity), (0.3, 0.2, (0.8, 0.5)));
        assert!((front.absorbed - 0.5).abs() < 1e-15);
        assert_eq!((back.normal, back.specular, back.emissivity), ([0.0, 0.0, 1.0], 0.1, (0.5, 0.8)));
        // Its torque: a lone plate 13 m^2 lit face on, 0.5 m along x from
        // the centre of mass: P A (1 + rho_s + 2/3 rho_d) 0.5 about y.
        let plate = [front];
        let (force, torque) = engine::radiation::force_and_torque(&plate, [0.0, 0.0, -1.0], 1.0, false);
        let push = 13.0 * (1.0 + 0.3 + 2.0 / 3.0 * 0.2);
        assert!(
            (force[2] - push).abs() < 1e-12 && (torque[1] + 0.5 * push).abs() < 1e-12,
            "{force:?} {torque:?}"
        );
        let refused = |plate: &str, key: &str, why: &str| {
            let s = shape(&format!("kind = \"sphere\"\nradius_m = 1.0\n[[plates]]\n{plate}"));
            let (k, w) = s.check().unwrap_err();
            assert_eq!(k, format!("body.shape.{key}"), "{w}");
            assert!(w.contains(why), "{w}");
        };
        let ok = "size_m = [1, 1]\ncenter_m = [0, 0, 0]\nnormal = [0, 0, 1]\naxis = [1, 0, 0]";
        refused(ok, "plates", "not a key of this shape (sphere)");
        let box_of = |plate: String| {
            format!(
                "kind = \"box_panel\"\nbus_m = [1, 1, 1]\npanel_m = [1, 1]\npanel_root_m = [0.5, 0, 0]\n\
                 panel_axis = [1, 0, 0]\npanel_normal = [0, 0, 1]\n[[plates]]\n{plate}"
            )
        };
        let refused_in_box = |plate: String, key: &str, why: &str| {
            let (k, w) = shape(&box_of(plate)).check().unwrap_err();
            assert_eq!(k, format!("body.shape.{key}"), "{w}");
            assert!(w.contains(why), "{w}");
        };
        assert_eq!(shape(&box_of(ok.into())).check(), Ok(()));
        assert_eq!(shape(&box_of(ok.into())).facet_count(), 10);
        refused_in_box(ok.replace("[1, 0, 0]", "[1, 0, 1]"), "plates[0].axis", "right angles");
        refused_in_box(ok.replace("size_m = [1, 1]", "size_m = [1, 0]"), "plates[0].size_m", "positive");
        refused_in_box(ok.replace("[0, 0, 1]", "[0, 0, 0]"), "plates[0].normal", "nonzero");
        refused_in_box(
            format!("{ok}\nspecular = 0.7\ndiffuse = 0.5"),
            "plates[0].specular",
            "sum to at most 1",
        );
        assert!(toml::from_str::<ShapeSection>(&box_of(format!("{ok}\ncolour = 1"))).is_err());
    }

    #[test]
    fn a_shape_refuses_what_it_does_not_take_and_needs_what_it_does() {
        let miss = shape("kind = \"cylinder\"\nradius_m = 2.0");
        assert_eq!(miss.check().unwrap_err().0, "body.shape.length_m");
        let extra = shape("kind = \"sphere\"\nradius_m = 2.0\nlength_m = 3.0");
        let (key, why) = extra.check().unwrap_err();
        assert_eq!(key, "body.shape.length_m");
        assert!(why.contains("not a key"), "{why}");
        let bad = shape(
            r#"kind = "box_panel"
               bus_m = [1.0, 1.0, 1.0]
               panel_m = [2.0, 1.0]
               panel_root_m = [0.5, 0.0, 0.0]
               panel_axis = [1.0, 0.0, 0.0]
               panel_normal = [1.0, 0.0, 1.0]"#,
        );
        assert!(bad.check().unwrap_err().1.contains("right angles"));
        let negative = shape("kind = \"sphere\"\nradius_m = -1.0");
        assert!(negative.check().unwrap_err().1.contains("positive"));
    }
}
