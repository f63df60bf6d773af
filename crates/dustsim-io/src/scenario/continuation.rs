//! Whether a scenario may continue another run's state (`dustsim run --start-from`): a settled
//! fill reused by every point of a sweep or a calibration, each going on with its own
//! parameters. The two scenarios (as resolved, every default written out) must build the same
//! bodies and walls: they may differ only in the interactions (friction, rolling friction,
//! restitution), the duration, the Verlet skin, the output, the `[calibration]` section, and wall motions that
//! start at or after the time the state was saved (a motion already under way would put the
//! wall somewhere else than the state has it).

use std::collections::BTreeMap;

use toml_edit::{DocumentMut, Item, TableLike};

fn flatten(prefix: &str, table: &dyn TableLike, out: &mut BTreeMap<String, String>) {
    for (key, item) in table.iter() {
        let path = if prefix.is_empty() {
            key.to_string()
        } else {
            format!("{prefix}.{key}")
        };
        flatten_item(&path, item, out);
    }
}

fn flatten_item(path: &str, item: &Item, out: &mut BTreeMap<String, String>) {
    match item {
        Item::Table(t) => flatten(path, t, out),
        Item::ArrayOfTables(a) => {
            for (i, t) in a.iter().enumerate() {
                flatten(&format!("{path}[{i}]"), t, out);
            }
        }
        Item::Value(toml_edit::Value::InlineTable(t)) => flatten(path, t, out),
        Item::Value(v) => {
            out.insert(path.to_string(), v.to_string().trim().to_string());
        }
        Item::None => {}
    }
}

/// Every value of a TOML text by its path (`geometry.tube.motion.translate.start`).
fn values(text: &str, what: &str) -> Result<BTreeMap<String, String>, String> {
    let doc: DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| format!("{what} is not valid TOML: {}", e.message()))?;
    let mut out = BTreeMap::new();
    flatten("", doc.as_table(), &mut out);
    Ok(out)
}

/// The earliest start of the motion of the wall whose motion keys are `motion.*` in `values`
/// (0 when a motion gives no start; infinite without a motion).
fn motion_start(values: &BTreeMap<String, String>, motion: &str) -> f64 {
    let mut start = f64::INFINITY;
    let mut any = false;
    for (k, v) in values.range(format!("{motion}.")..) {
        if !k.starts_with(&format!("{motion}.")) {
            break;
        }
        any = true;
        if k.ends_with(".start") {
            start = start.min(v.parse().unwrap_or(0.0));
        }
    }
    if any && start.is_infinite() {
        0.0
    } else {
        start
    }
}

/// Checks that the scenario `next` (resolved TOML) may continue the state that the run of
/// `settled` (resolved TOML) saved at time `at` (s); the error names the keys that differ.
pub fn check_continuation(settled: &str, next: &str, at: f64) -> Result<(), String> {
    let (a, b) = (
        values(settled, "the settled run's scenario")?,
        values(next, "the scenario")?,
    );
    let free = |path: &str| {
        path.starts_with("interactions[")
            || path.starts_with("output.")
            || path.starts_with("calibration.")
            || path == "simulation.duration"
            // The skin changes which pairs are candidates, never a result.
            || path == "simulation.skin"
    };
    let mut differ = Vec::new();
    let mut motions = Vec::new();
    for path in a.keys().chain(b.keys().filter(|k| !a.contains_key(*k))) {
        if a.get(path) == b.get(path) || free(path) {
            continue;
        }
        // geometry.<name>.motion.<...>: free when both motions start at or after `at`.
        if let Some(i) = path.find(".motion") {
            let motion = &path[..i + ".motion".len()];
            if path.starts_with("geometry.") && !motions.contains(&motion.to_string()) {
                motions.push(motion.to_string());
            }
            if path.starts_with("geometry.") {
                continue;
            }
        }
        differ.push(path.clone());
    }
    for motion in &motions {
        let started = motion_start(&a, motion).min(motion_start(&b, motion));
        if started < at - 1e-12 {
            differ.push(format!(
                "{motion} (it starts at {started} s, before the state's t = {at} s)"
            ));
        }
    }
    if differ.is_empty() {
        return Ok(());
    }
    let shown: Vec<String> = differ.iter().take(6).cloned().collect();
    Err(format!(
        "this scenario does not build the bodies and walls of the settled run: it differs in {}{}; only the interactions, the duration, the output, the calibration section and wall motions that start at or after t = {at} s may differ",
        shown.join(", "),
        if differ.len() > shown.len() {
            format!(" and {} more", differ.len() - shown.len())
        } else {
            String::new()
        }
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SETTLED: &str = r#"
[simulation]
duration = 0.5
seed = 1
[[interactions]]
pair = ["pe", "pe"]
friction = 0.2
[shapes.pellet]
diameter = 3.8e-3
[geometry.tube]
kind = "cylinder"
motion = { translate = { velocity = [0, 0, 0.007], start = 0.6 } }
[output]
csv_every = 0.01
"#;

    #[test]
    fn parameters_duration_and_later_motions_may_differ() {
        let next = SETTLED
            .replace("friction = 0.2", "friction = 0.7")
            .replace("seed = 1", "seed = 1\nskin = 1e-3")
            .replace("duration = 0.5", "duration = 30")
            .replace("0.007", "0.03")
            .replace("csv_every = 0.01", "csv_every = 0.02");
        check_continuation(SETTLED, &next, 0.5).unwrap();
    }

    #[test]
    fn other_bodies_or_a_motion_under_way_are_refused_by_name() {
        let e = check_continuation(SETTLED, &SETTLED.replace("3.8e-3", "4e-3"), 0.5).unwrap_err();
        assert!(e.contains("differs in shapes.pellet.diameter"), "{e}");
        let e =
            check_continuation(SETTLED, &SETTLED.replace("seed = 1", "seed = 2"), 0.5).unwrap_err();
        assert!(e.contains("simulation.seed"), "{e}");
        // The lift starting at 0.6 s changed, but the state is at 0.7 s: under way.
        let e = check_continuation(SETTLED, &SETTLED.replace("0.007", "0.03"), 0.7).unwrap_err();
        assert!(
            e.contains("geometry.tube.motion (it starts at 0.6 s"),
            "{e}"
        );
        // A motion added without a start is under way from 0.
        let e = check_continuation(
            SETTLED,
            &SETTLED.replace(
                "[output]",
                "[geometry.plate]\nmotion = { tilt = { rate = 0.03 } }\n[output]",
            ),
            0.5,
        )
        .unwrap_err();
        assert!(e.contains("geometry.plate"), "{e}");
    }
}
