//! `dustsim run`, `dustsim resume` and `dustsim check`: a scenario file turned into a world,
//! stepped to its duration with progress, ParaView files, a CSV time series and checkpoints.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use clap::Args;
use dustsim_core::model::law::ForceLaw;
use dustsim_core::model::select::LawVisitor;
use dustsim_core::pipeline::{World, WorldState};
use dustsim_io::build::{build_world, empty_world};
use dustsim_io::checkpoint::{read_checkpoint, write_checkpoint};
use dustsim_io::csv::TimeSeries;
use dustsim_io::scenario::{Scenario, parse_in};
use dustsim_io::vtk::{PvdIndex, write_mesh, write_particles, write_wall};
use indicatif::{ProgressBar, ProgressStyle};

/// The scenario run when `dustsim run` is given no file.
pub const DEFAULT_SCENARIO: &str = include_str!("../../../examples/drop-test/scenario.toml");

/// Exit status of a run stopped by Ctrl-C or SIGTERM (its checkpoint written).
const EXIT_INTERRUPTED: u8 = 130;
/// Exit status of bad input.
pub const EXIT_BAD_INPUT: u8 = 2;

/// Options of `dustsim run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (TOML). Without one, the built-in drop test runs.
    file: Option<PathBuf>,
    /// Output folder (default: `runs/<scenario file name>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the output folder's contents if it is not empty.
    #[arg(long)]
    force: bool,
    /// Stop as if interrupted after this many steps (writes the checkpoint; for testing resume).
    #[arg(long, hide = true)]
    stop_after_steps: Option<u64>,
}

/// Options of `dustsim resume`.
#[derive(Debug, Args)]
pub struct ResumeArgs {
    /// Output folder of a stopped run.
    dir: PathBuf,
}

/// Options of `dustsim check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Scenario file (TOML).
    file: PathBuf,
}

/// A failure of a command, with its exit status.
pub struct Failure {
    /// Exit status.
    pub code: u8,
    /// What to tell the user.
    pub message: String,
}

impl Failure {
    fn input(message: impl Into<String>) -> Self {
        Self {
            code: EXIT_BAD_INPUT,
            message: message.into(),
        }
    }

    fn run(message: impl Into<String>) -> Self {
        Self {
            code: 1,
            message: message.into(),
        }
    }
}

/// Reads and validates a scenario, printing its warnings; the errors become the failure.
pub fn load(name: &str, source: &str, base_dir: &Path) -> Result<Scenario, Failure> {
    match parse_in(source, base_dir) {
        Ok((scenario, warnings)) => {
            eprint!("{}", warnings.render(name, source));
            Ok(scenario)
        }
        Err(problems) => {
            let n = problems
                .problems
                .iter()
                .filter(|p| p.severity == dustsim_io::scenario::Severity::Error)
                .count();
            Err(Failure::input(format!(
                "{}{name}: {n} problem(s); nothing was run",
                problems.render(name, source)
            )))
        }
    }
}

fn read_file(path: &Path) -> Result<String, Failure> {
    std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("cannot read {}: {e}", path.display())))
}

/// `dustsim run`.
pub fn run(args: &RunArgs) -> Result<ExitCode, Failure> {
    let (name, source) = match &args.file {
        Some(path) => (path.display().to_string(), read_file(path)?),
        None => {
            eprintln!(
                "no scenario given: running the built-in drop test (dustsim new drop-test writes it out)"
            );
            (
                "drop-test (built in)".to_string(),
                DEFAULT_SCENARIO.to_string(),
            )
        }
    };
    let base_dir = args
        .file
        .as_ref()
        .and_then(|p| p.parent())
        .map_or(PathBuf::from("."), Path::to_path_buf);
    let scenario = load(&name, &source, &base_dir)?;
    let stem = args
        .file
        .as_ref()
        .and_then(|p| p.file_stem())
        .map_or("drop-test".into(), |s| s.to_string_lossy().to_string());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(stem));
    prepare_output_dir(&out, args.force)?;
    std::fs::write(out.join("scenario.toml"), &source).map_err(|e| io_failure(&out, e))?;
    // NOTE: checkpoints store the resolved scenario (absolute file names, every default), so
    // that a resume rebuilds the same world wherever it is started from.
    let resolved = scenario.to_toml();
    std::fs::write(out.join("scenario.resolved.toml"), &resolved)
        .map_err(|e| io_failure(&out, e))?;
    let contact = scenario.simulation.contact;
    contact.visit(Runner {
        scenario,
        source: resolved,
        out,
        resume: None,
        stop_after: args.stop_after_steps,
    })
}

