//! `dustsim export`: writes a scenario's mesh walls (generated tester geometry or meshes read
//! from files, in place) as STL files, to inspect them in any CAD viewer.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use dustsim_io::stl::write_stl;

use crate::run::{Failure, load};

/// Options of `dustsim export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Scenario file (TOML).
    file: PathBuf,
    /// Folder for the STL files (default: here).
    #[arg(long, default_value = ".")]
    out: PathBuf,
}

/// Writes `<out>/<geometry name>.stl` for every mesh wall of the scenario.
pub fn run(args: &ExportArgs) -> Result<ExitCode, Failure> {
    let source = std::fs::read_to_string(&args.file).map_err(|e| Failure {
        code: crate::run::EXIT_BAD_INPUT,
        message: format!("cannot read {}: {e}", args.file.display()),
    })?;
    let base = args
        .file
        .parent()
        .map_or(PathBuf::from("."), Path::to_path_buf);
    let scenario = load(&args.file.display().to_string(), &source, &base)?;
    if scenario.meshes.is_empty() {
        tell!(
            "{} has no mesh walls (analytic walls need no STL)",
            args.file.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    std::fs::create_dir_all(&args.out).map_err(|e| Failure {
        code: 1,
        message: format!("cannot create {}: {e}", args.out.display()),
    })?;
    for (name, mesh) in &scenario.meshes {
        let path = args.out.join(format!("{name}.stl"));
        write_stl(&path, &mesh.mesh).map_err(|e| Failure {
            code: 1,
            message: e.to_string(),
        })?;
        tell!(
            "wrote {} ({} triangles, metres)",
            path.display(),
            mesh.mesh.triangles.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}
