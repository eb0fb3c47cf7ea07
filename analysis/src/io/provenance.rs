//! What makes a file citable: the schema metadata every file carries.

use std::collections::HashMap;

/// What makes a file citable: the version that wrote it, the scenario text
/// and the seed (README), plus any further `despin.*` entries.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// `despin.version`.
    pub version: String,
    /// `despin.scenario`: the scenario's full text.
    pub scenario: String,
    /// `despin.seed`.
    pub seed: u64,
    /// Further entries, keys without the `despin.` prefix.
    pub extra: Vec<(String, String)>,
}

impl Provenance {
    /// The schema metadata entries.
    pub fn metadata(&self) -> HashMap<String, String> {
        let mut m = HashMap::new();
        m.insert("despin.version".into(), self.version.clone());
        m.insert("despin.scenario".into(), self.scenario.clone());
        m.insert("despin.seed".into(), self.seed.to_string());
        for (k, v) in &self.extra {
            m.insert(format!("despin.{k}"), v.clone());
        }
        m
    }
}
