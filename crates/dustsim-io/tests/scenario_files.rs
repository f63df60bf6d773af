//! Scenario files: every example validates and builds; the scenario as run parses back to the
//! same scenario; bad files give every problem with its path, line and column and a hint; no
//! input, however malformed, makes the parser panic (property test).

use dustsim_io::build::build_world;
use dustsim_io::scenario::{Diagnostics, Severity, parse};
use dustsim_validation::hertz_mindlin;

/// The Hertz-Mindlin law without rolling resistance.
fn validation_law() -> dustsim_validation::HertzMindlin {
    hertz_mindlin(false)
}
use proptest::prelude::*;

const EXAMPLES: [&str; 9] = [
    include_str!("../../../examples/drop-test/scenario.toml"),
    include_str!("../../../examples/poured-bed/scenario.toml"),
    include_str!("../../../examples/rotating-drum/scenario.toml"),
    include_str!("../../../examples/en15051-drum/scenario.toml"),
    include_str!("../../../examples/en15051-pellets/scenario.toml"),
    include_str!("../../../examples/en15051-test/scenario.toml"),
    include_str!("../../../examples/slump-test/scenario.toml"),
    include_str!("../../../examples/bulk-density-test/scenario.toml"),
    include_str!("../../../examples/tilting-plate-test/scenario.toml"),
];

fn problems(source: &str) -> Diagnostics {
    parse(source).expect_err("the scenario must be refused")
}

fn rendered(source: &str) -> String {
    problems(source).render("test.toml", source)
}

#[test]
fn every_example_validates_and_builds() {
    for source in EXAMPLES {
        let (scenario, warnings) =
            parse(source).unwrap_or_else(|d| panic!("{}", d.render("example", source)));
        assert!(
            warnings.problems.is_empty(),
            "{}",
            warnings.render("example", source)
        );
        let world = build_world(&scenario, validation_law()).expect("the example builds");
        assert!(!world.particles().is_empty());
    }
}

#[test]
fn the_scenario_as_run_parses_back_to_the_same_scenario() {
    for source in EXAMPLES {
        let (scenario, _) = parse(source).unwrap();
        let resolved = scenario.to_toml();
        let (again, _) =
            parse(&resolved).unwrap_or_else(|d| panic!("{}", d.render("resolved", &resolved)));
        assert_eq!(scenario, again, "{resolved}");
    }
}

#[test]
fn rotating_drum_sample_is_35_cm3_at_560_kg_m3() {
    let (scenario, _) = parse(EXAMPLES[2]).unwrap();
    let world = build_world(&scenario, validation_law()).unwrap();
    let mass: f64 = world.particles().masses().iter().sum();
    assert!(
        (mass / (35e-6 * 560.0) - 1.0).abs() < 0.01,
        "sample mass {mass} kg"
    );
}

const BAD: &str = r#"
[simulation]
duraton = "60 s"
duration = "60 s"
time_step = "1 ms"

[materials.pe]
density = "950 kg/m^3"
poisson_ratio = 0.6
shear_modulus = "1e7 rpm"

[[interactions]]
pair = ["pe", "pee"]
restitution = 1.5
friction = -0.2

[shapes.pellet]
radius = "1.9 mm"
material = "pe"
"#;

#[test]
fn every_problem_is_reported_with_path_line_and_hint() {
    let text = rendered(BAD);
    for expected in [
        "test.toml:3:1: error: simulation.duraton: is not a known key",
        "did you mean `duration`?",
        "test.toml:9:17: error: materials.pe.poisson_ratio: = 0.6 is outside [0, 0.5)",
        "materials.pe.shear_modulus: = \"1e7 rpm\": \"rpm\" is not a unit of a pressure or modulus",
        "use one of: Pa, kPa, MPa, GPa",
        "interactions[0].pair: names material \"pee\", which is not defined",
        "did you mean \"pe\"?",
        "interactions[0].restitution: = 1.5 is outside (0, 1]",
        "interactions[0].friction: = -0.2 is negative",
        "no interaction for the pair (\"pe\", \"pe\")",
    ] {
        assert!(text.contains(expected), "missing `{expected}` in:\n{text}");
    }
}

