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
//!
//! An axis of numbers can be a range, `range = { from = 0.01, to = 0.2, count = 5 }` (evenly
//! spaced, both ends included). Instead of a grid, a study can sample its axes with a
//! space-filling design: `sample = { method = "latin-hypercube", points = 20, seed = 1 }`, each
//! axis then giving `min` and `max`; the points are named `sample-001` ... and each axis's range
//! is cut into `points` equal strata, every stratum sampled once (McKay et al. 1979), the
//! strata paired at random from the seed. `method = "sobol"` takes the first `points` of an
//! Owen-scrambled Sobol sequence instead (best with a power of two).
//!
//! `plot = { x = "rolling friction", y = "friction", value = "angle_of_repose" }` chooses what
//! a laboratory test's study plots: the axis along the line plot's x (default: the first axis of
//! numbers), the second axis of a heat map over a grid (default: the next axis of numbers), and
//! the result value (default: the test's headline value). Each names an axis by its `name`.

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
    /// The values, as TOML values (empty for a sampled axis).
    pub values: Vec<Value>,
    /// The interval a sampled axis's values are drawn from (`min`, `max`).
    pub interval: Option<(f64, f64)>,
}

/// How a space-filling sample is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleMethod {
    /// A Latin hypercube: every axis cut into equal strata, each sampled once (McKay et al.
    /// 1979), the strata paired at random.
    LatinHypercube,
    /// The first points of a Sobol sequence (Joe and Kuo direction numbers), Owen-scrambled
    /// from the seed (Burley 2020): balanced in every projection when the count is a power of
    /// two.
    Sobol,
}

impl SampleMethod {
    /// Its name in a study file.
    pub fn name(self) -> &'static str {
        match self {
            SampleMethod::LatinHypercube => "latin-hypercube",
            SampleMethod::Sobol => "sobol",
        }
    }
}

/// A space-filling sample of a study's axes (instead of their grid).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// How the points are drawn.
    pub method: SampleMethod,
    /// Number of points.
    pub points: usize,
    /// Seed of the strata's pairing and the places within them.
    pub seed: u64,
}

