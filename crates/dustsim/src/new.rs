//! `dustsim new`: writes a commented scenario file to start from.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use crate::run::{EXIT_BAD_INPUT, Failure};

/// A scenario template.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Template {
    /// Pellets dropped onto a steel plate (restitution).
    DropTest,
    /// Spheres poured into a cylinder (packing, bulk density).
    PouredBed,
    /// Spheres in a rotating drum (analytic cylinder, no vanes).
    RotatingDrum,
    /// The EN 15051 drum with its eight vanes (a generated mesh).
    En15051Drum,
    /// The EN 15051 drum with the sample as 4-sphere pellets (rigid clumps).
    En15051Pellets,
    /// The EN 15051 dustiness test: the drum as a tester (metrics), a 35 cm^3 pellet sample
    /// heaped at the front, settled, 4 rpm for 60 s.
    En15051Test,
    /// The translating-tube slump test (angle of repose, heap profile): a 60 mm tube filled
    /// to 180 mm, trimmed flat, lifted at 7 mm/s; the run ends when the heap is at rest.
    SlumpTest,
    /// The loose-poured bulk density test: pellets poured through a hopper into a 1000 ml
    /// cylinder, struck off level with the rim; bulk density and solid fraction.
    BulkDensityTest,
    /// The tilting plate test: pellets at rest on a steel plate tilted at 2 deg/s; the angle
    /// at which each starts to roll or slide.
    TiltingPlateTest,
}

impl Template {
    /// The template's text.
    pub fn text(self) -> &'static str {
        match self {
            Template::DropTest => include_str!("../../../examples/drop-test/scenario.toml"),
            Template::PouredBed => include_str!("../../../examples/poured-bed/scenario.toml"),
            Template::RotatingDrum => include_str!("../../../examples/rotating-drum/scenario.toml"),
            Template::En15051Drum => include_str!("../../../examples/en15051-drum/scenario.toml"),
            Template::En15051Pellets => {
                include_str!("../../../examples/en15051-pellets/scenario.toml")
            }
            Template::En15051Test => include_str!("../../../examples/en15051-test/scenario.toml"),
            Template::SlumpTest => include_str!("../../../examples/slump-test/scenario.toml"),
            Template::BulkDensityTest => {
                include_str!("../../../examples/bulk-density-test/scenario.toml")
            }
            Template::TiltingPlateTest => {
                include_str!("../../../examples/tilting-plate-test/scenario.toml")
            }
        }
    }

    fn file_name(self) -> &'static str {
        match self {
            Template::DropTest => "drop-test.toml",
            Template::PouredBed => "poured-bed.toml",
            Template::RotatingDrum => "rotating-drum.toml",
            Template::En15051Drum => "en15051-drum.toml",
            Template::En15051Pellets => "en15051-pellets.toml",
            Template::En15051Test => "en15051-test.toml",
            Template::SlumpTest => "slump-test.toml",
            Template::BulkDensityTest => "bulk-density-test.toml",
            Template::TiltingPlateTest => "tilting-plate-test.toml",
        }
    }
}

/// Options of `dustsim new`.
#[derive(Debug, Args)]
pub struct NewArgs {
    /// Which template.
    #[arg(value_enum)]
    template: Template,
    /// File to write (default: `<template>.toml` here; `-`: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the file if it exists.
    #[arg(long)]
    force: bool,
}

/// Writes the template.
pub fn run(args: &NewArgs) -> Result<ExitCode, Failure> {
    if args.out.as_deref() == Some(std::path::Path::new("-")) {
        use std::io::Write;
        return match std::io::stdout().write_all(args.template.text().as_bytes()) {
            Ok(()) => Ok(ExitCode::SUCCESS),
            // A closed pipe (`| head`) has taken what it wanted.
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(ExitCode::SUCCESS),
            Err(e) => Err(Failure {
                code: 1,
                message: format!("cannot write the template to standard output: {e}"),
            }),
        };
    }
    let path = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(args.template.file_name()));
    if path.exists() && !args.force {
        return Err(Failure {
            code: EXIT_BAD_INPUT,
            message: format!(
                "{} exists; choose another --out or pass --force",
                path.display()
            ),
        });
    }
    std::fs::write(&path, args.template.text()).map_err(|e| Failure {
        code: 1,
        message: format!("cannot write {}: {e}", path.display()),
    })?;
    tell!(
        "wrote {}; run it with: dustsim run {}",
        path.display(),
        path.display()
    );
    Ok(ExitCode::SUCCESS)
}
