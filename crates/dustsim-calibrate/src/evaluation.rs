//! The results of one point of a calibration: every test's run folder read back into the
//! targets' simulated values (one per scalar target, one per measured radius of a profile)
//! and every other number the tests' `result.json` hold (to say what another target would
//! add).

use std::collections::BTreeMap;
use std::path::Path;

use crate::plan::{Measured, Plan};

/// One component of the targets: a scalar target, or one height of a measured profile.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentSpec {
    /// The target it belongs to (index into [`Plan::targets`]).
    pub target: usize,
    /// Its label: `drop.restitution_mean`, `slump.heap_profile@12.0mm`.
    pub label: String,
    /// The measured value.
    pub measured: f64,
    /// The measurement's standard uncertainty.
    pub uncertainty: f64,
    /// The quantity's unit (from result.json; `m` for a profile's heights; empty when not
    /// known yet).
    pub unit: String,
}

impl Plan {
    /// The targets' components, in order.
    pub fn components(&self) -> Vec<ComponentSpec> {
        let mut out = Vec::new();
        for (k, t) in self.targets.iter().enumerate() {
            let name = t.name(self);
            match &t.measured {
                Measured::Value { measured, .. } => out.push(ComponentSpec {
                    target: k,
                    label: name,
                    measured: *measured,
                    uncertainty: t.uncertainty,
                    unit: String::new(),
                }),
                Measured::Profile { points, .. } => {
                    for (r, h) in points {
                        out.push(ComponentSpec {
                            target: k,
                            label: format!("{name}@{:.1}mm", r * 1e3),
                            measured: *h,
                            uncertainty: t.uncertainty,
                            unit: "m".into(),
                        });
                    }
                }
            }
        }
        out
    }
}

/// What the runs of one point gave.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// Each component's simulated value (None where the test's result has no such number,
    /// e.g. a sliding angle when nothing slid).
    pub components: Vec<Option<f64>>,
    /// Every number of every test's result (`drop.restitution_sd`), for what-else analysis.
    pub quantities: BTreeMap<String, f64>,
    /// The unit of each quantity in `quantities`.
    pub units: BTreeMap<String, String>,
}

/// A point run: where it is, its parameters and its results.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The point's name and folder (`p-001`).
    pub name: String,
    /// The round that proposed it (0: the initial design).
    pub round: usize,
    /// Its scaled coordinates.
    pub u: Vec<f64>,
    /// Its parameter values.
    pub values: Vec<f64>,
    /// Its results.
    pub result: PointResult,
}

/// Linear interpolation of the profile `(r, h)` (sorted by r) at `r`, held at the end values
/// beyond its first and last rings.
fn interpolate(profile: &[(f64, f64)], r: f64) -> Option<f64> {
    let first = profile.first()?;
    let last = profile.last()?;
    if r <= first.0 {
        return Some(first.1);
    }
    if r >= last.0 {
        return Some(last.1);
    }
    let k = profile.partition_point(|p| p.0 <= r);
    let (a, b) = (profile[k - 1], profile[k]);
    Some(a.1 + (b.1 - a.1) * (r - a.0) / (b.0 - a.0))
}

