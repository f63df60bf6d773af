//! `dustsim calibrate`: fits scenario parameters to measured bench-test results. Runs the
//! calibration file's initial design and refinement rounds as independent single-threaded
//! runs (each point runs every test, each in its own folder), fits response surfaces to the
//! targets, and writes the fitted values, residuals, sensitivity and identifiability
//! (`calibration.md`, `.json`, `.csv`, `.png`). A point's folder is named by its parameter
//! values, so a stopped calibration, or one run again with other targets, reuses every point
//! already run.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Args;
use dustsim_calibrate::evaluation::{ComponentSpec, Evaluation, read_point};
use dustsim_calibrate::plan::{Plan, read_plan};
use dustsim_calibrate::report::{misfit_plot, points_csv, report};
use dustsim_calibrate::search::{fit_surfaces, measured_chi2, propose};

use crate::run::{Failure, read_input};
use crate::runner::{Job, State, run_jobs};

/// Options of `dustsim calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// The calibration file (TOML: tests, parameters with bounds, measured targets;
    /// docs/calibration.md).
    file: PathBuf,
    /// Folder of the calibration's runs and report (default: `runs/<file name>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Runs at once (default: the file's `jobs`, else the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
}

/// The folder name of the point with parameter `values`: each parameter's name and value.
fn point_name(plan: &Plan, values: &[f64]) -> String {
    plan.parameters
        .iter()
        .zip(values)
        .map(|(p, v)| {
            let name: String = p
                .name
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' {
                        c
                    } else {
                        '-'
                    }
                })
                .collect();
            format!("{name}-{v}")
        })
        .collect::<Vec<_>>()
        .join("_")
}

/// What stopped a batch short of its results.
enum Halt {
    Stopped,
    Failed(Failure),
}

impl From<Failure> for Halt {
    fn from(f: Failure) -> Self {
        Halt::Failed(f)
    }
}

struct Calibration<'a> {
    plan: &'a Plan,
    specs: Vec<ComponentSpec>,
    out: PathBuf,
    jobs: usize,
    interrupted: Arc<AtomicBool>,
    evals: Vec<Evaluation>,
}

/// The folder of test `test`'s settled state.
fn settled_dir(out: &Path, test: &str) -> PathBuf {
    out.join("settled").join(test)
}

