//! Study files: a base scenario and the axes of a grid of runs (any scenario key, each with its
//! values), with keys set in every run. Each point of the grid is the base scenario file with
//! its keys changed in place ([`crate::scenario::edit::set_key`]), so that every point is a
//! scenario file a user can read and run alone.
//!
//! ```toml
//! base = "en15051-test.toml"          # relative to the study file
//! jobs = 2                            # runs at once (default: the number of cores)
//! set = { "simulation.duration" = "30 s" }
//!
//! [[axis]]
//! name = "placement"
//! key = "fill[0].placement"
//! values = ["front", "end", "middle", "length"]
//!
//! [[axis]]
//! name = "model"
//! key = "shapes.pellet.template"
//! values = ["pellet-1s", "pellet-2s", "pellet-3s", "pellet-4s"]
//! ```

use std::path::{Path, PathBuf};

use toml_edit::{DocumentMut, Item, Value};

use crate::scenario::edit::set_key;

/// One axis of a study: a scenario key and its values.
#[derive(Debug, Clone)]
pub struct StudyAxis {
    /// The axis's name (a column of the comparison table).
    pub name: String,
    /// The scenario key it sets (`fill[0].placement`).
    pub key: String,
    /// The values, as TOML values.
    pub values: Vec<Value>,
}

/// A study file, read.
#[derive(Debug, Clone)]
pub struct Study {
    /// The base scenario file (absolute, or relative to the current folder).
    pub base: PathBuf,
    /// Runs at once (None: the number of cores).
    pub jobs: Option<usize>,
    /// Keys set in every run.
    pub set: Vec<(String, Value)>,
    /// The axes, the first varying slowest.
    pub axes: Vec<StudyAxis>,
}

/// One point of the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyPoint {
    /// A name made of the axis values (`placement-front_model-pellet-1s`), for its folder.
    pub name: String,
    /// Each axis's value, as shown in tables (strings without quotes).
    pub values: Vec<String>,
    /// The point's scenario file text.
    pub scenario: String,
}

/// The text of a value as a table shows it: a string without its quotes.
pub fn shown(value: &Value) -> String {
    match value.as_str() {
        Some(s) => s.to_string(),
        None => value.to_string().trim().to_string(),
    }
}

fn safe(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// Reads a study file; `dir` is the folder holding it. Every problem is named with its key.
pub fn read_study(text: &str, dir: &Path) -> Result<Study, String> {
    let doc: DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| format!("is not valid TOML: {}", e.message()))?;
    for (key, _) in doc.iter() {
        if !["base", "jobs", "set", "axis"].contains(&key) {
            return Err(format!(
                "`{key}` is not a key of a study (allowed: base, jobs, set, axis)"
            ));
        }
    }
    let base = doc.get("base").and_then(Item::as_str).ok_or(
        "`base` is missing: add base = \"scenario.toml\" (the scenario every run starts from)",
    )?;
    let jobs = match doc.get("jobs") {
        None => None,
        Some(item) => match item.as_integer() {
            Some(n) if n >= 1 => Some(n as usize),
            _ => return Err("`jobs` must be a whole number of runs at once, 1 or more".into()),
        },
    };
    let mut set = Vec::new();
    if let Some(item) = doc.get("set") {
        let table = item
            .as_table_like()
            .ok_or("`set` must be a table of \"scenario.key\" = value")?;
        for (k, v) in table.iter() {
            let value = v
                .as_value()
                .ok_or_else(|| format!("`set.\"{k}\"` must be a value"))?;
            set.push((k.to_string(), value.clone()));
        }
    }
    let mut axes = Vec::new();
    if let Some(item) = doc.get("axis") {
        let tables = item
            .as_array_of_tables()
            .ok_or("`axis` must be a list of [[axis]] tables")?;
        for (i, t) in tables.iter().enumerate() {
            for (key, _) in t.iter() {
                if !["name", "key", "values"].contains(&key) {
                    return Err(format!(
                        "axis[{i}].{key} is not a key of an axis (allowed: name, key, values)"
                    ));
                }
            }
            let key = t.get("key").and_then(Item::as_str).ok_or_else(|| {
                format!(
                    "axis[{i}].key is missing: the scenario key it sets, e.g. \"fill[0].placement\""
                )
            })?;
            let name = t.get("name").and_then(Item::as_str).unwrap_or(key);
            let values: Vec<Value> = t
                .get("values")
                .and_then(Item::as_array)
                .map(|a| a.iter().cloned().collect())
                .ok_or_else(|| {
                    format!("axis[{i}].values is missing: a list of the values to run")
                })?;
            if values.is_empty() {
                return Err(format!("axis[{i}].values is empty"));
            }
            axes.push(StudyAxis {
                name: name.to_string(),
                key: key.to_string(),
                values,
            });
        }
    }
    if axes.is_empty() {
        return Err("a study needs at least one [[axis]] with a key and its values".into());
    }
    Ok(Study {
        base: dir.join(base),
        jobs,
        set,
        axes,
    })
}