/// Reads `analysis/heap-profile.csv` of a slump run: (radius, height) per ring, m.
fn read_profile(dir: &Path) -> Result<Vec<(f64, f64)>, String> {
    let path = dir.join("analysis/heap-profile.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("{}: no column {name}", path.display()))
    };
    let (rc, hc) = (col("radius_m")?, col("height_m")?);
    let mut out = Vec::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let get = |c: usize| f.get(c).and_then(|v| v.parse::<f64>().ok());
        if let (Some(r), Some(h)) = (get(rc), get(hc)) {
            out.push((r, h));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// Reads the results of the point whose test runs are the folders `dir/<test name>`.
pub fn read_point(plan: &Plan, dir: &Path) -> Result<PointResult, String> {
    let mut quantities = BTreeMap::new();
    let mut units = BTreeMap::new();
    let mut values_of = Vec::new();
    for test in &plan.tests {
        let path = dir.join(&test.name).join("analysis/result.json");
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let json: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let values = json
            .get("values")
            .and_then(|v| v.as_object())
            .cloned()
            .unwrap_or_default();
        let unit_map = json
            .get("units")
            .and_then(|v| v.as_object())
            .cloned()
            .unwrap_or_default();
        for (k, v) in &values {
            if let Some(x) = v.as_f64() {
                let name = format!("{}.{k}", test.name);
                quantities.insert(name.clone(), x);
                units.insert(
                    name,
                    unit_map
                        .get(k)
                        .and_then(|u| u.as_str())
                        .unwrap_or("")
                        .to_string(),
                );
            }
        }
        values_of.push(values);
    }
    let mut components = Vec::new();
    for t in &plan.targets {
        match &t.measured {
            Measured::Value { quantity, .. } => {
                let values = &values_of[t.test];
                if !values.contains_key(quantity) {
                    return Err(format!(
                        "test {}: its result.json has no value `{quantity}` (it has: {})",
                        plan.tests[t.test].name,
                        values.keys().cloned().collect::<Vec<_>>().join(", ")
                    ));
                }
                components.push(values[quantity].as_f64());
            }
            Measured::Profile { points, .. } => {
                let profile = read_profile(&dir.join(&plan.tests[t.test].name))?;
                for (r, _) in points {
                    components.push(interpolate(&profile, *r));
                }
            }
        }
    }
    Ok(PointResult {
        components,
        quantities,
        units,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::read_plan;

    #[test]
    fn a_point_folder_gives_each_target_component_and_every_other_number() {
        let dir = std::env::temp_dir().join(format!("dustsim-point-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("p/slump/analysis")).unwrap();
        std::fs::write(
            dir.join("base.toml"),
            "[[interactions]]\nfriction = 0.3\n[calibration]\ntest = \"slump\"\n",
        )
        .unwrap();
        std::fs::write(
            dir.join("measured.csv"),
            "radius_m,height_m\n0.015,0.02\n0.045,0.004\n",
        )
        .unwrap();
        let plan = read_plan(
            r#"
[[test]]
name = "slump"
base = "base.toml"
[[parameter]]
name = "mu"
key = "interactions[0].friction"
min = 0.1
max = 0.9
[[target]]
test = "slump"
quantity = "angle_of_repose"
measured = 30.0
uncertainty = 1.0
[[target]]
test = "slump"
profile = "measured.csv"
uncertainty = 0.001
"#,
            &dir,
        )
        .unwrap();
        let specs = plan.components();
        let labels: Vec<&str> = specs.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "slump.angle_of_repose",
                "slump.heap_profile@15.0mm",
                "slump.heap_profile@45.0mm"
            ]
        );
        assert_eq!(specs[2].measured, 0.004);
        std::fs::write(
            dir.join("p/slump/analysis/result.json"),
            r#"{"values": {"angle_of_repose": 28.5, "heap_height": 0.03, "rings": 12, "fit": null},
                "units": {"angle_of_repose": "deg", "heap_height": "m", "rings": "count"}}"#,
        )
        .unwrap();
        std::fs::write(
            dir.join("p/slump/analysis/heap-profile.csv"),
            "radius_m,height_m,height_sd_m,in_fit\n0.03,0.01,0,1\n0.01,0.03,0,1\n0.05,0.0,0,0\n",
        )
        .unwrap();
        let r = read_point(&plan, &dir.join("p")).unwrap();
        assert_eq!(r.components[0], Some(28.5));
        // Between the rings at 10 and 30 mm (30 and 10 mm high): 20 mm at 15 mm.
        assert!((r.components[1].unwrap() - 0.025).abs() < 1e-12, "{r:?}");
        assert!((r.components[2].unwrap() - 0.0025).abs() < 1e-12, "{r:?}");
        assert_eq!(r.quantities["slump.heap_height"], 0.03);
        assert_eq!(r.units["slump.angle_of_repose"], "deg");
        assert!(!r.quantities.contains_key("slump.fit"));
        // A quantity the test's result does not have is refused before anything runs, with
        // those it has.
        let e = read_plan(
            "[[test]]\nname = \"slump\"\nbase = \"base.toml\"\n[[parameter]]\nkey = \"interactions[0].friction\"\nmin = 0.1\nmax = 0.9\n[[target]]\ntest = \"slump\"\nquantity = \"repose\"\nmeasured = 30\nuncertainty = 1\n",
            &dir,
        )
        .unwrap_err();
        assert!(
            e.contains("quantity = \"repose\" is not a value of the slump test's result (its values: angle_of_repose,"),
            "{e}"
        );
    }

    #[test]
    fn profiles_interpolate_between_rings_and_hold_beyond_them() {
        let p = [(0.01, 0.03), (0.02, 0.02), (0.03, 0.0)];
        assert_eq!(interpolate(&p, 0.0), Some(0.03));
        assert!((interpolate(&p, 0.015).unwrap() - 0.025).abs() < 1e-15);
        assert_eq!(interpolate(&p, 0.05), Some(0.0));
        assert_eq!(interpolate(&[], 0.05), None);
    }
}
