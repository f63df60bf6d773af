//! The drop test end to end (`[calibration] test = "drop"`, examples/drop-test): 25 pellets
//! dropped 250 mm onto a steel plate. Single spheres recover the input restitution (0.6,
//! pellet-steel) within 1 % at a time step of 5 % of the Rayleigh time (measured: 0.5982; at
//! the example's 20 %, about 9 steps per contact, 0.593 with a spread of 0.013); pellet-4s
//! clumps at random orientations rebound lower and sideways, and the selection of
//! near-vertical rebounds without spin keeps only those that meet its definition.

mod common;

use std::path::Path;

use common::{dustsim, root, s, scratch, stderr};

fn run(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join(name);
    let o = dustsim(&["run", s(&file), "--out", s(&out), "--threads", "1"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    out
}

/// The rows of drops.csv by column name.
fn drops(out: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let csv = std::fs::read_to_string(out.join("analysis/drops.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    assert_eq!(
        header.join(","),
        "body,drop_height_m,rebound_height_m,rebound_time_s,restitution,horizontal_speed_m_s,spin_speed_m_s,selected"
    );
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn num(row: &std::collections::HashMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap()
}

fn example() -> String {
    std::fs::read_to_string(root().join("examples/drop-test/scenario.toml")).unwrap()
}

#[test]
fn single_spheres_recover_the_input_restitution() {
    let dir = scratch("drop-spheres");
    let out = run(
        &dir,
        "spheres",
        &example().replace("rayleigh_fraction = 0.2", "rayleigh_fraction = 0.05"),
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("analysis/result.json")).unwrap())
            .unwrap();
    assert_eq!(json["test"], "drop");
    common::assert_value_names(&json);
    assert_eq!(json["warnings"].as_array().unwrap().len(), 0, "{json}");
    let v = &json["values"];
    let e = v["restitution_mean"].as_f64().unwrap();
    assert!((e / 0.6 - 1.0).abs() < 0.01, "{e}");
    assert!(v["restitution_sd"].as_f64().unwrap() < 0.005, "{v}");
    assert_eq!(v["rebounds"], 25);
    // Spheres dropped without spin rebound straight up: all selected.
    assert_eq!(v["selected_rebounds"], 25);
    let rows = drops(&out);
    assert_eq!(rows.len(), 25);
    for r in &rows {
        let (h0, h1) = (num(r, "drop_height_m"), num(r, "rebound_height_m"));
        // Dropped from 245 to 255 mm (centres), heights of the lowest point.
        assert!(h0 > 0.243 && h0 < 0.255, "{r:?}");
        assert!(
            (num(r, "restitution") - (h1 / h0).sqrt()).abs() < 1e-12,
            "{r:?}"
        );
        // The top of the rebound: about (e v)^2 / 2g after the impact at sqrt(2 h / g).
        let t = num(r, "rebound_time_s");
        let impact = (2.0 * h0 / 9.81f64).sqrt();
        let rise = (2.0 * h1 / 9.81f64).sqrt();
        assert!((t - impact - rise).abs() < 2e-3, "{r:?}");
        // Dropped without spin, a sphere rebounds without spin.
        assert!(num(r, "spin_speed_m_s") < 1e-6, "{r:?}");
    }
}

#[test]
fn pellets_at_random_orientations_and_the_selection() {
    let dir = scratch("drop-pellets");
    let text = example().replace(
        "kind = \"sphere\"\ndiameter = \"3.8 mm\"",
        "kind = \"clump\"\ntemplate = \"pellet-4s\"",
    );
    assert!(text.contains("pellet-4s"));
    let out = run(&dir, "pellets", &text);
    let rows = drops(&out);
    assert_eq!(rows.len(), 25);
    let mut selected = 0;
    for r in &rows {
        let h1 = num(r, "rebound_height_m");
        let take_off = (2.0 * 9.81 * h1).sqrt();
        let meets = num(r, "horizontal_speed_m_s") < 0.1 * take_off
            && num(r, "spin_speed_m_s") < 0.1 * take_off;
        assert_eq!(r["selected"] == "1", meets, "{r:?}");
        selected += meets as usize;
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("analysis/result.json")).unwrap())
            .unwrap();
    let v = &json["values"];
    assert_eq!(v["selected_rebounds"].as_u64().unwrap() as usize, selected);
    // A clump landing on an edge or an end turns part of its energy into spin: it rises less
    // than a sphere does, and most rebounds spin.
    let e = v["restitution_mean"].as_f64().unwrap();
    assert!(e < 0.58 && e > 0.1, "{e}");
    assert!(selected < 25, "{selected}");
}

/// A study of the drop test over two numeric axes draws `study.png` along the axis `plot.x`
/// names and the heat map `study-map.png` over both (the source paper's Figure 4 form); a
/// `plot` naming no axis of the study is refused with the axes it has.
#[test]
fn a_two_axis_study_draws_its_heat_map() {
    let dir = scratch("drop-map");
    let base = dir.join("drop.toml");
    std::fs::write(&base, example()).unwrap();
    let study = |plot: &str| {
        format!(
            "base = {:?}\nplot = {plot}\n\n[[axis]]\nname = \"e\"\nkey = \"interactions[1].restitution\"\nvalues = [0.4, 0.6, 0.8]\n\n[[axis]]\nname = \"mu\"\nkey = \"interactions[1].friction\"\nvalues = [0.2, 0.4]\n",
            s(&base)
        )
    };
    let file = dir.join("study.toml");
    std::fs::write(&file, study("{ x = \"mu\", value = \"restitution_mean\" }")).unwrap();
    let runs = dir.join("runs");
    let o = dustsim(&["study", s(&file), "--out", s(&runs), "--jobs", "2"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    for png in ["study.png", "study-map.png"] {
        let bytes = std::fs::read(runs.join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{png}");
    }
    assert!(stderr(&o).contains("study-map.png"), "{}", stderr(&o));
    // The restitution follows e, not mu: every row of the table says so (within 5 % at this
    // time step of 20 % of the Rayleigh time: 0.386 for e = 0.4, 0.593 for 0.6).
    let table = std::fs::read_to_string(runs.join("study.csv")).unwrap();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "restitution_mean")
        .unwrap();
    for row in table.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        let (e, measured): (f64, f64) = (f[1].parse().unwrap(), f[col].parse().unwrap());
        assert!((measured / e - 1.0).abs() < 0.05, "{row}");
    }
    std::fs::write(&file, study("{ x = \"friction\" }")).unwrap();
    let o = dustsim(&["study", s(&file), "--out", s(&runs), "--list"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(
            "plot.x = \"friction\" is not an axis of the study (its axes: \"e\", \"mu\")"
        ),
        "{}",
        stderr(&o)
    );
}