/// What a study's plots show (`plot = { x, y, value }`); None: the defaults.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlotChoice {
    /// The axis along x (an axis name).
    pub x: Option<String>,
    /// The heat map's second axis (an axis name).
    pub y: Option<String>,
    /// The result value plotted (a key of `result.json`'s values).
    pub value: Option<String>,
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
    /// A Latin hypercube sample of the axes instead of their grid.
    pub sample: Option<Sample>,
    /// What the plots show.
    pub plot: PlotChoice,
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
        if !["base", "jobs", "set", "axis", "sample", "plot"].contains(&key) {
            return Err(format!(
                "`{key}` is not a key of a study (allowed: base, jobs, set, axis, sample, plot)"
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
    let sample = match doc.get("sample") {
        None => None,
        Some(item) => Some(read_sample(item)?),
    };
    let mut axes = Vec::new();
    if let Some(item) = doc.get("axis") {
        let tables = item
            .as_array_of_tables()
            .ok_or("`axis` must be a list of [[axis]] tables")?;
        for (i, t) in tables.iter().enumerate() {
            let allowed: &[&str] = if sample.is_some() {
                &["name", "key", "min", "max"]
            } else {
                &["name", "key", "values", "range"]
            };
            for (key, _) in t.iter() {
                if !allowed.contains(&key) {
                    return Err(format!(
                        "axis[{i}].{key} is not a key of {} axis (allowed: {})",
                        if sample.is_some() { "a sampled" } else { "an" },
                        allowed.join(", ")
                    ));
                }
            }
            let key = t.get("key").and_then(Item::as_str).ok_or_else(|| {
                format!(
                    "axis[{i}].key is missing: the scenario key it sets, e.g. \"fill[0].placement\""
                )
            })?;
            let name = t.get("name").and_then(Item::as_str).unwrap_or(key);
            let number = |k: &str| -> Result<f64, String> {
                let item = t
                    .get(k)
                    .ok_or_else(|| format!("axis[{i}].{k} is missing: the sampled axis's {k}"))?;
                item.as_float()
                    .or_else(|| item.as_integer().map(|n| n as f64))
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| format!("axis[{i}].{k} must be a number"))
            };
            let (values, interval) = if sample.is_some() {
                let (lo, hi) = (number("min")?, number("max")?);
                if hi <= lo {
                    return Err(format!("axis[{i}]: max {hi} is not above min {lo}"));
                }
                (Vec::new(), Some((lo, hi)))
            } else if let Some(range) = t.get("range") {
                if t.get("values").is_some() {
                    return Err(format!("axis[{i}] gives both values and range: give one"));
                }
                (read_range(range, i)?, None)
            } else {
                let values: Vec<Value> = t
                    .get("values")
                    .and_then(Item::as_array)
                    .map(|a| a.iter().cloned().collect())
                    .ok_or_else(|| {
                        format!(
                            "axis[{i}].values is missing: a list of the values to run (or range = {{ from = 0.1, to = 0.5, count = 5 }})"
                        )
                    })?;
                if values.is_empty() {
                    return Err(format!("axis[{i}].values is empty"));
                }
                (values, None)
            };
            axes.push(StudyAxis {
                name: name.to_string(),
                key: key.to_string(),
                values,
                interval,
            });
        }
    }
    if axes.is_empty() {
        return Err("a study needs at least one [[axis]] with a key and its values".into());
    }
    let plot = match doc.get("plot") {
        None => PlotChoice::default(),
        Some(item) => read_plot(item, &axes)?,
    };
    Ok(Study {
        base: dir.join(base),
        jobs,
        set,
        axes,
        sample,
        plot,
    })
}

/// `plot = { x = "axis", y = "axis", value = "result key" }`, the axes by name.
fn read_plot(item: &Item, axes: &[StudyAxis]) -> Result<PlotChoice, String> {
    let t = item.as_table_like().ok_or(
        "`plot` must be a table: { x = \"axis name\", y = \"axis name\", value = \"result value\" }",
    )?;
    let mut choice = PlotChoice::default();
    for (key, v) in t.iter() {
        let text = v
            .as_str()
            .ok_or_else(|| format!("plot.{key} must be a name in quotes"))?
            .to_string();
        match key {
            "x" | "y" => {
                if !axes.iter().any(|a| a.name == text) {
                    return Err(format!(
                        "plot.{key} = \"{text}\" is not an axis of the study (its axes: {})",
                        axes.iter()
                            .map(|a| format!("\"{}\"", a.name))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
                if key == "x" {
                    choice.x = Some(text);
                } else {
                    choice.y = Some(text);
                }
            }
            "value" => choice.value = Some(text),
            _ => {
                return Err(format!(
                    "plot.{key} is not a key of plot (allowed: x, y, value)"
                ));
            }
        }
    }
    if choice.x.is_some() && choice.x == choice.y {
        return Err("plot.x and plot.y name the same axis: give two different ones".into());
    }
    Ok(choice)
}

/// `sample = { method = "latin-hypercube", points = N, seed = S }`.
fn read_sample(item: &Item) -> Result<Sample, String> {
    let t = item.as_table_like().ok_or(
        "`sample` must be a table: { method = \"latin-hypercube\", points = 20, seed = 1 }",
    )?;
    for (key, _) in t.iter() {
        if !["method", "points", "seed"].contains(&key) {
            return Err(format!(
                "sample.{key} is not a key of a sample (allowed: method, points, seed)"
            ));
        }
    }
    let method = match t.get("method").and_then(Item::as_str) {
        Some("latin-hypercube") => SampleMethod::LatinHypercube,
        Some("sobol") => SampleMethod::Sobol,
        Some(other) => {
            return Err(format!(
                "sample.method = \"{other}\" is not a sampling method (\"latin-hypercube\" or \"sobol\")"
            ));
        }
        None => {
            return Err(
                "sample.method is missing: method = \"latin-hypercube\" or \"sobol\"".into(),
            );
        }
    };
    let points = match t.get("points").and_then(Item::as_integer) {
        Some(n) if n >= 2 => n as usize,
        _ => return Err("sample.points must be a whole number of points, 2 or more".into()),
    };
    let seed = match t.get("seed") {
        None => 1,
        Some(s) => match s.as_integer() {
            Some(n) if n >= 0 => n as u64,
            _ => return Err("sample.seed must be a whole number, 0 or more".into()),
        },
    };
    if method == SampleMethod::Sobol && points > 1 << 16 {
        return Err("sample.points: a Sobol sample has at most 65536 points".into());
    }
    Ok(Sample {
        method,
        points,
        seed,
    })
}

/// `range = { from = a, to = b, count = n }`: n evenly spaced numbers from a to b.
fn read_range(item: &Item, i: usize) -> Result<Vec<Value>, String> {
    let t = item.as_table_like().ok_or_else(|| {
        format!("axis[{i}].range must be a table: {{ from = 0.1, to = 0.5, count = 5 }}")
    })?;
    let number = |k: &str| -> Result<f64, String> {
        t.get(k)
            .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|n| n as f64)))
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("axis[{i}].range.{k} must be a number"))
    };
    let (from, to) = (number("from")?, number("to")?);
    let count = match t.get("count").and_then(Item::as_integer) {
        Some(n) if n >= 2 => n as usize,
        _ => {
            return Err(format!(
                "axis[{i}].range.count must be a whole number, 2 or more"
            ));
        }
    };
    Ok((0..count)
        .map(|k| {
            let x = from + (to - from) * k as f64 / (count - 1) as f64;
            // Twelve significant digits: 0.1 + 3 x 0.05 shows as 0.25.
            let x: f64 = format!("{x:.11e}").parse().unwrap_or(x);
            Value::from(x)
        })
        .collect())
}

