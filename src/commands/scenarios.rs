//! `despin scenarios [NAME | --show NAME]`: the embedded scenarios, or one's text.

use sampling::embedded::EMBEDDED;

use crate::Failure;

/// `despin scenarios`: every embedded scenario's name and description.
pub fn list() {
    // The names in a column as wide as the longest, so that every
    // description starts at the same place.
    let width = EMBEDDED.iter().map(|(name, _)| name.len()).max().unwrap_or(0);
    for (name, text) in EMBEDDED {
        let description = crate::load::from_text(text, &format!("embedded:{name}"))
            .map(|s| s.scenario.file().description.clone())
            .unwrap_or_default();
        crate::outln!("{name:<width$}  {description}");
    }
}

/// `despin scenarios NAME` (or `--show NAME`): the text of an embedded scenario (or
/// objects table), to copy and change.
pub fn show(name: &str) -> Result<(), Failure> {
    crate::load::embedded_text(name).map(|text| crate::out!("{text}"))
}