impl Calibration<'_> {
    /// Runs each test that has a `settle` time once to it, with the base's parameters: the
    /// state its points start from.
    fn settle(&self) -> Result<(), Halt> {
        let plan = self.plan;
        let mut jobs = Vec::new();
        for test in &plan.tests {
            let Some(settle) = test.settle else { continue };
            let scenario = test
                .settling_scenario(settle)
                .map_err(|e| Failure::input(format!("test {}: settle: {e}", test.name)))?;
            let dir = settled_dir(&self.out, &test.name);
            std::fs::create_dir_all(self.out.join("settled"))
                .map_err(|e| Failure::run(format!("{}: {e}", self.out.display())))?;
            let file = self.out.join("settled").join(format!("{}.toml", test.name));
            if State::of(&dir) != State::New {
                let used = std::fs::read_to_string(dir.join("scenario.toml")).unwrap_or_default();
                if used != scenario {
                    return Err(Failure::input(format!(
                        "test {}: its settled state in {} was made from another scenario; give the calibration another --out, or remove that folder",
                        test.name,
                        dir.display()
                    ))
                    .into());
                }
            }
            std::fs::write(&file, &scenario)
                .map_err(|e| Failure::run(format!("{}: {e}", file.display())))?;
            jobs.push(Job {
                name: format!("settled/{}", test.name),
                scenario: file,
                log: self.out.join("settled").join(format!("{}.log", test.name)),
                dir,
                start_from: None,
            });
        }
        if jobs.is_empty() {
            return Ok(());
        }
        say!(
            "settling {} once: every point starts from that state",
            jobs.iter()
                .map(|j| j.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
        let outcome = run_jobs(&jobs, self.jobs, &self.interrupted, &|_| "settled".into())?;
        if !outcome.failed.is_empty() {
            return Err(Failure::run(format!(
                "the settling runs failed: {}; their logs say why",
                outcome.failed.join(", ")
            ))
            .into());
        }
        if outcome.stopped {
            return Err(Halt::Stopped);
        }
        Ok(())
    }

    /// Runs the points `us` (scaled) of `round`, every test of each, and reads their results.
    fn batch(&mut self, us: &[Vec<f64>], round: usize) -> Result<(), Halt> {
        let plan = self.plan;
        let scenarios = self.out.join("points");
        let mut jobs = Vec::new();
        let mut points = Vec::new();
        for u in us {
            let values = plan.values(u);
            let name = point_name(plan, &values);
            for (k, test) in plan.tests.iter().enumerate() {
                let scenario = plan.scenario(k, &values).map_err(|e| {
                    Failure::input(format!("point {name}, test {}: {e}", test.name))
                })?;
                let dir = self.out.join(&name).join(&test.name);
                if State::of(&dir) != State::New {
                    let used =
                        std::fs::read_to_string(dir.join("scenario.toml")).unwrap_or_default();
                    if used != scenario {
                        return Err(Failure::input(format!(
                            "point {name}, test {}: its scenario differs from the one its run in {} used (the test's base or set changed); give the calibration another --out, or remove that folder",
                            test.name,
                            dir.display()
                        ))
                        .into());
                    }
                }
                let file = scenarios.join(format!("{name}-{}.toml", test.name));
                std::fs::write(&file, &scenario)
                    .map_err(|e| Failure::run(format!("{}: {e}", file.display())))?;
                jobs.push(Job {
                    name: format!("{name}/{}", test.name),
                    scenario: file,
                    log: self.out.join(&name).join(format!("{}.log", test.name)),
                    dir,
                    start_from: test.settle.map(|_| settled_dir(&self.out, &test.name)),
                });
            }
            std::fs::create_dir_all(self.out.join(&name))
                .map_err(|e| Failure::run(format!("{}: {e}", self.out.display())))?;
            points.push((name, u.clone(), values));
        }
        let outcome = run_jobs(&jobs, self.jobs, &self.interrupted, &|_| "done".into())?;
        if !outcome.failed.is_empty() {
            return Err(Failure::run(format!(
                "{} runs failed: {}; their logs say why (a bound that makes a scenario invalid can be narrowed)",
                outcome.failed.len(),
                outcome.failed.join(", ")
            ))
            .into());
        }
        if outcome.stopped {
            return Err(Halt::Stopped);
        }
        for (name, _, values) in points {
            let result = read_point(plan, &self.out.join(&name))
                .map_err(|e| Failure::run(format!("point {name}: {e}")))?;
            let u = plan
                .parameters
                .iter()
                .zip(&values)
                .map(|(p, v)| p.scaled(*v))
                .collect();
            let chi2 = measured_chi2(&self.specs, &result);
            let shown: Vec<String> = self
                .specs
                .iter()
                .zip(&result.components)
                .filter(|(s, _)| !s.label.contains('@'))
                .map(|(s, y)| {
                    format!(
                        "{} {}",
                        s.label,
                        y.map_or("-".into(), |y| format!("{y:.5}"))
                    )
                })
                .collect();
            say!(
                "  {name}: {}; chi^2 {}",
                shown.join(", "),
                chi2.map_or("-".into(), |c| format!("{c:.3}"))
            );
            self.evals.push(Evaluation {
                name,
                round,
                u,
                values,
                result,
            });
        }
        Ok(())
    }
}

/// Runs the calibration.
pub fn run(args: &CalibrateArgs) -> Result<ExitCode, Failure> {
    let (text, dir) = read_input(&args.file)?;
    let plan = read_plan(&text, &dir)
        .map_err(|e| Failure::input(format!("{}: {e}", args.file.display())))?;
    let stem = args
        .file
        .file_stem()
        .map_or("calibration".into(), |s| s.to_string_lossy().to_string());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(stem));
    std::fs::create_dir_all(out.join("points"))
        .map_err(|e| Failure::run(format!("{}: {e}", out.display())))?;
    let jobs = args
        .jobs
        .or(plan.jobs)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let interrupted = Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    say!(
        "calibration of {} ({}) against {} targets ({}) from {} tests, in {}",
        plan.parameters
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        plan.parameters
            .iter()
            .map(|p| format!("{} to {}", p.min, p.max))
            .collect::<Vec<_>>()
            .join("; "),
        plan.targets.len(),
        plan.targets
            .iter()
            .map(|t| t.name(&plan))
            .collect::<Vec<_>>()
            .join(", "),
        plan.tests.len(),
        out.display()
    );
    let mut cal = Calibration {
        plan: &plan,
        specs: plan.components(),
        out: out.clone(),
        jobs,
        interrupted,
        evals: Vec::new(),
    };
    let again = format!(
        "dustsim calibrate {}{}",
        args.file.display(),
        args.out
            .as_ref()
            .map_or(String::new(), |o| format!(" --out {}", o.display()))
    );
    let halted = |h: Halt| -> Result<ExitCode, Failure> {
        match h {
            Halt::Stopped => {
                say!("calibration stopped; continue with: {again}");
                Ok(ExitCode::from(130))
            }
            Halt::Failed(f) => Err(f),
        }
    };
    say!(
        "initial design: a {} sample of {} points (seed {}), {} runs",
        plan.design.name(),
        plan.initial,
        plan.seed,
        plan.initial * plan.tests.len()
    );
    if let Err(h) = cal.settle() {
        return halted(h);
    }
    if let Err(h) = cal.batch(&plan.initial_design(), 0) {
        return halted(h);
    }
    let mut previous: Option<Vec<f64>> = None;
    for round in 1..=plan.rounds {
        let fit = fit_surfaces(&plan, &cal.specs, &cal.evals).map_err(Failure::run)?;
        let chi2 = dustsim_calibrate::fit::chi2(&fit.components(&cal.specs), &fit.u);
        say!(
            "round {round}: surfaces fitted to {} points; their minimum at {} (chi^2 {chi2:.3})",
            fit.local.len(),
            shown_values(&plan, &fit.u)
        );
        if let Some(prev) = &previous
            && prev.iter().zip(&fit.u).all(|(a, b)| (a - b).abs() < 2e-3)
        {
            say!("the minimum moved less than 0.2 % of the bounds: converged");
            break;
        }
        let best = measured_chi2(&cal.specs, &cal.evals[fit.best].result).unwrap_or(f64::INFINITY);
        if best - chi2 < 0.1 {
            say!(
                "the best run ({}, chi^2 {best:.3}) is within 0.1 of the surfaces' minimum: converged",
                cal.evals[fit.best].name
            );
            break;
        }
        previous = Some(fit.u.clone());
        let points = propose(&plan, &fit, &cal.evals, round);
        if points.is_empty() {
            say!("every proposed point was run already: converged");
            break;
        }
        if let Err(h) = cal.batch(&points, round) {
            return halted(h);
        }
    }
    let fit = fit_surfaces(&plan, &cal.specs, &cal.evals).map_err(Failure::run)?;
    let result = report(&plan, &cal.specs, &cal.evals, &fit);
    let write = |name: &str, text: String| -> Result<(), Failure> {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| Failure::run(format!("{}: {e}", path.display())))
    };
    write(
        "calibration.json",
        serde_json::to_string_pretty(&result.json(&plan)).unwrap_or_default() + "\n",
    )?;
    write("calibration.md", result.markdown(&plan, &again))?;
    write("calibration.csv", points_csv(&plan, &cal.specs, &cal.evals))?;
    if let Err(e) = misfit_plot(&cal.specs, &cal.evals, &out.join("calibration.png")) {
        say!("warning: no calibration.png: {e}");
    }
    for p in &result.parameters {
        say!(
            "{} = {} +- {}{}",
            p.name,
            p.value,
            if p.standard_error.is_finite() {
                format!("{:.3e}", p.standard_error)
            } else {
                "(not determined)".into()
            },
            if p.at_bound { " (at a bound)" } else { "" }
        );
    }
    for d in result.directions.iter().filter(|d| d.loose) {
        say!("loose: {}", d.description);
    }
    say!(
        "wrote {} (and calibration.json, calibration.csv, calibration.png)",
        out.join("calibration.md").display()
    );
    Ok(ExitCode::SUCCESS)
}

fn shown_values(plan: &Plan, u: &[f64]) -> String {
    plan.parameters
        .iter()
        .zip(plan.values(u))
        .map(|(p, v)| format!("{} {v}", p.name))
        .collect::<Vec<_>>()
        .join(", ")
}
