//! `dustsim analyse`: the drum metrics of a run folder recomputed from its frames, with the
//! run's thresholds or others given on the command line.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use dustsim_analysis::analyse::{
    ANALYSIS_DIR, DrumAnalysis, FRAMES_FILE, TABLE_FILES, analyse_drum,
};
use dustsim_analysis::figures::{
    DEFAULT_PICTURE_TIMES, Field, PLOT_FILES, field_picture_files, picture_files, picture_frames,
};
use dustsim_analysis::frames::Frame;
use dustsim_analysis::frames::FramesReader;
use dustsim_analysis::laboratory::{analyse_test, write_outputs};
use dustsim_analysis::slump::read_measured_profile;
use dustsim_analysis::timeline::Spread;
use dustsim_io::run_folder::RunFolder;

use crate::run::Failure;

/// Options of `dustsim analyse`.
#[derive(Debug, Args)]
pub struct AnalyseArgs {
    /// The run folder (written by `dustsim run`, finished or stopped).
    dir: PathBuf,
    /// Held by a vane: tangential speed within this share of the wall's (default: the run's).
    #[arg(long)]
    holdup_speed_tolerance: Option<f64>,
    /// Discharge starts below this share of the passage's peak holdup.
    #[arg(long)]
    discharge_start: Option<f64>,
    /// The vane is empty below this share of the peak.
    #[arg(long)]
    discharge_empty: Option<f64>,
    /// Width of the axial bins, m.
    #[arg(long)]
    axial_bin: Option<f64>,
    /// A bin is covered when it holds at least this share of the particles.
    #[arg(long)]
    coverage_share: Option<f64>,
    /// Times of the pictures, s after the drum's start (the last frame is always drawn).
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_PICTURE_TIMES)]
    pictures_at: Vec<f64>,
    /// Drum: also draw each picture's frame along the axis coloured by this field: `spin`
    /// (angular speed, rad/s), `height` (above the drum's bottom, m) or `axial` (along the
    /// axis from the inlet end, m), as `analysis/pictures/axial-FIELD-t*.png`.
    #[arg(long, value_parser = parse_field)]
    colour_by: Option<Field>,
    /// Slump test: a measured heap profile to plot beside the simulated one (CSV: radial
    /// distance and height per line, m).
    #[arg(long)]
    measured_profile: Option<PathBuf>,
}

/// A `--colour-by` field by its name.
fn parse_field(name: &str) -> Result<Field, String> {
    Field::from_name(name).ok_or_else(|| {
        format!(
            "`{name}` is no field to colour by (one of: {})",
            Field::ALL.map(Field::name).join(", ")
        )
    })
}

/// The laboratory test of the run folder (the slump test with an optional measured profile,
/// the bulk density, drop or tilting plate test): its results written into the folder's
/// `analysis` folder (each file recorded in the manifest first); returns the summary text.
pub fn write_test(folder: &mut RunFolder, measured: Option<&Path>) -> Result<String, Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::run(e.to_string());
    let measured = measured
        .map(read_measured_profile)
        .transpose()
        .map_err(|e| Failure::input(e.to_string()))?;
    let result = analyse_test(folder.dir(), measured).map_err(|e| fail(&e))?;
    let outputs = result.outputs().map_err(|e| fail(&e))?;
    folder.create_dir(ANALYSIS_DIR).map_err(|e| fail(&e))?;
    for (name, _) in &outputs {
        folder.claim(name).map_err(|e| fail(&e))?;
    }
    write_outputs(folder.dir(), outputs).map_err(|e| fail(&e))?;
    Ok(result.summary_text())
}