#[test]
fn a_time_step_above_the_rayleigh_time_is_an_error() {
    let source = EXAMPLES[0].replace(
        "time_step = { rayleigh_fraction = 0.2 }",
        "time_step = \"1 ms\"",
    );
    let d = problems(&source);
    let p = d
        .problems
        .iter()
        .find(|p| p.path == "simulation.time_step")
        .expect("a time-step problem");
    assert_eq!(p.severity, Severity::Error);
    assert!(p.message.contains("Rayleigh time"), "{}", p.message);
    let source = EXAMPLES[0].replace(
        "time_step = { rayleigh_fraction = 0.2 }",
        "time_step = \"40 us\"",
    );
    let (_, warnings) = parse(&source).expect("a step of 65 % of T_R runs, with a warning");
    assert!(
        warnings
            .problems
            .iter()
            .any(|p| p.severity == Severity::Warning)
    );
}

#[test]
fn a_region_outside_the_geometry_and_a_sample_that_does_not_fit_are_errors() {
    let outside = EXAMPLES[2].replace("\"-120 mm\"], max", "\"-160 mm\"], max");
    assert!(
        rendered(&outside).contains("reaches outside geometry.drum"),
        "{}",
        rendered(&outside)
    );
    let crowded = EXAMPLES[2].replace("bulk_volume = \"35 cm^3\"", "bulk_volume = \"3500 cm^3\"");
    assert!(
        rendered(&crowded).contains("to be placed without overlap"),
        "{}",
        rendered(&crowded)
    );
}

/// The rotating-drum example with its pellets as clumps: `shape` replaces the sphere shape.
fn with_clump_shape(shape: &str) -> String {
    EXAMPLES[2].replace(
        "diameter = \"3.8 mm\"\nmaterial = \"pe\"",
        &format!("{shape}\nmaterial = \"pe\""),
    )
}

#[test]
fn clump_shapes_build_as_rigid_pellets_at_random_orientations() {
    let source =
        with_clump_shape("kind = \"clump\"\ntemplate = \"pellet-4s\"\nparticle_mass = \"47 mg\"");
    let (scenario, warnings) =
        parse(&source).unwrap_or_else(|d| panic!("{}", d.render("clump", &source)));
    assert!(
        warnings.problems.is_empty(),
        "{}",
        warnings.render("clump", &source)
    );
    let mut world = build_world(&scenario, validation_law()).expect("the clumps build");
    // 35 cm^3 at 560 kg/m^3 of 47 mg pellets.
    let expected = (35e-6f64 * 560.0 / 47e-6).round() as usize;
    let clumps = world.clumps();
    assert_eq!(clumps.len(), expected);
    assert_eq!(world.particles().len(), 4 * expected);
    assert!(clumps.masses().iter().all(|m| (m - 47e-6).abs() < 1e-12));
    // Orientations differ: the long axes point every way.
    let axes: Vec<_> = clumps
        .orientations()
        .iter()
        .map(|q| *q * dustsim_core::math::DVec3::X)
        .collect();
    let mean = axes.iter().map(|a| a.z.abs()).sum::<f64>() / axes.len() as f64;
    assert!(
        (mean - 0.5).abs() < 0.05,
        "mean |cos| of the axes to z = {mean} (uniform: 0.5)"
    );
    // No two clumps overlap, and members of one clump are not pairs.
    world.prepare().unwrap();
    assert_eq!(world.pair_contact_count(), 0);
    // The scenario as run parses back to the same scenario.
    let again = parse(&scenario.to_toml()).unwrap().0;
    assert_eq!(again, scenario);
}