/// `text` (a scenario) with every relative input file (`file`, `template_file`) made absolute
/// against `dir`, so that the scenario can be run from another folder.
pub fn absolute_inputs(text: &str, dir: &Path) -> Result<String, String> {
    fn walk(table: &mut dyn toml_edit::TableLike, dir: &Path) {
        for (key, item) in table.iter_mut() {
            if (key == "file" || key == "template_file")
                && let Some(path) = item.as_str()
                && Path::new(path).is_relative()
            {
                let absolute = dir.join(path).display().to_string();
                let decor = item.as_value().map(|v| v.decor().clone());
                let mut value = Value::from(absolute);
                if let Some(decor) = decor {
                    *value.decor_mut() = decor;
                }
                *item = Item::Value(value);
                continue;
            }
            if let Some(t) = item.as_table_like_mut() {
                walk(t, dir);
            } else if let Some(tables) = item.as_array_of_tables_mut() {
                for t in tables.iter_mut() {
                    walk(t, dir);
                }
            }
        }
    }
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e: toml_edit::TomlError| format!("is not valid TOML: {}", e.message()))?;
    walk(doc.as_table_mut(), dir);
    Ok(doc.to_string())
}

impl Study {
    /// Every point of the grid (the first axis varying slowest), each with its scenario made
    /// from `base` (the base scenario's text).
    pub fn points(&self, base: &str) -> Result<Vec<StudyPoint>, String> {
        let mut text = base.to_string();
        for (key, value) in &self.set {
            text = set_key(&text, key, value.clone()).map_err(|e| format!("set: {e}"))?;
        }
        let mut points = vec![(Vec::<String>::new(), Vec::<String>::new(), text)];
        for axis in &self.axes {
            let mut next = Vec::new();
            for (names, values, text) in &points {
                for v in &axis.values {
                    let scenario = set_key(text, &axis.key, v.clone())
                        .map_err(|e| format!("axis {}: {e}", axis.name))?;
                    let mut names = names.clone();
                    names.push(format!("{}-{}", safe(&axis.name), safe(&shown(v))));
                    let mut values = values.clone();
                    values.push(shown(v));
                    next.push((names, values, scenario));
                }
            }
            points = next;
        }
        Ok(points
            .into_iter()
            .map(|(names, values, scenario)| StudyPoint {
                name: names.join("_"),
                values,
                scenario,
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STUDY: &str = r#"
base = "test.toml"
jobs = 2
set = { "simulation.duration" = "5 s" }

[[axis]]
name = "placement"
key = "fill[0].placement"
values = ["front", "middle"]

[[axis]]
name = "friction"
key = "interactions[0].friction"
values = [0.2, 0.5, 1]
"#;

    const BASE: &str = r#"[simulation]
duration = "61 s"

[[interactions]]
pair = ["pe", "pe"]
friction = 0.3

[[fill]]
shape = "pellet"
placement = "front"
"#;

    #[test]
    fn a_study_is_the_grid_of_its_axes_over_the_base_scenario() {
        let study = read_study(STUDY, Path::new("/studies")).unwrap();
        assert_eq!(study.base, Path::new("/studies/test.toml"));
        assert_eq!(study.jobs, Some(2));
        let points = study.points(BASE).unwrap();
        assert_eq!(points.len(), 6);
        assert_eq!(points[0].name, "placement-front_friction-0.2");
        assert_eq!(points[5].name, "placement-middle_friction-1");
        assert_eq!(points[4].values, vec!["middle", "0.5"]);
        assert!(points[4].scenario.contains("placement = \"middle\""));
        assert!(points[4].scenario.contains("friction = 0.5"));
        assert!(
            points
                .iter()
                .all(|p| p.scenario.contains("duration = \"5 s\""))
        );
    }

    #[test]
    fn relative_input_files_become_absolute() {
        let text = "[geometry.drum]\nkind = \"mesh\"\nfile = \"drum.stl\"  # the drum\n[shapes.p]\ntemplate_file = \"/abs/p.txt\"\n";
        let out = absolute_inputs(text, Path::new("/base")).unwrap();
        assert!(
            out.contains("file = \"/base/drum.stl\"  # the drum"),
            "{out}"
        );
        assert!(out.contains("template_file = \"/abs/p.txt\""));
    }

    #[test]
    fn a_bad_study_names_the_key() {
        let e =
            read_study("base = \"x.toml\"\n[[axis]]\nkey = \"a\"\n", Path::new(".")).unwrap_err();
        assert!(e.contains("axis[0].values is missing"), "{e}");
        let e = read_study("bse = \"x\"", Path::new(".")).unwrap_err();
        assert!(e.contains("`bse` is not a key"), "{e}");
        let study = read_study(
            "base = \"x.toml\"\n[[axis]]\nkey = \"fill[3].placement\"\nvalues = [\"end\"]\n",
            Path::new("."),
        )
        .unwrap();
        let e = study.points(BASE).unwrap_err();
        assert!(e.contains("fill") && e.contains("has 1 entries"), "{e}");
    }
}
