//! dustsim: DEM simulation of rotating-drum dustiness testers and their calibration tests.
//!
//! The only crate that prints and owns `main`. Exit codes: 0 success, 1 a run failed,
//! 2 bad input or usage (clap's own usage errors also exit with 2), 130 a run interrupted by
//! Ctrl-C or SIGTERM after writing its checkpoint.

/// Writes a line to standard error, ignoring failures: a closed terminal or pipe must never stop
/// a simulation (the `eprintln!` macro panics then).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// Writes to standard error without a line end, ignoring failures.
macro_rules! say_raw {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($arg)*);
    }};
}

/// Writes a line to standard output, ignoring failures (`dustsim check | head -1` must not panic).
macro_rules! tell {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

mod analyse;
mod bench;
mod calibrate;
mod export;
mod frames;
mod new;
mod report;
mod run;
mod runner;
mod study;
mod validate;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// dustsim: discrete element simulation of dustiness testers.
#[derive(Debug, Parser)]
#[command(version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scenario file: progress on the terminal, ParaView files, CSV and checkpoints in the
    /// output folder.
    ///
    /// Examples:
    ///   dustsim run                                  (the built-in drop test)
    ///   dustsim run examples/poured-bed/scenario.toml --out runs/bed
    ///   dustsim run drum.toml --out runs/drum --force
    #[command(verbatim_doc_comment)]
    Run(run::RunArgs),
    /// Validate a scenario file and print the derived figures (particle count, time step,
    /// Rayleigh time, steps, estimated run time from a trial that lets a poured fill settle)
    /// without running it.
    ///
    /// Example:
    ///   dustsim check examples/rotating-drum/scenario.toml
    #[command(verbatim_doc_comment)]
    Check(run::CheckArgs),
    /// Continue a stopped run from its last checkpoint (or extend a finished one with --until).
    ///
    /// Example:
    ///   dustsim resume runs/bed
    #[command(verbatim_doc_comment)]
    Resume(run::ResumeArgs),
    /// Recompute a drum run's metrics from its frames (vane holdup and discharge angles, axial
    /// spreading and coverage times, the bed), optionally with other thresholds; writes the
    /// tables into DIR/analysis.
    ///
    /// Examples:
    ///   dustsim analyse runs/front
    ///   dustsim analyse runs/front --discharge-start 0.8
    #[command(verbatim_doc_comment)]
    Analyse(analyse::AnalyseArgs),
    /// Write a self-contained HTML page of a drum run (parameters, pictures, plots, the summary
    /// beside the source paper's figures) as DIR/report.html, viewable offline.
    ///
    /// Example:
    ///   dustsim report runs/front
    #[command(verbatim_doc_comment)]
    Report(report::ReportArgs),
    /// Run a grid of scenarios (any scenario keys as axes: placements, shape models,
    /// friction...) as independent single-threaded runs, as many at once as there are cores;
    /// finished runs are skipped, stopped ones resumed. Writes study.csv, study.md and contact
    /// sheets.
    ///
    /// Examples:
    ///   dustsim study examples/drum-study/study.toml
    ///   dustsim study study.toml --list
    #[command(verbatim_doc_comment)]
    Study(study::StudyArgs),
    /// Fit scenario parameters (friction, rolling friction, restitution...) to measured
    /// bench-test results: runs an initial design and refinement rounds of the tests,
    /// fits response surfaces, and reports the fitted values with standard errors, each
    /// target's residual, the sensitivity table and which parameters the targets leave loose.
    /// A stopped calibration continues where it was.
    ///
    /// Example:
    ///   dustsim calibrate examples/calibration-fit/calibration.toml
    #[command(verbatim_doc_comment)]
    Calibrate(calibrate::CalibrateArgs),
    /// Write a scenario's mesh walls (generated drums, meshes from files) as STL files.
    ///
    /// Example:
    ///   dustsim export examples/en15051-drum/scenario.toml --out geometry
    #[command(verbatim_doc_comment)]
    Export(export::ExportArgs),
    /// Write a commented scenario file to start from.
    ///
    /// Examples:
    ///   dustsim new rotating-drum
    ///   dustsim new poured-bed --out my-bed.toml
    #[command(verbatim_doc_comment)]
    New(new::NewArgs),
    /// Measure throughput (particle-steps per second) of the engine's benchmark cases, or of
    /// any scenario stepped as `dustsim run` steps it.
    ///
    /// Each built-in case is a settled bed or a turning drum of polyethylene spheres or
    /// pellets (the bed, drum and pellet cases: Hertz-Mindlin with constant directional torque
    /// in the relative form; the cases of the real tests, en15051-*, slump-3500: the source
    /// paper's materials and rolling form), timed on 1 thread and on all cores. A scenario (or
    /// a run folder's checkpoint) is timed on each of the thread counts given. Every timing
    /// runs in alternating rounds (each thread count in turn, after measuring how far apart
    /// two threads' cores are) and reports the share of each stage, the spread of the rounds
    /// and whether the results were bitwise the same on every thread count.
    ///
    /// Examples:
    ///   dustsim bench
    ///   dustsim bench --threads 2 --case bed-10k
    ///   dustsim bench --from-checkpoint runs/en15051-test --threads 1,2
    ///   dustsim bench --scenario examples/en15051-test/scenario.toml --after "1.5 s"
    #[command(verbatim_doc_comment)]
    Bench(bench::BenchArgs),
    /// Run the validation cases and compare each with its analytic or published answer.
    ///
    /// Examples:
    ///   dustsim validate
    ///   dustsim validate --write docs/validation.md
    #[command(verbatim_doc_comment)]
    Validate(validate::ValidateArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::run(&args),
        Command::Check(args) => run::check(&args),
        Command::Resume(args) => run::resume(&args),
        Command::New(args) => new::run(&args),
        Command::Export(args) => export::run(&args),
        Command::Analyse(args) => analyse::run(&args),
        Command::Report(args) => report::run(&args),
        Command::Study(args) => study::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Validate(args) => {
            validate::run(&args).map_err(|message| run::Failure { code: 1, message })
        }
    };
    match result {
        Ok(code) => code,
        Err(failure) => {
            say!("error: {}", failure.message);
            ExitCode::from(failure.code)
        }
    }
}