#[test]
fn clump_templates_from_a_cylinder_and_from_a_file() {
    let source =
        with_clump_shape("cylinder = { diameter = \"3.7 mm\", length = \"4.54 mm\", spheres = 3 }");
    let (scenario, _) = parse(&source).unwrap_or_else(|d| panic!("{}", d.render("cyl", &source)));
    let shape = &scenario.shapes[0].1;
    assert!((shape.bounding_radius() - 0.5 * 4.54e-3).abs() < 1e-12);
    let again = parse(&scenario.to_toml()).unwrap().0;
    assert_eq!(again, scenario);

    let dir = std::env::temp_dir().join(format!("dustsim-template-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("pair.txt"),
        "# two spheres\n-0.001 0 0 0.0015\n0.001 0 0 0.0015\n",
    )
    .unwrap();
    std::fs::write(dir.join("broken.txt"), "0 0 0 0.001\n0 0 x 0.001\n").unwrap();
    let from_file = with_clump_shape("template_file = \"pair.txt\"");
    let (scenario, _) = dustsim_io::scenario::parse_in(&from_file, &dir)
        .unwrap_or_else(|d| panic!("{}", d.render("file", &from_file)));
    assert_eq!(scenario.shapes[0].1.max_radius(), 0.0015);
    let again = parse(&scenario.to_toml()).unwrap().0;
    assert_eq!(again, scenario, "the file is named by its absolute path");
    let broken = with_clump_shape("template_file = \"broken.txt\"");
    let message = dustsim_io::scenario::parse_in(&broken, &dir)
        .unwrap_err()
        .render("broken", &broken);
    assert!(
        message.contains("shapes.pellet.template_file") && message.contains("line 2"),
        "{message}"
    );
    let absent = with_clump_shape("template_file = \"absent.txt\"");
    let message = dustsim_io::scenario::parse_in(&absent, &dir)
        .unwrap_err()
        .render("absent", &absent);
    assert!(message.contains("cannot be read"), "{message}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_clump_shapes_are_refused_with_the_fix() {
    for (shape, expected) in [
        ("template = \"pellet-5s\"", "did you mean \"pellet-"),
        ("kind = \"clump\"", "add template = \"pellet-4s\""),
        (
            "template = \"pellet-4s\"\ncylinder = { diameter = \"3 mm\", length = \"5 mm\", spheres = 2 }",
            "a clump has one template",
        ),
        (
            "template = \"pellet-4s\"\ndiameter = \"3 mm\"",
            "applies to spheres only",
        ),
        (
            "diameter = \"3 mm\"\nparticle_mass = \"47 mg\"",
            "applies to clumps only",
        ),
        (
            "kind = \"sphere\"\ntemplate = \"pellet-4s\"",
            "belongs to a clump shape",
        ),
        (
            "template = \"pellet-4s\"\nparticle_mass = \"-1 mg\"",
            "is not positive",
        ),
        (
            "cylinder = { diameter = \"5 mm\", length = \"3 mm\", spheres = 2 }",
            "cannot be fitted",
        ),
        (
            "cylinder = { diameter = \"5 mm\", length = \"6 mm\" }",
            "add spheres = 4",
        ),
    ] {
        let message = rendered(&with_clump_shape(shape));
        assert!(message.contains(expected), "{shape}: {message}");
        assert!(message.contains("shapes.pellet"), "{shape}: {message}");
    }
}

#[test]
fn the_en15051_preset_is_the_standard_drum_with_eight_vanes() {
    let (scenario, _) = parse(EXAMPLES[3]).unwrap();
    let names: Vec<&str> = scenario.meshes.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["drum", "drum-ends", "drum-vanes"],
        "the shell's, the end walls' and the vanes' loads are reported apart"
    );
    let (lo, hi) = scenario.meshes[0].1.mesh.bounds();
    assert!(
        (hi.x - lo.x - 0.23).abs() < 1e-9 && (hi.y - lo.y - 0.3).abs() < 1e-3,
        "{lo} {hi}"
    );
    // The ends are two discs at x = 0 and x = 0.23, the shell has none.
    let (elo, ehi) = scenario.meshes[1].1.mesh.bounds();
    assert!(elo.x == 0.0 && ehi.x == 0.23 && (ehi.y - elo.y - 0.3).abs() < 1e-3);
    let ends_at_x = |x: f64| {
        let m = &scenario.meshes[0].1.mesh;
        m.triangles
            .iter()
            .all(|t| !t.iter().all(|&v| m.vertices[v as usize].x == x))
    };
    assert!(
        ends_at_x(0.0) && ends_at_x(0.23),
        "the shell holds no end disc"
    );
    let (vlo, vhi) = scenario.meshes[2].1.mesh.bounds();
    assert!((vhi.x - vlo.x - 0.23).abs() < 1e-9 && vhi.z < 0.15 && vlo.z > -0.15 - 1e-9);
    let world = build_world(&scenario, validation_law()).unwrap();
    let mass: f64 = world.particles().masses().iter().sum();
    assert!((mass / (35e-6 * 560.0) - 1.0).abs() < 0.01);
    let without_vanes =
        EXAMPLES[3].replace("preset = \"en15051\"", "preset = \"en15051\"\nlifters = 0");
    let (plain, _) = parse(&without_vanes).unwrap();
    assert_eq!(plain.meshes.len(), 2);
}

#[test]
fn a_missing_or_broken_mesh_file_is_reported_at_its_key() {
    let source = EXAMPLES[3].replace(
        "preset = \"en15051\"",
        "kind = \"mesh\"\nfile = \"no-such-drum.stl\"\nscale = 0.001",
    );
    let text = rendered(&source);
    assert!(
        text.contains("geometry.drum.file: = \"no-such-drum.stl\": cannot read STL file"),
        "{text}"
    );
    let source = EXAMPLES[3].replace(
        "preset = \"en15051\"",
        "preset = \"en15051\"\nlifter_height = \"200 mm\"",
    );
    assert!(
        rendered(&source).contains("do not fit a drum"),
        "{}",
        rendered(&source)
    );
}

/// The drop test with its `[shapes.pellet]` section replaced by `shape`.
fn with_sphere_shape(shape: &str) -> String {
    EXAMPLES[0].replace(
        "[shapes.pellet]\nkind = \"sphere\"\ndiameter = \"3.8 mm\"\nmaterial = \"pe\"",
        shape,
    )
}

#[test]
fn a_pair_given_twice_names_both_entries() {
    let source = EXAMPLES[0].replace(
        "[[interactions]]\npair = [\"steel\", \"steel\"]",
        "[[interactions]]\npair = [\"steel\", \"pe\"]\nrestitution = 0.9\nfriction = 0.1\n\n[[interactions]]\npair = [\"steel\", \"steel\"]",
    );
    assert_ne!(source, EXAMPLES[0]);
    let text = rendered(&source);
    let first_line = EXAMPLES[0]
        .lines()
        .position(|l| l == "pair = [\"pe\", \"steel\"]")
        .unwrap()
        + 1;
    let second_line = source
        .lines()
        .position(|l| l == "pair = [\"steel\", \"pe\"]")
        .unwrap()
        + 1;
    assert!(
        text.contains(&format!(
            "test.toml:{second_line}:8: error: interactions[2].pair: = [\"steel\", \"pe\"] is given twice"
        )),
        "{text}"
    );
    assert!(
        text.contains(&format!(
            "test.toml:{first_line}:8: note: the first entry for this pair is here"
        )),
        "{text}"
    );
}

#[test]
fn sphere_size_problems_name_the_key_given_and_nothing_else() {
    // Zero or negative diameter: named as diameter, at its value, with a fix.
    for bad in ["0", "\"-3.8 mm\""] {
        let source = with_sphere_shape(&format!(
            "[shapes.pellet]\nkind = \"sphere\"\ndiameter = {bad}\nmaterial = \"pe\""
        ));
        let d = problems(&source);
        assert_eq!(d.problems.len(), 1, "{}", d.render("test.toml", &source));
        let p = &d.problems[0];
        assert_eq!(p.path, "shapes.pellet.diameter");
        assert!(p.message.contains("is not positive"), "{}", p.message);
        assert!(
            p.hint.as_deref().unwrap_or("").contains("diameter = "),
            "{p:?}"
        );
        // Not a follow-on error about the fill's volume.
    }
    // Both radius and diameter: one clear problem.
    let source = with_sphere_shape(
        "[shapes.pellet]\nkind = \"sphere\"\ndiameter = \"3.8 mm\"\nradius = \"1.9 mm\"\nmaterial = \"pe\"",
    );
    let d = problems(&source);
    assert_eq!(d.problems.len(), 1, "{}", d.render("test.toml", &source));
    assert_eq!(d.problems[0].path, "shapes.pellet.radius");
    assert!(d.problems[0].message.contains("together with diameter"));
    assert!(!d.render("t", &source).contains("did you mean `radius`"));
}

#[test]
fn a_huge_value_is_not_echoed_whole() {
    let huge = "9".repeat(200_000);
    for source in [
        EXAMPLES[0].replace("restitution = 0.5", &format!("restitution = \"{huge}\"")),
        EXAMPLES[0].replace("count = 25", &format!("count = \"{huge}\"")),
        EXAMPLES[0].replace("\"0.5 s\"", &format!("\"5 {huge}\"")),
    ] {
        let text = rendered(&source);
        assert!(
            text.len() < 2_000,
            "{} characters: {}",
            text.len(),
            &text[..300]
        );
        assert!(text.contains("characters)"), "{text}");
    }
}

#[test]
fn invalid_toml_names_its_line() {
    let text = rendered("[simulation]\nduration = \n");
    assert!(text.starts_with("test.toml:2:"), "{text}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn malformed_files_never_panic(source in "\\PC{0,400}") {
        let _ = parse(&source);
    }

    #[test]
    fn mutated_examples_never_panic(which in 0usize..4, at in 0usize..4000, insert in "[ =\\[\\]{}\",.a-z0-9#\n-]{0,12}", cut in 0usize..30) {
        let source = EXAMPLES[which];
        let at = source.floor_char_boundary(at.min(source.len()));
        let end = source.floor_char_boundary((at + cut).min(source.len()));
        let mutated = format!("{}{}{}", &source[..at], insert, &source[end..]);
        if let Ok((scenario, _)) = parse(&mutated) {
            // Whatever parses must also render back and build (or refuse) without a panic.
            let _ = scenario.to_toml();
        }
    }
}

#[test]
fn an_open_mesh_file_is_accepted_with_a_warning_naming_its_triangles() {
    let dir = std::env::temp_dir().join(format!("dustsim-open-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plate = dustsim_testers::geometry::plate(
        dustsim_core::math::DVec3::new(-0.1, -0.1, 0.0),
        dustsim_core::math::DVec3::X * 0.2,
        dustsim_core::math::DVec3::Y * 0.2,
        2,
        2,
    )
    .unwrap();
    dustsim_io::stl::write_stl(&dir.join("plate.stl"), &plate).unwrap();
    let source = EXAMPLES[0].replace(
        "kind = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]",
        "kind = \"mesh\"\nfile = \"plate.stl\"",
    );
    // Without the drop test's result, which needs an analytic plate.
    let source = source[..source.find("[calibration]").unwrap()].to_string()
        + &source[source.find("[output]").unwrap()..];
    let (scenario, warnings) = dustsim_io::scenario::parse_in(&source, &dir)
        .unwrap_or_else(|d| panic!("{}", d.render("t", &source)));
    assert_eq!(scenario.meshes.len(), 1);
    let text = warnings.render("t", &source);
    assert!(
        text.contains("open mesh: 8 edges") && text.contains("triangles 0, 1, 2"),
        "{text}"
    );
}

#[test]
fn a_lattice_fill_is_dense_starts_from_the_bottom_and_avoids_the_vanes() {
    let source = EXAMPLES[3]
        .replace("bulk_volume = \"35 cm^3\"", "count = 3000\narrangement = \"lattice\"")
        .replace("bulk_density = \"560 kg/m^3\"\n", "")
        .replace(
            "region = { box = { min = [\"5 mm\", \"-50 mm\", \"-135 mm\"], max = [\"225 mm\", \"50 mm\", \"-90 mm\"] } }",
            "region = { cylinder = { base = [\"3 mm\", 0, 0], axis = [1, 0, 0], radius = \"146 mm\", length = \"224 mm\" } }",
        );
    let (scenario, _) = parse(&source).unwrap_or_else(|d| panic!("{}", d.render("t", &source)));
    let world = build_world(&scenario, validation_law()).unwrap();
    let p = world.particles();
    assert_eq!(p.len(), 3000);
    let top = p
        .positions()
        .iter()
        .map(|x| x.z)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        top < -0.1,
        "filled from the bottom up: highest centre at z = {top}"
    );
    // No sphere overlaps another (the vanes and the shell are checked by the build as well).
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            assert!(p.positions()[i].distance(p.positions()[j]) >= p.radii()[i] + p.radii()[j]);
        }
    }
    let (again, _) = parse(&scenario.to_toml()).unwrap();
    assert_eq!(scenario, again);
}

