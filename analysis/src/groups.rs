//! How a reader reads a group's name: the same words in the printed tables
//! and in the figures, with units.
//!
//! A group's key (the `group` column of runs.arrow and of every table) is
//! the scenario's cell name followed by the levels that tell its runs apart,
//! as `key=value` tokens (`no moment scale_s_m4=312500`), or a population's
//! object id. The key stays what scripts select on; [`GroupName`] is that
//! key taken apart once, and [`Names`] the names a reader sees: the cell's
//! own words, the tensor's scale as a multiple of the paper's F0, the
//! residual moment in A m^2, angles in degrees (`no moment, F = 5 F0`).

use std::collections::BTreeMap;

use crate::runs::ObjectName;
use crate::tables::ALL;

/// The paper's unit of the eddy-current tensor's scale, S m^4 (docs/model.md).
pub const F0_S_M4: f64 = 62.5e3;

/// The two typefaces one name is set in: plain text for the terminal
/// (`F0`, `m^2`, `deg`), or typeset for a figure (`F₀`, `m²`, `°`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Face {
    /// ASCII, for printed tables.
    Plain,
    /// With sub- and superscripts, for figures.
    Typeset,
}

impl Face {
    fn f0(self) -> &'static str {
        match self {
            Face::Plain => "F0",
            Face::Typeset => "F\u{2080}",
        }
    }

    fn squared(self) -> &'static str {
        match self {
            Face::Plain => "^2",
            Face::Typeset => "\u{b2}",
        }
    }

    fn degrees(self) -> &'static str {
        match self {
            Face::Plain => " deg",
            Face::Typeset => "\u{b0}",
        }
    }

    fn sub_zero(self) -> &'static str {
        match self {
            Face::Plain => "0",
            Face::Typeset => "\u{2080}",
        }
    }
}

/// A group's key taken apart: the cell's words and the levels that follow.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupName {
    /// The cell's own name (its `label`, or the scenario's name).
    pub cell: String,
    /// The levels, in the key's order: the factor's last key part and its
    /// value as written.
    pub levels: Vec<(String, String)>,
}

impl GroupName {
    /// Takes `group` apart: the words before the first `key=value` token
    /// are the cell's name, the tokens from there on its levels.
    pub fn parse(group: &str) -> GroupName {
        let mut cell: Vec<&str> = Vec::new();
        let mut levels = Vec::new();
        for token in group.split(' ').filter(|t| !t.is_empty()) {
            match token.split_once('=') {
                Some((key, value)) if !key.is_empty() => levels.push((key.to_string(), value.to_string())),
                _ if levels.is_empty() => cell.push(token),
                // A word after the levels (a cell label never follows them):
                // kept as a level without a value, so nothing is lost.
                _ => levels.push((token.to_string(), String::new())),
            }
        }
        GroupName { cell: cell.join(" "), levels }
    }

    /// The name a reader sees, in `face`; the cell's name is left out when
    /// it is the campaign's own (the title says it) and levels follow.
    pub fn display(&self, campaign: &str, face: Face) -> String {
        let mut words: Vec<String> = Vec::new();
        if !self.cell.is_empty() && (self.cell != campaign || self.levels.is_empty()) {
            words.push(self.cell.clone());
        }
        for (key, value) in &self.levels {
            let number = value.parse::<f64>().ok();
            let word = match (key.as_str(), number) {
                ("scale_s_m4", Some(v)) => format!("F = {}", multiple(v / F0_S_M4, face.f0())),
                ("magnitude_a_m2", Some(v)) => format!("|m| = {} A m{}", number_text(v), face.squared()),
                ("direction", _) if words.last().is_some_and(|w| w.starts_with("|m|")) => {
                    let m = words.pop().unwrap_or_default();
                    format!("{m} along {value}")
                }
                ("direction", _) => format!("m along {value}"),
                ("altitude_km", Some(v)) => format!("h = {} km", number_text(v)),
                ("inclination_deg", Some(v)) => format!("i = {}{}", number_text(v), face.degrees()),
                ("raan_deg", Some(v)) => format!("RAAN = {}{}", number_text(v), face.degrees()),
                ("u0_deg", Some(v)) => format!("u{} = {}{}", face.sub_zero(), number_text(v), face.degrees()),
                ("omega_deg_s", Some(v)) => {
                    let (omega, unit) =
                        if face == Face::Typeset { ("\u{3c9}", " \u{b0}/s") } else { ("omega", " deg/s") };
                    format!("{omega}{} = {}{unit}", face.sub_zero(), number_text(v))
                }
                (k, Some(v)) if k.starts_with("diagonal_s_m4") => {
                    let a = axis(k);
                    format!("F{a}{a} = {}", multiple(v / F0_S_M4, face.f0()))
                }
                (k, Some(v)) if k.starts_with("inertia_kg_m2") => {
                    format!("I{} = {} kg m{}", axis(k), number_text(v), face.squared())
                }
                (k, _) if value.is_empty() => k.to_string(),
                (k, _) => format!("{k}={value}"),
            };
            words.push(word);
        }
        words.join(", ")
    }
}

