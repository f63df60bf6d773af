//! `dustsim study`: a grid of runs (any scenario keys as axes) as independent single-threaded
//! processes, as many at once as there are cores, each in its own folder with its own scenario
//! file and command line; finished runs are skipped and stopped ones resumed, so a study that
//! was stopped goes on where it was. It ends with one comparison table (CSV and Markdown) and
//! contact sheets of the drum pictures.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Args;
use dustsim_analysis::analyse::{FRAMES_FILE, SummaryFile};
use dustsim_analysis::figures::DEFAULT_PICTURE_TIMES;
use dustsim_analysis::frames::{Frame, FramesHeader, FramesReader};
use dustsim_analysis::render::{Colouring, RenderOptions, Scene, SheetRow, View, contact_sheet};
use dustsim_io::study::{Study, StudyPoint, absolute_inputs, read_study};

use crate::run::{Failure, read_input};
use crate::runner::{Job, State, run_jobs};

/// Options of `dustsim study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// The study file (TOML: base scenario, axes, keys set in every run; docs/drum-study.md).
    file: PathBuf,
    /// Folder of the study's runs and tables (default: `runs/<study file name>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Runs at once (default: the study's `jobs`, else the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Only list the points and their state; run nothing.
    #[arg(long)]
    list: bool,
    /// Also write a Markdown document of the study's results beside the source paper's
    /// figures (its contact sheets copied into a folder named after it).
    #[arg(long)]
    write_doc: Option<PathBuf>,
    /// Write a cluster scheduler's job-array script for the points (each task runs one point,
    /// single-threaded, resuming it when it was stopped) instead of running them here.
    #[arg(long, value_enum)]
    emit: Option<Emit>,
    /// Run nothing: gather the points' results into the tables (after the job array ran).
    #[arg(long)]
    collect: bool,
}

/// A cluster scheduler to write a job-array script for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Emit {
    /// Slurm (`sbatch`): `slurm.sh`, one array task per point, listed in `points.txt`.
    Slurm,
}

