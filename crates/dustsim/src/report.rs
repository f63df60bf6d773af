//! `dustsim report`: one self-contained HTML page of a drum run: its parameters, the pictures,
//! the plots of every metric, and the summary beside the source paper's figures.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use dustsim_analysis::analyse::{DrumAnalysis, analyse_drum};
use dustsim_analysis::figures::{DEFAULT_PICTURE_TIMES, PLOT_FILES};
use dustsim_analysis::report::Report;
use dustsim_io::run_folder::RunFolder;
use dustsim_io::scenario::model::{Amount, Scenario, ShapeKind, TemplateSource};
use dustsim_io::scenario::parse_in;

use crate::analyse::write_analysis;
use crate::run::Failure;

/// The report's file in the run folder.
pub const REPORT_FILE: &str = "report.html";

/// Options of `dustsim report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The run folder (finished or stopped).
    dir: PathBuf,
}

/// Writes `DIR/report.html` (and the analysis it shows).
pub fn run(args: &ReportArgs) -> Result<ExitCode, Failure> {
    let analysis = analyse_drum(&args.dir, None).map_err(|e| Failure::input(e.to_string()))?;
    let resolved = args.dir.join("scenario.resolved.toml");
    let source = std::fs::read_to_string(&resolved)
        .map_err(|e| Failure::input(format!("{}: {e}", resolved.display())))?;
    let scenario = parse_in(&source, &args.dir)
        .map_err(|d| Failure::input(d.render(&resolved.display().to_string(), &source)))?
        .0;
    let mut folder = RunFolder::open(&args.dir).map_err(|e| Failure::input(e.to_string()))?;
    let written = write_analysis(&analysis, &mut folder, &DEFAULT_PICTURE_TIMES, None)?;
    let path = folder
        .claim(REPORT_FILE)
        .map_err(|e| Failure::run(e.to_string()))?;
    let name = args
        .dir
        .canonicalize()
        .ok()
        .and_then(|d| d.file_name().map(|n| n.to_string_lossy().to_string()))
        .unwrap_or_else(|| "run".into());
    let report = build(&analysis, &scenario, &name, &args.dir, &written)?;
    report
        .write(&path)
        .map_err(|e| Failure::run(e.to_string()))?;
    say!("wrote {}", path.display());
    Ok(ExitCode::SUCCESS)
}

