//! `dustsim run`, `dustsim resume` and `dustsim check`: a scenario file turned into a world,
//! stepped to its duration with progress, ParaView files, a CSV time series and checkpoints.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use clap::Args;
use dustsim_analysis::analyse::analyse_drum;
use dustsim_analysis::frames::FramesWriter;
use dustsim_core::body::ParticleId;
use dustsim_core::contact::impacts::ImpactStatistics;
use dustsim_core::geometry::sphere_mesh::{MAX_CANDIDATES, MAX_MESH_CONTACTS, MESH_SLOTS};
use dustsim_core::math::DQuat;
use dustsim_core::model::law::ForceLaw;
use dustsim_core::model::select::LawVisitor;
use dustsim_core::pipeline::{World, WorldState};
use dustsim_core::wall::DroppedContacts;
use dustsim_io::build::{build_world, empty_world};
use dustsim_io::checkpoint::{
    CHECKPOINT, PREVIOUS_CHECKPOINT, RunRecord, TEMPORARY_CHECKPOINT, load_run_checkpoint,
    save_run_checkpoint,
};
use dustsim_io::csv::TimeSeries;
use dustsim_io::impacts::{
    IMPACTS_FILE, IMPACTS_SUMMARY_FILE, histogram_table, kind_names, write_impacts,
};
use dustsim_io::run_folder::{ContentHash, InputChange, InputFile, RunFolder, RunFolderError};
use dustsim_io::scenario::continuation::check_continuation;
use dustsim_io::scenario::model::{Calibration, Removal};
use dustsim_io::scenario::{Scenario, parse_in};
use dustsim_io::units::{Dimension, parse_quantity};
use dustsim_io::vtk::{PvdIndex, write_mesh, write_particles, write_wall};
use indicatif::{ProgressBar, ProgressStyle};

use crate::frames::{Bodies, drum_angle};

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
    /// Run in a folder that is not empty: the files an earlier dustsim run wrote there (listed
    /// in its manifest) are removed first; every other file is kept. Refused on the folder that
    /// holds the scenario file or the current directory.
    #[arg(long)]
    force: bool,
    /// Threads to step the world on (default: one per 200 spheres, at most every core; results
    /// are the same for any).
    #[arg(long)]
    threads: Option<usize>,
    /// Start from the state another run saved (its folder's last checkpoint: a settled fill),
    /// going on with this scenario's parameters. The scenario must build the same bodies and
    /// walls: it may differ from that run's only in the interactions, the duration, the output,
    /// the calibration section and wall motions that start after the state's time.
    #[arg(long, value_name = "RUN_DIR")]
    start_from: Option<PathBuf>,
    /// Stop as if interrupted after this many steps (writes the checkpoint; for testing resume).
    #[arg(long, hide = true)]
    stop_after_steps: Option<u64>,
    /// Abort the process after this many steps, as a crash would (no checkpoint, no flush of
    /// buffered output; for testing recovery).
    #[arg(long, hide = true)]
    abort_after_steps: Option<u64>,
}

/// Options of `dustsim resume`.
#[derive(Debug, Args)]
pub struct ResumeArgs {
    /// Output folder of a stopped (or finished) run.
    dir: PathBuf,
    /// Continue to this simulated time instead of the scenario's duration, e.g. "90 s": extends
    /// a finished run.
    #[arg(long)]
    until: Option<String>,
    /// Threads to step the world on (default: one per 200 spheres, at most every core; results
    /// are the same for any).
    #[arg(long)]
    threads: Option<usize>,
    /// Stop as if interrupted after this many steps (writes the checkpoint; for testing resume).
    #[arg(long, hide = true)]
    stop_after_steps: Option<u64>,
    /// Abort the process after this many steps, as a crash would (no checkpoint, no flush of
    /// buffered output; for testing recovery).
    #[arg(long, hide = true)]
    abort_after_steps: Option<u64>,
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
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            code: EXIT_BAD_INPUT,
            message: message.into(),
        }
    }

    pub fn run(message: impl Into<String>) -> Self {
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
            let rendered = warnings.render(name, source);
            if !rendered.is_empty() {
                say_raw!("{rendered}");
            }
            Ok(scenario)
        }
        Err(problems) => {
            let n = problems
                .problems
                .iter()
                .filter(|p| p.severity == dustsim_io::scenario::Severity::Error)
                .count();
            // The problems are printed as they are (each line already says `error:`); the
            // failure only sums them up.
            say_raw!("{}", problems.render(name, source));
            Err(Failure::input(format!(
                "{name}: {}; nothing was run",
                count(n, "problem")
            )))
        }
    }
}

fn read_file(path: &Path) -> Result<String, Failure> {
    std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("cannot read {}: {e}", path.display())))
}

/// An input file's text and the folder holding it (what its relative paths are relative to).
pub fn read_input(path: &Path) -> Result<(String, PathBuf), Failure> {
    let dir = path.parent().map_or(PathBuf::from("."), Path::to_path_buf);
    Ok((read_file(path)?, dir))
}

/// The thread pool a world steps on, of `threads` threads (1 or more: `check_threads` and the
/// bench refuse 0). The stepping loop runs inside it (`ThreadPool::install`), so that the
/// calling thread is one of its workers and a parallel stage does not wake a sleeping thread to
/// start.
pub fn step_pool(threads: usize) -> Result<rayon::ThreadPool, Failure> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Failure::run(format!("cannot start {threads} threads: {e}")))
}

/// The world of `scenario` as built and prepared for its first step (a bad scenario is an
/// input failure).
pub fn prepared_world<L: ForceLaw>(scenario: &Scenario, law: L) -> Result<World<L>, Failure> {
    let mut world = build_world(scenario, law).map_err(|e| Failure::input(e.to_string()))?;
    world.prepare().map_err(|e| Failure::input(e.to_string()))?;
    Ok(world)
}

/// The world of `scenario` in the checkpointed `state`.
pub fn restored_world<L: ForceLaw>(
    scenario: &Scenario,
    law: L,
    state: WorldState,
) -> Result<World<L>, Failure> {
    let mut world = empty_world(scenario, law).map_err(|e| Failure::input(e.to_string()))?;
    world
        .restore(state)
        .map_err(|e| Failure::input(e.to_string()))?;
    Ok(world)
}

/// Refuses `--threads 0`.
fn check_threads(threads: Option<usize>) -> Result<(), Failure> {
    match threads {
        Some(0) => Err(Failure::input("--threads 0: give 1 or more")),
        _ => Ok(()),
    }
}

/// Spheres per thread below which another thread costs more than it gains: a step of a few
/// hundred spheres takes tens of microseconds, about what it takes to hand work to a second
/// thread and wait for it (docs/performance.md: in the EN 15051 drum 100 and 200 spheres step
/// no faster on two threads, 400 spheres 1.1 to 1.4 times faster).
pub const SPHERES_PER_THREAD: usize = 200;

/// The threads a world of `spheres` spheres steps on when `--threads` is not given: one per
/// [`SPHERES_PER_THREAD`], at least one, at most every core.
pub fn auto_threads(spheres: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (spheres / SPHERES_PER_THREAD).clamp(1, cores)
}

