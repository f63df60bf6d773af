//! Calibration files: the bench tests to simulate (each a base scenario), the parameters to fit
//! (scenario keys with bounds), the measured targets with their uncertainties, and the design
//! of the search.
//!
//! ```toml
//! seed = 1                  # of the initial design
//! design = "latin-hypercube" # or "sobol"
//! surface = "quadratic"     # or "linear"
//! initial = 12              # points of the initial design (default: twice the surface's terms)
//! rounds = 4                # refinement rounds after it
//! per_round = 2             # points run in each round
//! jobs = 2                  # runs at once (default: the number of cores)
//!
//! [[test]]
//! name = "drop"
//! base = "drop-test.toml"   # relative to the calibration file
//! set = { "output.vtk_every" = "1 s" }
//! settle = "0.3 s"          # run once to this time; every point starts from that state
//!
//! [[parameter]]
//! name = "restitution"
//! key = "interactions[1].restitution"  # or a list of keys set to the same value
//! tests = ["drop"]                     # the tests it applies to (default: all)
//! min = 0.3
//! max = 0.9
//!
//! [[target]]
//! test = "drop"
//! quantity = "restitution_mean"        # a value of the test's analysis/result.json
//! measured = 0.55                      # in the unit result.json gives it
//! uncertainty = 0.01
//!
//! [[target]]
//! test = "slump"
//! profile = "measured-profile.csv"     # a heap profile: radial distance, height (m)
//! uncertainty = 0.001                  # m, each height
//! ```

use std::path::{Path, PathBuf};

use dustsim_io::study::{Sample, SampleMethod, absolute_inputs, sample_points};
use toml_edit::{DocumentMut, Item, TableLike, Value};

use crate::surface::Degree;

/// One bench test of a calibration: a base scenario with keys set.
#[derive(Debug, Clone)]
pub struct TestPlan {
    /// The test's name (its folder in each point, and what targets refer to).
    pub name: String,
    /// The base scenario file.
    pub base: PathBuf,
    /// The base scenario's text, its input files made absolute, with `set` applied.
    pub scenario: String,
    /// `settle`: the time (s) to which the base scenario is run once, every point then
    /// starting from that state with its own parameters (None: each point runs from the start).
    pub settle: Option<f64>,
    /// The laboratory test its scenario is (`[calibration] test`: `slump`, `drop`...).
    pub kind: String,
}

impl TestPlan {
    /// The base scenario run to `settle` s: the state the points start from.
    pub fn settling_scenario(&self, settle: f64) -> Result<String, String> {
        dustsim_io::scenario::edit::set_key(
            &self.scenario,
            "simulation.duration",
            Value::from(settle),
        )
        .map_err(|e| e.to_string())
    }
}

/// One parameter to fit: scenario keys set to one value, within bounds.
#[derive(Debug, Clone)]
pub struct Parameter {
    /// The parameter's name (a column of the tables).
    pub name: String,
    /// The scenario keys it sets.
    pub keys: Vec<String>,
    /// The tests it applies to (indices into [`Plan::tests`]).
    pub tests: Vec<usize>,
    /// Lower bound, in the key's SI unit.
    pub min: f64,
    /// Upper bound, in the key's SI unit.
    pub max: f64,
}

impl Parameter {
    /// The width of the bounds, max - min.
    pub fn range(&self) -> f64 {
        self.max - self.min
    }

    /// The value at the scaled coordinate `u` (0 at min, 1 at max), rounded to six
    /// significant digits (what the scenario files hold).
    pub fn value(&self, u: f64) -> f64 {
        let x = self.min + u * self.range();
        format!("{x:.5e}").parse().unwrap_or(x)
    }

    /// The scaled coordinate of `value`.
    pub fn scaled(&self, value: f64) -> f64 {
        (value - self.min) / self.range()
    }
}

/// What a target measures.
#[derive(Debug, Clone, PartialEq)]
pub enum Measured {
    /// One value of the test's `result.json`, by its key.
    Value {
        /// The key in `values`.
        quantity: String,
        /// The measured value.
        measured: f64,
    },
    /// A heap profile: the simulated `analysis/heap-profile.csv` against measured heights.
    Profile {
        /// The measured profile file.
        file: PathBuf,
        /// Radial distance and height, m.
        points: Vec<(f64, f64)>,
    },
}