/// The page of a run.
fn build(
    a: &DrumAnalysis,
    scenario: &Scenario,
    name: &str,
    dir: &Path,
    written: &[PathBuf],
) -> Result<Report, Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::run(e.to_string());
    let mut r = Report::new(format!("Drum test {name}"));
    let d = &a.drum;
    let s = &a.summary;
    r.paragraph(format!(
        "{} particles ({:.2} g) in a drum of {:.0} mm by {:.0} mm with {} vanes of {:.0} mm, \
         turning at {:.2} rpm from t = {} s; {} frames to t = {:.2} s. Angles are measured about \
         the axis from the bottom (6 o'clock) in the direction of rotation; every metric is \
         defined in docs/drum-test.md.",
        a.header.bodies(),
        1e3 * a.header.mass.iter().sum::<f64>(),
        2e3 * d.radius,
        1e3 * d.length,
        d.vane_angles.len(),
        1e3 * d.vane_height,
        d.speed * 60.0 / std::f64::consts::TAU,
        d.start,
        a.metrics.len(),
        s.last_time
    ));

    // Parameters.
    let sim = &scenario.simulation;
    r.parameter(
        "drum inner diameter",
        format!("{:.1}", 2e3 * d.radius),
        "mm",
    )
    .parameter("drum length", format!("{:.1}", 1e3 * d.length), "mm")
    .parameter("vanes", d.vane_angles.len(), "")
    .parameter("vane height", format!("{:.1}", 1e3 * d.vane_height), "mm")
    .parameter(
        "drum speed",
        format!("{:.3}", d.speed * 60.0 / std::f64::consts::TAU),
        "rpm",
    )
    .parameter("drum starts", d.start, "s")
    .parameter("duration", sim.duration, "s")
    .parameter("contact law", format!("{:?}", sim.contact.law), "")
    .parameter("rolling resistance", sim.contact.rolling.name(), "")
    .parameter("seed", sim.seed, "");
    for (k, fill) in scenario.fills.iter().enumerate() {
        let (shape_name, shape) = &scenario.shapes[fill.shape];
        let kind = match &shape.kind {
            ShapeKind::Sphere { radius, .. } => format!("sphere of {:.2} mm", 2e3 * radius),
            ShapeKind::Clump(c) => match &c.source {
                TemplateSource::Named(t) => format!("clump {t}"),
                TemplateSource::File(f) => format!("clump from {}", f.display()),
                TemplateSource::Cylinder { spheres, .. } => {
                    format!("clump of {spheres} spheres fitted to a cylinder")
                }
            },
        };
        let amount = match fill.amount {
            Amount::Count(n) => format!("{n} particles"),
            Amount::Mass(m) => format!("{:.2} g", 1e3 * m),
            Amount::BulkVolume {
                volume,
                bulk_density,
            } => format!("{:.1} cm^3 at {bulk_density} kg/m^3", 1e6 * volume),
        };
        r.parameter(
            format!("{} ({})", fill.label(k), shape_name),
            format!("{kind}, {amount}"),
            "",
        );
    }
    for (i, j, p) in &scenario.interactions {
        let pair = format!("{}-{}", scenario.materials[*i].0, scenario.materials[*j].0);
        r.parameter(
            format!("{pair} restitution / friction / rolling friction"),
            format!(
                "{} / {} / {}",
                p.restitution, p.friction, p.rolling_friction
            ),
            "",
        );
    }
    for (m, mat) in &scenario.materials {
        r.parameter(
            format!("{m} density / shear modulus / Poisson ratio"),
            format!(
                "{} / {:e} / {}",
                mat.density, mat.shear_modulus, mat.poisson_ratio
            ),
            "kg/m^3 / Pa / -",
        );
    }

    // Summary beside the paper.
    let placement = a.header.groups.first().map(String::as_str).unwrap_or("");
    let heap_at_an_end = placement == "front" || placement == "end";
    let time = |t: Option<f64>| t.unwrap_or(f64::NAN);
    r.summary(
        "discharge starts",
        s.discharge_start_angle.mean,
        "deg",
        Some("96"),
        format!(
            "vane angle where the holdup falls below {:.0} % of the passage's peak; sd {:.1}, {} passages; the paper: first pellets leave at about 96 deg (sample along the length)",
            100.0 * a.settings.discharge_start,
            s.discharge_start_angle.std_dev,
            s.discharge_start_angle.n
        ),
    )
    .summary(
        "vane empty",
        s.discharge_empty_angle.mean,
        "deg",
        Some("132"),
        format!(
            "below {:.0} % of the peak; sd {:.1}; the paper: all gone by about 132 deg",
            100.0 * a.settings.discharge_empty,
            s.discharge_empty_angle.std_dev
        ),
    )
    .summary(
        "time between discharges",
        s.discharge_interval.mean,
        "s",
        Some("1.875"),
        "the vane period 15 s / 8; the paper: about every 2 s",
    )
    .summary(
        "coverage 50 % after",
        time(s.coverage_50),
        "s",
        None,
        if heap_at_an_end {
            "time after the drum starts; the paper gives when spreading starts (13.5-15.5 s), not a share"
        } else {
            "time after the drum starts"
        },
    )
    .summary(
        "coverage 90 % after",
        time(s.coverage_90),
        "s",
        Some(if heap_at_an_end { "31.5-35.5" } else { "5" }),
        if heap_at_an_end {
            "time after the drum starts; the paper: full vane length covered at 31.5-35.5 s for a front or end heap (54-56 s for its 3-sphere model)"
        } else {
            "time after the drum starts; the paper: full vanes by about 5 s for a middle heap or a sample along the length"
        },
    )
    .summary(
        "bed centre-of-mass angle",
        s.bed_centre_angle.mean,
        "deg",
        None,
        "mean while the drum turns at full speed",
    )
    .summary(
        "bed surface angle",
        s.bed_surface_angle.mean,
        "deg",
        None,
        "dynamic angle of the free surface, mean over the frames where it can be fitted",
    )
    .summary(
        "in flight",
        100.0 * s.in_flight.mean,
        "%",
        None,
        "share of particles touching nothing, mean while turning",
    )
    .summary(
        "drive torque",
        1e3 * s.drive_torque.mean,
        "mN m",
        None,
        "on the sample about the axis, mean over each complete revolution after the ramp",
    )
    .summary(
        "energy dissipated per revolution",
        1e3 * s.dissipated_per_revolution.mean,
        "mJ",
        None,
        format!(
            "drive work less the change of the sample's kinetic and potential energy; {} revolutions",
            s.dissipated_per_revolution.n
        ),
    );

    for c in &a.collisions.types {
        r.summary(
            format!("new contacts, {}", c.name),
            c.rate_per_particle,
            "1/s",
            None,
            format!(
                "per particle and second while the drum turns ({} in all)",
                c.new_contacts
            ),
        );
    }
    let find = |suffix: &str| {
        written
            .iter()
            .find(|p| p.to_string_lossy().ends_with(suffix))
    };
    r.section("Pictures");
    if let Some(sheet) = find("pictures/sheet.png") {
        r.figure_file(sheet, "The drum along its axis (seen from the front end), particles coloured by speed, at the times above.")
            .map_err(|e| fail(&e))?;
    }
    for (prefix, caption) in [
        (
            "axial-group",
            "Along the axis, coloured by starting location, at the last frame.",
        ),
        (
            "top-speed",
            "From above (front end at the left), coloured by speed, at the last frame.",
        ),
    ] {
        if let Some(last) = written.iter().rfind(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with(prefix))
        }) {
            r.figure_file(last, caption).map_err(|e| fail(&e))?;
        }
    }
    r.section("Vanes");
    let plot = |name: &str| dir.join(name);
    r.figure_file(
        &plot(PLOT_FILES[0]),
        "Vane holdup against the vane's angle, one line per complete passage.",
    )
    .map_err(|e| fail(&e))?;
    r.figure_file(
        &plot(PLOT_FILES[1]),
        "The angles at which each passage starts to discharge and is empty.",
    )
    .map_err(|e| fail(&e))?;
    r.section("Spreading along the drum");
    r.figure_file(
        &plot(PLOT_FILES[2]),
        "Share of the 10 mm bins along the drum that hold at least 1 % of the particles.",
    )
    .map_err(|e| fail(&e))?;
    r.figure_file(
        &plot(PLOT_FILES[3]),
        "Mean and standard deviation of the particles' axial position.",
    )
    .map_err(|e| fail(&e))?;
    r.section("The bed");
    r.figure_file(
        &plot(PLOT_FILES[4]),
        "The bed's centre-of-mass angle and the slope of its free surface.",
    )
    .map_err(|e| fail(&e))?;
    r.figure_file(&plot(PLOT_FILES[5]), "Share of the particles in flight.")
        .map_err(|e| fail(&e))?;
    r.section("The drive");
    r.figure_file(
        &plot(PLOT_FILES[6]),
        "Torque the drum exerts on the sample about its axis.",
    )
    .map_err(|e| fail(&e))?;
    Ok(r)
}
