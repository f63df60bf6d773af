//! The tilting plate test (wall friction, wall rolling friction): bodies at rest on a plate
//! tilted slowly; from the frames, the plate angle at which each body starts to move, whether
//! it rolls or slides, and tan of the angle. Files: `analysis/result.json`,
//! `analysis/onsets.csv`, the plot `analysis/tilt-displacement.png`.
//!
//! Definitions (docs/calibration.md): a body's *displacement* is how far its centre has moved
//! in the plate's own frame since the tilt began; it *starts to move* at the first frame at
//! which the displacement exceeds `distance`, and its *onset angle* is the plate's tilt angle at
//! that frame. At that frame, with the body's velocity relative to the plate v (the plate's own
//! velocity at the body's centre taken off) and its contact point's velocity relative to the
//! plate c (v plus the body's angular velocity relative to the plate's crossed with the lever
//! from the centre to the lowest point), the body *rolls* when |c| < |v| / 2 and *slides*
//! otherwise. A body that never moves is reported as such, above the largest angle reached.
//! The detection lags the true onset: a body starting from rest at angle theta_c moves
//! `distance` only some time later, while the plate goes on tilting (about half a degree at
//! 2 deg/s and 0.5 mm; less at slower tilts).

use std::path::Path;

use dustsim_core::math::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::analyse::AnalysisError;
use crate::frames::{Frame, FramesHeader};
use crate::laboratory::{TestResult, open_test, png};
use crate::plot::{Axis, LinePlot};
use crate::raster::{Image, PictureError};

/// The tilting plate test as the analysis sees it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TiltSpec {
    /// A point on the tilt axis, m.
    pub pivot: [f64; 3],
    /// Unit tilt axis.
    pub axis: [f64; 3],
    /// The plate's normal before the tilt (unit).
    pub normal: [f64; 3],
    /// Tilt rate, rad/s.
    pub rate: f64,
    /// When the tilt starts, s.
    pub start: f64,
    /// The largest tilt angle, rad.
    pub final_angle: f64,
    /// The displacement in the plate's frame at which a body counts as moving, m.
    pub distance: f64,
    /// The run's seed.
    pub seed: u64,
}

impl TiltSpec {
    /// The tilt angle at time `t`, rad.
    pub fn angle(&self, t: f64) -> f64 {
        (self.rate * (t - self.start)).clamp(0.0, self.final_angle)
    }

    fn rotation(&self, t: f64) -> DQuat {
        DQuat::from_axis_angle(DVec3::from_array(self.axis).normalize(), self.angle(t))
    }

    /// Point `x` (m) at time `t` in the plate's own frame (as it was before the tilt).
    pub fn to_plate(&self, t: f64, x: DVec3) -> DVec3 {
        let pivot = DVec3::from_array(self.pivot);
        pivot + self.rotation(t).inverse() * (x - pivot)
    }

    /// The plate's angular velocity at time `t`, rad/s.
    pub fn angular_velocity(&self, t: f64) -> DVec3 {
        let tilting = t > self.start && self.angle(t) < self.final_angle;
        DVec3::from_array(self.axis).normalize() * if tilting { self.rate } else { 0.0 }
    }
}

/// How a body starts to move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Rolling (its contact point moves slower than half its centre, relative to the plate).
    Rolls,
    /// Sliding.
    Slides,
}

/// One body's onset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Onset {
    /// The body's index.
    pub body: usize,
    /// The onset angle, rad (None: it never moved).
    pub angle: Option<f64>,
    /// Time of the onset, s.
    pub time: Option<f64>,
    /// How it started to move.
    pub mode: Option<Mode>,
    /// |c| / |v| at the onset (0: pure rolling, 1: sliding without turning).
    pub slip_ratio: Option<f64>,
}

/// Mean and spread of onset angles, degrees, and the mean of their tangents.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Angles {
    /// How many.
    pub n: usize,
    /// Mean angle, degrees.
    pub mean_deg: Option<f64>,
    /// Sample standard deviation, degrees.
    pub sd_deg: Option<f64>,
    /// Mean of tan(angle).
    pub mean_tan: Option<f64>,
}

