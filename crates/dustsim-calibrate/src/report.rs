//! The calibration's report: the fitted values with their standard errors, each target's
//! residual, the sensitivity table, the directions the targets leave loose and which other
//! quantity of the tests would pin them; written as `calibration.json`, `calibration.md`,
//! `calibration.csv` (every point run) and `calibration.png` (the misfit of the runs).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::json;

use crate::evaluation::{ComponentSpec, Evaluation};
use crate::fit::{LOOSE_EXTENT, chi2, linearise};
use crate::plan::{Measured, Plan};
use crate::search::{SurfaceFit, measured_chi2, surface_of};

/// A fitted parameter.
#[derive(Debug, Clone)]
pub struct FittedParameter {
    /// Its name.
    pub name: String,
    /// The fitted value (SI).
    pub value: f64,
    /// Its standard error from the linearised fit (infinite where the targets do not
    /// determine it).
    pub standard_error: f64,
    /// Its bounds.
    pub min: f64,
    /// Its bounds.
    pub max: f64,
    /// Whether the fit stopped at a bound (the match may lie beyond it).
    pub at_bound: bool,
}

/// A target component at the fit.
#[derive(Debug, Clone)]
pub struct FittedTarget {
    /// The component.
    pub spec: ComponentSpec,
    /// The surface's value at the fitted parameters.
    pub fitted: f64,
    /// The scatter of the runs about the surface (the surface's residual sd).
    pub scatter: f64,
    /// The value the best run gave.
    pub best_run: Option<f64>,
}

impl FittedTarget {
    /// The residual measured - fitted, in units of the uncertainty the fit weighed.
    pub fn normalised_residual(&self) -> f64 {
        (self.spec.measured - self.fitted) / self.spec.uncertainty.hypot(self.scatter)
    }
}

/// A direction of the information matrix.
#[derive(Debug, Clone)]
pub struct FittedDirection {
    /// Each parameter's share (scaled parameters, unit vector).
    pub vector: Vec<f64>,
    /// One standard deviation along it, fraction of the bounds.
    pub extent: f64,
    /// Whether the targets leave it loose (extent above [`LOOSE_EXTENT`]).
    pub loose: bool,
    /// What it means, in words.
    pub description: String,
    /// Other quantities of the tests that change most along it: (name, unit, change over
    /// a quarter of the bounds along it, that change over the quantity's scatter).
    pub would_pin: Vec<(String, String, f64, f64)>,
}

/// The calibration's result.
#[derive(Debug, Clone)]
pub struct Report {
    /// The fitted parameters.
    pub parameters: Vec<FittedParameter>,
    /// The target components.
    pub targets: Vec<FittedTarget>,
    /// d(component) / d(parameter) at the fit, physical units.
    pub sensitivity: Vec<Vec<f64>>,
    /// Correlations of the parameters' errors.
    pub correlation: Vec<Vec<f64>>,
    /// The eigen-directions, loosest first.
    pub directions: Vec<FittedDirection>,
    /// chi^2 on the surfaces at the fit.
    pub chi2: f64,
    /// The best run: its name and actual chi^2 (measurement uncertainty only).
    pub best_run: (String, f64),
    /// The number of points run and of those the final surfaces were fitted to.
    pub points: (usize, usize),
    /// The runs that match the targets: actual chi^2 at most [`MATCH_CHI2`] per component,
    /// best first (name, parameter values, chi^2).
    pub matching: Vec<(String, Vec<f64>, f64)>,
}

/// A run matches the targets when its chi^2 is at most this per target component (two
/// standard uncertainties each, on average).
pub const MATCH_CHI2: f64 = 4.0;

fn words(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    format!("{x:.digits$}")
}

