//! The translating-tube slump test end to end (`[calibration] test = "slump"`): scaled down so
//! that each run takes seconds (a 30 mm tube, 60 mm of 3.8 mm spheres, lifted at 40 mm/s; the
//! example's 60 mm tube and 180 mm column take tens of minutes). What the checks hold to: the
//! source paper's Figure 4 trend (the angle of repose rises with static friction and with
//! rolling friction), a low angle for low friction without rolling resistance, the result's
//! fields as defined (the angle is the fit through the CSV's flank rings), the run ending by
//! itself when the heap is at rest, and clear messages for a bad `[calibration]`.

mod common;

use std::path::{Path, PathBuf};

use common::{dustsim, root, s, scratch, stderr};

/// The example scaled down, with pellet-pellet `friction` and `rolling` friction, `seed`, and
/// the sphere radii spread by +-`spread` (relative; 0: monodisperse).
fn small_slump(dir: &Path, friction: f64, rolling: f64, seed: u64, spread: f64) -> PathBuf {
    let text = std::fs::read_to_string(root().join("examples/slump-test/scenario.toml"))
        .unwrap()
        .replace("duration = \"30 s\"", "duration = \"4 s\"")
        .replace(
            "gravity = [0, 0, -9.81]",
            &format!("gravity = [0, 0, -9.81]\nseed = {seed}"),
        )
        .replacen("friction = 0.2 ", &format!("friction = {friction} "), 1)
        .replacen(
            "rolling_friction = 0.05 ",
            &format!("rolling_friction = {rolling} "),
            1,
        )
        .replace(
            "diameter = \"3.8 mm\"",
            &format!("diameter = \"3.8 mm\"\nradius_spread = {spread}"),
        )
        .replace("diameter = \"60 mm\"", "diameter = \"30 mm\"")
        .replace("length = \"320 mm\"", "length = \"160 mm\"")
        .replace("\"7 mm/s\"", "\"40 mm/s\"")
        .replace("start = \"1.2 s\"", "start = \"0.6 s\"")
        .replace("count = 12000", "count = 1100")
        .replace(
            "radius = \"29 mm\", length = \"310 mm\"",
            "radius = \"14 mm\", length = \"150 mm\"",
        )
        .replace("at = \"1.0 s\"", "at = \"0.5 s\"")
        .replace("above = \"180 mm\"", "above = \"60 mm\"");
    let path = dir.join(format!("slump-{friction}-{rolling}-{seed}-{spread}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs a scenario on one thread; returns its folder.
fn run(dir: &Path, scenario: &Path) -> PathBuf {
    let out = dir.join(scenario.file_stem().unwrap());
    let o = dustsim(
        &["run", s(scenario), "--out", s(&out), "--threads", "1"],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    out
}

/// The result file's values.
fn values(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("analysis/result.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["test"], "slump");
    common::assert_value_names(&json);
    json["values"].clone()
}

fn angle(out: &Path) -> f64 {
    values(out)["angle_of_repose"].as_f64().unwrap()
}

#[test]
fn low_friction_spheres_without_rolling_resistance_form_almost_no_heap() {
    let dir = scratch("slump-low");
    let out = run(&dir, &small_slump(&dir, 0.1, 0.0, 1, 0.0));
    // Monodisperse spheres: a layer one or two spheres deep spreads over the floor, below 5
    // degrees (measured: 1.0).
    let low = angle(&out);
    assert!(low < 5.0, "{low}");
    // The run ended by itself, the heap at rest and clear of the tube, before its 4 s.
    let log = std::fs::read_to_string(out.join("run.log")).unwrap();
    assert!(log.contains("the test is complete at t = "), "{log}");
    assert!(log.contains("status: finished"), "{log}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("analysis/result.json")).unwrap())
            .unwrap();
    let t = json["time_s"].as_f64().unwrap();
    assert!(t > 0.6 && t < 4.0, "{t}");
    assert_eq!(json["warnings"].as_array().unwrap().len(), 0, "{json}");
    assert_eq!(json["seed"], 1);
}

#[test]
fn the_angle_rises_with_static_and_rolling_friction() {
    let dir = scratch("slump-trend");
    let sliding = angle(&run(&dir, &small_slump(&dir, 0.5, 0.0, 1, 0.05)));
    let rolling_out = run(&dir, &small_slump(&dir, 0.5, 0.2, 1, 0.05));
    let rolling = angle(&rolling_out);
    // Measured: about 5 and 18 degrees; the low-friction case is below 5 (test above).
    assert!(sliding > 2.5, "friction 0.5: {sliding}");
    assert!(rolling > sliding + 5.0, "{sliding} -> {rolling}");

    // The fields mean what result.json says: the angle is atan(-b) of the least-squares line
    // through the CSV's flank rings, the heap height the profile's largest value, the mass the
    // spheres left after the trim.
    let v = values(&rolling_out);
    let csv = std::fs::read_to_string(rolling_out.join("analysis/heap-profile.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("radius_m,height_m,height_sd_m,in_fit"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let flank: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r[3] == 1.0)
        .map(|r| (r[0], r[1]))
        .collect();
    assert_eq!(flank.len() as u64, v["flank_rings"].as_u64().unwrap());
    let n = flank.len() as f64;
    let (mr, mh) = (
        flank.iter().map(|p| p.0).sum::<f64>() / n,
        flank.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let b = flank.iter().map(|p| (p.0 - mr) * (p.1 - mh)).sum::<f64>()
        / flank.iter().map(|p| (p.0 - mr).powi(2)).sum::<f64>();
    assert!(
        ((-b).atan().to_degrees() - rolling).abs() < 1e-6,
        "{b} {rolling}"
    );
    let top = rows.iter().map(|r| r[1]).fold(0.0, f64::max);
    assert!((top - v["heap_height"].as_f64().unwrap()).abs() < 1e-9);
    assert!((flank[0].0 - v["flank_from"].as_f64().unwrap()).abs() < 1e-9);
    let bodies = v["bodies"].as_u64().unwrap();
    let log = std::fs::read_to_string(rolling_out.join("run.log")).unwrap();
    assert!(log.contains(&format!("; {bodies} spheres left")), "{log}");
    for file in ["heap.png", "heap-profile.png"] {
        let bytes = std::fs::read(rolling_out.join("analysis").join(file)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{file}");
    }

    // Analysed again with a measured profile: the same result, the plot redrawn.
    let measured = dir.join("measured.csv");
    std::fs::write(&measured, "r_m,h_m\n0,0.02\n0.02,0.01\n0.04,0\n").unwrap();
    let o = dustsim(
        &[
            "analyse",
            s(&rolling_out),
            "--measured-profile",
            s(&measured),
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(values(&rolling_out), v);
    std::fs::write(&measured, "r_m,h_m\n0,0.02\nten,0\n").unwrap();
    let o = dustsim(
        &[
            "analyse",
            s(&rolling_out),
            "--measured-profile",
            s(&measured),
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("measured.csv:3"), "{}", stderr(&o));
}

/// The heap of a 44 mm tube filled to 60 mm (about 1 700 spheres), lifted at 30 mm/s, with
/// friction 0.5 and rolling friction 0.2.
fn medium_slump(dir: &Path, seed: u64) -> PathBuf {
    let path = small_slump(dir, 0.5, 0.2, seed, 0.05);
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("diameter = \"30 mm\"", "diameter = \"44 mm\"")
        .replace(
            "radius = \"14 mm\", length = \"150 mm\"",
            "radius = \"21 mm\", length = \"150 mm\"",
        )
        .replace("count = 1100", "count = 2400")
        .replace("\"40 mm/s\"", "\"30 mm/s\"")
        .replace("duration = \"4 s\"", "duration = \"5 s\"");
    let path = dir.join(format!("medium-{seed}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn another_seed_gives_the_angle_within_the_scatter_of_seeds() {
    let dir = scratch("slump-seed");
    let (one, two) = (medium_slump(&dir, 1), medium_slump(&dir, 2));
    // The two runs at once (each on one thread).
    let (a, b) = std::thread::scope(|scope| {
        let first = scope.spawn(|| angle(&run(&dir, &one)));
        let b = angle(&run(&dir, &two));
        (first.join().unwrap(), b)
    });
    // A heap of 1 700 spheres is one realization: seeds 1 to 6 gave 31.2 to 37.0 degrees (twelve
    // runs, two builds whose round-off differs: mean 34.8, standard deviation 1.9; the fit's
    // own standard error, 0.4-0.6 degrees, is smaller than this scatter). The difference of two
    // seeds then has a standard deviation of 2.7 degrees: 8 degrees is three of them.
    assert!(a > 25.0 && b > 25.0, "{a} {b}");
    assert!((a - b).abs() < 8.0, "{a} {b}");
}

#[test]
fn a_bad_calibration_section_is_named() {
    let dir = scratch("slump-bad");
    let file = small_slump(&dir, 0.5, 0.2, 1, 0.05);
    let text = std::fs::read_to_string(&file).unwrap();
    for (from, to, says) in [
        ("tube = \"tube\"", "tube = \"tub\"", "did you mean \"tube\""),
        ("tube = \"tube\"", "tube = \"floor\"", "calibration.tube"),
        (
            "motion = { translate = { velocity = [0, 0, \"40 mm/s\"], start = \"0.6 s\" } }",
            "",
            "lifted upwards",
        ),
        (
            "flank = [0.2, 0.8]",
            "flank = [0.8, 0.2]",
            "calibration.flank",
        ),
        (
            "test = \"slump\"",
            "test = \"slumps\"",
            "did you mean \"slump\"",
        ),
        (
            "profile_bin = \"4 mm\"",
            "profile_bin = \"-4 mm\"",
            "calibration.profile_bin",
        ),
    ] {
        std::fs::write(&file, text.replace(from, to)).unwrap();
        let o = dustsim(&["check", s(&file)], &dir);
        assert_eq!(o.status.code(), Some(2), "{to}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{to}: {}", stderr(&o));
    }
}