/// One measured target.
#[derive(Debug, Clone)]
pub struct Target {
    /// The test it is measured by (index into [`Plan::tests`]).
    pub test: usize,
    /// What it measures.
    pub measured: Measured,
    /// The standard uncertainty of the measured value (each height of a profile).
    pub uncertainty: f64,
}

impl Target {
    /// A short name: `drop.restitution_mean`, `slump.profile`.
    pub fn name(&self, plan: &Plan) -> String {
        let test = &plan.tests[self.test].name;
        match &self.measured {
            Measured::Value { quantity, .. } => format!("{test}.{quantity}"),
            Measured::Profile { .. } => format!("{test}.heap_profile"),
        }
    }
}

/// A calibration file, read.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The tests.
    pub tests: Vec<TestPlan>,
    /// The parameters, in order.
    pub parameters: Vec<Parameter>,
    /// The targets.
    pub targets: Vec<Target>,
    /// The surfaces' degree.
    pub degree: Degree,
    /// Points of the initial design.
    pub initial: usize,
    /// Refinement rounds.
    pub rounds: usize,
    /// Points per round.
    pub per_round: usize,
    /// Seed of the initial design.
    pub seed: u64,
    /// How the initial design is drawn.
    pub design: SampleMethod,
    /// Runs at once (None: the number of cores).
    pub jobs: Option<usize>,
}

fn number(item: &Item) -> Option<f64> {
    item.as_float()
        .or_else(|| item.as_integer().map(|n| n as f64))
        .filter(|x| x.is_finite())
}

fn count(doc: &dyn TableLike, key: &str, least: i64) -> Result<Option<usize>, String> {
    match doc.get(key) {
        None => Ok(None),
        Some(item) => match item.as_integer() {
            Some(n) if n >= least => Ok(Some(n as usize)),
            _ => Err(format!("`{key}` must be a whole number, {least} or more")),
        },
    }
}

/// An error naming the first key of `table` not in `allowed`; `within` is the table's path
/// with its dot (`test[0].`), empty at the top.
fn only(table: &dyn TableLike, within: &str, allowed: &[&str]) -> Result<(), String> {
    for (key, _) in table.iter() {
        if !allowed.contains(&key) {
            return Err(format!(
                "`{within}{key}` is not a key here (allowed: {})",
                allowed.join(", ")
            ));
        }
    }
    Ok(())
}

fn tables<'a>(doc: &'a DocumentMut, key: &str) -> Result<Vec<&'a toml_edit::Table>, String> {
    match doc.get(key) {
        None => Ok(Vec::new()),
        Some(item) => item
            .as_array_of_tables()
            .map(|a| a.iter().collect())
            .ok_or_else(|| format!("`{key}` must be a list of [[{key}]] tables")),
    }
}