/// `dustsim resume`.
pub fn resume(args: &ResumeArgs) -> Result<ExitCode, Failure> {
    let path = args.dir.join(CHECKPOINT);
    let (state, source) = read_checkpoint(&path).map_err(|e| Failure::input(format!("{e}")))?;
    let scenario = load(
        &format!("{} (scenario stored in the checkpoint)", path.display()),
        &source,
        Path::new("."),
    )?;
    eprintln!(
        "resuming {} at t = {:.6} s (step {})",
        args.dir.display(),
        state.time,
        state.step_count
    );
    let contact = scenario.simulation.contact;
    contact.visit(Runner {
        scenario,
        source,
        out: args.dir.clone(),
        resume: Some(state),
        stop_after: None,
    })
}

/// `dustsim check`.
pub fn check(args: &CheckArgs) -> Result<ExitCode, Failure> {
    let source = read_file(&args.file)?;
    let base_dir = args
        .file
        .parent()
        .map_or(PathBuf::from("."), Path::to_path_buf);
    let scenario = load(&args.file.display().to_string(), &source, &base_dir)?;
    let contact = scenario.simulation.contact;
    contact.visit(Checker { scenario })
}

fn io_failure(path: &Path, e: std::io::Error) -> Failure {
    Failure::run(format!("cannot write in {}: {e}", path.display()))
}

fn prepare_output_dir(out: &Path, force: bool) -> Result<(), Failure> {
    if out.exists() {
        let non_empty = std::fs::read_dir(out)
            .map_err(|e| io_failure(out, e))?
            .next()
            .is_some();
        if non_empty && !force {
            return Err(Failure::input(format!(
                "{} already holds output; choose another --out, resume it with `dustsim resume {}`, or pass --force to replace it",
                out.display(),
                out.display()
            )));
        }
        if non_empty {
            std::fs::remove_dir_all(out).map_err(|e| io_failure(out, e))?;
        }
    }
    std::fs::create_dir_all(out.join("vtk")).map_err(|e| io_failure(out, e))
}

/// The checkpoint file of an output folder.
const CHECKPOINT: &str = "checkpoint.dsc";

struct Checker {
    scenario: Scenario,
}

impl LawVisitor for Checker {
    type Output = Result<ExitCode, Failure>;

