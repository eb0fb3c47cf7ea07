//! Resolving a scenario argument: a path, or the name of an embedded scenario.

use sampling::Plan;
use sampling::embedded::{EMBEDDED, embedded};

use crate::Failure;

/// A scenario resolved from a path or an embedded name: its text, the name
/// used in messages, and the parsed scenario.
#[derive(Clone, Debug)]
pub struct LoadedScenario {
    /// The exact text (goes into every file's metadata).
    pub text: String,
    /// The file's path, or `embedded:NAME`.
    pub source: String,
    /// The parsed, validated scenario.
    pub scenario: Plan,
}

/// Reads `arg` as a file if one exists there, else as an embedded name.
pub fn load_scenario(arg: &str) -> Result<LoadedScenario, Failure> {
    let (text, source) = scenario_text(arg)?;
    from_text(&text, &source).map_err(|e| Failure::Input(e.to_string()))
}

/// The text of the scenario `arg` names (a file if one exists there, else
/// an embedded name, also where a directory of that name is in the way)
/// and the name it goes by in messages (the path, or `embedded:NAME`); not
/// parsed.
pub fn scenario_text(arg: &str) -> Result<(String, String), Failure> {
    let path = std::path::Path::new(arg);
    // A directory is never a scenario: most often a campaign written under
    // the embedded scenario's own name (`despin run quick -o quick`), so
    // the name means the embedded one.
    if path.exists() && !path.is_dir() {
        let bytes = std::fs::read(path).map_err(|e| Failure::Input(format!("{arg}: {e}")))?;
        let text = String::from_utf8(bytes).map_err(|_| {
            Failure::Input(format!("{arg}: not a TOML scenario (the file is not UTF-8 text)"))
        })?;
        if text.contains('\0') {
            return Err(Failure::Input(format!("{arg}: not a TOML scenario (the file is binary)")));
        }
        Ok((text, arg.to_string()))
    } else if let Some(text) = embedded(arg) {
        Ok((text.to_string(), format!("embedded:{arg}")))
    } else {
        let what = if path.is_dir() { "a directory, not a scenario file" } else { "no such file" };
        // A path (a separator, or a .toml name) names no embedded scenario:
        // the list would only hide what is wrong.
        let is_path = arg.contains(std::path::MAIN_SEPARATOR) || arg.contains('/') || arg.ends_with(".toml");
        if is_path {
            return Err(Failure::Input(format!("{arg}: {what}")));
        }
        Err(Failure::Input(format!("{arg}: {what}, and {}", unknown_name(arg))))
    }
}

/// A scenario from its text, `source` naming it in messages; the error
/// keeps the file, line and key apart (the Python package's ScenarioError).
/// A population's objects table is read (relative to `source`'s
/// directory) and written into the text, which is the text kept.
pub fn from_text(text: &str, source: &str) -> Result<LoadedScenario, sampling::ScenarioError> {
    let (text, objects) = crate::population::inline_objects(text, source)?;
    let (text, facets) = crate::population::inline_facets(&text, source)?;
    let (text, triangles) = crate::obj::inline_obj(&text, source)?;
    // Each error is moved back through the tables in the reverse of the
    // order they went in.
    let scenario = Plan::parse(&text, source).map_err(|e| {
        [triangles.as_ref(), facets.as_ref(), objects.as_ref()]
            .into_iter()
            .flatten()
            .fold(e, |e, origin| crate::population::at_table(e, origin, source))
    })?;
    Ok(LoadedScenario { text, source: source.to_string(), scenario })
}

/// The text of the embedded scenario `name` (for `despin scenarios --show`).
pub fn embedded_text(name: &str) -> Result<&'static str, Failure> {
    embedded(name)
        .or_else(|| sampling::embedded::table(name))
        .ok_or_else(|| Failure::Input(format!("{name}: {}", unknown_name(name))))
}

/// "no embedded scenario of that name", with the nearest name when one is
/// close, and the list.
fn unknown_name(name: &str) -> String {
    let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
    let nearest = names
        .iter()
        .map(|n| (strsim::damerau_levenshtein(name, n), *n))
        .min()
        .filter(|(d, n)| *d <= 2.max(n.len() / 3));
    let hint = nearest.map_or(String::new(), |(_, n)| format!(" (did you mean `{n}`?)"));
    format!("no embedded scenario of that name{hint}; embedded: {}", names.join(", "))
}
