//! `dustsim calibrate` end to end: a fit to synthetic targets made by a known simulation
//! recovers its parameters within the reported uncertainty, says which parameter the targets
//! do not pin down, reports sensitivities that match the physics (the drop test's restitution
//! follows the input restitution, the tilting plate's onset follows the rolling friction),
//! writes a table whose columns mean what their names say, and reuses every point on a second
//! call.

mod common;

use std::path::Path;

use common::{dustsim, root, s, scratch, stderr};

/// The example scenarios with the pellet-steel contact set to restitution `e`, friction `mu`
/// and rolling friction `mu_r`, the tilt cut to 12 degrees as the calibration example does.
fn with_contact(text: &str, e: f64, mu: f64, mu_r: f64) -> String {
    let from = "pair = [\"pe\", \"steel\"]\nrestitution = 0.6\nfriction = 0.3";
    assert!(text.contains(from));
    let text = text.replacen(
        from,
        &format!("pair = [\"pe\", \"steel\"]\nrestitution = {e}\nfriction = {mu}"),
        1,
    );
    // The pe-steel rolling friction is the second `rolling_friction` line (0.05 in both).
    let key = "rolling_friction = ";
    let at = text.match_indices(key).nth(1).unwrap().0 + key.len();
    assert!(text[at..].starts_with("0.05"));
    format!("{}{mu_r}{}", &text[..at], &text[at + 4..])
}

/// The calibration example with its bases made absolute (it is written into a scratch folder).
fn example_plan() -> String {
    let examples = root().join("examples");
    std::fs::read_to_string(examples.join("calibration-fit/calibration.toml"))
        .unwrap()
        .replace(
            "base = \"../drop-test/scenario.toml\"",
            &format!(
                "base = \"{}\"",
                examples.join("drop-test/scenario.toml").display()
            ),
        )
        .replace(
            "base = \"../tilting-plate-test/scenario.toml\"",
            &format!(
                "base = \"{}\"",
                examples.join("tilting-plate-test/scenario.toml").display()
            ),
        )
}

fn value(dir: &Path, key: &str) -> f64 {
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("analysis/result.json")).unwrap())
            .unwrap();
    json["values"][key].as_f64().unwrap()
}