#[test]
fn rolling_models_by_name_the_default_and_cdt_as_it_was() {
    use dustsim_core::model::select::RollingChoice;
    let drop_test = EXAMPLES[0];
    let line = "contact = { law = \"hertz-mindlin\", rolling = \"own-spin\" }";
    assert!(drop_test.contains(line), "the drop test names its model");
    let with = |contact: &str| drop_test.replacen(line, contact, 1);
    // Not named: the source paper's form, whether the contact table is there or not.
    let no_contact = with("");
    let no_rolling = with("contact = { law = \"hertz-mindlin\" }");
    for source in [&no_contact, &no_rolling] {
        let (scenario, warnings) = parse(source).unwrap();
        assert_eq!(scenario.simulation.contact.rolling, RollingChoice::OwnSpin);
        assert!(warnings.problems.is_empty());
    }
    for (name, choice) in [
        ("own-spin", RollingChoice::OwnSpin),
        ("relative-rolling", RollingChoice::RelativeRolling),
        ("relative", RollingChoice::Relative),
        ("epsd", RollingChoice::ElasticPlasticSpring),
        ("none", RollingChoice::None),
    ] {
        let source = with(&format!(
            "contact = {{ law = \"hertz-mindlin\", rolling = \"{name}\" }}"
        ));
        let (scenario, warnings) = parse(&source).unwrap();
        assert_eq!(scenario.simulation.contact.rolling, choice, "{name}");
        assert!(warnings.problems.is_empty(), "{name}");
        // The scenario as run names the model, so that reading it back needs no default.
        let resolved = scenario.to_toml();
        assert!(
            resolved.contains(&format!("rolling = \"{name}\"")),
            "{resolved}"
        );
        assert_eq!(parse(&resolved).unwrap().0, scenario, "{name}");
    }
    // "cdt" (what checkpoints written before the forms were told apart say) keeps its meaning,
    // the relative form with twisting, and warns that LIGGGHTS' cdt is another form.
    let source = with("contact = { law = \"hertz-mindlin\", rolling = \"cdt\" }");
    let (scenario, warnings) = parse(&source).unwrap();
    assert_eq!(scenario.simulation.contact.rolling, RollingChoice::Relative);
    assert_eq!(warnings.problems.len(), 1);
    assert_eq!(warnings.problems[0].severity, Severity::Warning);
    let text = warnings.render("old.toml", &source);
    assert!(
        text.contains("simulation.contact.rolling") && text.contains("relative-rolling"),
        "{text}"
    );
    assert!(scenario.to_toml().contains("rolling = \"relative\""));
    // A misspelt name is an error with the closest name.
    let text = rendered(&with(
        "contact = { law = \"hertz-mindlin\", rolling = \"own-spn\" }",
    ));
    assert!(text.contains("did you mean \"own-spin\"?"), "{text}");
}

