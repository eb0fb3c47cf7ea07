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
fn optics_that_leave_nothing_to_absorb_are_refused_by_their_keys_or_drawn_again() {
    // Fixed: refused at the key (it was "body.shape: facet 6 of the shape").
    let fixed = PANEL.replace("panel_specular = 0.05", "panel_specular = 0.85");
    let e = Plan::parse(&scenario("radiation = true\n", &fixed), "r.toml").unwrap_err();
    assert_eq!((e.key.as_str(), e.line), ("body.shape.panel_specular", Some(24)), "{e}");
    assert!(e.message.starts_with("panel_specular + panel_diffuse = 1.07 is more than 1"), "{e}");
    let bus = PANEL.replace("diffuse = 0.375", "diffuse = 0.95");
    let e = Plan::parse(&scenario("radiation = true\n", &bus), "r.toml").unwrap_err();
    assert_eq!(e.key, "body.shape.specular", "{e}");
    assert!(e.message.contains("specular + diffuse = 1.0"), "{e}");
    // Drawn: a draw that would is drawn again, so every run absorbs.
    let drawn = PANEL.replace("panel_specular = 0.05", "panel_specular = { uniform = [0.5, 0.9] }");
    let s = Plan::parse(&scenario("radiation = true\n", &drawn), "r.toml").unwrap();
    let runs = s.runs();
    assert!(runs.iter().any(|r| r.redraws > 0), "about half the draws exceed 0.78");
    for run in runs {
        let Some(Value::Number(specular)) = run.factor(Factor::PanelSpecular) else { panic!() };
        assert!(specular + 0.22 <= 1.0 && run.body.shape[6].absorbed >= 0.0, "{specular}");
    }
}

