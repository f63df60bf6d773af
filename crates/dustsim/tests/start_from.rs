//! `dustsim run --start-from`: a run that starts from the state another run saved (a settled
//! fill reused by every point of a calibration). With the same parameters it goes on exactly as
//! the uninterrupted run, removals made before the state are not made again, other parameters
//! take effect, and a scenario that would build other bodies is refused by the keys that differ.

mod common;

use std::path::Path;

use common::{dustsim, root, s, scratch, stderr};

/// The tilting plate example, 6.3 s up to 12 degrees, with the pellets of x > 0 removed at
/// 0.2 s (while they settle).
fn tilt() -> String {
    std::fs::read_to_string(root().join("examples/tilting-plate-test/scenario.toml"))
        .unwrap()
        .replace("duration = \"15.5 s\"", "duration = \"6.3 s\"")
        .replace("final_angle = \"30 deg\"", "final_angle = \"12 deg\"")
        + "\n[[remove]]\nat = \"0.2 s\"\nregion = { box = { min = [\"0 mm\", \"-80 mm\", \"-10 mm\"], max = [\"80 mm\", \"80 mm\", \"20 mm\"] } }\n"
}

fn run(dir: &Path, name: &str, text: &str, from: Option<&Path>) -> std::process::Output {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join(name);
    let mut args = vec!["run", s(&file), "--out", s(&out), "--threads", "1"];
    if let Some(f) = from {
        args.extend(["--start-from", s(f)]);
    }
    dustsim(&args, dir)
}

fn last_row(dir: &Path) -> String {
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    csv.lines().last().unwrap().to_string()
}

fn result(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("analysis/result.json")).unwrap())
        .unwrap()
}

#[test]
fn a_settled_state_continued_with_the_same_parameters_is_the_uninterrupted_run() {
    let dir = scratch("start-from");
    let o = run(&dir, "whole", &tilt(), None);
    assert!(o.status.success(), "{}", stderr(&o));
    let settle = tilt().replace("duration = \"6.3 s\"", "duration = \"0.3 s\"");
    let o = run(&dir, "settled", &settle, None);
    assert!(o.status.success(), "{}", stderr(&o));
    let log = stderr(&o);
    let removed: u64 = log
        .split("removed ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no removal: {log}"));
    assert!(removed > 0 && removed < 16, "{log}");
    let o = run(&dir, "continued", &tilt(), Some(&dir.join("settled")));
    let log = stderr(&o);
    assert!(o.status.success(), "{log}");
    assert!(log.contains("starting from the state of"), "{log}");
    assert!(
        !log.contains("removed"),
        "the removal at 0.2 s is not made again: {log}"
    );
    // Bit for bit the uninterrupted run from there on.
    assert_eq!(
        last_row(&dir.join("continued")),
        last_row(&dir.join("whole"))
    );
    assert_eq!(
        result(&dir.join("continued"))["values"],
        result(&dir.join("whole"))["values"]
    );
    assert_eq!(
        result(&dir.join("whole"))["values"]["moved"].as_u64(),
        Some(16 - removed)
    );

    // Another rolling friction takes effect from the state on: the pellets roll later.
    let steeper = tilt().replacen(
        "rolling_friction = 0.05  # what a rolling",
        "rolling_friction = 0.1  # what a rolling",
        1,
    );
    assert_ne!(steeper, tilt());
    let o = run(&dir, "steeper", &steeper, Some(&dir.join("settled")));
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) = (
        result(&dir.join("whole"))["values"]["onset_tan_mean"]
            .as_f64()
            .unwrap(),
        result(&dir.join("steeper"))["values"]["onset_tan_mean"]
            .as_f64()
            .unwrap(),
    );
    assert!(b > a + 0.04, "{a} -> {b}");

    // Other pellets, or a tilt that would have started before the state, are refused.
    let bigger = tilt().replace("diameter = \"3.8 mm\"", "diameter = \"4 mm\"");
    let o = run(&dir, "bigger", &bigger, Some(&dir.join("settled")));
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("differs in shapes.pellet.radius"),
        "{}",
        stderr(&o)
    );
    let early = tilt().replace("start = \"0.3 s\"", "start = \"0.1 s\"");
    let o = run(&dir, "early", &early, Some(&dir.join("settled")));
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("geometry.plate.motion (it starts at 0.1 s"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("bigger").exists() && !dir.join("early").exists());
}