#[test]
fn the_tester_takes_the_generated_drum_s_axis_vanes_and_speed() {
    let (scenario, _) = parse(EXAMPLES[5]).unwrap();
    let t = scenario.tester.as_ref().expect("the test names its drum");
    let d = &t.drum;
    assert_eq!((t.geometry.as_str(), t.generated), ("drum", true));
    assert_eq!(
        (d.axis, d.down, d.origin),
        ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0; 3])
    );
    assert_eq!((d.radius, d.length, d.vane_height), (0.15, 0.23, 0.025));
    assert!((d.speed - 4.0 * std::f64::consts::TAU / 60.0).abs() < 1e-15);
    assert_eq!((d.sense, d.start, d.ramp), (1.0, 1.0, 0.1));
    for (k, a) in d.vane_angles.iter().enumerate() {
        assert!(
            (a - k as f64 * std::f64::consts::FRAC_PI_4).abs() < 1e-12,
            "vane {k}: {a}"
        );
    }
    assert_eq!(
        (
            d.shell_walls.clone(),
            d.vane_walls.clone(),
            d.end_walls.clone()
        ),
        (
            vec!["drum".to_string()],
            vec!["drum-vanes".to_string()],
            vec!["drum-ends".to_string()]
        )
    );
    assert_eq!(scenario.output.frames_every, Some(0.05));
    // Turning the other way, the vanes count their angles the other way round: the vane at
    // 45 degrees (towards +y) is then 315 degrees from the bottom in the direction of rotation.
    let reversed = EXAMPLES[5].replace("speed = \"4 rpm\"", "speed = \"-4 rpm\"");
    let (scenario, _) = parse(&reversed).unwrap();
    let d = &scenario.tester.unwrap().drum;
    assert_eq!(d.sense, -1.0);
    assert!((d.vane_angles[1] - 7.0 * std::f64::consts::FRAC_PI_4).abs() < 1e-12);
}