/// Reads a calibration file; `dir` is the folder holding it (bases and profiles are relative
/// to it). Every problem is named with its key and the fix.
pub fn read_plan(text: &str, dir: &Path) -> Result<Plan, String> {
    let doc: DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| format!("is not valid TOML: {}", e.message()))?;
    only(
        doc.as_table(),
        "",
        &[
            "seed",
            "design",
            "surface",
            "initial",
            "rounds",
            "per_round",
            "jobs",
            "test",
            "parameter",
            "target",
        ],
    )?;

    let mut tests = Vec::new();
    for (i, t) in tables(&doc, "test")?.into_iter().enumerate() {
        only(
            t,
            &format!("test[{i}]."),
            &["name", "base", "set", "settle"],
        )?;
        let name = t
            .get("name")
            .and_then(Item::as_str)
            .ok_or_else(|| format!("test[{i}].name is missing: a short name such as \"drop\""))?;
        if !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
            || name.is_empty()
        {
            return Err(format!(
                "test[{i}].name = \"{name}\": use letters, digits, - and _ (it names a folder)"
            ));
        }
        if tests.iter().any(|x: &TestPlan| x.name == name) {
            return Err(format!("test[{i}].name = \"{name}\" is used twice"));
        }
        let base = t.get("base").and_then(Item::as_str).ok_or_else(|| {
            format!("test[{i}].base is missing: the test's scenario file, e.g. \"drop-test.toml\"")
        })?;
        let base = dir.join(base);
        let source = std::fs::read_to_string(&base)
            .map_err(|e| format!("test[{i}].base = {}: {e}", base.display()))?;
        let base_dir = base.parent().map_or(PathBuf::from("."), Path::to_path_buf);
        let mut scenario = absolute_inputs(
            &source,
            &base_dir.canonicalize().unwrap_or(base_dir.clone()),
        )
        .map_err(|e| format!("test[{i}].base = {}: {e}", base.display()))?;
        if let Some(set) = t.get("set") {
            let set = set.as_table_like().ok_or_else(|| {
                format!("test[{i}].set must be a table of \"scenario.key\" = value")
            })?;
            for (k, v) in set.iter() {
                let value = v
                    .as_value()
                    .ok_or_else(|| format!("test[{i}].set.\"{k}\" must be a value"))?;
                scenario = dustsim_io::scenario::edit::set_key(&scenario, k, value.clone())
                    .map_err(|e| format!("test[{i}].set: {e}"))?;
            }
        }
        let settle = match t.get("settle") {
            None => None,
            Some(item) => {
                let seconds = match item.as_str() {
                    Some(text) => {
                        dustsim_io::units::parse_quantity(text, dustsim_io::units::Dimension::Time)
                            .ok()
                    }
                    None => number(item),
                };
                match seconds {
                    Some(s) if s > 0.0 => Some(s),
                    _ => {
                        return Err(format!(
                            "test[{i}].settle must be a time above 0, e.g. \"0.5 s\" (the state every point starts from)"
                        ));
                    }
                }
            }
        };
        let kind = scenario
            .parse::<DocumentMut>()
            .ok()
            .and_then(|d| {
                d.get("calibration")
                    .and_then(|c| c.get("test"))
                    .and_then(Item::as_str)
                    .map(String::from)
            })
            .filter(|k| dustsim_analysis::laboratory::value_names(k).is_some())
            .ok_or_else(|| {
                format!(
                    "test[{i}].base = {}: the scenario is no laboratory test; a calibration fits the results of scenarios with [calibration] test = \"slump\", \"bulk-density\", \"drop\" or \"tilting-plate\"",
                    base.display()
                )
            })?;
        tests.push(TestPlan {
            name: name.to_string(),
            base,
            scenario,
            settle,
            kind,
        });
    }
    if tests.is_empty() {
        return Err("no [[test]]: name at least one bench test with its base scenario".into());
    }
    let test_index = |name: &str, what: &str| -> Result<usize, String> {
        tests.iter().position(|t| t.name == name).ok_or_else(|| {
            format!(
                "{what} = \"{name}\" is not one of the tests ({})",
                tests
                    .iter()
                    .map(|t| t.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
    };

    let mut parameters: Vec<Parameter> = Vec::new();
    for (i, t) in tables(&doc, "parameter")?.into_iter().enumerate() {
        only(
            t,
            &format!("parameter[{i}]."),
            &["name", "key", "tests", "min", "max"],
        )?;
        let keys: Vec<String> = match t.get("key") {
            Some(item) if item.as_str().is_some() => {
                vec![item.as_str().unwrap_or_default().to_string()]
            }
            Some(item) if item.as_array().is_some() => {
                let keys: Option<Vec<String>> = item
                    .as_array()
                    .into_iter()
                    .flatten()
                    .map(|v| v.as_str().map(String::from))
                    .collect();
                keys.filter(|k| !k.is_empty())
                    .ok_or_else(|| format!("parameter[{i}].key must be a key or a list of keys"))?
            }
            _ => {
                return Err(format!(
                    "parameter[{i}].key is missing: the scenario key it sets, e.g. \"interactions[0].friction\""
                ));
            }
        };
        let name = t
            .get("name")
            .and_then(Item::as_str)
            .unwrap_or(&keys[0])
            .to_string();
        if parameters.iter().any(|p| p.name == name) {
            return Err(format!("parameter[{i}].name = \"{name}\" is used twice"));
        }
        let bound = |k: &str| -> Result<f64, String> {
            t.get(k).and_then(number).ok_or_else(|| {
                format!("parameter[{i}].{k} is missing or not a number: the parameter's bound (SI)")
            })
        };
        let (min, max) = (bound("min")?, bound("max")?);
        if max <= min {
            return Err(format!(
                "parameter[{i}] ({name}): max {max} is not above min {min}"
            ));
        }
        let applies: Vec<usize> = match t.get("tests") {
            None => (0..tests.len()).collect(),
            Some(item) => {
                let names = item
                    .as_array()
                    .ok_or_else(|| format!("parameter[{i}].tests must be a list of test names"))?;
                let mut v = Vec::new();
                for n in names {
                    let n = n.as_str().ok_or_else(|| {
                        format!("parameter[{i}].tests must be a list of test names")
                    })?;
                    v.push(
                        test_index(n, &format!("parameter[{i}].tests"))
                            .map_err(|e| e.to_string())?,
                    );
                }
                v
            }
        };
        // Every key must exist in every test it applies to: set it once to check.
        for &k in &applies {
            for key in &keys {
                dustsim_io::scenario::edit::set_key(&tests[k].scenario, key, Value::from(min))
                    .map_err(|e| {
                        format!(
                            "parameter[{i}] ({name}) in test {}: {e} (give `tests` to apply it to some tests only)",
                            tests[k].name
                        )
                    })?;
            }
        }
        parameters.push(Parameter {
            name,
            keys,
            tests: applies,
            min,
            max,
        });
    }
    if parameters.is_empty() {
        return Err(
            "no [[parameter]]: name at least one scenario key to fit, with min and max".into(),
        );
    }

    let mut targets = Vec::new();
    for (i, t) in tables(&doc, "target")?.into_iter().enumerate() {
        only(
            t,
            &format!("target[{i}]."),
            &["test", "quantity", "measured", "profile", "uncertainty"],
        )?;
        let test = t
            .get("test")
            .and_then(Item::as_str)
            .ok_or_else(|| format!("target[{i}].test is missing: the test that measures it"))?;
        let test = test_index(test, &format!("target[{i}].test"))?;
        let uncertainty = t
            .get("uncertainty")
            .and_then(number)
            .filter(|u| *u > 0.0)
            .ok_or_else(|| {
                format!(
                    "target[{i}].uncertainty is missing or not above 0: the measurement's standard uncertainty, in the quantity's unit"
                )
            })?;
        let measured = match (t.get("quantity"), t.get("profile")) {
            (Some(q), None) => {
                let quantity = q.as_str().ok_or_else(|| {
                    format!("target[{i}].quantity must be a key of result.json's values")
                })?;
                let measured = t.get("measured").and_then(number).ok_or_else(|| {
                    format!(
                        "target[{i}].measured is missing or not a number: the measured {quantity}"
                    )
                })?;
                let kind = &tests[test].kind;
                let names = dustsim_analysis::laboratory::value_names(kind).unwrap_or(&[]);
                if !names.contains(&quantity) {
                    return Err(format!(
                        "target[{i}].quantity = \"{quantity}\" is not a value of the {kind} test's result (its values: {})",
                        names.join(", ")
                    ));
                }
                Measured::Value {
                    quantity: quantity.to_string(),
                    measured,
                }
            }
            (None, Some(p)) => {
                if t.get("measured").is_some() {
                    return Err(format!(
                        "target[{i}]: a profile target takes its heights from `profile`; remove `measured`"
                    ));
                }
                if tests[test].kind != "slump" {
                    return Err(format!(
                        "target[{i}]: a heap profile is measured by a slump test; test {} is a {} test",
                        tests[test].name, tests[test].kind
                    ));
                }
                let file = dir.join(
                    p.as_str()
                        .ok_or_else(|| format!("target[{i}].profile must be a file name"))?,
                );
                let points = dustsim_analysis::slump::read_measured_profile(&file)
                    .map_err(|e| format!("target[{i}].profile: {e}"))?;
                if points.is_empty() {
                    return Err(format!(
                        "target[{i}].profile = {}: no points",
                        file.display()
                    ));
                }
                Measured::Profile { file, points }
            }
            (Some(_), Some(_)) => {
                return Err(format!(
                    "target[{i}] gives both quantity and profile: give one"
                ));
            }
            (None, None) => {
                return Err(format!(
                    "target[{i}] needs quantity = \"...\" (a value of result.json) with measured, or profile = \"file.csv\""
                ));
            }
        };
        targets.push(Target {
            test,
            measured,
            uncertainty,
        });
    }
    if targets.is_empty() {
        return Err("no [[target]]: give at least one measured value with its uncertainty".into());
    }
    for (k, test) in tests.iter().enumerate() {
        if !targets.iter().any(|t| t.test == k) {
            return Err(format!(
                "test {} has no target: remove it, or add a [[target]] it measures",
                test.name
            ));
        }
    }

    let degree = match doc.get("surface").map(|s| s.as_str()) {
        None => Degree::Quadratic,
        Some(Some("quadratic")) => Degree::Quadratic,
        Some(Some("linear")) => Degree::Linear,
        Some(_) => return Err("`surface` must be \"quadratic\" or \"linear\"".into()),
    };
    let terms = degree.terms(parameters.len());
    let initial = count(doc.as_table(), "initial", 2)?.unwrap_or(2 * terms);
    if initial < terms {
        return Err(format!(
            "`initial` = {initial}: a {} surface over {} parameters has {terms} terms; run at least that many points (twice is better)",
            degree.name(),
            parameters.len()
        ));
    }
    let seed = match doc.get("seed") {
        None => 1,
        Some(s) => match s.as_integer() {
            Some(n) if n >= 0 => n as u64,
            _ => return Err("`seed` must be a whole number, 0 or more".into()),
        },
    };
    let design = match doc.get("design").map(|s| s.as_str()) {
        None | Some(Some("latin-hypercube")) => SampleMethod::LatinHypercube,
        Some(Some("sobol")) => SampleMethod::Sobol,
        Some(_) => return Err("`design` must be \"latin-hypercube\" or \"sobol\"".into()),
    };
    Ok(Plan {
        tests,
        design,
        parameters,
        targets,
        degree,
        initial,
        rounds: count(doc.as_table(), "rounds", 0)?.unwrap_or(4),
        per_round: count(doc.as_table(), "per_round", 1)?.unwrap_or(2),
        seed,
        jobs: count(doc.as_table(), "jobs", 1)?,
    })
}

impl Plan {
    /// The initial design: [`Plan::initial`] points of a Latin hypercube (or a Sobol
    /// sequence) in scaled coordinates, from the seed.
    pub fn initial_design(&self) -> Vec<Vec<f64>> {
        let unit = vec![(0.0, 1.0); self.parameters.len()];
        sample_points(
            &unit,
            Sample {
                method: self.design,
                points: self.initial,
                seed: self.seed,
            },
        )
    }

    /// The physical parameter values at the scaled point `u`.
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        self.parameters
            .iter()
            .zip(u)
            .map(|(p, x)| p.value(*x))
            .collect()
    }

    /// The scenario text of test `test` with the parameters set to `values`.
    pub fn scenario(&self, test: usize, values: &[f64]) -> Result<String, String> {
        let mut text = self.tests[test].scenario.clone();
        for (p, v) in self.parameters.iter().zip(values) {
            if !p.tests.contains(&test) {
                continue;
            }
            for key in &p.keys {
                text = dustsim_io::scenario::edit::set_key(&text, key, Value::from(*v))
                    .map_err(|e| format!("parameter {}: {e}", p.name))?;
            }
        }
        Ok(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every calibration file among the examples reads (their bases, keys and targets).
    #[test]
    fn the_example_calibrations_read() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/calibration-fit");
        let mut read = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let text = std::fs::read_to_string(&path).unwrap();
                let plan =
                    read_plan(&text, &dir).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                assert!(!plan.targets.is_empty());
                read += 1;
            }
        }
        assert_eq!(read, 2);
    }
}
