//! `[body.shape]` and `[model] radiation` in scenarios: builders whose
//! numbers are drawn like any other, the facets each run gets, and what is
//! refused with its key.

use sampling::{Factor, Plan, Value};

fn scenario(model: &str, shape: &str) -> String {
    format!(
        "name = \"r\"\nseed = 7\nhorizon_years = 0.01\n[sampling]\ndesign = \"monte-carlo\"\nruns = 64\n\
         [orbit]\naltitude_km = 765\ninclination_deg = 98.4\nepoch = \"2013-06-01\"\n\
         [body]\ninertia_kg_m2 = [16980, 124801, 129180]\n\
         [body.magnetic_tensor]\nkind = \"spherical\"\nscale_s_m4 = 1e6\n{shape}\
         [initial]\nomega_deg_s = 2.67\ndirection = \"isotropic\"\n[model]\n{model}"
    )
}

const PANEL: &str = r#"[body.shape]
kind = "box_panel"
bus_m = [10.0, 2.6, 2.8]
panel_m = [14.0, 5.0]
panel_root_m = [-5.0, 0.0, 1.4]
panel_axis = [-1.0, 0.0, 0.0]
panel_normal = [0.0, 0.0, 1.0]
panel_tilt_deg = { uniform = [-10, 5] }
panel_specular = 0.05
panel_diffuse = 0.22
panel_back = { specular = 0.17, diffuse = 0.66, emissivity = 0.8 }
panel_emissivity = 0.8
specular = { uniform = [0.1, 0.3] }
diffuse = 0.375
"#;

#[test]
fn a_drawn_panel_tilt_and_optics_give_each_run_its_own_facets() {
    let s = Plan::parse(&scenario("radiation = true\nthermal_reemission = true\n", PANEL), "r.toml").unwrap();
    let kind = s.batch_kind(0).unwrap();
    let mut tilts = Vec::new();
    for id in 0..s.run_count() {
        let run = s.run(id).unwrap();
        assert!(run.switches.radiation && run.switches.thermal_reemission);
        assert_eq!(run.elements.epoch.as_deref(), Some("2013-06-01"));
        assert_eq!(run.body.shape.len(), 8);
        assert_eq!(s.batch_kind(id).unwrap(), kind);
        let Some(Value::Number(tilt)) = run.factor(Factor::PanelTilt) else { panic!("{:?}", run.factors) };
        let Some(Value::Number(specular)) = run.factor(Factor::Specular) else { panic!() };
        assert!((-10.0..5.0).contains(&tilt) && (0.1..0.3).contains(&specular));
        // The panel front's normal is +z turned by the tilt about -x.
        let front = run.body.shape[6];
        let t = tilt.to_radians();
        assert!((front.normal[1] - t.sin()).abs() < 1e-12 && (front.normal[2] - t.cos()).abs() < 1e-12);
        assert_eq!(front.centroid_m, [-12.0, 0.0, 1.4]);
        assert!((run.body.shape[0].specular - specular).abs() < 1e-15);
        assert!((run.body.shape[0].absorbed - (1.0 - specular - 0.375)).abs() < 1e-12);
        assert_eq!(run.body.shape[7].emissivity, (0.8, 0.8));
        run.params().expect("every run is valid");
        tilts.push(tilt);
    }
    let mean = tilts.iter().sum::<f64>() / tilts.len() as f64;
    assert!((mean + 2.5).abs() < 1.5, "{mean}");
    // A scenario without radiation keeps its kind and runs: no shape, off.
    let plain = Plan::parse(&scenario("", ""), "p.toml").unwrap();
    let run = plain.run(0).unwrap();
    assert!(!run.switches.radiation && run.body.shape.is_empty());
}

