//! The analysis of a run folder: its frames turned into the drum metrics, written as tables
//! under `analysis/` (`metrics.csv`, `discharge.csv`, `axial.csv`, `summary.json`). The same
//! code runs at the end of a run and in `dustsim analyse`, so the two always agree.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::collisions::{Collisions, QUANTITIES, collisions};
use crate::drum::{FrameMetrics, frame_metrics};
use crate::energy::{DriveSeries, Revolution, read_drive, revolutions};
use crate::frames::{Frame, FramesError, FramesHeader, FramesReader};
use crate::tester::{DrumSpec, MetricSettings};
use crate::timeline::{DrumSummary, Passage, Spread, discharges, summarise};

/// The folder of a run's analysis, inside the run folder.
pub const ANALYSIS_DIR: &str = "analysis";
/// The frames file of a run folder.
pub const FRAMES_FILE: &str = "frames.bin";

/// Problems analysing a run.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The frames cannot be read.
    #[error(transparent)]
    Frames(#[from] FramesError),
    /// A file cannot be written.
    #[error("{path}: {source}")]
    Write {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// The run has nothing to analyse.
    #[error("{0}")]
    Nothing(String),
}

/// The drum metrics of a whole run.
#[derive(Debug, Clone, PartialEq)]
pub struct DrumAnalysis {
    /// The frames' header.
    pub header: FramesHeader,
    /// The drum.
    pub drum: DrumSpec,
    /// The thresholds used.
    pub settings: MetricSettings,
    /// The metrics of each frame.
    pub metrics: Vec<FrameMetrics>,
    /// Every complete discharge.
    pub passages: Vec<Passage>,
    /// The summary.
    pub summary: DrumSummary,
    /// The drive over time (empty without `timeseries.csv`).
    pub drive: DriveSeries,
    /// The complete revolutions after the ramp.
    pub revolutions: Vec<Revolution>,
    /// New contacts by contact type while the drum turned, and their spectra.
    pub collisions: Collisions,
}

/// What `summary.json` holds: the summary with the thresholds that produced it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SummaryFile {
    /// The thresholds.
    pub settings: MetricSettings,
    /// Number of frames analysed.
    pub frames: u64,
    /// Number of particles.
    pub particles: usize,
    /// Total sample mass, kg.
    pub sample_mass: f64,
    /// The results.
    pub summary: DrumSummary,
    /// Every complete discharge.
    pub passages: Vec<Passage>,
    /// New contacts per contact type while the drum turned, and their spectra.
    #[serde(default)]
    pub collisions: Collisions,
}

/// Reads every frame of a run folder.
pub fn read_frames(dir: &Path) -> Result<(FramesHeader, Vec<Frame>), AnalysisError> {
    let mut reader = FramesReader::open(&dir.join(FRAMES_FILE))?;
    let frames = reader.read_all()?;
    Ok((reader.header.clone(), frames))
}

/// The drum metrics of a run folder's frames, with `settings` (None: the run's own).
pub fn analyse_drum(
    dir: &Path,
    settings: Option<MetricSettings>,
) -> Result<DrumAnalysis, AnalysisError> {
    let mut reader = FramesReader::open(&dir.join(FRAMES_FILE))?;
    let header = reader.header.clone();
    let Some(drum) = header.drum.clone() else {
        return Err(AnalysisError::Nothing(format!(
            "{}: the run has no drum tester (add a [tester] section naming the drum)",
            dir.display()
        )));
    };
    if reader.is_empty() {
        return Err(AnalysisError::Nothing(format!(
            "{}: {FRAMES_FILE} holds no frame yet",
            dir.display()
        )));
    }
    let settings = settings.unwrap_or(header.metrics);
    // Frame by frame: a long run's frames need not fit in memory at once.
    let mut frame = Frame::default();
    let mut metrics = Vec::with_capacity(reader.len() as usize);
    for k in 0..reader.len() {
        reader.read_into(k, &mut frame)?;
        metrics.push(frame_metrics(&frame, &header, &drum, &settings));
    }
    let passages = discharges(&metrics, &drum, &settings);
    let mut summary = summarise(&metrics, &passages, &drum);
    // The drive, when the run's time series is there; the potential energy from the frames.
    let drive = read_drive(dir, &drum).unwrap_or_default();
    let potential = |t: f64| {
        metrics
            .iter()
            .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
            .map_or(0.0, |m| m.potential_energy)
    };
    let revolutions = revolutions(&drive, &drum, potential);
    summary.drive_torque = Spread::of(revolutions.iter().map(|r| r.mean_torque));
    summary.drive_work_per_revolution = Spread::of(revolutions.iter().map(|r| r.drive_work));
    summary.dissipated_per_revolution = Spread::of(revolutions.iter().map(|r| r.dissipated));
    let collisions = collisions(dir, &header.impact_kinds, &metrics, header.bodies(), &drum);
    Ok(DrumAnalysis {
        header,
        drum,
        settings,
        metrics,
        passages,
        summary,
        drive,
        revolutions,
        collisions,
    })
}

fn write(path: &Path, text: &str) -> Result<(), AnalysisError> {
    // Written beside and renamed, so that a reader never sees half a file.
    let temporary = path.with_extension("partial");
    std::fs::write(&temporary, text)
        .and_then(|()| std::fs::rename(&temporary, path))
        .map_err(|source| AnalysisError::Write {
            path: path.display().to_string(),
            source,
        })
}