/// Builds the report from the final surface fit.
pub fn report(
    plan: &Plan,
    specs: &[ComponentSpec],
    evals: &[Evaluation],
    fit: &SurfaceFit,
) -> Report {
    let ranges: Vec<f64> = plan.parameters.iter().map(|p| p.range()).collect();
    let comps = fit.components(specs);
    let lin = linearise(&comps, &fit.u, &ranges);
    let values = plan.values(&fit.u);
    let parameters = plan
        .parameters
        .iter()
        .enumerate()
        .map(|(k, p)| FittedParameter {
            name: p.name.clone(),
            value: values[k],
            standard_error: lin.standard_error[k],
            min: p.min,
            max: p.max,
            at_bound: fit.u[k] < 1e-6 || fit.u[k] > 1.0 - 1e-6,
        })
        .collect();
    let best = &evals[fit.best];
    let mut units = std::collections::BTreeMap::new();
    for e in evals {
        units.extend(e.result.units.clone());
    }
    let targets = specs
        .iter()
        .enumerate()
        .map(|(c, s)| {
            let mut spec = s.clone();
            if let Measured::Value { quantity, .. } = &plan.targets[s.target].measured {
                let key = format!(
                    "{}.{quantity}",
                    plan.tests[plan.targets[s.target].test].name
                );
                spec.unit = units.get(&key).cloned().unwrap_or_default();
            }
            FittedTarget {
                spec,
                fitted: fit.surfaces[c].value(&fit.u),
                scatter: fit.surfaces[c].residual_sd,
                best_run: best.result.components[c],
            }
        })
        .collect();

    // Quantities that are no target, for what would pin a loose direction.
    let target_keys: Vec<String> = plan
        .targets
        .iter()
        .filter_map(|t| match &t.measured {
            Measured::Value { quantity, .. } => {
                Some(format!("{}.{quantity}", plan.tests[t.test].name))
            }
            Measured::Profile { .. } => None,
        })
        .collect();
    let others: Vec<(String, String, crate::surface::Surface)> = units
        .iter()
        .filter(|(k, u)| !target_keys.contains(k) && u.as_str() != "count")
        .filter_map(|(k, u)| {
            surface_of(plan, evals, &fit.local, |e| {
                e.result.quantities.get(k).copied()
            })
            .ok()
            .filter(|s| s.points == fit.local.len())
            .map(|s| (k.clone(), u.clone(), s))
        })
        .collect();

    let directions = lin
        .directions
        .iter()
        .map(|d| {
            let loose = d.extent > LOOSE_EXTENT;
            let named: Vec<usize> = (0..d.vector.len())
                .filter(|&k| d.vector[k].abs() >= 0.3)
                .collect();
            let description = if !loose {
                format!(
                    "determined: one standard deviation is {:.1} % of the bounds",
                    100.0 * d.extent
                )
            } else if named.len() == 1 {
                let p = &plan.parameters[named[0]];
                if d.extent.is_infinite() {
                    format!(
                        "{} is not pinned down: the targets do not depend on it",
                        p.name
                    )
                } else {
                    format!(
                        "{} is not pinned down: one standard deviation spans {:.0} % of its bounds",
                        p.name,
                        100.0 * d.extent * d.vector[named[0]].abs()
                    )
                }
            } else {
                let scale = if d.extent.is_finite() {
                    d.extent
                } else {
                    LOOSE_EXTENT
                };
                let moves: Vec<String> = named
                    .iter()
                    .map(|&k| {
                        let p = &plan.parameters[k];
                        format!("{} by {:+}", p.name, words(d.vector[k] * scale * p.range()))
                    })
                    .collect();
                format!(
                    "{} trade off along a valley: changing {} together changes the targets by {}",
                    named
                        .iter()
                        .map(|&k| plan.parameters[k].name.as_str())
                        .collect::<Vec<_>>()
                        .join(" and "),
                    moves.join(" and "),
                    if d.extent.is_finite() {
                        "one standard uncertainty"
                    } else {
                        "nothing, to first order"
                    }
                )
            };
            let mut would_pin: Vec<(String, String, f64, f64)> = if loose {
                others
                    .iter()
                    .filter_map(|(k, unit, s)| {
                        let g = s.gradient(&fit.u);
                        let change =
                            LOOSE_EXTENT * g.iter().zip(&d.vector).map(|(a, b)| a * b).sum::<f64>();
                        let over = if s.residual_sd > 0.0 {
                            change.abs() / s.residual_sd
                        } else {
                            f64::INFINITY
                        };
                        (change.abs() > 1e-12 && over > 2.0)
                            .then(|| (k.clone(), unit.clone(), change, over))
                    })
                    .collect()
            } else {
                Vec::new()
            };
            would_pin.sort_by(|a, b| b.3.total_cmp(&a.3).then(a.0.cmp(&b.0)));
            would_pin.truncate(3);
            FittedDirection {
                vector: d.vector.clone(),
                extent: d.extent,
                loose,
                description,
                would_pin,
            }
        })
        .collect();
    Report {
        parameters,
        targets,
        sensitivity: lin.sensitivity,
        correlation: lin.correlation,
        directions,
        chi2: chi2(&comps, &fit.u),
        best_run: (
            best.name.clone(),
            measured_chi2(specs, &best.result).unwrap_or(f64::NAN),
        ),
        points: (evals.len(), fit.local.len()),
        matching: {
            let mut m: Vec<(String, Vec<f64>, f64)> = evals
                .iter()
                .filter_map(|e| {
                    measured_chi2(specs, &e.result)
                        .filter(|c| *c <= MATCH_CHI2 * specs.len() as f64)
                        .map(|c| (e.name.clone(), e.values.clone(), c))
                })
                .collect();
            m.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(&b.0)));
            m
        },
    }
}