#[test]
fn radiation_without_its_needs_and_shapes_with_wrong_keys_are_refused_by_key() {
    let refused = |text: String| Plan::parse(&text, "r.toml").unwrap_err();
    let e = refused(scenario("radiation = true\n", ""));
    assert_eq!(e.key, "model.radiation");
    assert!(e.message.contains("[body.shape]"), "{e}");
    // A shape with radiation off is checked, then unused: the runs are the
    // radiation runs' draws with the switch off, so one switch compares them.
    let on = Plan::parse(&scenario("radiation = true\n", PANEL), "on.toml").unwrap();
    let off = Plan::parse(&scenario("", PANEL), "off.toml").unwrap();
    for id in 0..off.run_count() {
        let (a, b) = (on.run(id).unwrap(), off.run(id).unwrap());
        assert!(a.switches.radiation && !b.switches.radiation);
        assert_eq!(
            (&a.factors, a.body.inertia, a.initial_state),
            (&b.factors, b.body.inertia, b.initial_state)
        );
        assert!(!b.params().unwrap().switches().radiation);
    }
    assert_ne!(off.batch_kind(0), on.batch_kind(0));
    let e = refused(scenario("", &PANEL.replace("[0.0, 0.0, 1.0]", "[1.0, 0.0, 1.0]")));
    assert!(e.message.contains("right angles"), "a shape is checked with radiation off too: {e}");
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
    // A plate's key is named with its index, at its own line.
    let plate = "[[body.shape.plates]]\nsize_m = [10.0, 1.3]\ncenter_m = [0, 0, -1.6]\nnormal = [0, 0, -1]\naxis = [1, 0, 1]\n";
    let text = scenario("radiation = true\n", &format!("{PANEL}{plate}"));
    let e = refused(text.clone());
    assert_eq!(e.key, "body.shape.plates[0].axis");
    assert_eq!(e.line, text.lines().position(|l| l == "axis = [1, 0, 1]").map(|i| i + 1), "{e}");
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
    // draw fails the scenario is refused at the drawn key.
    let e = refused(scenario(
        "radiation = true\n",
        &PANEL.replace("specular = { uniform = [0.1, 0.3] }", "specular = { uniform = [0.7, 0.9] }"),
    ));
    assert_eq!(e.key, "body.shape.specular");
    assert!(e.message.contains("specular + diffuse = ") && e.message.contains("is more than 1"), "{e}");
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
    // A row's missing or unknown key, a row that is no table, and a value
    // that is neither a name nor rows, each said (they were "data did not
    // match any variant of untagged enum FacetTable").
    for (from, to, expected) in [
        (", diffuse = 0.0 }", " }", "body.shape.facets: row 2: no key diffuse"),
        (
            ", diffuse = 0.0 }",
            ", diffuse = 0.0, colour = 1 }",
            "row 2: unknown key colour, expected one of area_m2,",
        ),
        (
            "{ area_m2 = 2.0, normal_x = 0.0, normal_y = 0.0, normal_z = -1.0",
            "5, { area_m2 = 2.0, normal_x = 0.0, normal_y = 0.0, normal_z = -1.0",
            "row 2: invalid type: integer 5, expected a table",
        ),
    ] {
        let e =
            Plan::parse(&scenario("radiation = true\n", &facets.replace(from, to)), "f.toml").unwrap_err();
        assert!(e.to_string().contains(expected), "{e}");
    }
    let e = Plan::parse(
        &scenario("radiation = true\n", "[body.shape]\nkind = \"facets\"\nfacets = 5\n"),
        "f.toml",
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("body.shape.facets: expected a facet table's name (\"shape.csv\") or its rows"),
        "{e}"
    );
    let e = Plan::parse(
        &scenario(
            "radiation = true\n",
            "[body.shape]\nkind = \"obj\"\nobj = [{ group = \"a\", v = [[0, 0, 0], [1, 0, 0]] }]\n",
        ),
        "f.toml",
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("body.shape.obj: row 1: invalid length 2, expected an array of length 3"),
        "{e}"
    );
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

/// A population of two objects of the PANEL shape, rows setting `columns`.
fn shaped_population(rows: [&str; 2], shape: &str) -> String {
    let s = scenario("radiation = true\n", shape).replace(
        "[sampling]\ndesign = \"monte-carlo\"\nruns = 64\n",
        "[sampling]\ndesign = \"monte-carlo\"\n",
    );
    format!(
        "{s}[population]\ndraws_per_object = 4\nobjects = [\n  {{ id = \"a\", {} }},\n  {{ id = \"b\", {} }},\n]\n",
        rows[0], rows[1]
    )
}

#[test]
fn a_populations_rows_set_the_shapes_numbers_by_column() {
    let shape = PANEL
        .replace("panel_tilt_deg = { uniform = [-10, 5] }", "panel_tilt_deg = { relative_uniform = 0.1 }");
    let text = shaped_population(["panel_tilt_deg = -4.5, specular = 0.2", "panel_tilt_deg = 3.0"], &shape);
    let s = Plan::parse(&text, "pop.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.run_count(), 8);
    for id in 0..8 {
        let run = s.run(id).unwrap();
        let Some(Value::Number(tilt)) = run.factor(Factor::PanelTilt) else { panic!("{:?}", run.factors) };
        // Drawn within 10% of the row's tilt.
        let row = if id % 2 == 0 { -4.5 } else { 3.0 };
        assert!((tilt - row).abs() <= 0.1 * row.abs() + 1e-12 && tilt != row, "run {id}: {tilt}");
        let t = tilt.to_radians();
        assert!((run.body.shape[6].normal[1] - t.sin()).abs() < 1e-12);
        // Object a's body surface is the row's 0.2; b's the scenario's draw.
        let specular = run.body.shape[0].specular;
        if id % 2 == 0 {
            assert_eq!(specular, 0.2);
        } else {
            assert!((0.1..0.3).contains(&specular));
        }
    }
    // A column the shape's kind does not take is refused at that column.
    let e = Plan::parse(&shaped_population(["com_offset_m = 0.3", "specular = 0.1"], PANEL), "pop.toml")
        .unwrap_err();
    assert!(e.key.ends_with("com_offset_m"), "{e:?}");
    assert!(e.message.contains("not a key") && e.message.contains("row 1"), "{e}");
    // Without a shape, a shape column has nothing to set.
    let plain = shaped_population(["panel_tilt_deg = 1.0", "panel_tilt_deg = 2.0"], "")
        .replace("radiation = true\n", "");
    let e = Plan::parse(&plain, "pop.toml").unwrap_err();
    assert!(e.message.contains("[body.shape]"), "{e}");
}

/// The OBJ triangles (as the loader writes them in) of a box `size`
/// centred at `center` and of a flat `length` x `width` plate in the x-y
/// plane, its root edge's middle at `root`, running along -x, its front
/// +z: the box_panel builder's shape at zero tilt.
fn box_and_plate_triangles(size: [f64; 3], center: [f64; 3], plate: [f64; 2], root: [f64; 3]) -> String {
    let mut out = String::new();
    let mut push = |group: &str, c: [[f64; 3]; 4]| {
        for t in [[c[0], c[1], c[2]], [c[0], c[2], c[3]]] {
            let v: Vec<String> = t.iter().map(|p| format!("[{}, {}, {}]", p[0], p[1], p[2])).collect();
            out.push_str(&format!("  {{ group = \"{group}\", v = [{}] }},\n", v.join(", ")));
        }
    };
    let h = size.map(|x| x / 2.0);
    let p = |sx: f64, sy: f64, sz: f64| [center[0] + sx * h[0], center[1] + sy * h[1], center[2] + sz * h[2]];
    // Each face counter-clockwise seen from outside.
    push("bus", [p(1., -1., -1.), p(1., 1., -1.), p(1., 1., 1.), p(1., -1., 1.)]);
    push("bus", [p(-1., -1., -1.), p(-1., -1., 1.), p(-1., 1., 1.), p(-1., 1., -1.)]);
    push("bus", [p(-1., 1., -1.), p(-1., 1., 1.), p(1., 1., 1.), p(1., 1., -1.)]);
    push("bus", [p(-1., -1., -1.), p(1., -1., -1.), p(1., -1., 1.), p(-1., -1., 1.)]);
    push("bus", [p(-1., -1., 1.), p(1., -1., 1.), p(1., 1., 1.), p(-1., 1., 1.)]);
    push("bus", [p(-1., -1., -1.), p(-1., 1., -1.), p(1., 1., -1.), p(1., -1., -1.)]);
    let [l, w] = plate;
    let q = |x: f64, y: f64| [root[0] - x, root[1] + y, root[2]];
    push("panel", [q(0.0, -w / 2.0), q(0.0, w / 2.0), q(l, w / 2.0), q(l, -w / 2.0)]);
    out
}

#[test]
fn an_obj_box_and_plate_push_as_the_box_panel_builder_does() {
    let builder = PANEL
        .replace("panel_tilt_deg = { uniform = [-10, 5] }\n", "")
        .replace("specular = { uniform = [0.1, 0.3] }", "specular = 0.2");
    let built = Plan::parse(&scenario("radiation = true\nthermal_reemission = true\n", &builder), "b.toml")
        .unwrap()
        .run(0)
        .unwrap()
        .body
        .shape;
    let triangles = box_and_plate_triangles([10.0, 2.6, 2.8], [0.0; 3], [14.0, 5.0], [-5.0, 0.0, 1.4]);
    let obj = format!(
        "[body.shape]\nkind = \"obj\"\nobj = [\n{triangles}]\nspecular = 0.2\ndiffuse = 0.375\n\
         [body.shape.groups.panel]\nspecular = 0.05\ndiffuse = 0.22\nemissivity = 0.8\n\
         back = {{ specular = 0.17, diffuse = 0.66, emissivity = 0.8 }}\n"
    );
    let plan = Plan::parse(&scenario("radiation = true\nthermal_reemission = true\n", &obj), "o.toml")
        .unwrap_or_else(|e| panic!("{e}"));
    let facets = plan.run(0).unwrap().body.shape;
    assert_eq!(facets.len(), 16, "12 bus triangles, and the panel's 2 two-sided");
    for sun in [[1.0, 0.0, 0.0], [0.0, 0.6, 0.8], [-0.48, 0.6, -0.64], [0.36, -0.48, 0.8]] {
        let (f0, t0) = engine::radiation::force_and_torque(&built, sun, 4.56e-6, true);
        let (f1, t1) = engine::radiation::force_and_torque(&facets, sun, 4.56e-6, true);
        for i in 0..3 {
            assert!((f0[i] - f1[i]).abs() < 1e-12 * 4.56e-6 * 200.0, "{sun:?}: {f0:?} {f1:?}");
            assert!((t0[i] - t1[i]).abs() < 1e-11 * 4.56e-6 * 2000.0, "{sun:?}: {t0:?} {t1:?}");
        }
    }
    // scale and com_m: the same box in centimetres, its centre of mass
    // moved, moves every centroid.
    let cm = box_and_plate_triangles([1000.0, 260.0, 280.0], [0.0; 3], [1400.0, 500.0], [-500.0, 0.0, 140.0]);
    let obj_cm = obj
        .replace(&triangles, &cm)
        .replace("kind = \"obj\"\n", "kind = \"obj\"\nscale = 0.01\ncom_m = [0.5, 0.0, 0.0]\n");
    let moved =
        Plan::parse(&scenario("radiation = true\n", &obj_cm), "o.toml").unwrap().run(0).unwrap().body.shape;
    for (a, b) in facets.iter().zip(&moved) {
        assert!(
            (a.area_m2 - b.area_m2).abs() < 1e-9 && (a.centroid_m[0] - 0.5 - b.centroid_m[0]).abs() < 1e-9
        );
    }
    // What is refused, by key.
    let refused = |text: &str| Plan::parse(&scenario("radiation = true\n", text), "o.toml").unwrap_err();
    let e = refused(&obj.replace("groups.panel", "groups.pannel"));
    assert_eq!(e.key, "body.shape.groups.pannel");
    assert!(e.message.contains("its groups are bus, panel"), "{e}");
    let flat = obj.replacen(
        "v = [[5, -1.3, -1.4], [5, 1.3, -1.4], [5, 1.3, 1.4]]",
        "v = [[5, -1.3, -1.4], [5, 1.3, -1.4], [5, 3.9, -1.4]]",
        1,
    );
    assert_ne!(flat, obj);
    let e = refused(&flat);
    assert_eq!(e.key, "body.shape.obj[0].f");
    assert!(e.message.contains("triangle 1: its corners are in a line"), "{e}");
    // A corner so far out that the area overflows is not said to be flat.
    let huge = obj.replacen("[5, 1.3, 1.4]]", "[5, 1.3, 1e300]]", 1);
    assert_ne!(huge, obj);
    let e = refused(&huge);
    assert_eq!(e.key, "body.shape.obj[0].f");
    assert!(e.message.contains("triangle 1: its area overflows"), "{e}");
    let e = refused(&obj.replace("diffuse = 0.22", "diffuse = 0.99"));
    assert_eq!(e.key, "body.shape.groups.panel");
    let e = refused(&obj.replace("kind = \"obj\"\n", "kind = \"obj\"\nradius_m = 1.0\n"));
    assert!(e.message.contains("not a key of this shape (obj)"), "{e}");
}

#[test]
fn self_shadowing_gives_each_run_its_outlines_and_is_refused_where_there_are_none() {
    let shading = "radiation = true\nself_shadowing = true\n";
    let s = Plan::parse(&scenario(shading, PANEL), "r.toml").unwrap_or_else(|e| panic!("{e}"));
    let run = s.run(3).unwrap();
    assert!(run.switches.self_shadowing);
    assert_eq!(run.body.outlines.len(), run.body.shape.len());
    run.params().expect("valid");
    // Without it, no outlines: the runs are as before.
    let plain = Plan::parse(&scenario("radiation = true\n", PANEL), "r.toml").unwrap().run(3).unwrap();
    assert!(plain.body.outlines.is_empty() && !plain.switches.self_shadowing);
    assert_eq!(plain.body.shape, run.body.shape);
    let refused = |model: &str, shape: &str| Plan::parse(&scenario(model, shape), "r.toml").unwrap_err();
    let e = refused("self_shadowing = true\n", "");
    assert_eq!(e.key, "model.self_shadowing");
    assert!(e.message.contains("part of radiation"), "{e}");
    let e = refused(shading, "[body.shape]\nkind = \"sphere\"\nradius_m = 1.0\n");
    assert_eq!(e.key, "model.self_shadowing");
    assert!(e.message.contains("a sphere cannot shade itself"), "{e}");
    let table = "[body.shape]\nkind = \"facets\"\nfacets = [\n\
        { area_m2 = 2.0, normal_x = 0.0, normal_y = 0.0, normal_z = 1.0, centroid_x = 3.0, centroid_y = 0.0, centroid_z = 0.0, absorbed = 1.0, specular = 0.0, diffuse = 0.0 },\n]\n";
    let e = refused(shading, table);
    assert!(e.message.contains("a facet table does not give"), "{e}");
}

#[test]
fn a_smooth_cylinder_is_its_caps_and_one_side_and_is_refused_where_it_cannot_be() {
    let smooth = "[body.shape]\nkind = \"cylinder\"\nradius_m = 1.2\nlength_m = 7.5\naxis = \"x\"\n\
                  segments = \"smooth\"\ncom_offset_m = { uniform = [-1, 1] }\nspecular = 0.2\ndiffuse = 0.3\n\
                  emissivity = 0.8\n";
    let s = Plan::parse(&scenario("radiation = true\nthermal_reemission = true\n", smooth), "r.toml")
        .unwrap_or_else(|e| panic!("{e}"));
    let kind = s.batch_kind(0).unwrap();
    for id in 0..8 {
        let run = s.run(id).unwrap();
        let Some(Value::Number(offset)) = run.factor(Factor::ComOffset) else { panic!("{:?}", run.factors) };
        // Two round caps, each pi R^2 at the ends, and the side along x
        // with its middle -offset from the centre of mass.
        assert_eq!(run.body.shape.len(), 2);
        assert_eq!(s.batch_kind(id).unwrap(), kind);
        for (cap, sign) in run.body.shape.iter().zip([1.0, -1.0]) {
            assert!((cap.area_m2 - std::f64::consts::PI * 1.44).abs() < 1e-12, "{cap:?}");
            assert_eq!(cap.normal, [sign, 0.0, 0.0]);
            assert!((cap.centroid_m[0] - (sign * 3.75 - offset)).abs() < 1e-12);
        }
        let [side] = run.body.sides[..] else { panic!("{:?}", run.body.sides) };
        assert_eq!((side.axis, side.radius_m, side.length_m), ([1.0, 0.0, 0.0], 1.2, 7.5));
        assert_eq!((side.offset_m, side.specular, side.diffuse, side.emissivity), (-offset, 0.2, 0.3, 0.8));
        assert!((side.absorbed - 0.5).abs() < 1e-15);
        run.params().expect("valid");
    }
    // A faceted cylinder has no smooth side.
    let faceted = smooth.replace("segments = \"smooth\"", "segments = 30");
    let run = Plan::parse(&scenario("radiation = true\n", &faceted), "r.toml").unwrap().run(0).unwrap();
    assert_eq!((run.body.shape.len(), run.body.sides.len()), (32, 0));
    let refused = |model: &str, shape: &str| Plan::parse(&scenario(model, shape), "r.toml").unwrap_err();
    let e = refused("radiation = true\nself_shadowing = true\n", smooth);
    assert_eq!(e.key, "model.self_shadowing");
    assert!(
        e.message.contains("a smooth cylinder's side does not have") && e.message.contains("segments = N"),
        "{e}"
    );
    let sphere = "[body.shape]\nkind = \"sphere\"\nradius_m = 1.0\nsegments = \"smooth\"\n";
    let e = refused("radiation = true\n", sphere);
    assert_eq!(e.key, "body.shape.segments");
    assert!(e.message.contains("a sphere's segments are a count"), "{e}");
    for (value, says) in
        [("\"round\"", "got \"round\""), ("-3", "got -3"), ("2.5", "a count of facets or \"smooth\"")]
    {
        let e = refused("radiation = true\n", &smooth.replace("\"smooth\"", value));
        assert!(e.key.ends_with("segments") && e.message.contains(says), "{value}: {e}");
    }
    let e = refused("radiation = true\n", &smooth.replace("\"smooth\"", "2"));
    assert!(e.message.contains("must be 3 to 1000 or \"smooth\", got 2"), "{e}");
}

#[test]
fn radiation_beyond_the_shadow_s_model_is_refused_at_the_altitude_or_drawn_again() {
    // The engine's shadow holds within 1e9 m of the Earth's centre; every
    // run of such a scenario failed, one by one, where the scenario is what
    // is wrong.
    let far = |altitude: &str, model: &str| {
        scenario(model, PANEL).replace("altitude_km = 765", &format!("altitude_km = {altitude}"))
    };
    let text = far("1000000", "radiation = true\n");
    let e = Plan::parse(&text, "r.toml").unwrap_err();
    assert_eq!((e.key.as_str(), e.line), ("orbit.altitude_km", Some(8)), "{e}");
    assert!(e.message.starts_with("must be at most 993621 km with [model] radiation, got 1000000 km"), "{e}");
    // The highest allowed runs; without radiation the Hill sphere is the bound.
    Plan::parse(&far("993621", "radiation = true\n"), "r.toml").unwrap().run(0).unwrap().params().unwrap();
    Plan::parse(&far("1000000", ""), "r.toml").unwrap();
    // Drawn across the bound: the draws beyond it are drawn again.
    let s = Plan::parse(&far("{ uniform = [900000, 1100000] }", "radiation = true\n"), "r.toml").unwrap();
    let runs = s.runs();
    assert!(runs.iter().any(|r| r.redraws > 0), "half the draws are beyond");
    assert!(runs.iter().all(|r| r.elements.altitude_km <= 993621.0 && r.params().is_ok()));
}

#[test]
fn a_cylinder_s_centre_of_mass_beyond_its_ends_is_refused_at_its_key_or_drawn_again() {
    let cylinder = |offset: &str| {
        format!(
            "[body.shape]\nkind = \"cylinder\"\nradius_m = 1.2\nlength_m = 6.5\ncom_offset_m = {offset}\n"
        )
    };
    let text = scenario("radiation = true\n", &cylinder("4"));
    let e = Plan::parse(&text, "r.toml").unwrap_err();
    let line = text.lines().position(|l| l == "com_offset_m = 4").map(|i| i + 1);
    assert_eq!((e.key.as_str(), e.line), ("body.shape.com_offset_m", line), "{e}");
    assert!(
        e.message.starts_with("must be within -3.25..3.25 m, half the cylinder's length_m of 6.5 m"),
        "{e}"
    );
    // At the end itself, and toward the other end, it runs.
    for offset in ["3.25", "-3.25", "-1"] {
        let s = Plan::parse(&scenario("radiation = true\n", &cylinder(offset)), "r.toml").unwrap();
        s.run(0).unwrap().params().unwrap();
    }
    // Drawn across the ends: the draws beyond are drawn again.
    let s =
        Plan::parse(&scenario("radiation = true\n", &cylinder("{ uniform = [0, 5] }")), "r.toml").unwrap();
    let runs = s.runs();
    assert!(runs.iter().any(|r| r.redraws > 0), "a third of the draws are beyond the end");
    for run in runs {
        let Some(Value::Number(offset)) = run.factor(Factor::ComOffset) else { panic!() };
        assert!((0.0..=3.25).contains(&offset), "{offset}");
    }
}