/// The tables [`DrumAnalysis::write_tables`] writes, relative to the run folder.
pub const TABLE_FILES: [&str; 7] = [
    "analysis/metrics.csv",
    "analysis/discharge.csv",
    "analysis/axial.csv",
    "analysis/summary.json",
    "analysis/revolutions.csv",
    "analysis/collisions.csv",
    "analysis/impact-spectra.csv",
];

/// The column names of `metrics.csv` for a drum of `vanes` vanes.
pub fn metrics_columns(vanes: usize) -> Vec<String> {
    let mut c: Vec<String> = [
        "time_s",
        "time_since_drum_start_s",
        "drum_angle_deg",
        "axial_mean_m",
        "axial_std_m",
        "coverage",
        "bed_centre_angle_deg",
        "bed_surface_angle_deg",
        "in_flight_share",
        "held_mass_kg",
    ]
    .map(String::from)
    .to_vec();
    for k in 0..vanes {
        c.push(format!("vane{k}_angle_deg"));
        c.push(format!("vane{k}_holdup_kg"));
        c.push(format!("vane{k}_holdup_count"));
    }
    c
}

impl DrumAnalysis {
    /// Writes the tables into `dir/analysis/`; returns the files written.
    pub fn write_tables(&self, dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
        let out = dir.join(ANALYSIS_DIR);
        std::fs::create_dir_all(&out).map_err(|source| AnalysisError::Write {
            path: out.display().to_string(),
            source,
        })?;
        let mut written = Vec::new();
        let vanes = self.drum.vane_angles.len();

        let mut t = metrics_columns(vanes).join(",");
        t.push('\n');
        for m in &self.metrics {
            let held: f64 = m.holdup.iter().map(|h| h.mass).sum();
            let _ = write!(
                t,
                "{},{},{},{},{},{},{},{},{},{}",
                m.time,
                m.time - self.drum.start,
                m.drum_angle.to_degrees(),
                m.axial.mean,
                m.axial.std_dev,
                m.axial.coverage,
                m.bed.centre_angle.to_degrees(),
                m.bed.surface_angle.to_degrees(),
                m.bed.in_flight,
                held
            );
            for h in &m.holdup {
                let _ = write!(t, ",{},{},{}", h.angle.to_degrees(), h.mass, h.count);
            }
            t.push('\n');
        }
        let path = dir.join(TABLE_FILES[0]);
        write(&path, &t)?;
        written.push(path);

        let mut t = String::from(
            "vane,turn,peak_holdup_kg,peak_angle_deg,start_time_s,start_angle_deg,empty_time_s,empty_angle_deg\n",
        );
        for p in &self.passages {
            let _ = writeln!(
                t,
                "{},{},{},{},{},{},{},{}",
                p.vane,
                p.turn,
                p.peak_mass,
                p.peak_angle,
                p.start_time,
                p.start_angle,
                p.empty_time,
                p.empty_angle
            );
        }
        let path = dir.join(TABLE_FILES[1]);
        write(&path, &t)?;
        written.push(path);

        let bin = self.settings.axial_bin;
        let mut t = String::from("time_s,bin_from_m,bin_to_m,mass_kg,count\n");
        for m in &self.metrics {
            for (k, (mass, count)) in m.axial.mass.iter().zip(&m.axial.count).enumerate() {
                let to = ((k + 1) as f64 * bin).min(self.drum.length);
                let _ = writeln!(t, "{},{},{},{},{}", m.time, k as f64 * bin, to, mass, count);
            }
        }
        let path = dir.join(TABLE_FILES[2]);
        write(&path, &t)?;
        written.push(path);

        let mut t = String::from(
            "revolution,from_s,to_s,drive_work_J,energy_change_J,dissipated_J,mean_drive_torque_Nm\n",
        );
        for r in &self.revolutions {
            let _ = writeln!(
                t,
                "{},{},{},{},{},{},{}",
                r.number, r.from, r.to, r.drive_work, r.energy_change, r.dissipated, r.mean_torque
            );
        }
        let path = dir.join(TABLE_FILES[4]);
        write(&path, &t)?;
        written.push(path);

        let mut t =
            String::from("contact_type,new_contacts,per_particle_per_second_1_per_s,below_range\n");
        for c in &self.collisions.types {
            let _ = writeln!(
                t,
                "{},{},{},{}",
                c.name, c.new_contacts, c.rate_per_particle, c.below_range
            );
        }
        let path = dir.join(TABLE_FILES[5]);
        write(&path, &t)?;
        written.push(path);
        let mut t = String::from("contact_type,quantity,bin_low,bin_high,count\n");
        for c in &self.collisions.types {
            for (quantity, edges, counts) in [
                (QUANTITIES[0], &c.speed_edges, &c.speed_counts),
                (QUANTITIES[1], &c.energy_edges, &c.energy_counts),
            ] {
                for (k, n) in counts.iter().enumerate() {
                    let _ = writeln!(t, "{},{quantity},{},{},{n}", c.name, edges[k], edges[k + 1]);
                }
            }
        }
        let path = dir.join(TABLE_FILES[6]);
        write(&path, &t)?;
        written.push(path);

        let file = SummaryFile {
            settings: self.settings,
            frames: self.metrics.len() as u64,
            particles: self.header.bodies(),
            sample_mass: self.header.mass.iter().sum(),
            summary: self.summary.clone(),
            passages: self.passages.clone(),
            collisions: self.collisions.clone(),
        };
        let path = dir.join(TABLE_FILES[3]);
        let json = serde_json::to_string_pretty(&file).expect("the summary serialises");
        write(&path, &json)?;
        written.push(path);
        Ok(written)
    }
}