    fn visit<L: ForceLaw>(self, law: L) -> Self::Output {
        let mut world =
            build_world(&self.scenario, law).map_err(|e| Failure::input(e.to_string()))?;
        world.prepare().map_err(|e| Failure::input(e.to_string()))?;
        let report = world
            .time_step_report()
            .map_err(|e| Failure::input(e.to_string()))?;
        let duration = self.scenario.simulation.duration;
        let steps = (duration / report.time_step).ceil() as u64;
        let trial = 20.min(steps);
        let start = Instant::now();
        world
            .run_steps(trial)
            .map_err(|e| Failure::run(e.to_string()))?;
        let per_step = start.elapsed().as_secs_f64() / trial.max(1) as f64;
        println!("particles:        {}", particle_summary(&world));
        let triangles: usize = world.meshes().iter().map(|m| m.mesh.triangles.len()).sum();
        println!(
            "walls:            {} analytic, {} meshes ({triangles} triangles)",
            world.walls().len(),
            world.meshes().len()
        );
        println!(
            "time step:        {:.4e} s ({:.1} % of the Rayleigh time)",
            report.time_step,
            100.0 * report.time_step / report.rayleigh_time
        );
        println!("Rayleigh time:    {:.4e} s", report.rayleigh_time);
        println!(
            "contact time:     {:.4e} s at {} m/s ({:.0} steps)",
            report.contact_time,
            report.impact_speed,
            report.contact_time / report.time_step
        );
        println!("duration:         {duration} s, {steps} steps");
        println!(
            "estimated run:    {} (from {trial} trial steps on {} threads)",
            human_time(per_step * steps as f64),
            rayon::current_num_threads()
        );
        for w in &report.warnings {
            println!("warning: {w}");
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// Seconds as `1 h 02 min`, `3 min 20 s` or `12.3 s`.
pub fn human_time(seconds: f64) -> String {
    if seconds >= 3600.0 {
        format!(
            "{} h {:02} min",
            (seconds / 3600.0) as u64,
            ((seconds % 3600.0) / 60.0) as u64
        )
    } else if seconds >= 60.0 {
        format!(
            "{} min {:02} s",
            (seconds / 60.0) as u64,
            (seconds % 60.0) as u64
        )
    } else {
        format!("{seconds:.1} s")
    }
}

struct Runner {
    scenario: Scenario,
    source: String,
    out: PathBuf,
    resume: Option<WorldState>,
    stop_after: Option<u64>,
}

/// When the next output of a kind is due.
struct Schedule {
    every: Option<f64>,
    next: f64,
}

impl Schedule {
    fn new(every: Option<f64>, now: f64, include_now: bool) -> Self {
        let next = match every {
            Some(_) if include_now => now,
            Some(e) => ((now / e + 1e-9).floor() + 1.0) * e,
            None => f64::INFINITY,
        };
        Self { every, next }
    }

    /// Whether output is due at time `t` (s); advances the schedule when it is.
    fn due(&mut self, t: f64, dt: f64) -> bool {
        if t + 0.5 * dt < self.next {
            return false;
        }
        if let Some(e) = self.every {
            while self.next <= t + 0.5 * dt {
                self.next += e;
            }
        }
        true
    }
}

impl LawVisitor for Runner {
    type Output = Result<ExitCode, Failure>;

    fn visit<L: ForceLaw>(self, law: L) -> Self::Output {
        let Runner {
            scenario,
            source,
            out,
            resume,
            stop_after,
        } = self;
        let resumed = resume.is_some();
        let mut world: World<L> = match resume {
            Some(state) => {
                let mut w =
                    empty_world(&scenario, law).map_err(|e| Failure::input(e.to_string()))?;
                w.restore(state)
                    .map_err(|e| Failure::input(e.to_string()))?;
                w
            }
            None => {
                let mut w =
                    build_world(&scenario, law).map_err(|e| Failure::input(e.to_string()))?;
                w.prepare().map_err(|e| Failure::input(e.to_string()))?;
                w
            }
        };
        let report = world
            .time_step_report()
            .map_err(|e| Failure::input(e.to_string()))?;
        let duration = scenario.simulation.duration;
        let dt = world.time_step();
        let total_steps = (duration / dt - 1e-9).ceil() as u64;
        eprintln!(
            "{}, {} walls; time step {:.4e} s ({:.1} % of the Rayleigh time {:.4e} s), {} steps to {duration} s",
            particle_summary(&world),
            world.walls().len() + world.meshes().len(),
            dt,
            100.0 * dt / report.rayleigh_time,
            report.rayleigh_time,
            total_steps
        );
        for w in &report.warnings {
            eprintln!("warning: {w}");
        }

        let wall_names: Vec<String> = scenario
            .walls
            .iter()
            .map(|(n, _)| n.clone())
            .chain(scenario.meshes.iter().map(|(n, _)| n.clone()))
            .collect();
        let csv_path = out.join("timeseries.csv");
        let mut csv = if resumed {
            TimeSeries::resume(&csv_path, world.time())
        } else {
            TimeSeries::create(&csv_path, &wall_names)
        }
        .map_err(|e| io_failure(&out, e))?;
        let vtk_dir = out.join("vtk");
        let resumed_at = resumed.then(|| world.time());
        let mut particles_pvd = open_pvd(&vtk_dir.join("particles.pvd"), resumed_at)?;
        let mut wall_pvds = wall_names
            .iter()
            .map(|n| open_pvd(&vtk_dir.join(format!("wall-{n}.pvd")), resumed_at))
            .collect::<Result<Vec<_>, _>>()?;
        let now = world.time();
        let mut csv_due = Schedule::new(Some(scenario.output.csv_every), now, !resumed);
        let mut vtk_due = Schedule::new(scenario.output.vtk_every, now, !resumed);
        let mut checkpoint_due = Schedule::new(scenario.output.checkpoint_every, now, false);

        let interrupted = Arc::new(AtomicBool::new(false));
        let flag = interrupted.clone();
        // A second handler cannot be installed in the same process; only the first run needs it.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));

        let mut progress = Progress::new(total_steps, world.step_count(), world.particles.len());
        let start = Instant::now();
        let first_step = world.step_count();
        let extent = extent_of(&scenario);
        loop {
            let t = world.time();
            if csv_due.due(t, dt) {
                csv.row(&world).map_err(|e| io_failure(&out, e))?;
            }
            if vtk_due.due(t, dt) {
                let frame = world.step_count();
                let file = format!("particles-{frame:010}.vtu");
                write_particles(&vtk_dir.join(&file), &world.particles, world.clumps())
                    .map_err(|e| Failure::run(e.to_string()))?;
                particles_pvd
                    .add(t, &file)
                    .map_err(|e| Failure::run(e.to_string()))?;
                let n_walls = world.walls().len();
                for (k, (name, pvd)) in wall_names.iter().zip(&mut wall_pvds).enumerate() {
                    let file = format!("wall-{name}-{frame:010}.vtu");
                    let path = vtk_dir.join(&file);
                    let written = match world.walls().get(k) {
                        Some(wall) => write_wall(&path, &wall.current, extent),
                        None => {
                            let mesh = &world.meshes()[k - n_walls];
                            write_mesh(&path, &mesh.mesh, &mesh.pose)
                        }
                    };
                    written.map_err(|e| Failure::run(e.to_string()))?;
                    pvd.add(t, &file).map_err(|e| Failure::run(e.to_string()))?;
                }
            }
            let finished = world.step_count() >= total_steps;
            let stop = interrupted.load(Ordering::SeqCst)
                || stop_after.is_some_and(|n| world.step_count() - first_step >= n);
            if finished || stop || checkpoint_due.due(t, dt) {
                csv.flush().map_err(|e| io_failure(&out, e))?;
                save(&mut world, &out, &source)?;
            }
            if finished || stop {
                progress.finish();
                let steps = world.step_count() - first_step;
                let wall = start.elapsed().as_secs_f64();
                let rate = world.particles.len() as f64 * steps as f64 / wall.max(1e-9);
                let log = format!(
                    "dustsim {}\nscenario: {}\ntime step: {dt:e} s\nsteps: {steps} (to step {}, t = {} s)\nwall time: {wall:.3} s\nparticles: {}\nparticle-steps per second: {rate:.4e}\nthreads: {}\nstatus: {}\n",
                    env!("CARGO_PKG_VERSION"),
                    out.join("scenario.toml").display(),
                    world.step_count(),
                    world.time(),
                    particle_summary(&world),
                    rayon::current_num_threads(),
                    if finished {
                        "finished"
                    } else {
                        "interrupted (resume with dustsim resume)"
                    }
                );
                let log_name = if resumed {
                    format!("run-resumed-at-{first_step}.log")
                } else {
                    "run.log".to_string()
                };
                std::fs::write(out.join(log_name), &log).map_err(|e| io_failure(&out, e))?;
                eprintln!(
                    "{} at t = {:.6} s after {steps} steps in {}: {rate:.3e} particle-steps/s; output in {}",
                    if finished { "finished" } else { "interrupted" },
                    world.time(),
                    human_time(wall),
                    out.display()
                );
                if !finished {
                    eprintln!(
                        "checkpoint written; continue with: dustsim resume {}",
                        out.display()
                    );
                    return Ok(ExitCode::from(EXIT_INTERRUPTED));
                }
                return Ok(ExitCode::SUCCESS);
            }
            if let Err(e) = world.step() {
                progress.finish();
                csv.flush().map_err(|e| io_failure(&out, e))?;
                return Err(Failure::run(format!(
                    "{e}\nthe last checkpoint in {} is kept",
                    out.display()
                )));
            }
            progress.update(world.step_count(), world.time());
        }
    }
}

/// The `.pvd` index at `path`: new, or for a resumed run the existing one without the steps
/// after the checkpoint at `time` (s).
fn open_pvd(path: &Path, resumed_at: Option<f64>) -> Result<PvdIndex, Failure> {
    match resumed_at {
        Some(time) if path.exists() => {
            let mut index = PvdIndex::open(path).map_err(|e| Failure::run(e.to_string()))?;
            index.truncate_after(time);
            Ok(index)
        }
        _ => Ok(PvdIndex::new(path)),
    }
}

/// Size of the patch drawn for infinite planes: twice the largest extent of the fill regions and
/// cylinders, m.
fn extent_of(s: &Scenario) -> f64 {
    let mut extent: f64 = 0.1;
    for f in &s.fills {
        for x in f.region.outline() {
            extent = extent.max(2.0 * x.abs().max_element());
        }
    }
    for (_, w) in &s.walls {
        if let dustsim_core::wall::WallShape::Cylinder { radius, length, .. } = w.shape {
            extent = extent.max(2.0 * radius.max(length));
        }
    }
    for (_, m) in &s.meshes {
        let (lo, hi) = m.mesh.bounds();
        extent = extent.max(2.0 * lo.abs().max(hi.abs()).max_element());
    }
    extent
}

fn save<L: ForceLaw>(world: &mut World<L>, out: &Path, source: &str) -> Result<(), Failure> {
    let state = world.snapshot().map_err(|e| Failure::run(e.to_string()))?;
    write_checkpoint(&out.join(CHECKPOINT), &state, source).map_err(|e| Failure::run(e.to_string()))
}

/// Progress on a terminal (a bar with simulated time, steps per second, time left, particles) or,
/// when not on a terminal, a plain line every 10 % of the run.
struct Progress {
    bar: Option<ProgressBar>,
    total: u64,
    first: u64,
    particles: usize,
    start: Instant,
    next_report: u64,
}

impl Progress {
    fn new(total: u64, done: u64, particles: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total);
            bar.set_position(done);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:30} {percent:>3}% {msg} [{elapsed_precise}, {eta} left]",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar
        });
        Self {
            bar,
            total,
            first: done,
            particles,
            start: Instant::now(),
            next_report: done + (total / 10).max(1),
        }
    }

    fn update(&mut self, step: u64, time: f64) {
        if !step.is_multiple_of(64) && step != self.total {
            return;
        }
        let elapsed = self.start.elapsed().as_secs_f64().max(1e-9);
        let rate = (step - self.first) as f64 / elapsed;
        match &self.bar {
            Some(bar) => {
                bar.set_position(step);
                bar.set_message(format!(
                    "t = {time:.4} s, {rate:.0} steps/s, {} particles",
                    self.particles
                ));
            }
            None if step >= self.next_report => {
                let left = (self.total - step) as f64 / rate.max(1e-9);
                eprintln!(
                    "step {step}/{} (t = {time:.4} s): {rate:.0} steps/s, {} left, {} particles",
                    self.total,
                    human_time(left),
                    self.particles
                );
                self.next_report = step + (self.total / 10).max(1);
            }
            None => {}
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// The particles of `world` in words: "720 spheres", or "420 clumps of 1680 spheres and 0 free
/// spheres".
fn particle_summary<L: ForceLaw>(world: &World<L>) -> String {
    let spheres = world.particles.len();
    let clumps = world.clumps().len();
    if clumps == 0 {
        return format!("{spheres} spheres");
    }
    let free = world.body_count() - clumps;
    format!(
        "{clumps} clumps of {} spheres and {free} free spheres",
        spheres - free
    )
}