/// Runs the study.
pub fn run(args: &StudyArgs) -> Result<ExitCode, Failure> {
    let (text, dir) = read_input(&args.file)?;
    let study = read_study(&text, &dir)
        .map_err(|e| Failure::input(format!("{}: {e}", args.file.display())))?;
    let base = std::fs::read_to_string(&study.base).map_err(|e| {
        Failure::input(format!(
            "{}: base = {}: {e}",
            args.file.display(),
            study.base.display()
        ))
    })?;
    let base_dir = study
        .base
        .parent()
        .map_or(PathBuf::from("."), Path::to_path_buf);
    let base = absolute_inputs(&base, &base_dir.canonicalize().unwrap_or(base_dir.clone()))
        .map_err(|e| Failure::input(format!("{}: {e}", study.base.display())))?;
    let points = study
        .points(&base)
        .map_err(|e| Failure::input(format!("{}: {e}", args.file.display())))?;
    let stem = args
        .file
        .file_stem()
        .map_or("study".into(), |s| s.to_string_lossy().to_string());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(stem));
    let scenarios = out.join("points");
    std::fs::create_dir_all(&scenarios)
        .map_err(|e| Failure::run(format!("{}: {e}", scenarios.display())))?;

    // Each point's scenario file; a point whose file changed since its run is refused (its
    // results would not be those of the study as it now reads).
    let mut states = Vec::new();
    for p in &points {
        let file = scenarios.join(format!("{}.toml", p.name));
        let run_dir = out.join(&p.name);
        let state = State::of(&run_dir);
        if state != State::New {
            let used = std::fs::read_to_string(run_dir.join("scenario.toml")).unwrap_or_default();
            if used != p.scenario {
                return Err(Failure::input(format!(
                    "point {}: its scenario differs from the one its run in {} used; remove that folder to run it again, or give the study another --out",
                    p.name,
                    run_dir.display()
                )));
            }
        }
        std::fs::write(&file, &p.scenario)
            .map_err(|e| Failure::run(format!("{}: {e}", file.display())))?;
        states.push(state);
    }
    let axes: Vec<String> = study.axes.iter().map(|a| a.name.clone()).collect();
    say!(
        "study of {} points ({}) in {}",
        points.len(),
        match study.sample {
            Some(s) => format!(
                "a {} sample of {} over {}",
                s.method.name(),
                s.points,
                study
                    .axes
                    .iter()
                    .map(|a| a.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            None => study
                .axes
                .iter()
                .map(|a| format!("{} x {}", a.values.len(), a.name))
                .collect::<Vec<_>>()
                .join(", "),
        },
        out.display()
    );
    if args.list {
        for (p, s) in points.iter().zip(&states) {
            say!("  {:<40} {}", p.name, s.name());
        }
        return Ok(ExitCode::SUCCESS);
    }
    if args.emit == Some(Emit::Slurm) {
        let script = write_slurm(&out, &args.file, &points)?;
        say!(
            "wrote {} ({} array tasks, one per point; points.txt lists them); submit with: sbatch {}\nthen gather the results with: dustsim study {} --out {} --collect",
            script.display(),
            points.len(),
            script.display(),
            args.file.display(),
            out.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    if args.collect {
        let table = write_tables(&out, &axes, &points)?;
        say!("{table}");
        for plot in write_test_plot(&out, &study, &points) {
            say!("plot: {}", plot.display());
        }
        if let Ok(sheets) = write_sheets(&out, &points, study.axes.len())
            && !sheets.is_empty()
        {
            say!("contact sheets: {}", sheets.len());
        }
        let done = states.iter().filter(|s| **s == State::Finished).count();
        say!(
            "{done} of {} points finished; wrote {}",
            points.len(),
            out.join("study.csv").display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let jobs = args
        .jobs
        .or(study.jobs)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);

    let interrupted = Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));

    let batch: Vec<Job> = points
        .iter()
        .map(|p| Job {
            name: p.name.clone(),
            scenario: scenarios.join(format!("{}.toml", p.name)),
            dir: out.join(&p.name),
            log: out.join(format!("{}.log", p.name)),
            start_from: None,
        })
        .collect();
    let skipped = states.iter().filter(|s| **s == State::Finished).count();
    if skipped > 0 {
        say!("{skipped} points already finished: skipped");
    }
    let outcome = run_jobs(&batch, jobs, &interrupted, &|job: &Job| one_line(&job.dir))?;
    let table = write_tables(&out, &axes, &points)?;
    say!("{table}");
    for plot in write_test_plot(&out, &study, &points) {
        say!("plot: {}", plot.display());
    }
    match write_sheets(&out, &points, study.axes.len()) {
        Ok(sheets) if !sheets.is_empty() => say!(
            "contact sheets: {}",
            sheets
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Ok(_) => {}
        Err(e) => say!("warning: no contact sheets: {}", e.message),
    }
    if let Some(doc) = &args.write_doc {
        let command = format!(
            "dustsim study {}{} --write-doc {}",
            args.file.display(),
            args.out
                .as_ref()
                .map_or(String::new(), |o| format!(" --out {}", o.display())),
            doc.display()
        );
        write_doc(doc, &command, &text, &out, &axes, &points, &table)?;
        say!("wrote {}", doc.display());
    }
    if outcome.stopped {
        say!(
            "study stopped; continue with: dustsim study {}{}",
            args.file.display(),
            args.out
                .as_ref()
                .map_or(String::new(), |o| format!(" --out {}", o.display()))
        );
        return Ok(ExitCode::from(130));
    }
    if !outcome.failed.is_empty() {
        return Err(Failure::run(format!(
            "{} of {} runs failed: {}",
            outcome.failed.len(),
            points.len(),
            outcome.failed.join(", ")
        )));
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes `points.txt` (one point name per line) and `slurm.sh`, a Slurm job array whose task
/// k runs point k single-threaded in its folder under `out` (resuming it when it was started
/// before); returns the script's path. `DUSTSIM` in the environment names the program (default:
/// this one's path).
fn write_slurm(out: &Path, file: &Path, points: &[StudyPoint]) -> Result<PathBuf, Failure> {
    let io = |p: &Path, e: std::io::Error| Failure::run(format!("{}: {e}", p.display()));
    let out_abs = out.canonicalize().map_err(|e| io(out, e))?;
    let list = out.join("points.txt");
    let names: String = points.iter().map(|p| format!("{}\n", p.name)).collect();
    std::fs::write(&list, names).map_err(|e| io(&list, e))?;
    let exe = std::env::current_exe().map_err(|e| Failure::run(e.to_string()))?;
    let stem = file
        .file_stem()
        .map_or("study".into(), |s| s.to_string_lossy().to_string());
    let script = format!(
        "#!/bin/bash\n\
         # The study {file} as a Slurm job array: task k runs the k-th point of points.txt,\n\
         # single-threaded, in its own folder. Written by: dustsim study {file} --emit slurm\n\
         # Submit: sbatch slurm.sh   Gather the results: dustsim study {file} --out {out} --collect\n\
         #SBATCH --job-name=dustsim-{stem}\n\
         #SBATCH --array=1-{n}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={dir}/%x-%a.out\n\
         set -euo pipefail\n\
         cd {dir:?}\n\
         dustsim=\"${{DUSTSIM:-{exe:?}}}\"\n\
         name=$(sed -n \"${{SLURM_ARRAY_TASK_ID}}p\" points.txt)\n\
         if [ -f \"$name/checkpoint.dsc\" ]; then\n\
         \x20   exec \"$dustsim\" resume \"$name\" --threads 1\n\
         else\n\
         \x20   exec \"$dustsim\" run \"points/$name.toml\" --out \"$name\" --force --threads 1\n\
         fi\n",
        file = file.display(),
        out = out.display(),
        n = points.len(),
        dir = out_abs.display().to_string(),
        exe = exe.display().to_string(),
    );
    let path = out.join("slurm.sh");
    std::fs::write(&path, script).map_err(|e| io(&path, e))?;
    Ok(path)
}

fn summary_of(dir: &Path) -> Option<SummaryFile> {
    let text = std::fs::read_to_string(dir.join("analysis/summary.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// A laboratory test's result (`analysis/result.json`): the test's name and its values.
fn test_result_of(dir: &Path) -> Option<(String, serde_json::Map<String, serde_json::Value>)> {
    let text = std::fs::read_to_string(dir.join("analysis/result.json")).ok()?;
    let json: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some((
        json["test"].as_str()?.to_string(),
        json["values"].as_object()?.clone(),
    ))
}

fn one_line(dir: &Path) -> String {
    if let Some((test, values)) = test_result_of(dir) {
        let (key, _, _) = headline(&test);
        return match values.get(key).and_then(|v| v.as_f64()) {
            Some(x) => format!("{test}: {key} {x:.4}"),
            None => format!("{test}: no {key}"),
        };
    }
    match summary_of(dir) {
        Some(s) => {
            let s = s.summary;
            let discharge = if s.discharge_start_angle.n == 0 {
                "no complete discharge".to_string()
            } else {
                format!(
                    "discharge {:.0}-{:.0} deg",
                    s.discharge_start_angle.mean, s.discharge_empty_angle.mean
                )
            };
            format!(
                "{discharge}, coverage 90 % after {}",
                s.coverage_90
                    .map_or("(not reached)".into(), |t| format!("{t:.1} s"))
            )
        }
        None => "no drum metrics".into(),
    }
}

/// The comparison table's columns after the axes.
const COLUMNS: [&str; 13] = [
    "state",
    "particles",
    "discharge_start_deg",
    "discharge_start_sd_deg",
    "discharge_empty_deg",
    "discharge_empty_sd_deg",
    "passages",
    "discharge_interval_s",
    "coverage_50_s",
    "coverage_90_s",
    "bed_centre_angle_deg",
    "bed_surface_angle_deg",
    "in_flight_percent",
];

/// Writes `study.csv` and `study.md`; returns the Markdown table. A study of a laboratory test
/// (its points write `analysis/result.json`) has the test's values as columns, sorted by
/// name; a drum study the drum metrics ([`COLUMNS`]).
fn write_tables(out: &Path, axes: &[String], points: &[StudyPoint]) -> Result<String, Failure> {
    let lab: Option<Vec<String>> = points
        .iter()
        .find_map(|p| test_result_of(&out.join(&p.name)))
        .map(|(_, values)| values.keys().cloned().collect());
    if let Some(columns) = lab {
        return write_test_tables(out, axes, points, &columns);
    }
    let mut csv = String::new();
    let header: Vec<String> = std::iter::once("point".to_string())
        .chain(axes.iter().cloned())
        .chain(COLUMNS.iter().map(|c| c.to_string()))
        .collect();
    let _ = writeln!(csv, "{}", header.join(","));
    let mut md = format!(
        "| {} |\n|{}\n",
        header[1..].join(" | "),
        "---|".repeat(header.len() - 1)
    );
    for p in points {
        let dir = out.join(&p.name);
        let state = State::of(&dir).name();
        let cells: Vec<String> = match summary_of(&dir) {
            Some(f) => {
                let s = &f.summary;
                let num = |x: f64, d: usize| {
                    if x.is_finite() {
                        format!("{x:.d$}")
                    } else {
                        String::new()
                    }
                };
                let opt = |x: Option<f64>| x.map_or(String::new(), |t| format!("{t:.2}"));
                vec![
                    state.to_string(),
                    f.particles.to_string(),
                    num(s.discharge_start_angle.mean, 1),
                    num(s.discharge_start_angle.std_dev, 1),
                    num(s.discharge_empty_angle.mean, 1),
                    num(s.discharge_empty_angle.std_dev, 1),
                    s.discharge_start_angle.n.to_string(),
                    num(s.discharge_interval.mean, 3),
                    opt(s.coverage_50),
                    opt(s.coverage_90),
                    num(s.bed_centre_angle.mean, 1),
                    num(s.bed_surface_angle.mean, 1),
                    num(100.0 * s.in_flight.mean, 2),
                ]
            }
            None => std::iter::once(state.to_string())
                .chain(std::iter::repeat_n(String::new(), COLUMNS.len() - 1))
                .collect(),
        };
        let row: Vec<String> = std::iter::once(p.name.clone())
            .chain(p.values.iter().cloned())
            .chain(cells)
            .collect();
        let _ = writeln!(csv, "{}", row.join(","));
        let _ = writeln!(md, "| {} |", row[1..].join(" | "));
    }
    save_tables(out, &csv, md)
}

/// Writes `study.csv` and `study.md` into `out`; returns the Markdown.
fn save_tables(out: &Path, csv: &str, md: String) -> Result<String, Failure> {
    for (name, text) in [("study.csv", csv), ("study.md", md.as_str())] {
        let path = out.join(name);
        std::fs::write(&path, text)
            .map_err(|e| Failure::run(format!("{}: {e}", path.display())))?;
    }
    Ok(md)
}

/// The value a laboratory test's study plots, with its label.
fn headline(test: &str) -> (&'static str, &'static str, &'static str) {
    match test {
        "slump" => ("angle_of_repose", "angle of repose", "deg"),
        "drop" => ("restitution_mean", "restitution", ""),
        "tilting-plate" => ("onset_angle_mean", "onset angle", "deg"),
        _ => ("bulk_density", "bulk density", "kg/m^3"),
    }
}

/// The plots of a laboratory test's study, as `plot` chooses them: `study.png`, the value
/// (default: the test's headline, the angle of repose, bulk density...) against the x axis
/// (default: the first axis whose values are all numbers), one line per combination of the
/// other axes' values (the source paper's Figure 2: bulk density against rolling friction, a
/// line per shape model); and for a grid with a second axis of numbers (`plot.y`, default the
/// next one), `study-map.png`, a heat map of the value over the two with contours (Figure 4:
/// the angle of repose over static and rolling friction), one per combination of any further
/// axes. Empty when no axis is numeric.
fn write_test_plot(out: &Path, study: &Study, points: &[StudyPoint]) -> Vec<PathBuf> {
    let axes: Vec<String> = study.axes.iter().map(|a| a.name.clone()).collect();
    let Some((test, _)) = points
        .iter()
        .find_map(|p| test_result_of(&out.join(&p.name)))
    else {
        return Vec::new();
    };
    let (key, label, unit) = match &study.plot.value {
        Some(v) => (v.as_str(), v.replace('_', " "), unit_of(out, points, v)),
        None => {
            let (k, l, u) = headline(&test);
            (k, l.to_string(), u.to_string())
        }
    };
    let numeric = |a: usize| points.iter().all(|p| p.values[a].parse::<f64>().is_ok());
    let by_name =
        |name: &Option<String>| name.as_ref().and_then(|n| axes.iter().position(|a| a == n));
    let Some(x_axis) = by_name(&study.plot.x).or_else(|| (0..axes.len()).find(|&a| numeric(a)))
    else {
        return Vec::new();
    };
    let value_of = |p: &StudyPoint| {
        test_result_of(&out.join(&p.name)).and_then(|(_, v)| v.get(key).and_then(|y| y.as_f64()))
    };
    let number = |p: &StudyPoint, a: usize| p.values[a].parse::<f64>().unwrap_or(f64::NAN);
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for p in points {
        let Some(y) = value_of(p) else { continue };
        let name: Vec<String> = (0..axes.len())
            .filter(|&a| a != x_axis)
            .map(|a| format!("{} {}", axes[a], p.values[a]))
            .collect();
        let name = if name.is_empty() {
            test.clone()
        } else {
            name.join(", ")
        };
        match lines.iter_mut().find(|(n, _)| *n == name) {
            Some((_, line)) => line.push((number(p, x_axis), y)),
            None => lines.push((name, vec![(number(p, x_axis), y)])),
        }
    }
    let mut plot = dustsim_analysis::plot::LinePlot::new(
        format!("{label} against {}", axes[x_axis]),
        dustsim_analysis::plot::Axis::new(axes[x_axis].clone(), ""),
        dustsim_analysis::plot::Axis::new(label.clone(), unit.clone()),
    );
    for (name, mut line) in lines {
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        plot = plot.series(name, line);
    }
    let mut written = Vec::new();
    let path = out.join("study.png");
    if plot.save(&path).is_ok() {
        written.push(path);
    }
    // The heat map: a grid (not a sample) with a second numeric axis.
    if study.sample.is_some() {
        return written;
    }
    let Some(y_axis) =
        by_name(&study.plot.y).or_else(|| (0..axes.len()).find(|&a| a != x_axis && numeric(a)))
    else {
        return written;
    };
    let sorted = |a: usize| {
        let mut v: Vec<f64> = points.iter().map(|p| number(p, a)).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (xs, ys) = (sorted(x_axis), sorted(y_axis));
    let rest: Vec<usize> = (0..axes.len())
        .filter(|&a| a != x_axis && a != y_axis)
        .collect();
    let mut combos: Vec<Vec<String>> = Vec::new();
    for p in points {
        let c: Vec<String> = rest.iter().map(|&a| p.values[a].clone()).collect();
        if !combos.contains(&c) {
            combos.push(c);
        }
    }
    for combo in combos {
        let mut values = vec![vec![f64::NAN; xs.len()]; ys.len()];
        for p in points {
            if rest.iter().zip(&combo).any(|(&a, v)| p.values[a] != *v) {
                continue;
            }
            let (Some(i), Some(j)) = (
                xs.iter().position(|x| *x == number(p, x_axis)),
                ys.iter().position(|y| *y == number(p, y_axis)),
            ) else {
                continue;
            };
            values[j][i] = value_of(p).unwrap_or(f64::NAN);
        }
        let named: Vec<String> = rest
            .iter()
            .zip(&combo)
            .map(|(&a, v)| format!("{} {v}", axes[a]))
            .collect();
        let title = if named.is_empty() {
            format!("{label} over {} and {}", axes[x_axis], axes[y_axis])
        } else {
            format!(
                "{label} over {} and {} ({})",
                axes[x_axis],
                axes[y_axis],
                named.join(", ")
            )
        };
        let file = if named.is_empty() {
            "study-map.png".to_string()
        } else {
            let safe: String = named
                .join("_")
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                        c
                    } else {
                        '-'
                    }
                })
                .collect();
            format!("study-map-{safe}.png")
        };
        let map = dustsim_analysis::heat_map::HeatMap::new(
            title,
            (
                dustsim_analysis::plot::Axis::new(axes[x_axis].clone(), ""),
                dustsim_analysis::plot::Axis::new(axes[y_axis].clone(), ""),
                dustsim_analysis::plot::Axis::new(label.clone(), unit.clone()),
            ),
            xs.clone(),
            ys.clone(),
            values,
        );
        let path = out.join(file);
        if map.save(&path).is_ok() {
            written.push(path);
        }
    }
    written
}

/// The unit `result.json` gives the value `key` in, from the first point that has it.
fn unit_of(out: &Path, points: &[StudyPoint], key: &str) -> String {
    points
        .iter()
        .find_map(|p| {
            let text =
                std::fs::read_to_string(out.join(&p.name).join("analysis/result.json")).ok()?;
            let json: serde_json::Value = serde_json::from_str(&text).ok()?;
            json["units"][key].as_str().map(String::from)
        })
        .filter(|u| u != "1")
        .unwrap_or_default()
}

/// [`write_tables`] for a laboratory test: the state and the result file's `columns`.
fn write_test_tables(
    out: &Path,
    axes: &[String],
    points: &[StudyPoint],
    columns: &[String],
) -> Result<String, Failure> {
    let header: Vec<String> = std::iter::once("point".to_string())
        .chain(axes.iter().cloned())
        .chain(std::iter::once("state".to_string()))
        .chain(columns.iter().cloned())
        .collect();
    let mut csv = format!("{}\n", header.join(","));
    let mut md = format!(
        "| {} |\n|{}\n",
        header[1..].join(" | "),
        "---|".repeat(header.len() - 1)
    );
    for p in points {
        let dir = out.join(&p.name);
        let values = test_result_of(&dir).map(|(_, v)| v).unwrap_or_default();
        // The CSV keeps every digit; the Markdown table five significant ones.
        let cell = |c: &String, short: bool| match values.get(c) {
            Some(serde_json::Value::Number(x)) => match (x.as_f64(), x.is_f64() && short) {
                (Some(v), true) if v != 0.0 => format!("{v:.4e}")
                    .parse::<f64>()
                    .map_or_else(|_| x.to_string(), |r| r.to_string()),
                _ => x.to_string(),
            },
            Some(serde_json::Value::Null) | None => String::new(),
            Some(other) => other.to_string(),
        };
        let lead = || {
            std::iter::once(p.name.clone())
                .chain(p.values.iter().cloned())
                .chain(std::iter::once(State::of(&dir).name().to_string()))
        };
        let row: Vec<String> = lead()
            .chain(columns.iter().map(|c| cell(c, false)))
            .collect();
        let short: Vec<String> = lead()
            .chain(columns.iter().map(|c| cell(c, true)))
            .collect();
        let _ = writeln!(csv, "{}", row.join(","));
        let _ = writeln!(md, "| {} |", short[1..].join(" | "));
    }
    save_tables(out, &csv, md)
}

/// The frame of `dir` nearest `time` s after its drum's start.
fn frame_at(dir: &Path, time: f64) -> Option<(FramesHeader, Frame)> {
    let mut reader = FramesReader::open(&dir.join(FRAMES_FILE)).ok()?;
    let start = reader.header.drum.as_ref()?.start;
    let n = reader.len();
    if n == 0 {
        return None;
    }
    let mut f = Frame::default();
    reader.read_into(n - 1, &mut f).ok()?;
    if f.time + 1e-9 < start + time {
        return None;
    }
    // Frames are evenly spaced: find the nearest by the first two.
    let mut first = Frame::default();
    reader.read_into(0, &mut first).ok()?;
    let every = if n > 1 {
        (f.time - first.time) / (n - 1) as f64
    } else {
        1.0
    };
    let k = (((start + time - first.time) / every).round().max(0.0) as u64).min(n - 1);
    reader.read_into(k, &mut f).ok()?;
    Some((reader.header.clone(), f))
}

/// One contact sheet per value of every axis but the last, rows of the last axis's values,
/// columns of the default picture times that every run of the sheet reached.
fn write_sheets(out: &Path, points: &[StudyPoint], axes: usize) -> Result<Vec<PathBuf>, Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::run(e.to_string());
    let mut groups: Vec<(String, Vec<&StudyPoint>)> = Vec::new();
    for p in points {
        let key = p.values[..axes - 1].join(", ");
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, list)) => list.push(p),
            None => groups.push((key, vec![p])),
        }
    }
    let sheets = out.join("sheets");
    let mut written = Vec::new();
    for (key, list) in groups {
        let times: Vec<f64> = DEFAULT_PICTURE_TIMES
            .iter()
            .copied()
            .filter(|&t| {
                list.iter()
                    .all(|p| frame_at(&out.join(&p.name), t).is_some())
            })
            .collect();
        if times.is_empty() {
            continue;
        }
        let loaded: Vec<Vec<(FramesHeader, Frame)>> = list
            .iter()
            .map(|p| {
                times
                    .iter()
                    .filter_map(|&t| frame_at(&out.join(&p.name), t))
                    .collect()
            })
            .collect();
        let rows: Vec<SheetRow> = list
            .iter()
            .zip(&loaded)
            .filter_map(|(p, frames)| {
                let scenes = frames
                    .iter()
                    .map(|(h, f)| h.drum.as_ref().map(|d| Scene::new(h, d, f)))
                    .collect::<Option<Vec<_>>>()?;
                Some(SheetRow {
                    label: p.values.last().cloned().unwrap_or_default(),
                    scenes,
                })
            })
            .collect();
        if rows.is_empty() {
            continue;
        }
        let labels: Vec<String> = times.iter().map(|t| format!("{t} s")).collect();
        std::fs::create_dir_all(&sheets).map_err(|e| fail(&e))?;
        let name = if key.is_empty() {
            "sheet".to_string()
        } else {
            key.replace(", ", "_")
        };
        // Along the axis (the paper's pictures) and from above (the spreading along the drum).
        for (view, suffix) in [(View::Axial, ""), (View::Top, "-top")] {
            let options = RenderOptions {
                view,
                colouring: Colouring::Speed,
                diameter_px: 260,
                annotations: false,
                ..RenderOptions::default()
            };
            let path = sheets.join(format!("{}{suffix}.png", name.replace(['/', ' '], "-")));
            contact_sheet(&rows, &labels, &options)
                .and_then(|image| image.save_png(&path))
                .map_err(|e| fail(&e))?;
            written.push(path);
        }
    }
    Ok(written)
}

/// The study as a Markdown document: how it was made, its results, the paper's figures, the
/// contact sheets, and how to read the comparison.
fn write_doc(
    path: &Path,
    command: &str,
    study_text: &str,
    out: &Path,
    axes: &[String],
    points: &[StudyPoint],
    table: &str,
) -> Result<(), Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::run(format!("{}: {e}", path.display()));
    let mut d = String::new();
    let _ = writeln!(
        d,
        "# The drum study\n\nGenerated by `{command}` (dustsim {}); run the command again to \
         regenerate it. Every run is a scenario file in `{}/points/` and its run folder holds its\n\
         frames, tables, plots, pictures and `report.html`.\n",
        env!("CARGO_PKG_VERSION"),
        out.display()
    );
    let _ = writeln!(d, "## The study\n\n```toml\n{}\n```\n", study_text.trim());
    let _ = writeln!(
        d,
        "## Results\n\nAngles in degrees from the bottom in the direction of rotation, times in \
         seconds after the drum started; definitions in docs/drum-test.md. Passages: complete vane \
         passages found.\n\n{table}"
    );
    let _ = writeln!(
        d,
        "## The source paper's figures\n\n\
         | starting location | what the paper reports |\n|---|---|\n\
         | along the length | pellets start to leave a vane at about 96 deg and are all gone by about 132 deg; a vane discharges about every 2 s (the vane period is 1.875 s) |\n\
         | front or end heap | material starts to spread along the vanes at 13.5-15.5 s and covers their full length at 31.5-35.5 s (its 3-sphere model: 23 s and 54-56 s) |\n\
         | middle heap or along the length | the full vanes are covered by about 5 s |\n"
    );
    // The contact sheets beside the document.
    let sheets_dir = out.join("sheets");
    let stem = path
        .file_stem()
        .map_or("drum-study".into(), |s| s.to_string_lossy().to_string());
    let images = path.with_file_name(&stem);
    let mut sheets: Vec<PathBuf> = std::fs::read_dir(&sheets_dir)
        .map(|r| r.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    sheets.sort();
    if !sheets.is_empty() {
        std::fs::create_dir_all(&images).map_err(|e| fail(&e))?;
        let _ = writeln!(
            d,
            "## Contact sheets\n\nThe drum along its axis (from the front end) and from above (the front end at the left), particles coloured by speed; columns are seconds after the drum started.\n"
        );
        for sheet in &sheets {
            let name = sheet.file_name().unwrap().to_string_lossy().to_string();
            std::fs::copy(sheet, images.join(&name)).map_err(|e| fail(&e))?;
            let _ = writeln!(d, "![{name}]({stem}/{name})\n");
        }
    }
    let unfinished = points
        .iter()
        .filter(|p| State::of(&out.join(&p.name)) != State::Finished)
        .count();
    if unfinished > 0 {
        let _ = writeln!(
            d,
            "**{unfinished} of {} points are not finished**: their rows hold what their runs reached.\n",
            points.len()
        );
    }
    let _ = writeln!(
        d,
        "## Reading the comparison\n\n\
         - The paper's spreading times are read from its pictures (when material is first seen to \
         spread, when the vanes look covered); dustsim's are coverage shares of 10 mm bins \
         (50 % and 90 %), so only their order and size compare, not their exact values.\n\
         - The paper's discharge angles are where the first and the last pellets leave a vane; \
         dustsim's are where the holdup falls below 90 % and 5 % of the passage's peak, so the \
         first and last few particles do not move them.\n\
         - The material parameters are the seed's (a shear modulus of 1e7 Pa, reduced for speed \
         as in the paper; restitution and friction as in docs/models.md); nothing is tuned \
         towards the paper's figures. The rolling resistance is the paper's form (own spin, own \
         lever arm); the axes here ({}) are the only differences between the runs.\n\
         - One seed per point: the spread between passages is in the table; differences between \
         points smaller than it are not resolved.",
        axes.join(", ")
    );
    std::fs::write(path, d).map_err(|e| fail(&e))
}
