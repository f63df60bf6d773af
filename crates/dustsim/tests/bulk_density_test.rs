//! The loose-poured bulk density test end to end (`[calibration] test = "bulk-density"`),
//! scaled down so that a run takes seconds: a 40 mm cup 40 mm deep (50 ml) filled through a
//! hopper from 20 mm above its rim, struck off at 1.2 s. What the checks hold to: a bulk
//! density and solid fraction in the range of loose random packings of spheres (about 0.55 to
//! 0.62 solid; less near the walls of so small a cup), the source paper's Figure 2 trend (the
//! bulk density falls as rolling friction rises), the result's fields as defined, the run
//! ending by itself, a study gathering the results into one table, and clear messages for a
//! bad section.

mod common;

use std::path::{Path, PathBuf};

use common::{dustsim, root, s, scratch, stderr};

fn small_bulk(dir: &Path, rolling: f64) -> PathBuf {
    let text = std::fs::read_to_string(root().join("examples/bulk-density-test/scenario.toml"))
        .unwrap()
        .replace("duration = \"6 s\"", "duration = \"3 s\"")
        .replacen(
            "rolling_friction = 0.05 ",
            &format!("rolling_friction = {rolling} "),
            1,
        )
        .replace(
            "diameter = \"100 mm\"\nheight = \"127.3 mm\"",
            "diameter = \"40 mm\"\nheight = \"40 mm\"",
        )
        .replace("top_diameter = \"200 mm\"", "top_diameter = \"80 mm\"")
        .replace("outlet_diameter = \"60 mm\"", "outlet_diameter = \"26 mm\"")
        .replace("height = \"120 mm\"", "height = \"50 mm\"")
        .replace("base = [0, 0, \"177.3 mm\"]", "base = [0, 0, \"60 mm\"]")
        .replace("count = 23000", "count = 1500")
        .replace(
            "base = [0, 0, \"300 mm\"], axis = [0, 0, 1], radius = \"95 mm\", length = \"500 mm\"",
            "base = [0, 0, \"112 mm\"], axis = [0, 0, 1], radius = \"38 mm\", length = \"100 mm\"",
        )
        .replace("at = \"3 s\"", "at = \"1.2 s\"")
        .replace("above = \"127.3 mm\"", "above = \"40 mm\"");
    let path = dir.join(format!("bulk-{rolling}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn result(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("analysis/result.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["test"], "bulk-density");
    common::assert_value_names(&json);
    json
}

#[test]
fn bulk_density_of_poured_spheres_and_its_fall_with_rolling_friction() {
    let dir = scratch("bulk");
    // Through a study: the two points run at once, one thread each, and their results are
    // gathered into one table.
    let base = small_bulk(&dir, 0.05);
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        format!(
            "base = {:?}\n\n[[axis]]\nname = \"rolling\"\nkey = \"interactions[0].rolling_friction\"\nvalues = [0.01, 0.2]\n",
            s(&base)
        ),
    )
    .unwrap();
    let runs = dir.join("runs");
    let o = dustsim(
        &["study", s(&study), "--out", s(&runs), "--jobs", "2"],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let table = std::fs::read_to_string(runs.join("study.csv")).unwrap();
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..3], ["point", "rolling", "state"], "{table}");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2, "{table}");
    let (a, b) = (runs.join(rows[0][0]), runs.join(rows[1][0]));
    assert_eq!(rows[0][1], "0.01");
    assert_eq!(rows[1][1], "0.2");
    let column = header.iter().position(|h| *h == "bulk_density").unwrap();
    for (row, dir) in rows.iter().zip([&a, &b]) {
        assert_eq!(row[2], "finished", "{table}");
        let value: f64 = row[column].parse().unwrap();
        assert_eq!(
            value,
            result(dir)["values"]["bulk_density"].as_f64().unwrap()
        );
    }
    // Its plot: the bulk density against the rolling friction.
    let plot = std::fs::read(runs.join("study.png")).unwrap();
    assert!(plot.starts_with(b"\x89PNG"));
    // The same study for a cluster: a Slurm job array of the two points; and the tables
    // gathered again without running anything.
    let o = dustsim(
        &["study", s(&study), "--out", s(&runs), "--emit", "slurm"],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let script = std::fs::read_to_string(runs.join("slurm.sh")).unwrap();
    assert!(script.contains("#SBATCH --array=1-2"), "{script}");
    assert!(script.contains("--threads 1"), "{script}");
    let listed = std::fs::read_to_string(runs.join("points.txt")).unwrap();
    assert_eq!(listed, format!("{}\n{}\n", rows[0][0], rows[1][0]));
    std::fs::remove_file(runs.join("study.csv")).unwrap();
    let o = dustsim(&["study", s(&study), "--out", s(&runs), "--collect"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 of 2 points finished"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(runs.join("study.csv")).unwrap(),
        table
    );
    let (ra, rb) = (result(&a), result(&b));
    let density = |r: &serde_json::Value| r["values"]["bulk_density"].as_f64().unwrap();
    let solid = |r: &serde_json::Value| r["values"]["solid_fraction"].as_f64().unwrap();
    // Loose packings of equal spheres, less dense in a cup ten spheres across.
    for r in [&ra, &rb] {
        assert!(solid(r) > 0.45 && solid(r) < 0.64, "{r}");
        assert_eq!(r["warnings"].as_array().unwrap().len(), 0, "{r}");
        // Bulk density = particle density x solid fraction (all of one material).
        assert!(
            (density(r) - 950.0 * solid(r)).abs() < 1e-6 * density(r),
            "{r}"
        );
        // mass / volume, as defined.
        let v = &r["values"];
        let by_definition = v["mass"].as_f64().unwrap() / v["container_volume"].as_f64().unwrap();
        assert!((by_definition - density(r)).abs() < 1e-9 * density(r));
    }
    // The 64-sided cup of 40 mm by 40 mm.
    let volume = ra["values"]["container_volume"].as_f64().unwrap();
    let polygon = 32.0 * 0.02f64.powi(2) * (std::f64::consts::TAU / 64.0).sin() * 0.04;
    assert!((volume - polygon).abs() < 1e-15, "{volume}");
    // Figure 2's trend.
    assert!(
        density(&rb) < density(&ra) - 10.0,
        "{} -> {}",
        density(&ra),
        density(&rb)
    );

    // The run ended by itself after the strike-off; the packing profile's slices average to
    // the whole container's solid fraction.
    let log = std::fs::read_to_string(a.join("run.log")).unwrap();
    assert!(log.contains("the test is complete at t = "), "{log}");
    let t = ra["time_s"].as_f64().unwrap();
    assert!(t > 1.2 && t < 3.0, "{t}");
    let csv = std::fs::read_to_string(a.join("analysis/packing-profile.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("height_m,solid_fraction"));
    let slices: Vec<f64> = lines
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(slices.len(), 8); // 40 mm in 5 mm slices
    let mean = slices.iter().sum::<f64>() / slices.len() as f64;
    // (A body inside may reach above the rim by up to its radius: that part is left out of
    // the slices.)
    assert!((mean - solid(&ra)).abs() < 0.03, "{mean} {}", solid(&ra));
    for file in ["container.png", "packing-profile.png"] {
        let bytes = std::fs::read(a.join("analysis").join(file)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{file}");
    }
    // Analysed again: the same result.
    let o = dustsim(&["analyse", s(&a)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(result(&a)["values"], ra["values"]);
}

#[test]
fn a_bad_bulk_density_section_is_named() {
    let dir = scratch("bulk-bad");
    let file = small_bulk(&dir, 0.05);
    let text = std::fs::read_to_string(&file).unwrap();
    for (from, to, says) in [
        (
            "container = \"cup\"",
            "container = \"cups\"",
            "did you mean \"cup\"",
        ),
        (
            "container = \"cup\"",
            "container = \"hopper\"",
            "calibration.container",
        ),
        ("slice = \"5 mm\"", "slice = \"1 m\"", "calibration.slice"),
        (
            "kind = \"hopper\"",
            "kind = \"hoper\"",
            "did you mean \"hopper\"",
        ),
        (
            "outlet_diameter = \"26 mm\"",
            "outlet_diameter = \"-26 mm\"",
            "outlet_diameter",
        ),
    ] {
        std::fs::write(&file, text.replace(from, to)).unwrap();
        let o = dustsim(&["check", s(&file)], &dir);
        assert_eq!(o.status.code(), Some(2), "{to}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{to}: {}", stderr(&o));
    }
}

#[test]
fn pellet_4s_bulk_density_also_falls_with_rolling_friction() {
    let dir = scratch("bulk-pellets");
    let pellets = |rolling: f64| {
        let path = small_bulk(&dir, rolling);
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .replace(
                "kind = \"sphere\"\ndiameter = \"3.8 mm\"",
                "kind = \"clump\"\ntemplate = \"pellet-4s\"",
            )
            .replace("count = 1500", "count = 900")
            .replace(
                "radius = \"38 mm\", length = \"100 mm\"",
                "radius = \"38 mm\", length = \"200 mm\"",
            )
            .replace("at = \"1.2 s\"", "at = \"1.5 s\"");
        assert!(text.contains("pellet-4s") && text.contains("count = 900"));
        let path = dir.join(format!("pellets-{rolling}.toml"));
        std::fs::write(&path, text).unwrap();
        path
    };
    let run = |file: &Path| {
        let out = dir.join(file.file_stem().unwrap());
        let o = dustsim(&["run", s(file), "--out", s(&out), "--threads", "1"], &dir);
        assert!(o.status.success(), "{}", stderr(&o));
        result(&out)["values"]["bulk_density"].as_f64().unwrap()
    };
    let (low, high) = (pellets(0.01), pellets(0.2));
    let (a, b) = std::thread::scope(|scope| {
        let first = scope.spawn(|| run(&low));
        let b = run(&high);
        (first.join().unwrap(), b)
    });
    // Measured: 580 and 543 kg/m^3 (at the material's 950 kg/m^3).
    assert!(b < a - 15.0, "{a} -> {b}");
    assert!(a > 450.0 && a < 650.0, "{a}");
}