fn finite(x: f64) -> serde_json::Value {
    if x.is_finite() {
        json!(x)
    } else {
        serde_json::Value::Null
    }
}

impl Report {
    /// `calibration.json`.
    pub fn json(&self, plan: &Plan) -> serde_json::Value {
        json!({
            "parameters": self.parameters.iter().map(|p| json!({
                "name": p.name,
                "value": p.value,
                "standard_error": finite(p.standard_error),
                "min": p.min,
                "max": p.max,
                "at_bound": p.at_bound,
            })).collect::<Vec<_>>(),
            "targets": self.targets.iter().map(|t| json!({
                "name": t.spec.label,
                "unit": t.spec.unit,
                "measured": t.spec.measured,
                "uncertainty": t.spec.uncertainty,
                "fitted": t.fitted,
                "scatter": t.scatter,
                "best_run": t.best_run,
                "normalised_residual": t.normalised_residual(),
            })).collect::<Vec<_>>(),
            "sensitivity": {
                "rows": self.targets.iter().map(|t| t.spec.label.clone()).collect::<Vec<_>>(),
                "columns": self.parameters.iter().map(|p| p.name.clone()).collect::<Vec<_>>(),
                "values": self.sensitivity.iter().map(|r| r.iter().map(|x| finite(*x)).collect::<Vec<_>>()).collect::<Vec<_>>(),
            },
            "correlation": self.correlation.iter().map(|r| r.iter().map(|x| finite(*x)).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "directions": self.directions.iter().map(|d| json!({
                "vector": d.vector,
                "extent": finite(d.extent),
                "loose": d.loose,
                "description": d.description,
                "would_pin": d.would_pin.iter().map(|(k, u, c, o)| json!({"quantity": k, "unit": u, "change": c, "change_over_scatter": finite(*o)})).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "chi2": self.chi2,
            "components": self.targets.len(),
            "best_run": { "point": self.best_run.0, "chi2": finite(self.best_run.1) },
            "matching_runs": self.matching.iter().map(|(n, v, c)| json!({"point": n, "values": v, "chi2": c})).collect::<Vec<_>>(),
            "points_run": self.points.0,
            "points_fitted": self.points.1,
            "surface": plan.degree.name(),
            "definitions": {
                "chi2": "sum over the target components of ((surface - measured) / sqrt(uncertainty^2 + scatter^2))^2 at the fitted parameters",
                "scatter": "standard deviation of the runs about the component's response surface (simulation noise and what the polynomial cannot follow)",
                "standard_error": "sqrt of the diagonal of the inverse of J^T W J (J: the surfaces' slopes at the fit, W: 1 / (uncertainty^2 + scatter^2)); null where the targets do not determine the parameter",
                "sensitivity": "d(target) / d(parameter) at the fit, from the response surfaces, in the target's unit per the parameter's SI unit",
                "extent": "one standard deviation along the direction, as a fraction of the bounds (scaled parameters); a direction is loose above 0.25",
                "would_pin": "quantities of the tests' results, not targets, ranked by how far they change over a quarter of the bounds along a loose direction against their scatter",
                "best_run": "the point run whose actual results have the least chi2 (measurement uncertainty only)",
                "matching_runs": "the runs whose actual chi2 is at most 4 per target component (within two uncertainties on average), best first",
            },
        })
    }

    /// `calibration.md`: the tables a user reads.
    pub fn markdown(&self, plan: &Plan, command: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Calibration\n\n`{command}`\n");
        let _ = writeln!(
            s,
            "{} points run ({} surface, fitted to the {} nearest the best run, {}); chi^2 at the fit {:.3} over {} target components.\n",
            self.points.0,
            plan.degree.name(),
            self.points.1,
            self.best_run.0,
            self.chi2,
            self.targets.len()
        );
        if self.targets.len() < self.parameters.len() {
            let _ = writeln!(
                s,
                "{} target components for {} parameters: at least {} direction(s) of the parameters cannot be pinned down by these targets whatever their values.\n",
                self.targets.len(),
                self.parameters.len(),
                self.parameters.len() - self.targets.len()
            );
        }
        let _ = writeln!(
            s,
            "## Fitted parameters\n\n| parameter | value | standard error | bounds | |\n|---|---|---|---|---|"
        );
        for p in &self.parameters {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} to {} | {} |",
                p.name,
                words(p.value),
                if p.standard_error.is_finite() {
                    words(p.standard_error)
                } else {
                    "not determined".into()
                },
                p.min,
                p.max,
                if p.at_bound {
                    "at a bound: the match may lie beyond it"
                } else {
                    ""
                }
            );
        }
        let _ = writeln!(
            s,
            "\n## Targets\n\n| target | unit | measured | uncertainty | fitted | residual / sd | run scatter | best run |\n|---|---|---|---|---|---|---|---|"
        );
        for t in &self.targets {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {:+.2} | {} | {} |",
                t.spec.label,
                t.spec.unit,
                words(t.spec.measured),
                words(t.spec.uncertainty),
                words(t.fitted),
                t.normalised_residual(),
                words(t.scatter),
                t.best_run.map_or("-".into(), words)
            );
        }
        let _ = writeln!(
            s,
            "\n## Sensitivity\n\nd(target) / d(parameter) at the fit (target unit per parameter unit); in brackets, the change over the parameter's whole bounds in target uncertainties.\n"
        );
        let _ = write!(s, "| target |");
        for p in &self.parameters {
            let _ = write!(s, " {} |", p.name);
        }
        let _ = write!(s, "\n|---|");
        for _ in &self.parameters {
            let _ = write!(s, "---|");
        }
        let _ = writeln!(s);
        for (t, row) in self.targets.iter().zip(&self.sensitivity) {
            let _ = write!(s, "| {} |", t.spec.label);
            for (x, p) in row.iter().zip(&plan.parameters) {
                let _ = write!(
                    s,
                    " {} ({:.1}) |",
                    words(*x),
                    x * p.range() / t.spec.uncertainty
                );
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(s, "\n## What the targets pin down\n");
        for d in &self.directions {
            let shares: Vec<String> = plan
                .parameters
                .iter()
                .zip(&d.vector)
                .map(|(p, v)| format!("{} {:+.2}", p.name, v))
                .collect();
            let _ = writeln!(s, "- ({}): {}", shares.join(", "), d.description);
            for (k, u, c, o) in &d.would_pin {
                let _ = writeln!(
                    s,
                    "  - {k} would pin it: it changes by {} {u} over a quarter of the bounds along it ({} times its scatter)",
                    words(*c),
                    if o.is_finite() {
                        format!("{o:.0}")
                    } else {
                        "many".into()
                    }
                );
            }
        }
        let _ = writeln!(
            s,
            "\n## Runs that match the targets\n\nActual chi^2 at most {MATCH_CHI2} per target component; runs far apart here show what the targets leave open.\n"
        );
        if self.matching.is_empty() {
            let _ = writeln!(s, "None yet.");
        } else {
            let _ = write!(s, "| point |");
            for p in &self.parameters {
                let _ = write!(s, " {} |", p.name);
            }
            let _ = writeln!(
                s,
                " chi^2 |\n|---|{}---|",
                "---|".repeat(self.parameters.len())
            );
            for (name, values, c) in &self.matching {
                let _ = write!(s, "| {name} |");
                for v in values {
                    let _ = write!(s, " {v} |");
                }
                let _ = writeln!(s, " {c:.3} |");
            }
        }
        s
    }
}

/// `calibration.csv`: every point run, its parameters, its components and chi^2.
pub fn points_csv(plan: &Plan, specs: &[ComponentSpec], evals: &[Evaluation]) -> String {
    let mut s = String::from("point,round");
    for p in &plan.parameters {
        let _ = write!(s, ",{}", p.name);
    }
    for c in specs {
        let _ = write!(s, ",{}", c.label);
    }
    s.push_str(",chi2\n");
    for e in evals {
        let _ = write!(s, "{},{}", e.name, e.round);
        for v in &e.values {
            let _ = write!(s, ",{v}");
        }
        for c in &e.result.components {
            let _ = write!(s, ",{}", c.map_or(String::new(), |x| x.to_string()));
        }
        let _ = writeln!(
            s,
            ",{}",
            measured_chi2(specs, &e.result).map_or(String::new(), |x| x.to_string())
        );
    }
    s
}

/// `calibration.png`: log10 chi^2 of each run in order, and the best so far.
pub fn misfit_plot(
    specs: &[ComponentSpec],
    evals: &[Evaluation],
    path: &Path,
) -> Result<PathBuf, String> {
    use dustsim_analysis::plot::{Axis, LinePlot};
    let chi: Vec<(f64, f64)> = evals
        .iter()
        .enumerate()
        .filter_map(|(k, e)| {
            measured_chi2(specs, &e.result).map(|c| ((k + 1) as f64, c.max(1e-12).log10()))
        })
        .collect();
    let mut best = f64::INFINITY;
    let running: Vec<(f64, f64)> = chi
        .iter()
        .map(|&(k, c)| {
            best = best.min(c);
            (k, best)
        })
        .collect();
    LinePlot::new(
        "Misfit of the runs",
        Axis::new("point run", ""),
        Axis::new("log10 chi^2", ""),
    )
    .series("each run", chi)
    .series("best so far", running)
    .save(path)
    .map_err(|e| e.to_string())?;
    Ok(path.to_path_buf())
}