/// Runs the analysis and prints the summary.
pub fn run(args: &AnalyseArgs) -> Result<ExitCode, Failure> {
    let header = FramesReader::open(&args.dir.join(dustsim_analysis::analyse::FRAMES_FILE))
        .map_err(|e| {
            Failure::input(format!(
                "{e}\n(the run writes frames when its scenario has a [tester] or [calibration] section, or [output] frames_every)"
            ))
        })?
        .header;
    if header.slump.is_some()
        || header.bulk.is_some()
        || header.drop.is_some()
        || header.tilt.is_some()
    {
        let mut folder = RunFolder::open(&args.dir).map_err(|e| Failure::input(e.to_string()))?;
        let text = write_test(&mut folder, args.measured_profile.as_deref())?;
        say!("{text}");
        say!(
            "wrote its files in {}",
            args.dir.join(ANALYSIS_DIR).display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    if args.measured_profile.is_some() {
        return Err(Failure::input(format!(
            "--measured-profile: {} is no slump test",
            args.dir.display()
        )));
    }
    let mut settings = header.metrics;
    let shares = [
        (
            "--holdup-speed-tolerance",
            args.holdup_speed_tolerance,
            &mut settings.holdup_speed_tolerance,
        ),
        (
            "--discharge-start",
            args.discharge_start,
            &mut settings.discharge_start,
        ),
        (
            "--discharge-empty",
            args.discharge_empty,
            &mut settings.discharge_empty,
        ),
        (
            "--coverage-share",
            args.coverage_share,
            &mut settings.coverage_share,
        ),
    ];
    for (flag, given, into) in shares {
        if let Some(x) = given {
            if !(x > 0.0 && x < 1.0) {
                return Err(Failure::input(format!(
                    "{flag} {x}: give a share between 0 and 1"
                )));
            }
            *into = x;
        }
    }
    if let Some(b) = args.axial_bin {
        if b.is_nan() || b <= 0.0 {
            return Err(Failure::input(format!(
                "--axial-bin {b}: give a positive width in m"
            )));
        }
        settings.axial_bin = b;
    }
    if settings.discharge_empty >= settings.discharge_start {
        return Err(Failure::input(format!(
            "the empty share {} is not below the discharge start share {}",
            settings.discharge_empty, settings.discharge_start
        )));
    }
    let analysis =
        analyse_drum(&args.dir, Some(settings)).map_err(|e| Failure::input(e.to_string()))?;
    // The folder is locked while its files are written: a run still writing it refuses.
    let mut folder = RunFolder::open(&args.dir).map_err(|e| Failure::input(e.to_string()))?;
    let written = write_analysis(&analysis, &mut folder, &args.pictures_at, args.colour_by)?;
    say!("{}", summary_text(&analysis));
    say!(
        "wrote {} files in {} (tables, plots, pictures)",
        written.len(),
        args.dir.join(ANALYSIS_DIR).display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Writes the analysis's tables, plots and pictures (of the frames nearest `picture_times`, s
/// after the drum's start, and of the last frame) into the run folder, each recorded in its
/// manifest first.
pub fn write_analysis(
    analysis: &DrumAnalysis,
    folder: &mut RunFolder,
    picture_times: &[f64],
    field: Option<Field>,
) -> Result<Vec<PathBuf>, Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::run(e.to_string());
    let mut times = picture_times.to_vec();
    if let Some(last) = analysis.metrics.last() {
        times.push(last.time - analysis.drum.start);
    }
    let chosen = picture_frames(analysis, &times);
    let mut reader = FramesReader::open(&folder.dir().join(FRAMES_FILE)).map_err(|e| fail(&e))?;
    let frames = chosen
        .iter()
        .map(|&k| {
            let mut f = Frame::default();
            reader.read_into(k as u64, &mut f).map(|()| f)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| fail(&e))?;
    let frame_times: Vec<f64> = frames.iter().map(|f| f.time).collect();
    folder.create_dir(ANALYSIS_DIR).map_err(|e| fail(&e))?;
    folder
        .create_dir(format!("{ANALYSIS_DIR}/pictures"))
        .map_err(|e| fail(&e))?;
    let names: Vec<String> = TABLE_FILES
        .iter()
        .chain(PLOT_FILES.iter())
        .map(|s| s.to_string())
        .chain(picture_files(&frame_times))
        .chain(field.map_or_else(Vec::new, |f| field_picture_files(&frame_times, f)))
        .collect();
    for name in &names {
        folder.claim(name).map_err(|e| fail(&e))?;
    }
    let dir = folder.dir();
    let mut written = analysis.write_tables(dir).map_err(|e| fail(&e))?;
    written.extend(analysis.write_plots(dir).map_err(|e| fail(&e))?);
    written.extend(
        analysis
            .write_pictures(dir, &frames)
            .map_err(|e| fail(&e))?,
    );
    if let Some(field) = field {
        written.extend(
            analysis
                .write_field_pictures(dir, &frames, field)
                .map_err(|e| Failure::input(e.to_string()))?,
        );
    }
    Ok(written)
}

fn spread(s: &Spread, unit: &str, digits: usize) -> String {
    if s.n == 0 {
        return "none".into();
    }
    format!(
        "{:.digits$} {unit} (sd {:.digits$}, n = {})",
        s.mean, s.std_dev, s.n
    )
}

/// The summary in words, a line per result.
pub fn summary_text(a: &DrumAnalysis) -> String {
    let mut text = drum_text(a);
    for c in &a.collisions.types {
        text.push_str(&format!(
            "\nnew contacts {:<18} {:.3} per particle per second ({} while turning)",
            format!("{}:", c.name),
            c.rate_per_particle,
            c.new_contacts
        ));
    }
    text
}

fn drum_text(a: &DrumAnalysis) -> String {
    let s = &a.summary;
    let time = |t: Option<f64>| t.map_or("not reached".into(), |t| format!("{t:.2} s"));
    format!(
        "drum metrics of {} particles ({:.2} g), {} frames to t = {:.2} s (drum started at {:.2} s)\n\
         discharge starts at:   {}\n\
         vane empty at:         {}\n\
         between discharges:    {}\n\
         coverage 50 % after:   {}\n\
         coverage 90 % after:   {}\n\
         coverage first / last: {:.0} % / {:.0} %\n\
         bed centre angle:      {}\n\
         bed surface angle:     {}\n\
         in flight:             {}\n\
         drive torque:          {}\n\
         dissipated per turn:   {}",
        a.header.bodies(),
        1e3 * a.header.mass.iter().sum::<f64>(),
        a.metrics.len(),
        s.last_time,
        s.drum_start,
        spread(&s.discharge_start_angle, "deg", 1),
        spread(&s.discharge_empty_angle, "deg", 1),
        spread(&s.discharge_interval, "s", 3),
        time(s.coverage_50),
        time(s.coverage_90),
        100.0 * s.coverage_first_last.0,
        100.0 * s.coverage_first_last.1,
        spread(&s.bed_centre_angle, "deg", 1),
        spread(&s.bed_surface_angle, "deg", 1),
        spread(&s.in_flight.scaled(100.0), "%", 2),
        spread(&s.drive_torque.scaled(1e3), "mN m", 2),
        spread(&s.dissipated_per_revolution.scaled(1e3), "mJ", 3),
    )
}