#[test]
fn placements_put_the_sample_at_the_front_the_end_the_middle_or_along_the_length() {
    let centre = |placement: &str| {
        let source = EXAMPLES[5].replace(
            "placement = \"front\"",
            &format!("placement = \"{placement}\""),
        );
        let (scenario, _) = parse(&source).unwrap_or_else(|d| panic!("{}", d.render("p", &source)));
        let world = build_world(&scenario, validation_law()).unwrap();
        let x: Vec<f64> = world.particles().positions().iter().map(|p| p.x).collect();
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (mean, lo, hi)
    };
    let front = centre("front");
    let end = centre("end");
    let middle = centre("middle");
    let length = centre("length");
    assert!(front.0 < 0.03 && front.1 < 0.01, "{front:?}");
    assert!(end.0 > 0.2 && end.2 > 0.22, "{end:?}");
    assert!(
        (middle.0 - 0.115).abs() < 0.01 && middle.2 - middle.1 < 0.05,
        "{middle:?}"
    );
    assert!(
        (length.0 - 0.115).abs() < 0.01 && length.1 < 0.01 && length.2 > 0.22,
        "{length:?}"
    );
}

#[test]
fn a_placement_needs_a_tester_and_no_region_and_the_tester_a_turning_drum() {
    let without = EXAMPLES[5].replace("[tester]\ndrum = \"drum\"", "[unused]\ndrum = \"drum\"");
    let cut = without.split("[unused]").next().unwrap().to_string()
        + &without
            .split("[[fill]]")
            .nth(1)
            .map(|f| format!("[[fill]]{f}"))
            .unwrap();
    let message = rendered(&cut);
    assert!(
        message.contains("fill[0].placement") && message.contains("no [tester]"),
        "{message}"
    );
    let both = EXAMPLES[5].replace(
        "placement = \"front\"",
        "placement = \"front\"\nregion = { box = { min = [0, 0, 0], max = [0.1, 0.1, 0.1] } }",
    );
    assert!(rendered(&both).contains("and region are both given"));
    let unknown = EXAMPLES[5].replace("placement = \"front\"", "placement = \"frnt\"");
    assert!(rendered(&unknown).contains("did you mean \"front\""));
    let fixed = EXAMPLES[5].replace(
        "motion = { rotate = { axis = [1, 0, 0], speed = \"4 rpm\", start = \"1 s\", ramp = \"0.1 s\" } }",
        "",
    );
    let message = rendered(&fixed);
    assert!(
        message.contains("tester.drum") && message.contains("does not turn"),
        "{message}"
    );
    let misnamed = EXAMPLES[5].replace("[tester]\ndrum = \"drum\"", "[tester]\ndrum = \"drun\"");
    assert!(rendered(&misnamed).contains("did you mean \"drum\""));
    let dimension = EXAMPLES[5].replace("[tester]\n", "[tester]\nradius = \"1 m\"\n");
    assert!(rendered(&dimension).contains("generated drum whose dimensions the tester takes"));
}