#[test]
fn radiation_without_its_needs_and_shapes_with_wrong_keys_are_refused_by_key() {
    let refused = |text: String| Plan::parse(&text, "r.toml").unwrap_err();
    let e = refused(scenario("radiation = true\n", ""));
    assert_eq!(e.key, "model.radiation");
    assert!(e.message.contains("[body.shape]"), "{e}");
    let e = refused(scenario("", PANEL));
    assert_eq!(e.key, "body.shape");
    assert!(e.message.contains("radiation = true"), "{e}");
    let e = refused(scenario("thermal_reemission = true\n", ""));
    assert_eq!(e.key, "model.thermal_reemission");
    let e = refused(scenario("radiation = true\n", PANEL).replace("epoch = \"2013-06-01\"\n", ""));
    assert_eq!(e.key, "model.radiation");
    assert!(e.message.contains("orbit.epoch"), "{e}");
    let e = refused(scenario("radiation = true\n", &PANEL.replace("panel_m = [14.0, 5.0]\n", "")));
    assert_eq!(e.key, "body.shape.panel_m");
    assert!(e.line.is_some());
    let e = refused(scenario("radiation = true\n", &format!("{PANEL}radius_m = 2.0\n")));
    assert_eq!(e.key, "body.shape.radius_m");
    assert!(e.message.contains("not a key"), "{e}");
    let e = refused(scenario("radiation = true\n", &PANEL.replace("[0.0, 0.0, 1.0]", "[1.0, 0.0, 1.0]")));
    assert!(e.message.contains("right angles"), "{e}");
    let e = refused(
        scenario("radiation = true\n", &PANEL.replace("radiation", "x"))
            .replace("kind = \"box_panel\"", "kind = \"boxpanel\""),
    );
    assert_eq!(e.key, "body.shape.kind");
    // A facet table not written in by the loader names the loader.
    let e =
        refused(scenario("radiation = true\n", "[body.shape]\nkind = \"facets\"\nfacets = \"shape.csv\"\n"));
    assert!(e.message.contains("loader"), "{e}");
    // Drawn optics that leave nothing absorbed are re-drawn, and when every
    // draw fails the scenario is refused at the shape's key.
    let e = refused(scenario(
        "radiation = true\n",
        &PANEL.replace("specular = { uniform = [0.1, 0.3] }", "specular = { uniform = [0.7, 0.9] }"),
    ));
    assert_eq!(e.key, "body.shape");
    assert!(e.message.contains("sum to 1") || e.message.contains("0..1"), "{e}");
}

#[test]
fn inline_facets_and_the_other_builders_make_their_shapes() {
    let facets = "[body.shape]\nkind = \"facets\"\nfacets = [\n\
        { area_m2 = 2.0, normal_x = 0.0, normal_y = 0.0, normal_z = 1.0, centroid_x = 3.0, centroid_y = 0.0, centroid_z = 0.0, absorbed = 0.5, specular = 0.3, diffuse = 0.2, emissivity_front = 0.9 },\n\
        { area_m2 = 2.0, normal_x = 0.0, normal_y = 0.0, normal_z = -1.0, centroid_x = 3.0, centroid_y = 0.0, centroid_z = 0.0, absorbed = 1.0, specular = 0.0, diffuse = 0.0 },\n]\n";
    let s = Plan::parse(&scenario("radiation = true\n", facets), "f.toml").unwrap();
    let run = s.run(3).unwrap();
    assert_eq!(run.body.shape.len(), 2);
    assert_eq!(run.body.shape[0].emissivity, (0.9, 0.0));
    assert_eq!(run.body.shape[1].normal, [0.0, 0.0, -1.0]);
    let bad = facets.replace("absorbed = 0.5", "absorbed = 0.9");
    let e = Plan::parse(&scenario("radiation = true\n", &bad), "f.toml").unwrap_err();
    assert_eq!(e.key, "body.shape.facets[0]");
    assert!(e.message.contains("sum to 1"), "{e}");
    let cylinder = "[body.shape]\nkind = \"cylinder\"\nradius_m = 1.95\nlength_m = 11.0\ncom_offset_m = { normal = { mean = 0.5, sd = 0.2 } }\nspecular = 0.1\ndiffuse = 0.2\n";
    let s = Plan::parse(&scenario("radiation = true\n", cylinder), "c.toml").unwrap();
    let run = s.run(0).unwrap();
    assert_eq!(run.body.shape.len(), 26);
    let Some(Value::Number(offset)) = run.factor(Factor::ComOffset) else { panic!() };
    assert!((run.body.shape[24].centroid_m[2] - (5.5 - offset)).abs() < 1e-12);
    let sphere = "[body.shape]\nkind = \"sphere\"\nradius_m = 0.9\nsegments = 12\n";
    let run = Plan::parse(&scenario("radiation = true\n", sphere), "s.toml").unwrap().run(0).unwrap();
    assert_eq!(run.body.shape.len(), 72);
}
