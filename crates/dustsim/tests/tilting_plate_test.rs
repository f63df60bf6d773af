//! The tilting plate test end to end (`[calibration] test = "tilting-plate"`,
//! examples/tilting-plate-test): 16 spheres of 3.8 mm on a steel plate tilted at 2 deg/s. A
//! sphere held by friction mu and the own-spin rolling torque mu_r starts to move when
//! tan(angle) exceeds the smaller of the two: it rolls when mu_r < mu (the example: mu_r 0.05,
//! 2.86 deg) and slides when mu < mu_r. The detection lags by about half a degree at this tilt
//! rate (docs/calibration.md): measured 3.36 deg (tan 0.0587) for rolling.

mod common;

use std::path::Path;

use common::{dustsim, root, s, scratch, stderr};

fn run(dir: &Path, name: &str, text: &str) -> (serde_json::Value, String) {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join(name);
    let o = dustsim(&["run", s(&file), "--out", s(&out), "--threads", "1"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let json =
        serde_json::from_str(&std::fs::read_to_string(out.join("analysis/result.json")).unwrap())
            .unwrap();
    common::assert_value_names(&json);
    let csv = std::fs::read_to_string(out.join("analysis/onsets.csv")).unwrap();
    (json, csv)
}

fn example() -> String {
    std::fs::read_to_string(root().join("examples/tilting-plate-test/scenario.toml"))
        .unwrap()
        .replace("duration = \"15.5 s\"", "duration = \"8 s\"")
}

#[test]
fn spheres_roll_at_the_rolling_friction_and_slide_at_the_friction() {
    let dir = scratch("tilt");
    let (rolling, csv) = run(&dir, "rolling", &example());
    let v = &rolling["values"];
    assert_eq!(rolling["test"], "tilting-plate");
    assert_eq!(v["rolling"], 16, "{v}");
    assert_eq!(v["sliding"], 0, "{v}");
    let tan = v["rolling_tan_mean"].as_f64().unwrap();
    // tan(onset) = mu_r = 0.05, plus the detection's lag (below 0.015 in tan at 2 deg/s).
    assert!(tan > 0.05 && tan < 0.065, "{tan}");
    assert!(v["onset_angle_sd"].as_f64().unwrap() < 0.3, "{v}");
    // The CSV's rows are the bodies; their angles average to the result's.
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("body,onset_angle_deg,onset_time_s,mode,slip_ratio")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 16);
    let angles: Vec<f64> = rows.iter().map(|r| r[1].parse().unwrap()).collect();
    let mean = angles.iter().sum::<f64>() / 16.0;
    assert!((mean - v["onset_angle_mean"].as_f64().unwrap()).abs() < 1e-9);
    for r in &rows {
        assert_eq!(r[3], "rolls");
        let (angle, time): (f64, f64) = (r[1].parse().unwrap(), r[2].parse().unwrap());
        // The plate's angle at the onset: 2 deg/s from 0.3 s.
        assert!((angle - 2.0 * (time - 0.3)).abs() < 1e-9, "{r:?}");
        assert!(r[4].parse::<f64>().unwrap() < 0.5);
    }

    // Friction 0.03 below the rolling friction 0.05: they slide, at about 1.7 deg.
    let (sliding, _) = run(
        &dir,
        "sliding",
        &example().replace("friction = 0.3           #", "friction = 0.03           #"),
    );
    let v = &sliding["values"];
    assert_eq!(v["sliding"], 16, "{v}");
    let tan = v["sliding_tan_mean"].as_f64().unwrap();
    assert!(tan > 0.03 && tan < 0.045, "{tan}");
}

#[test]
fn a_plate_that_does_not_tilt_is_named() {
    let dir = scratch("tilt-bad");
    let file = dir.join("bad.toml");
    let text = example();
    for (from, to, says) in [
        (
            "motion = { tilt = { axis = [1, 0, 0], pivot = [0, 0, 0], rate = \"2 deg/s\", start = \"0.3 s\", final_angle = \"30 deg\" } }",
            "",
            "that tilts",
        ),
        (
            "distance = \"0.5 mm\"",
            "distance = \"-1 mm\"",
            "calibration.distance",
        ),
        (
            "plate = \"plate\"",
            "plate = \"plates\"",
            "did you mean \"plate\"",
        ),
    ] {
        std::fs::write(&file, text.replace(from, to)).unwrap();
        let o = dustsim(&["check", s(&file)], &dir);
        assert_eq!(o.status.code(), Some(2), "{to}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{to}: {}", stderr(&o));
    }
}