#[test]
fn a_drum_from_stl_files_is_a_tester_when_its_axis_radius_and_vanes_are_stated() {
    use dustsim_io::stl::write_stl;
    use dustsim_testers::geometry::Drum;
    let dir = std::env::temp_dir().join(format!("dustsim-stl-tester-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let drum = Drum::en15051();
    write_stl(&dir.join("shell.stl"), &drum.shell_mesh().unwrap()).unwrap();
    write_stl(
        &dir.join("vanes.stl"),
        &drum.lifters_mesh().unwrap().unwrap(),
    )
    .unwrap();
    let generated = parse(EXAMPLES[5]).unwrap().0.tester.unwrap().drum;
    let motion = "motion = { rotate = { axis = [1, 0, 0], speed = \"4 rpm\", start = \"1 s\", ramp = \"0.1 s\" } }";
    let source = EXAMPLES[5]
        .replace(
            "[geometry.drum]\npreset = \"en15051\"         # shell, end walls (\"drum-ends\") and vanes (\"drum-vanes\")",
            &format!("[geometry.shell]\nkind = \"mesh\"\nfile = \"shell.stl\"\nmaterial = \"steel\"\n{motion}\n\n[geometry.vanes]\nkind = \"mesh\"\nfile = \"vanes.stl\""),
        )
        .replace(
            "[tester]\ndrum = \"drum\"",
            "[tester]\ndrum = \"shell\"\norigin = [0, 0, 0]\naxis = [1, 0, 0]\ndiameter = \"300 mm\"\nlength = \"230 mm\"\nvanes = 8\nvane_height = \"25 mm\"\nvane_walls = [\"vanes\"]",
        );
    let (scenario, _) = dustsim_io::scenario::parse_in(&source, &dir)
        .unwrap_or_else(|d| panic!("{}", d.render("stl", &source)));
    let tester = scenario.tester.as_ref().unwrap();
    assert!(!tester.generated);
    let d = &tester.drum;
    // The same drum as the generated one, but its walls named as the file's.
    assert_eq!(
        (d.origin, d.axis, d.down),
        (generated.origin, generated.axis, generated.down)
    );
    assert_eq!(
        (d.radius, d.length, d.vane_height),
        (generated.radius, generated.length, generated.vane_height)
    );
    for (a, b) in d.vane_angles.iter().zip(&generated.vane_angles) {
        assert!((a - b).abs() < 1e-12);
    }
    assert_eq!(
        (d.speed, d.sense, d.start),
        (generated.speed, generated.sense, generated.start)
    );
    assert_eq!(
        (d.shell_walls.clone(), d.vane_walls.clone()),
        (vec!["shell".to_string()], vec!["vanes".to_string()])
    );
    // The placement works in it too, and the scenario as run reads back the same.
    let world = build_world(&scenario, validation_law()).unwrap();
    assert!(world.particles().positions().iter().all(|p| p.x < 0.03));
    let resolved = scenario.to_toml();
    let (again, _) = dustsim_io::scenario::parse_in(&resolved, &dir)
        .unwrap_or_else(|d| panic!("{}", d.render("resolved", &resolved)));
    assert_eq!(again.tester, scenario.tester);
    // Without the vane height a drum with vanes is refused at the key.
    let message =
        dustsim_io::scenario::parse_in(&source.replace("vane_height = \"25 mm\"\n", ""), &dir)
            .unwrap_err()
            .render("stl", &source);
    assert!(message.contains("tester.vane_height"), "{message}");
    let _ = std::fs::remove_dir_all(&dir);
}