/// The points of `sample` over `intervals`: `points` rows of one value per interval, each
/// rounded to six significant digits (what the scenario files hold).
pub fn sample_points(intervals: &[(f64, f64)], sample: Sample) -> Vec<Vec<f64>> {
    match sample.method {
        SampleMethod::LatinHypercube => latin_hypercube(intervals, sample),
        SampleMethod::Sobol => sobol(intervals, sample),
    }
}

/// The first `points` points of the Owen-scrambled Sobol sequence of seed `seed` (the
/// sobol_burley crate; at most 256 intervals).
fn sobol(intervals: &[(f64, f64)], sample: Sample) -> Vec<Vec<f64>> {
    (0..sample.points as u32)
        .map(|i| {
            intervals
                .iter()
                .enumerate()
                .map(|(d, &(lo, hi))| {
                    let u = sobol_burley::sample(i, d as u32, sample.seed as u32) as f64;
                    let x = lo + (hi - lo) * u;
                    format!("{x:.5e}").parse().unwrap_or(x)
                })
                .collect()
        })
        .collect()
}

/// A Latin hypercube sample: `points` rows of one value per interval.
fn latin_hypercube(intervals: &[(f64, f64)], sample: Sample) -> Vec<Vec<f64>> {
    let n = sample.points;
    let mut rng = dustsim_core::random::SplitMix64::new(sample.seed);
    let columns: Vec<Vec<f64>> = intervals
        .iter()
        .map(|&(lo, hi)| {
            // A random permutation of the strata (Fisher-Yates), a random place in each.
            let mut strata: Vec<usize> = (0..n).collect();
            for k in (1..n).rev() {
                let j = (rng.next_u64() % (k as u64 + 1)) as usize;
                strata.swap(k, j);
            }
            strata
                .iter()
                .map(|&s| {
                    let x = lo + (hi - lo) * (s as f64 + rng.uniform()) / n as f64;
                    format!("{x:.5e}").parse().unwrap_or(x)
                })
                .collect()
        })
        .collect();
    (0..n)
        .map(|row| columns.iter().map(|c| c[row]).collect())
        .collect()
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
        if let Some(sample) = self.sample {
            let intervals: Vec<(f64, f64)> = self
                .axes
                .iter()
                .map(|a| a.interval.unwrap_or((0.0, 1.0)))
                .collect();
            return sample_points(&intervals, sample)
                .into_iter()
                .enumerate()
                .map(|(k, row)| {
                    let mut scenario = text.clone();
                    for (axis, x) in self.axes.iter().zip(&row) {
                        scenario = set_key(&scenario, &axis.key, Value::from(*x))
                            .map_err(|e| format!("axis {}: {e}", axis.name))?;
                    }
                    Ok(StudyPoint {
                        name: format!("sample-{:03}", k + 1),
                        values: row.iter().map(|x| x.to_string()).collect(),
                        scenario,
                    })
                })
                .collect();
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
    fn a_range_axis_and_a_latin_hypercube() {
        let study = read_study(
            "base = \"t.toml\"\n[[axis]]\nname = \"friction\"\nkey = \"interactions[0].friction\"\nrange = { from = 0.1, to = 0.3, count = 5 }\n",
            Path::new("."),
        )
        .unwrap();
        let points = study.points(BASE).unwrap();
        let shown: Vec<&str> = points.iter().map(|p| p.values[0].as_str()).collect();
        assert_eq!(shown, ["0.1", "0.15", "0.2", "0.25", "0.3"]);
        let text = "base = \"t.toml\"\nsample = { method = \"latin-hypercube\", points = 8, seed = 3 }\n[[axis]]\nname = \"friction\"\nkey = \"interactions[0].friction\"\nmin = 0.1\nmax = 0.9\n[[axis]]\nname = \"duration\"\nkey = \"simulation.duration\"\nmin = 1\nmax = 2\n";
        let study = read_study(text, Path::new(".")).unwrap();
        let points = study.points(BASE).unwrap();
        assert_eq!(points.len(), 8);
        assert_eq!(points[0].name, "sample-001");
        // Every axis: one value in each of the 8 equal strata.
        for (axis, (lo, hi)) in [(0, (0.1, 0.9)), (1, (1.0, 2.0))] {
            let mut strata: Vec<usize> = points
                .iter()
                .map(|p| {
                    let x: f64 = p.values[axis].parse().unwrap();
                    assert!(x >= lo && x <= hi);
                    ((x - lo) / (hi - lo) * 8.0) as usize
                })
                .collect();
            strata.sort();
            assert_eq!(strata, (0..8).collect::<Vec<_>>());
        }
        assert!(
            points[3]
                .scenario
                .contains(&format!("friction = {}", points[3].values[0]))
        );
        // The same seed, the same sample; another seed, another.
        assert_eq!(study.points(BASE).unwrap(), points);
        let other = read_study(&text.replace("seed = 3", "seed = 4"), Path::new(".")).unwrap();
        assert_ne!(other.points(BASE).unwrap()[0].values, points[0].values);
        let e = read_study(&text.replace("min = 0.1", "values = [1]"), Path::new(".")).unwrap_err();
        assert!(
            e.contains("axis[0].values is not a key of a sampled axis"),
            "{e}"
        );
    }

    #[test]
    fn a_sobol_sample_of_a_power_of_two_fills_every_half_and_quarter_equally() {
        let text = "base = \"t.toml\"\nsample = { method = \"sobol\", points = 16, seed = 2 }\n[[axis]]\nname = \"mu\"\nkey = \"interactions[0].friction\"\nmin = 0.0\nmax = 1.0\n[[axis]]\nname = \"mu_r\"\nkey = \"interactions[0].rolling_friction\"\nmin = 0.0\nmax = 0.2\n";
        let study = read_study(text, Path::new(".")).unwrap();
        let points = study.points(BASE).unwrap();
        assert_eq!(points.len(), 16);
        let xy: Vec<(f64, f64)> = points
            .iter()
            .map(|p| {
                (
                    p.values[0].parse().unwrap(),
                    p.values[1].parse::<f64>().unwrap() / 0.2,
                )
            })
            .collect();
        // A (0, 4, 2)-net in base 2: every box of area 1/16 of the forms 1/16 x 1, 1/4 x 1/4,
        // 1 x 1/16 holds one point; checked here for the 4 x 4 boxes and each axis's sixteenths.
        let mut boxes = [0; 16];
        for (x, y) in &xy {
            assert!((0.0..1.0).contains(x) && (0.0..1.0).contains(y));
            boxes[(x * 4.0) as usize * 4 + (y * 4.0) as usize] += 1;
        }
        assert_eq!(boxes, [1; 16], "{xy:?}");
        for axis in 0..2 {
            let mut cells: Vec<usize> = xy
                .iter()
                .map(|p| ((if axis == 0 { p.0 } else { p.1 }) * 16.0) as usize)
                .collect();
            cells.sort();
            assert_eq!(cells, (0..16).collect::<Vec<_>>());
        }
        let other = read_study(&text.replace("seed = 2", "seed = 3"), Path::new(".")).unwrap();
        assert_ne!(other.points(BASE).unwrap()[0].values, points[0].values);
        let e = read_study(&text.replace("\"sobol\"", "\"halton\""), Path::new(".")).unwrap_err();
        assert!(e.contains("(\"latin-hypercube\" or \"sobol\")"), "{e}");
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