impl Angles {
    fn of(angles: &[f64]) -> Self {
        let n = angles.len();
        let deg: Vec<f64> = angles.iter().map(|a| a.to_degrees()).collect();
        let mean = (n > 0).then(|| deg.iter().sum::<f64>() / n as f64);
        Self {
            n,
            mean_deg: mean,
            sd_deg: mean.filter(|_| n > 1).map(|m| {
                (deg.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
            }),
            mean_tan: (n > 0).then(|| angles.iter().map(|a| a.tan()).sum::<f64>() / n as f64),
        }
    }
}

/// The files a tilting plate test's analysis writes, relative to the run folder.
pub const TILT_FILES: [&str; 3] = [
    "analysis/result.json",
    "analysis/onsets.csv",
    "analysis/tilt-displacement.png",
];

/// The tilting plate test of one run.
#[derive(Debug, Clone)]
pub struct TiltAnalysis {
    /// The test.
    pub spec: TiltSpec,
    /// Every body's onset.
    pub onsets: Vec<Onset>,
    /// All bodies that moved.
    pub all: Angles,
    /// Those that rolled.
    pub rolling: Angles,
    /// Those that slid.
    pub sliding: Angles,
    /// The largest tilt angle in the frames, rad.
    pub largest_angle: f64,
    /// Each body's displacement against the tilt angle (deg, mm), for the plot.
    pub curves: Vec<Vec<(f64, f64)>>,
}

/// The tilting plate test of frames `frames` described by `header`.
pub fn onsets_of(header: &FramesHeader, spec: &TiltSpec, frames: &[Frame]) -> TiltAnalysis {
    let start = frames
        .iter()
        .rposition(|f| f.time <= spec.start)
        .unwrap_or(0);
    let mut onsets = Vec::new();
    let mut curves = Vec::new();
    for b in 0..header.bodies() {
        // A body removed before the tilt began is no part of the test.
        if !frames[start].position[b].is_finite() {
            continue;
        }
        let at_start = spec.to_plate(frames[start].time, frames[start].position[b]);
        let mut onset = Onset {
            body: b,
            angle: None,
            time: None,
            mode: None,
            slip_ratio: None,
        };
        let mut curve = Vec::new();
        for f in &frames[start..] {
            if !f.position[b].is_finite() {
                break;
            }
            let moved = (spec.to_plate(f.time, f.position[b]) - at_start).length();
            curve.push((spec.angle(f.time).to_degrees(), 1e3 * moved));
            if onset.angle.is_none() && moved > spec.distance {
                let plate_spin = spec.angular_velocity(f.time);
                let pivot = DVec3::from_array(spec.pivot);
                let x = f.position[b];
                let v = f.velocity[b] - plate_spin.cross(x - pivot);
                let normal = spec.rotation(f.time) * DVec3::from_array(spec.normal);
                let lowest = header
                    .spheres_of(b, x, f.orientation[b])
                    .map(|(c, r)| c - r * normal)
                    .min_by(|p, q| p.dot(normal).total_cmp(&q.dot(normal)))
                    .unwrap_or(x);
                let c = v + (f.angular_velocity[b] - plate_spin).cross(lowest - x);
                let ratio = c.length() / v.length().max(f64::MIN_POSITIVE);
                onset.angle = Some(spec.angle(f.time));
                onset.time = Some(f.time);
                onset.slip_ratio = Some(ratio);
                onset.mode = Some(if ratio < 0.5 {
                    Mode::Rolls
                } else {
                    Mode::Slides
                });
            }
        }
        curves.push(curve);
        onsets.push(onset);
    }
    let angles = |mode: Option<Mode>| -> Vec<f64> {
        onsets
            .iter()
            .filter(|o| mode.is_none() || o.mode == mode)
            .filter_map(|o| o.angle)
            .collect()
    };
    TiltAnalysis {
        spec: spec.clone(),
        all: Angles::of(&angles(None)),
        rolling: Angles::of(&angles(Some(Mode::Rolls))),
        sliding: Angles::of(&angles(Some(Mode::Slides))),
        largest_angle: frames.last().map_or(0.0, |f| spec.angle(f.time)),
        onsets,
        curves,
    }
}

/// The tilting plate test of the run folder `dir`.
pub fn analyse_tilt(dir: &Path) -> Result<TiltAnalysis, AnalysisError> {
    let (mut reader, spec) = open_test(dir, |h| h.tilt.clone(), "tilting plate")?;
    let frames = reader.read_all()?;
    Ok(onsets_of(&reader.header, &spec, &frames))
}

impl TiltAnalysis {
    /// Bodies that never moved.
    pub fn at_rest(&self) -> usize {
        self.onsets.iter().filter(|o| o.angle.is_none()).count()
    }

