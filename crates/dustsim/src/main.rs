//! dustsim: DEM simulation of rotating-drum dustiness testers and their calibration tests.
//!
//! The only crate that prints and owns `main`. Exit codes: 0 success, 1 a run failed,
//! 2 bad input or usage (clap's own usage errors also exit with 2).

mod bench;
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
    /// Measure throughput (particle-steps per second) of the engine's benchmark cases.
    ///
    /// Each case is a settled bed of polyethylene spheres (Hertz-Mindlin with constant
    /// directional torque rolling friction) in a steel box, timed on 1 thread and on all cores.
    ///
    /// Examples:
    ///   dustsim bench
    ///   dustsim bench --threads 2 --case bed-10k
    Bench(bench::BenchArgs),
    /// Run the validation cases and compare each with its analytic or published answer.
    ///
    /// Examples:
    ///   dustsim validate
    ///   dustsim validate --write docs/validation.md
    Validate(validate::ValidateArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Bench(args) => bench::run(&args),
        Command::Validate(args) => validate::run(&args),
    };
    match result {
        Ok(code) => code,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(1)
        }
    }
}
