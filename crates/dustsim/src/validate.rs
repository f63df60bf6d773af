//! `dustsim validate`: runs the validation cases and prints (or writes) measured against
//! expected figures.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use dustsim_validation::{CaseReport, Check, Reference, all_cases};

/// Options of `dustsim validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Write the report as Markdown to this file (e.g. docs/validation.md).
    #[arg(long)]
    write: Option<PathBuf>,
}

fn reference_text(check: &Check) -> (String, String) {
    match check.reference {
        Reference::Within {
            expected,
            tolerance,
        } => (
            format!("{expected:.6e}"),
            format!(
                "{:.3} % (limit {} %)",
                100.0 * check.relative_error().unwrap_or(f64::NAN),
                100.0 * tolerance
            ),
        ),
        Reference::Between { low, high } => (format!("[{low}, {high}]"), "in range".into()),
        Reference::Below { limit } => (format!("< {limit:e}"), "below".into()),
    }
}

/// The report as Markdown.
fn markdown(reports: &[CaseReport]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Validation report\n\nMeasured against analytic or published values. Regenerate with\n\
         `cargo run --release -p dustsim -- validate --write docs/validation.md`. The tests in \
         `crates/dustsim-core/tests/` assert the same checks. How much the rolling-resistance \
         form changes the slump test's angle of repose and the drum's spreading times, from \
         study runs (their commands and seeds there): docs/models.md, \"How much the form \
         matters\". The laboratory tests' own checks (slump, bulk density, drop, tilting \
         plate): docs/calibration.md.\n"
    );
    for r in reports {
        let _ = writeln!(
            out,
            "## {} ({})\n\n{}\n\n| quantity | measured | expected | error |\n|---|---|---|---|",
            r.title,
            if r.passes() { "pass" } else { "FAIL" },
            r.description
        );
        for c in &r.checks {
            let (expected, error) = reference_text(c);
            let mark = if c.passes() { "" } else { " **FAIL**" };
            let _ = writeln!(
                out,
                "| {} | {:.6e} | {expected} | {error}{mark} |",
                c.quantity, c.measured
            );
        }
        let _ = writeln!(out);
    }
    out
}

/// Runs every case; exit status 1 when any check fails.
pub fn run(args: &ValidateArgs) -> Result<ExitCode, String> {
    let start = Instant::now();
    let reports = all_cases();
    say!("# all cases ran in {:.1} s", start.elapsed().as_secs_f64());
    for r in &reports {
        tell!("{} {}", if r.passes() { "pass" } else { "FAIL" }, r.title);
        for c in r.failures() {
            tell!(
                "    {}: measured {:.6e}, {:?}",
                c.quantity,
                c.measured,
                c.reference
            );
        }
    }
    if let Some(path) = &args.write {
        std::fs::write(path, markdown(&reports))
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        tell!("wrote {}", path.display());
    }
    Ok(if reports.iter().all(CaseReport::passes) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