#[test]
fn a_fit_to_synthetic_targets_recovers_the_parameters_and_names_the_loose_one() {
    let dir = scratch("calibrate");
    let examples = root().join("examples");
    let drop = std::fs::read_to_string(examples.join("drop-test/scenario.toml")).unwrap();
    let tilt = std::fs::read_to_string(examples.join("tilting-plate-test/scenario.toml"))
        .unwrap()
        .replace("duration = \"15.5 s\"", "duration = \"6.3 s\"")
        .replace("final_angle = \"30 deg\"", "final_angle = \"12 deg\"");
    // The truth: restitution 0.55, rolling friction 0.08, friction 0.35.
    let (e, mu_r, mu) = (0.55, 0.08, 0.35);
    let mut measured = Vec::new();
    for (name, text, key) in [
        ("drop", &drop, "restitution_mean"),
        ("tilt", &tilt, "onset_tan_mean"),
    ] {
        let file = dir.join(format!("truth-{name}.toml"));
        let scenario = with_contact(text, e, mu, mu_r);
        assert!(
            scenario.contains(&format!("rolling_friction = {mu_r}")),
            "{scenario}"
        );
        std::fs::write(&file, scenario).unwrap();
        let out = dir.join(format!("truth-{name}"));
        let o = dustsim(&["run", s(&file), "--out", s(&out), "--threads", "1"], &dir);
        assert!(o.status.success(), "{}", stderr(&o));
        measured.push(value(&out, key));
    }
    let (u_e, u_tan) = (0.005, 0.002);
    let plan = example_plan()
        .replace("measured = 0.5418", &format!("measured = {}", measured[0]))
        .replace("measured = 0.0889", &format!("measured = {}", measured[1]));
    assert!(plan.contains(&format!("measured = {}", measured[1])));
    let file = dir.join("calibration.toml");
    std::fs::write(&file, &plan).unwrap();
    let out = dir.join("fit");
    let o = dustsim(
        &["calibrate", s(&file), "--out", s(&out), "--jobs", "2"],
        &dir,
    );
    let log = stderr(&o);
    assert!(o.status.success(), "{log}");
    assert!(log.contains("friction is not pinned down"), "{log}");

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap())
            .unwrap();
    let p = json["parameters"].as_array().unwrap();
    let (fit_e, se_e) = (
        p[0]["value"].as_f64().unwrap(),
        p[0]["standard_error"].as_f64().unwrap(),
    );
    let (fit_r, se_r) = (
        p[1]["value"].as_f64().unwrap(),
        p[1]["standard_error"].as_f64().unwrap(),
    );
    // Recovered within the reported standard error.
    assert!((fit_e - e).abs() <= se_e, "restitution {fit_e} +- {se_e}");
    assert!(
        (fit_r - mu_r).abs() <= se_r,
        "rolling friction {fit_r} +- {se_r}"
    );
    // The standard errors are the targets' uncertainties through the slopes (about 1 each):
    // 0.005 / 1.03 and 0.002 / 1.0, within 15 %.
    assert!((se_e / (u_e / 1.03) - 1.0).abs() < 0.15, "{se_e}");
    assert!((se_r / u_tan - 1.0).abs() < 0.15, "{se_r}");
    // Friction: two targets for three parameters, and neither depends on it.
    assert!(p[2]["standard_error"].is_null(), "{}", p[2]);
    let loose = &json["directions"][0];
    assert_eq!(loose["loose"], true);
    assert!(loose["vector"][2].as_f64().unwrap() > 0.99, "{loose}");
    assert!(json["directions"][1]["loose"] == false && json["directions"][2]["loose"] == false);
    // Sensitivities: d e_measured / d e_input about 1 (a slightly lower rebound: 0.5418 at
    // 0.55), d tan(onset) / d mu_r about 1 (own-spin: the pellets roll at tan = mu_r plus
    // the lag of the slow tilt), cross terms small.
    let sens = &json["sensitivity"]["values"];
    let at = |i: usize, j: usize| sens[i][j].as_f64().unwrap();
    assert!(at(0, 0) > 0.95 && at(0, 0) < 1.1, "{sens}");
    assert!(at(1, 1) > 0.9 && at(1, 1) < 1.1, "{sens}");
    assert!(at(0, 1).abs() < 0.02 && at(1, 0).abs() < 0.01, "{sens}");
    // The runs that match: within two uncertainties on average, the best run first.
    let matching = json["matching_runs"].as_array().unwrap();
    assert!(!matching.is_empty());
    assert_eq!(matching[0]["point"], json["best_run"]["point"]);
    assert!(matching.iter().all(|m| m["chi2"].as_f64().unwrap() <= 8.0));
    for t in json["targets"].as_array().unwrap() {
        assert!(
            t["normalised_residual"].as_f64().unwrap().abs() < 1.0,
            "{t}"
        );
    }

    // calibration.csv: every point with its parameters and results; chi2 from the columns.
    let csv = std::fs::read_to_string(out.join("calibration.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "point,round,restitution,rolling_friction,friction,drop.restitution_mean,tilt.onset_tan_mean,chi2"
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert!(rows.len() >= 21, "{csv}");
    assert_eq!(rows.len() as u64, json["points_run"].as_u64().unwrap());
    for r in &rows {
        let f = |k: usize| r[k].parse::<f64>().unwrap();
        // The point's folder holds the runs of those parameters.
        let run = out.join(&r[0]).join("drop");
        assert!(
            (value(&run, "restitution_mean") - f(5)).abs() < 1e-12,
            "{r:?}"
        );
        let scenario = std::fs::read_to_string(run.join("scenario.toml")).unwrap();
        assert!(
            scenario.contains(&format!("restitution = {}", r[2])),
            "{r:?}"
        );
        let chi2 = ((f(5) - measured[0]) / u_e).powi(2) + ((f(6) - measured[1]) / u_tan).powi(2);
        assert!((chi2 / f(7) - 1.0).abs() < 1e-9, "{r:?}");
    }
    assert_eq!(rows.iter().filter(|r| r[1] == "0").count(), 20);
    // The tilt settles once (settle = "0.3 s"): every point's tilt starts from that state.
    assert!(out.join("settled/tilt/checkpoint.dsc").exists());
    let log = std::fs::read_to_string(out.join(&rows[3][0]).join("tilt.log")).unwrap();
    assert!(log.contains("starting from the state of"), "{log}");
    assert!(out.join("calibration.png").exists() && out.join("calibration.md").exists());

    // Again: every point is reused, the same fit comes out.
    let o = dustsim(&["calibrate", s(&file), "--out", s(&out)], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("started"), "{}", stderr(&o));
    let again: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap())
            .unwrap();
    assert_eq!(again["parameters"], json["parameters"]);
}

#[test]
fn a_bad_calibration_file_names_the_key_and_the_fix() {
    let dir = scratch("calibrate-bad");
    let plan = example_plan();
    let cases = [
        (
            plan.replace(
                "key = \"interactions[1].friction\"",
                "key = \"interactions[7].friction\"",
            ),
            "parameter[2] (friction) in test drop",
        ),
        (
            plan.replace("min = 0.2\nmax = 0.6", "min = 0.6\nmax = 0.2"),
            "max 0.2 is not above min 0.6",
        ),
        (
            plan.replace("test = \"tilt\"", "test = \"tilted\""),
            "target[1].test = \"tilted\" is not one of the tests (drop, tilt)",
        ),
        (
            plan.replace("uncertainty = 0.002", "uncertainty = 0"),
            "target[1].uncertainty",
        ),
        (
            plan.replace("rounds = 4", "round = 4"),
            "`round` is not a key here",
        ),
    ];
    for (k, (text, message)) in cases.iter().enumerate() {
        let file = dir.join(format!("bad-{k}.toml"));
        std::fs::write(&file, text).unwrap();
        let o = dustsim(&["calibrate", s(&file), "--out", s(&dir.join("out"))], &dir);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(message), "{message}: {}", stderr(&o));
    }
}
