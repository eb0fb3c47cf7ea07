//! Scenario files: the embedded ones parse and expand; broken ones get
//! messages that name the file, the line and the key.

use sampling::Scenario;
use sampling::embedded::EMBEDDED;

#[test]
fn every_embedded_scenario_parses_and_expands() {
    for (name, text) in EMBEDDED {
        let s = Scenario::parse(text, name).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(&s.name, name);
        let runs = s.runs();
        assert_eq!(runs.len() as u64, s.run_count());
        for (k, run) in runs.iter().enumerate() {
            assert_eq!(run.run_id, k as u64);
            assert_eq!(Some(run.clone()), s.run(k as u64), "run {k} alone equals row {k}");
        }
    }
}

#[test]
fn typical_sso_is_the_typical_satellite_over_the_dodecahedron() {
    let text = sampling::embedded::embedded("typical-sso").unwrap();
    let s = Scenario::parse(text, "typical-sso").unwrap();
    assert_eq!(s.run_count(), 20);
    let run = s.run(3).unwrap();
    assert_eq!(run.params.body, engine::Body::default());
    assert_eq!(run.config.horizon_days, 40.0 * 365.25);
    let (rho, sigma) = engine::initial::dodecahedron_directions()[3];
    assert_eq!((run.rho0_deg, run.sigma0_deg), (rho, sigma));
    assert!(s.run(20).is_none());
}

const GOOD: &str = r#"name = "t"
horizon_years = 1
[orbit]
altitude_km = 770
inclination_deg = 98.3
[body]
inertia_kg_m2 = [2750, 2570, 4070]
[body.magnetic_tensor]
kind = "spherical"
scale_s_m4 = 62.5e3
[body.residual_moment]
magnitude_a_m2 = 10
direction = "x"
[initial]
omega_deg_s = 2.0
direction = { rho_deg = 30, sigma_deg = 120 }
"#;

fn error_of(text: &str) -> String {
    Scenario::parse(text, "bad.toml").expect_err("should be refused").to_string()
}

#[test]
fn the_good_base_parses_to_one_run() {
    let s = Scenario::parse(GOOD, "good.toml").unwrap();
    assert_eq!(s.run_count(), 1);
    assert_eq!(s.run(0).unwrap().rho0_deg, 30.0);
}

#[test]
fn broken_scenarios_get_messages_naming_file_line_and_key() {
    let cases: &[(&str, &str, &str)] = &[
        // (replace, with, expected fragments separated by '|')
        ("altitude_km = 770", "altitude_km = 770\naltitude_kn = 3", "bad.toml:5:|altitude_kn|unknown field"),
        ("inclination_deg = 98.3", "inclination_deg = \"high\"", "bad.toml:5:|inclination_deg|"),
        ("[2750, 2570, 4070]", "[1000, 1000, 2500]", "bad.toml:7:|body.inertia_kg_m2|triangle inequality"),
        ("[2750, 2570, 4070]", "[2750, -1, 4070]", "bad.toml:7:|body.inertia_kg_m2|positive"),
        ("inclination_deg = 98.3", "inclination_deg = nan", "bad.toml:5:|orbit.inclination_deg|finite"),
        ("inclination_deg = 98.3", "inclination_deg = 200", "bad.toml:5:|orbit.inclination_deg|0..180"),
        ("horizon_years = 1", "horizon_years = -1", "bad.toml:2:|horizon_years|positive"),
        (
            "direction = \"x\"",
            "direction = \"w\"",
            "bad.toml:13:|body.residual_moment.direction|unknown direction",
        ),
        ("kind = \"spherical\"", "kind = \"round\"", "bad.toml:9:|body.magnetic_tensor.kind|unknown kind"),
        (
            "scale_s_m4 = 62.5e3",
            "scale_s_m4 = -5.0",
            "bad.toml:8:|body.magnetic_tensor|positive semi-definite",
        ),
        ("rho_deg = 30", "rho_deg = 190", "bad.toml:16:|initial.direction|rho_deg"),
        ("altitude_km = 770", "altitude_km = [770", "bad.toml:5:|missing comma"),
        ("name = \"t\"", "", "bad.toml:1:|name|missing field"),
    ];
    for (from, to, expected) in cases {
        assert!(GOOD.contains(from), "{from}");
        let msg = error_of(&GOOD.replacen(from, to, 1));
        for fragment in expected.split('|').filter(|f| !f.is_empty()) {
            assert!(msg.contains(fragment), "for {to:?}: expected {fragment:?} in {msg:?}");
        }
    }
}

#[test]
fn levels_and_distributions_are_refused_plainly_for_now() {
    let msg = error_of(&GOOD.replace("altitude_km = 770", "altitude_km = { levels = [770, 800] }"));
    assert!(msg.contains("bad.toml:4") && msg.contains("altitude_km"), "{msg}");
    assert!(msg.contains("not supported by this version"), "{msg}");
    let msg = error_of(&format!("{GOOD}[sampling]\ndesign = \"sobol\"\n"));
    assert!(msg.contains("sampling.design") && msg.contains("not supported yet"), "{msg}");
}