/// Advances `world` by `steps` steps, as the run loop does between its outputs: in blocks of
/// at most [`MAX_BLOCK`] steps, each one `World::run_steps`.
pub fn stepping<L: ForceLaw>(world: &mut World<L>, steps: u64) -> Result<(), Failure> {
    let mut left = steps;
    while left > 0 {
        let block = left.min(MAX_BLOCK);
        world
            .run_steps(block)
            .map_err(|e| Failure::run(e.to_string()))?;
        left -= block;
    }
    Ok(())
}

/// `dustsim run`.
pub fn run(args: &RunArgs) -> Result<ExitCode, Failure> {
    check_threads(args.threads)?;
    let (name, source) = match &args.file {
        Some(path) => (path.display().to_string(), read_file(path)?),
        None => {
            say!(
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
    let from = match &args.start_from {
        None => None,
        Some(dir) => Some(Box::new(settled_state(dir, &scenario)?)),
    };
    let contact = scenario.simulation.contact;
    contact.visit(Runner {
        scenario,
        threads: args.threads,
        start: Start::New {
            out,
            force: args.force,
            source,
            scenario_file: args.file.clone(),
            from,
        },
        stop_after: args.stop_after_steps,
        abort_after: args.abort_after_steps,
    })
}

/// The state the run in `dir` saved last, checked to be one `scenario` can continue
/// ([`check_continuation`]).
fn settled_state(dir: &Path, scenario: &Scenario) -> Result<WorldState, Failure> {
    let loaded = load_run_checkpoint(dir).map_err(|e| {
        Failure::input(format!(
            "--start-from {}: {e}; give the folder of a run that wrote a checkpoint",
            dir.display()
        ))
    })?;
    let at = loaded.state.time;
    if at >= scenario.simulation.duration {
        return Err(Failure::input(format!(
            "--start-from {}: its state is at t = {at} s, not before this scenario's end ({} s)",
            dir.display(),
            scenario.simulation.duration
        )));
    }
    check_continuation(&loaded.record.scenario, &scenario.to_toml(), at)
        .map_err(|e| Failure::input(format!("--start-from {}: {e}", dir.display())))?;
    say!(
        "starting from the state of {} at t = {at} s (step {}), with this scenario's parameters",
        dir.display(),
        loaded.state.step_count
    );
    Ok(loaded.state)
}

/// `dustsim resume`.
pub fn resume(args: &ResumeArgs) -> Result<ExitCode, Failure> {
    check_threads(args.threads)?;
    let folder = RunFolder::open(&args.dir).map_err(|e| Failure::input(e.to_string()))?;
    let loaded = load_run_checkpoint(&args.dir).map_err(|e| {
        Failure::input(format!(
            "{e}\nno readable checkpoint in {}; the run cannot be continued (start it again with --force)",
            args.dir.display()
        ))
    })?;
    if let Some(reason) = &loaded.fallback_reason {
        say!(
            "warning: {reason}\nwarning: continuing from the previous checkpoint {} (step {}); the output after it is rewritten",
            loaded.path.display(),
            loaded.state.step_count
        );
    }
    check_inputs(&args.dir, &loaded.record.inputs)?;
    let mut scenario = load(
        &format!("{} (the scenario stored in it)", loaded.path.display()),
        &loaded.record.scenario,
        &args.dir,
    )?;
    let mut record = loaded.record;
    if let Some(until) = &args.until {
        let duration = parse_quantity(until, Dimension::Time).map_err(|_| {
            Failure::input(format!(
                "--until {until:?} is not a time; give the new end time with its unit, e.g. --until \"90 s\" ({})",
                Dimension::Time.accepted_units()
            ))
        })?;
        if duration.is_nan() || duration <= loaded.state.time {
            return Err(Failure::input(format!(
                "--until {until}: the run is already at t = {} s; give a later time",
                loaded.state.time
            )));
        }
        scenario.simulation.duration = duration;
        record.scenario = scenario.to_toml();
    }
    let state = &loaded.state;
    let total_steps = (scenario.simulation.duration / state.time_step - 1e-9).ceil() as u64;
    if state.step_count >= total_steps {
        return Err(Failure::input(format!(
            "the run in {} is finished (t = {} s, step {}); to continue it, give a later end time: dustsim resume {} --until \"{} s\"",
            args.dir.display(),
            state.time,
            state.step_count,
            args.dir.display(),
            2.0 * scenario.simulation.duration
        )));
    }
    say!(
        "resuming {} at t = {:.6} s (step {}), to t = {} s",
        args.dir.display(),
        loaded.state.time,
        loaded.state.step_count,
        scenario.simulation.duration
    );
    let contact = scenario.simulation.contact;
    contact.visit(Runner {
        scenario,
        threads: args.threads,
        start: Start::Resume {
            folder,
            state: Box::new(loaded.state),
            record,
            extended: args.until.is_some(),
        },
        stop_after: args.stop_after_steps,
        abort_after: args.abort_after_steps,
    })
}

/// Refuses a resume whose copied inputs were edited (it would not continue the same run), and
/// warns about edited originals and an edited `scenario.toml` (the run goes on with its copies
/// and the scenario stored in the checkpoint).
fn check_inputs(dir: &Path, inputs: &[InputFile]) -> Result<(), Failure> {
    for input in inputs {
        let is_scenario = input.copy == Path::new(SCENARIO_COPY);
        for change in input.changes(dir) {
            match change {
                InputChange::CopyChanged(copy) if is_scenario => say!(
                    "warning: {} was edited after the run started; the run continues with the scenario it started with (stored in the checkpoint). To run the edited scenario, start a new run: dustsim run {} --out NEW_FOLDER",
                    copy.display(),
                    copy.display()
                ),
                InputChange::CopyChanged(copy) => {
                    return Err(Failure::input(format!(
                        "{} is not the file the run started with (its content changed); restore it from {} or start a new run",
                        copy.display(),
                        input.original.display()
                    )));
                }
                InputChange::OriginalChanged(original) => say!(
                    "warning: {} changed after the run started; the run continues with its copy {}",
                    original.display(),
                    dir.join(&input.copy).display()
                ),
            }
        }
    }
    Ok(())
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

fn folder_failure(e: RunFolderError) -> Failure {
    match e {
        RunFolderError::Io { .. } => Failure::run(e.to_string()),
        _ => Failure::input(e.to_string()),
    }
}

/// Where a run folder keeps the scenario file as the user wrote it.
const SCENARIO_COPY: &str = "scenario.toml";

/// The run's log, one per folder: every start, resume and stop is appended to it.
const RUN_LOG: &str = "run.log";

/// `1 thing` or `n things` (`meshes` after a sibilant).
pub fn count(n: usize, thing: &str) -> String {
    match n {
        1 => format!("1 {thing}"),
        _ if thing.ends_with("sh") || thing.ends_with('s') => format!("{n} {thing}es"),
        _ => format!("{n} {thing}s"),
    }
}

struct Checker {
    scenario: Scenario,
}

/// Steps the trial of `dustsim check` takes at least.
const TRIAL_MIN_STEPS: u64 = 1000;
/// Neighbour rebuilds (with their mesh proximity checks) the trial waits for, when it can.
const TRIAL_MIN_REBUILDS: u64 = 3;
/// Largest share of the run the trial takes.
const TRIAL_MAX_SHARE: f64 = 0.05;
/// Wall-clock time after which a trial stops, s.
const TRIAL_MAX_SECONDS: f64 = 15.0;

/// What a trial of some steps measured.
struct Trial {
    /// Steps taken.
    steps: u64,
    /// Wall-clock seconds per step.
    per_step: f64,
    /// Neighbour rebuilds during the trial.
    rebuilds: u64,
    /// Touching pairs at its end.
    contacts: usize,
}

/// Steps per `World::run_steps` call of [`trial`].
const TRIAL_BLOCK: u64 = 64;

/// Steps `world` long enough to include neighbour rebuilds and mesh proximity checks (a few
/// steps without them underestimate by a factor of two or more), at most `max_steps`.
fn trial<L: ForceLaw>(world: &mut World<L>, max_steps: u64) -> Result<Trial, Failure> {
    let rebuilds_before = world.neighbour_rebuilds();
    let start = Instant::now();
    let mut steps = 0;
    while steps < max_steps {
        // In blocks, as the run loop steps (whole steps only at a block's end), one of them
        // ending at the least length.
        let to_least = TRIAL_MIN_STEPS.saturating_sub(steps);
        let block =
            TRIAL_BLOCK
                .min(max_steps - steps)
                .min(if to_least > 0 { to_least } else { u64::MAX });
        world
            .run_steps(block)
            .map_err(|e| Failure::run(e.to_string()))?;
        steps += block;
        let rebuilt = world.neighbour_rebuilds() - rebuilds_before >= TRIAL_MIN_REBUILDS;
        if (steps >= TRIAL_MIN_STEPS && rebuilt)
            || start.elapsed().as_secs_f64() > TRIAL_MAX_SECONDS
        {
            break;
        }
    }
    Ok(Trial {
        steps,
        per_step: start.elapsed().as_secs_f64() / steps.max(1) as f64,
        rebuilds: world.neighbour_rebuilds() - rebuilds_before,
        contacts: world.pair_contact_count(),
    })
}

/// How far `settle` went.
#[derive(Clone, Copy)]
struct Settled {
    /// Simulated time reached, s.
    time: f64,
    /// Whether the contact count levelled off (else a cap stopped it).
    levelled: bool,
}

/// Steps `world` until its pair contact count levels off (within 5 % over 500 steps, with at
/// least one contact per two spheres), at most `max_steps` steps or [`TRIAL_MAX_SECONDS`].
fn settle<L: ForceLaw>(world: &mut World<L>, max_steps: u64) -> Result<Settled, Failure> {
    const BLOCK: u64 = 500;
    let start = Instant::now();
    let mut last = world.pair_contact_count();
    let mut taken = 0;
    while taken < max_steps && start.elapsed().as_secs_f64() < TRIAL_MAX_SECONDS {
        world
            .run_steps(BLOCK)
            .map_err(|e| Failure::run(e.to_string()))?;
        taken += BLOCK;
        let now = world.pair_contact_count();
        if 2 * now >= world.particles().len() && now.abs_diff(last) as f64 <= 0.05 * now as f64 {
            return Ok(Settled {
                time: world.time(),
                levelled: true,
            });
        }
        last = now;
    }
    Ok(Settled {
        time: world.time(),
        levelled: false,
    })
}

/// Wall-clock seconds to write one set of ParaView files of `world` (particles and walls), in
/// a temporary folder that is removed again.
fn output_cost<L: ForceLaw>(world: &World<L>, extent: f64) -> f64 {
    let dir = std::env::temp_dir().join(format!("dustsim-check-{}", std::process::id()));
    if std::fs::create_dir_all(&dir).is_err() {
        return 0.0;
    }
    let start = Instant::now();
    let _ = write_particles(&dir.join("p.vtu"), world.particles(), world.clumps());
    for (k, wall) in world.walls().iter().enumerate() {
        let _ = write_wall(&dir.join(format!("w{k}.vtu")), &wall.current, extent);
    }
    for (k, mesh) in world.meshes().iter().enumerate() {
        let _ = write_mesh(&dir.join(format!("m{k}.vtu")), &mesh.mesh, &mesh.pose);
    }
    let seconds = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    seconds
}

impl LawVisitor for Checker {
    type Output = Result<ExitCode, Failure>;

    fn visit<L: ForceLaw>(self, law: L) -> Self::Output {
        let scenario = &self.scenario;
        let world = prepared_world(scenario, law)?;
        // Timed on the threads `dustsim run` would choose.
        let pool = step_pool(auto_threads(world.particles().len()))?;
        pool.install(move || check_report(world, scenario))
    }
}

/// What `dustsim check` prints of a built and prepared world: the derived figures and the
/// estimated run time from trial steps.
fn check_report<L: ForceLaw>(
    mut world: World<L>,
    scenario: &Scenario,
) -> Result<ExitCode, Failure> {
    let report = world
        .time_step_report()
        .map_err(|e| Failure::input(e.to_string()))?;
    let duration = scenario.simulation.duration;
    let steps = (duration / report.time_step - 1e-9).ceil() as u64;
    let max_trial = ((steps as f64 * TRIAL_MAX_SHARE) as u64).max(TRIAL_MIN_STEPS.min(steps));
    let frames = scenario
        .output
        .vtk_every
        .map_or(0.0, |e| (duration / e).floor() + 1.0);
    let output = frames * output_cost(&world, extent_of(scenario));
    let first = trial(&mut world, max_trial)?;
    // A fill placed at random falls as a loose cloud and settles into a bed whose steps cost
    // two to ten times more (contacts, longer neighbour lists): when the fill has few
    // contacts, run on until the contact count levels off (or a cap), then time again.
    let spheres = world.particles().len();
    let settled = if first.contacts < spheres / 2 {
        Some(settle(&mut world, steps / 4)?)
    } else {
        None
    };
    let settled_trial = match settled {
        Some(_) => Some(trial(&mut world, max_trial)?),
        None => None,
    };
    tell!("particles:        {}", particle_summary(&world));
    let triangles: usize = world.meshes().iter().map(|m| m.mesh.triangles.len()).sum();
    tell!(
        "walls:            {} analytic, {} ({triangles} triangles)",
        world.walls().len(),
        count(world.meshes().len(), "mesh")
    );
    tell!(
        "time step:        {:.4e} s ({:.1} % of the Rayleigh time)",
        report.time_step,
        100.0 * report.time_step / report.rayleigh_time
    );
    tell!("Rayleigh time:    {:.4e} s", report.rayleigh_time);
    tell!(
        "contact time:     {:.4e} s at {} m/s ({:.0} steps)",
        report.contact_time,
        report.impact_speed,
        report.contact_time / report.time_step
    );
    tell!("duration:         {duration} s, {steps} steps");
    let threads = count(rayon::current_num_threads(), "thread");
    let describe = |t: &Trial| {
        format!(
            "{} steps with {} and {}",
            t.steps,
            count(t.rebuilds as usize, "neighbour rebuild"),
            count(t.contacts, "pair contact")
        )
    };
    let run_time = |t: &Trial| human_time(t.per_step * steps as f64 + output);
    let output_note = if output > 0.0 {
        format!(", {} of it ParaView output", human_time(output))
    } else {
        String::new()
    };
    match (settled, settled_trial) {
        (Some(settled), Some(later)) => tell!(
            "estimated run:    {} on {threads}{output_note} (at the rate of the bed {} t = {:.3} s: {}; at the rate of the start, {})",
            run_time(&later),
            if settled.levelled {
                "settled at"
            } else {
                "still settling at"
            },
            settled.time,
            describe(&later),
            run_time(&first)
        ),
        _ => tell!(
            "estimated run:    {} on {threads}{output_note} (from {} of the fill as placed)",
            run_time(&first),
            describe(&first)
        ),
    }
    for w in &report.warnings {
        tell!("warning: {w}");
    }
    Ok(ExitCode::SUCCESS)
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

/// How a run begins: in a new folder, or from a folder's checkpoint.
enum Start {
    New {
        out: PathBuf,
        force: bool,
        /// The scenario file's text, copied into the folder as written.
        source: String,
        /// The scenario file (None: the built-in drop test).
        scenario_file: Option<PathBuf>,
        /// Another run's state to start from (`--start-from`).
        from: Option<Box<WorldState>>,
    },
    Resume {
        folder: RunFolder,
        state: Box<WorldState>,
        record: RunRecord,
        /// Whether `--until` moved the end time (the scenario as run is rewritten).
        extended: bool,
    },
}

struct Runner {
    scenario: Scenario,
    start: Start,
    /// `--threads`; None: chosen from the number of spheres ([`auto_threads`]).
    threads: Option<usize>,
    stop_after: Option<u64>,
    abort_after: Option<u64>,
}

/// Most steps the run loop takes at once between its looks at the interrupt flag and the
/// progress line (about 40 ms of the EN 15051 pellet test).
const MAX_BLOCK: u64 = 256;

/// The first of `events` (step numbers) after `step`, `step + 1` when none is.
fn next_event_after(step: u64, events: impl IntoIterator<Item = u64>) -> u64 {
    events
        .into_iter()
        .filter(|&s| s > step)
        .min()
        .unwrap_or(step + 1)
}

/// When the outputs of one kind are due, on the step grid: the m-th output falls on the step
/// nearest to m times the interval. Counting in steps (not in accumulated time) makes a resumed
/// run continue exactly the sequence of an uninterrupted one.
struct Schedule {
    /// Interval in steps (not rounded), None: never.
    every_steps: Option<f64>,
    /// Index of the next output.
    next: u64,
}

impl Schedule {
    /// Outputs every `every` s with time step `dt`, the next one the first after `step`
    /// (`None`: the first at step 0).
    fn new(every: Option<f64>, dt: f64, after: Option<u64>) -> Self {
        let mut schedule = Self {
            every_steps: every.map(|e| e / dt),
            next: 0,
        };
        if let (Some(step), Some(every_steps)) = (after, schedule.every_steps) {
            schedule.next = ((step as f64 / every_steps).floor() as u64).saturating_sub(1);
            while schedule.step_of(schedule.next) <= step {
                schedule.next += 1;
            }
        }
        schedule
    }

    fn step_of(&self, index: u64) -> u64 {
        match self.every_steps {
            Some(e) => (index as f64 * e).round() as u64,
            None => u64::MAX,
        }
    }

    /// Whether `step` is one of the schedule's steps.
    fn includes(&self, step: u64) -> bool {
        let Some(e) = self.every_steps else {
            return false;
        };
        let k = (step as f64 / e).floor() as u64;
        (k.saturating_sub(1)..=k + 1).any(|i| self.step_of(i) == step)
    }

    /// The step of the next output (`u64::MAX`: never).
    fn next_step(&self) -> u64 {
        self.step_of(self.next)
    }

    /// Whether an output is due at `step`; advances the schedule when it is.
    fn due(&mut self, step: u64) -> bool {
        if step < self.step_of(self.next) {
            return false;
        }
        while self.step_of(self.next) <= step {
            self.next += 1;
        }
        true
    }
}

/// The scenario's input files copied into the run folder; the scenario then names the copies
/// (relative to the folder), so that the folder holds everything a resume needs.
fn copy_inputs(
    folder: &mut RunFolder,
    scenario: &mut Scenario,
    source: &str,
    scenario_file: Option<&Path>,
) -> Result<Vec<InputFile>, Failure> {
    folder
        .write(SCENARIO_COPY, source)
        .map_err(folder_failure)?;
    let mut inputs = vec![InputFile {
        copy: PathBuf::from(SCENARIO_COPY),
        original: scenario_file
            .map(|f| std::fs::canonicalize(f).unwrap_or_else(|_| f.to_path_buf()))
            .unwrap_or_default(),
        hash: ContentHash::of(source.as_bytes()),
    }];
    let mut copied: Vec<(PathBuf, PathBuf)> = Vec::new();
    for path in scenario.input_files_mut() {
        let copy = match copied.iter().find(|(original, _)| original == path) {
            Some((_, copy)) => copy.clone(),
            None => {
                let input = folder.copy_input(path).map_err(folder_failure)?;
                copied.push((path.clone(), input.copy.clone()));
                let copy = input.copy.clone();
                inputs.push(input);
                copy
            }
        };
        *path = copy;
    }
    Ok(inputs)
}

impl LawVisitor for Runner {
    type Output = Result<ExitCode, Failure>;

    fn visit<L: ForceLaw>(self, law: L) -> Self::Output {
        let Runner {
            mut scenario,
            start,
            threads,
            stop_after,
            abort_after,
        } = self;
        // Nothing is written before the world is built: a scenario that cannot start leaves no
        // folder behind.
        let (world, folder, record, resumed_from): (World<L>, _, _, _) = match start {
            Start::Resume {
                mut folder,
                state,
                record,
                extended,
            } => {
                let w = restored_world(&scenario, law, *state)?;
                if extended {
                    folder
                        .write("scenario.resolved.toml", &record.scenario)
                        .map_err(folder_failure)?;
                }
                let step = w.step_count();
                (w, folder, record, Some(step))
            }
            Start::New {
                out,
                force,
                source,
                scenario_file,
                from,
            } => {
                let w = match from {
                    Some(state) => restored_world(&scenario, law, *state)?,
                    None => prepared_world(&scenario, law)?,
                };
                let mut folder = RunFolder::create(&out, force, scenario_file.as_deref())
                    .map_err(folder_failure)?;
                let inputs = copy_inputs(
                    &mut folder,
                    &mut scenario,
                    &source,
                    scenario_file.as_deref(),
                )?;
                // NOTE: the folder stores the resolved scenario (every default, input files
                // named by their copies in the folder), so that a resume rebuilds the same world
                // from the folder alone.
                let resolved = scenario.to_toml();
                folder
                    .write("scenario.resolved.toml", &resolved)
                    .map_err(folder_failure)?;
                let record = RunRecord {
                    scenario: resolved,
                    inputs,
                };
                (w, folder, record, None)
            }
        };
        // The loop runs on its own pool, the calling thread one of its workers.
        let threads = threads.unwrap_or_else(|| auto_threads(world.particles().len()));
        let pool = step_pool(threads)?;
        pool.install(move || {
            run_loop(
                world,
                folder,
                record,
                resumed_from,
                &scenario,
                (stop_after, abort_after),
            )
        })
    }
}

/// The run loop of a built (or restored) world: outputs, checkpoints, progress and the end of
/// the run, in the folder `folder`; `stops` are the hidden `--stop-after-steps` and
/// `--abort-after-steps`.
fn run_loop<L: ForceLaw>(
    mut world: World<L>,
    mut folder: RunFolder,
    record: RunRecord,
    resumed_from: Option<u64>,
    scenario: &Scenario,
    (stop_after, abort_after): (Option<u64>, Option<u64>),
) -> Result<ExitCode, Failure> {
    let out = folder.dir().to_path_buf();
    let report = world
        .time_step_report()
        .map_err(|e| Failure::input(e.to_string()))?;
    let duration = scenario.simulation.duration;
    let dt = world.time_step();
    let total_steps = (duration / dt - 1e-9).ceil() as u64;
    let threads = rayon::current_num_threads();
    let summary = format!(
        "{}, {}; time step {:.4e} s ({:.1} % of the Rayleigh time {:.4e} s), {} steps to {duration} s",
        particle_summary(&world),
        count(world.walls().len() + world.meshes().len(), "wall"),
        dt,
        100.0 * dt / report.rayleigh_time,
        report.rayleigh_time,
        total_steps
    );
    say!("{summary}");
    for w in &report.warnings {
        say!("warning: {w}");
    }
    let mut log = RunLog::open(&mut folder)?;
    log.append(&format!(
        "== dustsim {} {} at {}: step {} (t = {} s), {}, contact loops for {}\n{summary}\nscenario: {}\n",
        env!("CARGO_PKG_VERSION"),
        if resumed_from.is_some() {
            "resumed"
        } else {
            "started"
        },
        utc_now(),
        world.step_count(),
        world.time(),
        count(threads, "thread"),
        world.instruction_set(),
        out.join(SCENARIO_COPY).display(),
    ))?;

    let wall_names: Vec<String> = scenario
        .walls
        .iter()
        .map(|(n, _)| n.clone())
        .chain(scenario.meshes.iter().map(|(n, _)| n.clone()))
        .collect();
    let csv_path = folder.claim("timeseries.csv").map_err(folder_failure)?;
    let mut csv = match resumed_from {
            Some(step) => match TimeSeries::resume(&csv_path, &wall_names, step) {
                // A file with other columns (written by an older dustsim, or edited): kept
                // under another name, and the rows go on in a new file.
                Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
                    let kept = format!("timeseries-to-step-{step}.csv");
                    let kept_path = folder.claim(&kept).map_err(folder_failure)?;
                    std::fs::rename(&csv_path, &kept_path).map_err(|e| io_failure(&out, e))?;
                    let message = format!(
                        "{e}; kept as {kept}, and timeseries.csv starts again at step {step} with the columns of this version"
                    );
                    say!("warning: {message}");
                    log.append(&format!("warning: {message}\n"))?;
                    TimeSeries::create(&csv_path, &wall_names)
                }
                other => other,
            },
            None => TimeSeries::create(&csv_path, &wall_names),
        }
        .map_err(|e| io_failure(&out, e))?;
    let mut frames = match scenario.output.frames_every {
        Some(_) => Some(open_frames(
            &mut folder,
            &world,
            scenario,
            wall_names.clone(),
            resumed_from,
        )?),
        None => None,
    };
    folder.create_dir("vtk").map_err(folder_failure)?;
    let resumed_at = resumed_from.map(|_| world.time());
    let mut particles_pvd = open_pvd(&mut folder, "vtk/particles.pvd", resumed_at)?;
    let mut wall_pvds = wall_names
        .iter()
        .map(|n| open_pvd(&mut folder, &format!("vtk/wall-{n}.pvd"), resumed_at))
        .collect::<Result<Vec<_>, _>>()?;
    for name in [CHECKPOINT, PREVIOUS_CHECKPOINT, TEMPORARY_CHECKPOINT] {
        folder.claim(name).map_err(folder_failure)?;
    }
    let impact_tables = ImpactTables {
        histograms: folder.claim(IMPACTS_FILE).map_err(folder_failure)?,
        summary: folder.claim(IMPACTS_SUMMARY_FILE).map_err(folder_failure)?,
        kinds: kind_names(&wall_names),
    };
    // The impacts when the drum starts, so that the spectra of the turning drum are the
    // final ones less these (written once, on the first step at or after the start).
    let mut drum_start_impacts = match &scenario.tester {
        Some(t) => {
            let path = folder.claim(DRUM_START_IMPACTS).map_err(folder_failure)?;
            let step = (t.drum.start / dt).ceil() as u64;
            (!path.exists() || world.step_count() < step).then_some((path, step))
        }
        None => None,
    };
    let mut csv_due = Schedule::new(Some(scenario.output.csv_every), dt, resumed_from);
    let mut vtk_due = Schedule::new(scenario.output.vtk_every, dt, resumed_from);
    let mut frames_due = Schedule::new(scenario.output.frames_every, dt, resumed_from);
    let mut complete_due = Schedule::new(Some(scenario.output.csv_every), dt, resumed_from);
    let mut checkpoint_due = Schedule::new(
        scenario.output.checkpoint_every,
        dt,
        Some(resumed_from.unwrap_or(0)),
    );

    let interrupted = Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    // A second handler cannot be installed in the same process; only the first run needs it.
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));

    let mut progress = Progress::new(total_steps, world.step_count(), world.particles().len());
    let start = Instant::now();
    let first_step = world.step_count();
    let extent = extent_of(scenario);
    let mut warned_dropped = false;
    // The removals still to come: the step of each (its time rounded up to a step); at a
    // resume, those at or before the checkpoint's step are done (a removal happens before
    // that step's output and checkpoint).
    let mut removals: Vec<(u64, &Removal)> = scenario
        .removals
        .iter()
        .map(|r| ((r.at / dt - 1e-9).ceil().max(0.0) as u64, r))
        .filter(|(s, _)| {
            // A run started from another's state: that run made the removals up to its step.
            let done = resumed_from.or((first_step > 0).then_some(first_step));
            done.is_none_or(|from| *s > from)
        })
        .collect();
    removals.reverse();
    loop {
        let step = world.step_count();
        let t = world.time();
        while let Some(&(_, removal)) = removals.last().filter(|(s, _)| *s <= step) {
            removals.pop();
            let removed = world
                .remove_bodies(|x| removal.region.holds(x))
                .map_err(|e| Failure::run(e.to_string()))?;
            let message = format!(
                "removed {} {} ({} spheres, {:.4e} kg) at step {step} (t = {t} s); {} left",
                removed.bodies,
                if removed.bodies == 1 {
                    "body"
                } else {
                    "bodies"
                },
                removed.spheres,
                removed.mass,
                particle_summary(&world),
            );
            match &progress.bar {
                Some(bar) => bar.suspend(|| say!("{message}")),
                None => say!("{message}"),
            }
            log.append(&format!("{message}\n"))?;
            progress.particles = world.particles().len();
        }
        // Once per process, the first time the mesh contact limits have dropped a contact
        // (at the start, for a resume whose checkpoint already counts some).
        if !warned_dropped && world.dropped_contacts().total() > 0 {
            warned_dropped = true;
            let message = format!(
                "warning: by step {step} (t = {t} s) the mesh contact limits dropped {}; the timeseries.csv column dropped_contacts counts them (a mesh much finer than the particles, or spheres wedged among many faces, touch more triangles than one sphere's search keeps)",
                dropped_summary(world.dropped_contacts())
            );
            match &progress.bar {
                Some(bar) => bar.suspend(|| say!("{message}")),
                None => say!("{message}"),
            }
            log.append(&format!("{message}\n"))?;
        }
        if csv_due.due(step) {
            csv.row(&world).map_err(|e| io_failure(&out, e))?;
        }
        if let Some((path, at)) = &drum_start_impacts
            && step >= *at
        {
            let table = histogram_table(world.impacts(), &impact_tables.kinds)
                .map_err(|e| io_failure(path, e))?;
            std::fs::write(path, table).map_err(|e| io_failure(path, e))?;
            drum_start_impacts = None;
        }
        if let Some(f) = frames.as_mut().filter(|_| frames_due.due(step)) {
            f.append(&world, scenario, &wall_names)
                .map_err(|e| io_failure(&out, e))?;
            f.last_step = Some(step);
        }
        if vtk_due.due(step) {
            let file = format!("particles-{step:010}.vtu");
            let path = folder
                .claim(Path::new("vtk").join(&file))
                .map_err(folder_failure)?;
            write_particles(&path, world.particles(), world.clumps())
                .map_err(|e| Failure::run(e.to_string()))?;
            particles_pvd
                .add(t, &file)
                .map_err(|e| Failure::run(e.to_string()))?;
            let n_walls = world.walls().len();
            for (k, (name, pvd)) in wall_names.iter().zip(&mut wall_pvds).enumerate() {
                let file = format!("wall-{name}-{step:010}.vtu");
                let path = folder
                    .claim(Path::new("vtk").join(&file))
                    .map_err(folder_failure)?;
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
        if abort_after.is_some_and(|n| step - first_step >= n) {
            std::process::abort();
        }
        // A laboratory test that has reached its end (checked at the CSV rows' steps, and at
        // the step a run resumes from when that is one of them).
        let complete = scenario.calibration.as_ref().is_some_and(|c| {
            let checked = if step == first_step {
                complete_due.includes(step)
            } else {
                complete_due.due(step)
            };
            checked && test_complete(c, &world)
        });
        if step == first_step {
            complete_due.due(step);
        }
        let finished = step >= total_steps || complete;
        // A finished laboratory test's frames end with its final state (its analysis reads
        // the last frame; a drum's frames stay on their grid).
        if finished
            && scenario.calibration.is_some()
            && let Some(f) = frames.as_mut().filter(|f| f.last_step != Some(step))
        {
            f.append(&world, scenario, &wall_names)
                .map_err(|e| io_failure(&out, e))?;
            f.last_step = Some(step);
        }
        let stop = interrupted.load(Ordering::SeqCst)
            || stop_after.is_some_and(|n| step - first_step >= n);
        if finished || stop || checkpoint_due.due(step) {
            csv.flush().map_err(|e| io_failure(&out, e))?;
            if let Some(f) = frames.as_mut() {
                f.writer.flush().map_err(|e| io_failure(&out, e))?;
            }
            save(&mut world, &out, &record)?;
            impact_tables.write(&world)?;
        }
        if finished || stop {
            progress.finish();
            if let Some(f) = frames.as_mut() {
                f.writer.flush().map_err(|e| io_failure(&out, e))?;
            }
            let steps = step - first_step;
            let wall = start.elapsed().as_secs_f64();
            let rate = world.particles().len() as f64 * steps as f64 / wall.max(1e-9);
            if complete {
                log.append(&format!(
                    "the test is complete at t = {} s ({})\n",
                    world.time(),
                    match scenario.calibration {
                        Some(Calibration::Slump { .. }) => "the heap clear of the tube and at rest",
                        _ => "the struck-off container at rest",
                    }
                ))?;
            }
            let status = if finished {
                "finished".to_string()
            } else {
                format!(
                    "interrupted (continue with: dustsim resume {})",
                    out.display()
                )
            };
            log.append(&format!(
                    "== stopped at {}: step {step} (t = {} s)\nsteps: {steps}\nwall time: {wall:.3} s\nparticle-steps per second: {rate:.4e}\ndropped contacts: {}\nnew contacts (impacts): {}\nstatus: {status}\n",
                    utc_now(),
                    world.time(),
                    dropped_summary(world.dropped_contacts()),
                    impact_tables.summary_line(world.impacts()),
                ))?;
            // The drum metrics, after the run's end is on record: a problem drawing them
            // is a warning, never a failed run (`dustsim analyse` redoes them).
            if scenario.tester.is_some() {
                let analysed = analyse_drum(&out, None)
                    .map_err(|e| Failure::run(e.to_string()))
                    .and_then(|analysis| {
                        crate::analyse::write_analysis(
                            &analysis,
                            &mut folder,
                            &dustsim_analysis::figures::DEFAULT_PICTURE_TIMES,
                            None,
                        )
                        .map(|_| crate::analyse::summary_text(&analysis))
                    });
                match analysed {
                    Ok(text) => {
                        say!("{text}");
                        log.append(&format!("{text}\n"))?;
                    }
                    Err(e) => {
                        let message = format!(
                            "warning: no drum metrics: {}; try again with: dustsim analyse {}",
                            e.message,
                            out.display()
                        );
                        say!("{message}");
                        log.append(&format!("{message}\n"))?;
                    }
                }
            }
            // The laboratory test's result, likewise a warning when it fails.
            if scenario.calibration.is_some() {
                let text = match crate::analyse::write_test(&mut folder, None) {
                    Ok(text) => text,
                    Err(e) => format!(
                        "warning: no test result: {}; try again with: dustsim analyse {}",
                        e.message,
                        out.display()
                    ),
                };
                say!("{text}");
                log.append(&format!("{text}\n"))?;
            }
            say!(
                "{} at t = {:.6} s after {steps} steps in {}: {rate:.3e} particle-steps/s; output in {}",
                if finished { "finished" } else { "interrupted" },
                world.time(),
                human_time(wall),
                out.display()
            );
            if !finished {
                say!(
                    "checkpoint written; continue with: dustsim resume {}",
                    out.display()
                );
                return Ok(ExitCode::from(EXIT_INTERRUPTED));
            }
            return Ok(ExitCode::SUCCESS);
        }
        // On to the next step at which something is due (an output, a removal, the drum's
        // start, the end), in one `run_steps` (bitwise single steps; whole steps only at the
        // block's end, where the outputs above read the state), at most `MAX_BLOCK` steps so
        // that an interrupt and the progress line are seen promptly.
        let block = next_event_after(
            step,
            [
                csv_due.next_step(),
                vtk_due.next_step(),
                checkpoint_due.next_step(),
                total_steps,
                step.saturating_add(MAX_BLOCK),
            ]
            .into_iter()
            .chain(removals.last().map(|&(s, _)| s))
            .chain(drum_start_impacts.as_ref().map(|&(_, s)| s))
            .chain(frames.as_ref().map(|_| frames_due.next_step()))
            .chain(
                scenario
                    .calibration
                    .as_ref()
                    .map(|_| complete_due.next_step()),
            )
            .chain(abort_after.map(|n| first_step + n))
            .chain(stop_after.map(|n| first_step + n)),
        ) - step;
        if let Err(e) = world.run_steps(block) {
            progress.finish();
            csv.flush().map_err(|e| io_failure(&out, e))?;
            let message = format!("{e}\nthe last checkpoint in {} is kept", out.display());
            log.append(&format!(
                "== failed at {}: step {} (t = {} s)\nstatus: failed: {message}\n",
                utc_now(),
                world.step_count(),
                world.time()
            ))?;
            return Err(Failure::run(message));
        }
        progress.update(world.step_count(), world.time());
    }
}

/// Whether a laboratory test has reached its end before the scenario's duration: the slump
/// test's heap free of the tube and at rest (every sphere below the tube's lower end and
/// slower than `AT_REST_SPEED`); the bulk density test's container, after the strike-off,
/// at rest.
fn test_complete<L: ForceLaw>(calibration: &Calibration, world: &World<L>) -> bool {
    match calibration {
        Calibration::Slump { spec, .. } => {
            let p = world.particles();
            spec.complete(
                world.time(),
                (0..p.len()).map(|k| (p.positions()[k], p.radii()[k], p.velocities()[k].length())),
                dustsim_analysis::slump::AT_REST_SPEED,
            )
        }
        // The drop and tilting plate tests run their duration (the rebounds' tops and the
        // onsets are found in the frames).
        Calibration::Drop { .. } | Calibration::TiltingPlate { .. } => false,
        Calibration::BulkDensity { spec, .. } => {
            // Every sphere inside (a clump's members by their own centres: a clump whose
            // centre is inside has its members there or at the rim).
            let p = world.particles();
            spec.complete(
                world.time(),
                (0..p.len()).map(|k| (p.positions()[k], p.velocities()[k].length())),
                dustsim_analysis::slump::AT_REST_SPEED,
            )
        }
    }
}

/// The frames file of a run and the bodies it describes.
struct FramesOutput {
    writer: FramesWriter,
    bodies: Bodies,
    /// The step of the last frame this process appended.
    last_step: Option<u64>,
}

impl FramesOutput {
    /// Appends the world's state now.
    fn append<L: ForceLaw>(
        &mut self,
        world: &World<L>,
        scenario: &Scenario,
        wall_names: &[String],
    ) -> std::io::Result<()> {
        let angle = match &scenario.tester {
            Some(t) => {
                let n_walls = world.walls().len();
                let rotation = wall_names
                    .iter()
                    .position(|n| *n == t.drum.shell_walls[0])
                    .map_or(DQuat::IDENTITY, |k| match world.walls().get(k) {
                        Some(w) => w.pose.rotation,
                        None => world.meshes()[k - n_walls].pose.rotation,
                    });
                drum_angle(&t.drum, rotation, world.time())
            }
            None => 0.0,
        };
        let stats = world.impacts();
        let impacts: Vec<u64> = (0..stats.kinds())
            .map(|k| stats.total_new_contacts(k))
            .collect();
        self.writer.append_bodies(
            world.step_count(),
            world.time(),
            angle,
            &impacts,
            self.bodies.states(world),
        )
    }
}

/// `frames.bin`, new or continued after the resume step.
fn open_frames<L: ForceLaw>(
    folder: &mut RunFolder,
    world: &World<L>,
    scenario: &Scenario,
    wall_names: Vec<String>,
    resumed_from: Option<u64>,
) -> Result<FramesOutput, Failure> {
    let path = folder.claim(FRAMES).map_err(folder_failure)?;
    let kinds = kind_names(&wall_names);
    // A resumed run goes on with the bodies its file describes (some may have been removed
    // since the file began); a file from before the header listed them, or a new file,
    // describes the world's bodies now.
    let existing = match resumed_from {
        Some(_) if path.exists() => Some(
            dustsim_analysis::frames::FramesReader::open(&path)
                .map_err(|e| Failure::run(e.to_string()))?
                .header,
        ),
        _ => None,
    };
    let (bodies, writer) = match (resumed_from, existing) {
        (Some(step), Some(header)) if !header.body_ids.is_empty() => {
            let bodies =
                Bodies::with_ids(header.body_ids.iter().copied().map(ParticleId).collect());
            (bodies, FramesWriter::resume(&path, header, step))
        }
        (resumed, existing) => {
            let mut bodies = Bodies::of(world);
            let mut header = bodies.header(world, scenario, kinds, wall_names);
            // A file from before body ids and angular velocities: going on in its layout.
            if let Some(old) = &existing {
                header.angular_velocity = old.angular_velocity;
                header.body_ids.clone_from(&old.body_ids);
            }
            let writer = match (resumed, existing) {
                (Some(step), Some(_)) => FramesWriter::resume(&path, header, step),
                _ => FramesWriter::create(&path, header),
            };
            (bodies, writer)
        }
    };
    let writer = writer.map_err(|e| Failure::run(e.to_string()))?;
    // The step of the file's last record (a resumed run that is already finished does not
    // append its final state twice).
    let last_step = match resumed_from {
        Some(_) => {
            let mut reader = dustsim_analysis::frames::FramesReader::open(&path)
                .map_err(|e| Failure::run(e.to_string()))?;
            let mut frame = dustsim_analysis::frames::Frame::default();
            match reader.len() {
                0 => None,
                n => {
                    reader
                        .read_into(n - 1, &mut frame)
                        .map_err(|e| Failure::run(e.to_string()))?;
                    Some(frame.step)
                }
            }
        }
        None => None,
    };
    Ok(FramesOutput {
        writer,
        bodies,
        last_step,
    })
}

/// The frames file's name in a run folder.
pub const FRAMES: &str = "frames.bin";

/// The impact histograms when the drum starts (the format of `impacts.csv`).
pub const DRUM_START_IMPACTS: &str = "impacts-at-drum-start.csv";

/// The contacts the mesh contact limits dropped since the start of the run, in words: the total,
/// then each limit's share.
fn dropped_summary(d: DroppedContacts) -> String {
    format!(
        "{} ({} candidate triangles beyond {MAX_CANDIDATES} per sphere, {} contacts beyond {MAX_MESH_CONTACTS} per sphere and mesh, {} beyond {MESH_SLOTS} per particle)",
        d.total(),
        d.triangle_candidates,
        d.contacts_per_mesh,
        d.contacts_per_particle
    )
}

/// `run.log`: every start, resume and stop of the run in its folder, appended.
struct RunLog {
    path: PathBuf,
    file: std::fs::File,
}

impl RunLog {
    fn open(folder: &mut RunFolder) -> Result<Self, Failure> {
        let path = folder.claim(RUN_LOG).map_err(folder_failure)?;
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| io_failure(&path, e))?;
        Ok(Self { path, file })
    }

    fn append(&mut self, text: &str) -> Result<(), Failure> {
        use std::io::Write;
        self.file
            .write_all(text.as_bytes())
            .map_err(|e| io_failure(&self.path, e))
    }
}

/// The current time as `2026-12-15 13:40:02 UTC`.
fn utc_now() -> String {
    let seconds = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rest) = (seconds / 86_400, seconds % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC",
        rest / 3600,
        rest % 3600 / 60,
        rest % 60
    )
}

/// The `.pvd` index at `relative` in the folder: new, or for a resumed run the existing one
/// without the steps after the checkpoint at `time` (s; the index stores times exactly).
fn open_pvd(
    folder: &mut RunFolder,
    relative: &str,
    resumed_at: Option<f64>,
) -> Result<PvdIndex, Failure> {
    let path = folder.claim(relative).map_err(folder_failure)?;
    match resumed_at {
        Some(time) if path.exists() => {
            let mut index = PvdIndex::open(&path).map_err(|e| Failure::run(e.to_string()))?;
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

/// `impacts.csv` and `impacts-summary.csv` of a run folder, and the names of the contact kinds.
struct ImpactTables {
    histograms: PathBuf,
    summary: PathBuf,
    kinds: Vec<String>,
}

impl ImpactTables {
    /// Writes the world's impact statistics (since the start of the run) over both files.
    fn write<L: ForceLaw>(&self, world: &World<L>) -> Result<(), Failure> {
        write_impacts(
            &self.histograms,
            &self.summary,
            world.impacts(),
            &self.kinds,
            world.step_count(),
            world.time(),
        )
        .map_err(|e| io_failure(&self.histograms, e))
    }

    /// The new contacts since the start of the run in words: the total, then each kind's.
    fn summary_line(&self, impacts: &ImpactStatistics) -> String {
        let kinds: Vec<String> = self
            .kinds
            .iter()
            .enumerate()
            .map(|(k, name)| format!("{} {name}", impacts.total_new_contacts(k)))
            .collect();
        format!("{} ({})", impacts.all_new_contacts(), kinds.join(", "))
    }
}

fn save<L: ForceLaw>(world: &mut World<L>, out: &Path, record: &RunRecord) -> Result<(), Failure> {
    let state = world.snapshot().map_err(|e| Failure::run(e.to_string()))?;
    save_run_checkpoint(out, &state, record).map_err(|e| Failure::run(e.to_string()))
}

/// Progress on a terminal (a bar with simulated time, steps per second, time left, particles) or,
/// when not on a terminal, a plain line every 10 % of the run. The rate and the time left are
/// measured from the steps of this process only (a resumed run's earlier steps took no time
/// here).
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
                ProgressStyle::with_template("{bar:30} {percent:>3}% {msg} [{elapsed_precise}]")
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
        let left = human_time(time_left(self.total, self.first, step, elapsed));
        match &self.bar {
            Some(bar) => {
                bar.set_position(step);
                bar.set_message(format!(
                    "t = {time:.4} s, {rate:.0} steps/s, {left} left, {} particles",
                    self.particles
                ));
            }
            None if step >= self.next_report => {
                say!(
                    "step {step}/{} (t = {time:.4} s): {rate:.0} steps/s, {left} left, {} particles",
                    self.total,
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

/// Seconds left to reach step `total` at the rate of this process (`step - first` steps in
/// `elapsed` s): the steps before `first`, done by an earlier process, took no time here.
fn time_left(total: u64, first: u64, step: u64, elapsed: f64) -> f64 {
    let rate = step.saturating_sub(first) as f64 / elapsed.max(1e-9);
    total.saturating_sub(step) as f64 / rate.max(1e-9)
}

/// The particles of `world` in words: "720 spheres", or "420 clumps of 1680 spheres and 0 free
/// spheres".
fn particle_summary<L: ForceLaw>(world: &World<L>) -> String {
    let spheres = world.particles().len();
    let clumps = world.clumps().len();
    if clumps == 0 {
        return count(spheres, "sphere");
    }
    let free = world.body_count() - clumps;
    format!(
        "{} of {} and {}",
        count(clumps, "clump"),
        count(spheres - free, "sphere"),
        count(free, "free sphere")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_worlds_step_on_one_thread_and_large_ones_on_every_core() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        assert_eq!(auto_threads(0), 1);
        assert_eq!(auto_threads(SPHERES_PER_THREAD - 1), 1);
        assert_eq!(auto_threads(2 * SPHERES_PER_THREAD), 2.min(cores));
        assert_eq!(auto_threads(1_000_000), cores);
    }

    #[test]
    fn time_left_counts_only_this_process_s_steps() {
        // Resumed at step 50 000 of 100 000; 10 000 steps in 20 s since: 40 000 left at
        // 500 steps/s is 80 s (not the 20 s that 60 000 steps in 20 s would give).
        assert_eq!(time_left(100_000, 50_000, 60_000, 20.0), 80.0);
        assert_eq!(time_left(100_000, 0, 100_000, 20.0), 0.0);
    }

    #[test]
    fn outputs_fall_on_the_step_grid_and_continue_after_a_resume() {
        // Every 1 ms with dt = 12.354 us: the steps nearest to each millisecond.
        let dt = 12.354e-6;
        let mut from_start = Schedule::new(Some(1e-3), dt, None);
        let due: Vec<u64> = (0..400).filter(|&s| from_start.due(s)).collect();
        let expected: Vec<u64> = (0..5)
            .map(|m| (m as f64 * 1e-3 / dt).round() as u64)
            .collect();
        assert_eq!(due, expected);
        // Resumed at an output step, at the step after, and between outputs: the same sequence
        // goes on, the output at the resume step itself is not repeated.
        for resumed in [expected[2], expected[2] + 1, expected[2] + 40] {
            let mut after = Schedule::new(Some(1e-3), dt, Some(resumed));
            let next: Vec<u64> = (resumed..400).filter(|&s| after.due(s)).collect();
            let want: Vec<u64> = expected.iter().copied().filter(|&s| s > resumed).collect();
            assert_eq!(next, want, "resumed at {resumed}");
        }
        let mut never = Schedule::new(None, dt, None);
        assert!((0..1000).all(|s| !never.due(s)));
    }
}