/// The body axis of a vector key's component (`inertia_kg_m2[1]` is y).
fn axis(key: &str) -> &'static str {
    match key.trim_end_matches(']').rsplit('[').next() {
        Some("0") => "x",
        Some("1") => "y",
        _ => "z",
    }
}

/// A number as a label writes it, without trailing zeros: 35, 0.25, 1.9,
/// 2000, 1e-4.
pub fn number_text(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { String::new() };
    }
    if v.abs() < 1e-3 {
        return format!("{v:.0e}");
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// `x` as a multiple of a unit named `unit`: "F0" for 1, "2 F0", "1.5 F0".
fn multiple(x: f64, unit: &str) -> String {
    let k = number_text(x);
    if k == "1" { unit.into() } else { format!("{k} {unit}") }
}

/// The names of a campaign's groups, as its readers see them.
#[derive(Clone, Debug, Default)]
pub struct Names {
    campaign: String,
    face: Option<Face>,
    objects: BTreeMap<String, String>,
}

impl Names {
    /// The names for a campaign called `campaign` with a population's
    /// `objects` (their names name their groups), set in `face`.
    pub fn new(campaign: &str, objects: &[ObjectName], face: Face) -> Names {
        Names {
            campaign: campaign.into(),
            face: Some(face),
            objects: objects.iter().map(|o| (o.id.clone(), o.name.clone())).collect(),
        }
    }

    /// No renaming: every group is called by its key.
    pub fn keys() -> Names {
        Names::default()
    }

    /// How `group` is called: "all runs" for the aggregate, an object's
    /// name, or the key's [`GroupName::display`].
    pub fn of(&self, group: &str) -> String {
        let Some(face) = self.face else { return group.into() };
        if group == ALL {
            return "all runs".into();
        }
        match self.objects.get(group) {
            Some(name) => name.clone(),
            None => GroupName::parse(group).display(&self.campaign, face),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plain(group: &str, campaign: &str) -> String {
        GroupName::parse(group).display(campaign, Face::Plain)
    }

    #[test]
    fn groups_are_named_with_their_units() {
        let label = "paper-sso scale_s_m4=125000 magnitude_a_m2=10 direction=x";
        assert_eq!(plain(label, "paper-sso"), "F = 2 F0, |m| = 10 A m^2 along x");
        assert_eq!(
            GroupName::parse(label).display("paper-sso", Face::Typeset),
            "F = 2 F\u{2080}, |m| = 10 A m\u{b2} along x"
        );
        assert_eq!(plain("s scale_s_m4=62500", "s"), "F = F0");
        // A cell's own words are kept as one phrase; numbers get their units.
        assert_eq!(
            plain("20 A m^2 along x altitude_km=700 inclination_deg=98.5", "quick"),
            "20 A m^2 along x, h = 700 km, i = 98.5 deg"
        );
        assert_eq!(plain("no moment scale_s_m4=312500", "quick"), "no moment, F = 5 F0");
        assert_eq!(plain("quick", "quick"), "quick");
        assert_eq!(plain("s inertia_kg_m2[1]=2570 omega_deg_s=2", "s"), "Iy = 2570 kg m^2, omega0 = 2 deg/s");
    }

    #[test]
    fn a_key_comes_apart_into_its_cell_and_levels() {
        let g = GroupName::parse("20 A m^2 along x scale_s_m4=312500 direction=z");
        assert_eq!(g.cell, "20 A m^2 along x");
        assert_eq!(
            g.levels,
            [("scale_s_m4".to_string(), "312500".to_string()), ("direction".to_string(), "z".to_string())]
        );
    }

    #[test]
    fn objects_and_the_aggregate_have_their_own_names() {
        let objects = [ObjectName { id: "o3".into(), name: "Envisat".into(), class: String::new() }];
        let names = Names::new("leo", &objects, Face::Plain);
        assert_eq!(names.of("o3"), "Envisat");
        assert_eq!(names.of(ALL), "all runs");
        assert_eq!(names.of("leo scale_s_m4=125000"), "F = 2 F0");
        assert_eq!(Names::keys().of("leo scale_s_m4=125000"), "leo scale_s_m4=125000");
    }

    #[test]
    fn numbers_have_no_trailing_zeros() {
        let labels: Vec<String> =
            [35.0, 0.25, 1.9, 2000.0, 0.0, -1.5, 1e-4].into_iter().map(number_text).collect();
        assert_eq!(labels, ["35", "0.25", "1.9", "2000", "0", "-1.5", "1e-4"]);
    }
}