    /// What may make the result wrong.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.at_rest() > 0 {
            out.push(format!(
                "{} of {} bodies had not moved by the largest angle reached, {:.1} deg (tilt further or run longer)",
                self.at_rest(),
                self.onsets.len(),
                self.largest_angle.to_degrees()
            ));
        }
        out
    }

    /// `result.json`.
    pub fn result_json(&self) -> String {
        let json = serde_json::json!({
            "test": "tilting-plate",
            "seed": self.spec.seed,
            "values": {
                "onset_angle_mean": self.all.mean_deg,
                "onset_angle_sd": self.all.sd_deg,
                "onset_tan_mean": self.all.mean_tan,
                "moved": self.all.n,
                "rolling_angle_mean": self.rolling.mean_deg,
                "rolling_tan_mean": self.rolling.mean_tan,
                "rolling": self.rolling.n,
                "sliding_angle_mean": self.sliding.mean_deg,
                "sliding_tan_mean": self.sliding.mean_tan,
                "sliding": self.sliding.n,
                "at_rest": self.at_rest(),
                "largest_angle": self.largest_angle.to_degrees(),
            },
            "units": {
                "onset_angle_mean": "degree", "onset_angle_sd": "degree", "onset_tan_mean": "1",
                "moved": "count", "rolling_angle_mean": "degree", "rolling_tan_mean": "1",
                "rolling": "count", "sliding_angle_mean": "degree", "sliding_tan_mean": "1",
                "sliding": "count", "at_rest": "count", "largest_angle": "degree",
            },
            "definitions": {
                "displacement": "how far the body's centre has moved in the plate's own frame since the tilt began",
                "onset_angle": "the plate's tilt angle at the first frame at which the displacement exceeds `distance` (it lags the true onset a little: docs/calibration.md)",
                "rolls": "at the onset, the contact point's velocity relative to the plate is below half the centre's (slip_ratio < 0.5); otherwise the body slides",
                "tan": "the mean of tan(onset angle): the friction (sliding) or rolling resistance (rolling) it measures",
            },
            "settings": self.spec,
            "warnings": self.warnings(),
        });
        serde_json::to_string_pretty(&json).unwrap_or_default() + "\n"
    }

    /// `onsets.csv`, one row per body.
    pub fn onsets_csv(&self) -> String {
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:e}"));
        let mut out = String::from("body,onset_angle_deg,onset_time_s,mode,slip_ratio\n");
        for o in &self.onsets {
            out.push_str(&format!(
                "{},{},{},{},{}\n",
                o.body,
                opt(o.angle.map(f64::to_degrees)),
                opt(o.time),
                match o.mode {
                    Some(Mode::Rolls) => "rolls",
                    Some(Mode::Slides) => "slides",
                    None => "",
                },
                opt(o.slip_ratio)
            ));
        }
        out
    }

    /// Every body's displacement against the plate's angle.
    pub fn plot(&self) -> Result<Image, PictureError> {
        let title = match self.all.mean_deg {
            Some(a) => format!(
                "Tilting plate: onset {a:.1} deg ({} roll, {} slide, {} at rest)",
                self.rolling.n,
                self.sliding.n,
                self.at_rest()
            ),
            None => "Tilting plate: no body moved".into(),
        };
        let mut plot = LinePlot::new(
            title,
            Axis::new("plate angle", "deg"),
            Axis::new("displacement on the plate", "mm"),
        );
        for (b, curve) in self.curves.iter().enumerate().take(40) {
            // Up to 20 mm: the onsets, not the runs down the plate.
            plot = plot.series(
                format!("body {b}"),
                curve.iter().copied().take_while(|(_, d)| *d < 20.0),
            );
        }
        plot.render()
    }
}

impl TestResult for TiltAnalysis {
    fn outputs(&self) -> Result<Vec<(&'static str, Vec<u8>)>, AnalysisError> {
        Ok(vec![
            (TILT_FILES[0], self.result_json().into_bytes()),
            (TILT_FILES[1], self.onsets_csv().into_bytes()),
            (TILT_FILES[2], png(self.plot())?),
        ])
    }

    fn summary_text(&self) -> String {
        let f = |a: &Angles| match (a.mean_deg, a.mean_tan) {
            (Some(m), Some(t)) => format!("{} at {m:.2} deg (tan {t:.4})", a.n),
            _ => "none".into(),
        };
        let mut out = format!(
            "tilting plate: {} bodies moved; rolling {}; sliding {}",
            self.all.n,
            f(&self.rolling),
            f(&self.sliding)
        );
        for w in self.warnings() {
            out.push_str(&format!("\nwarning: {w}"));
        }
        out
    }
}
