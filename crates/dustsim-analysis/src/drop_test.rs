//! The drop test (restitution): bodies dropped onto a level plate; from the frames, each
//! body's drop height, its first rebound's height, and e = sqrt(rebound height / drop height),
//! as the source paper measures it; the mean and spread over all drops and over the rebounds
//! that stay near-vertical without spin. Files: `analysis/result.json`, `analysis/drops.csv`,
//! the plot `analysis/drop-heights.png`.
//!
//! Definitions (docs/calibration.md): a body's *height* is that of its lowest point (its
//! lowest sphere's bottom) above the plate; the *drop height* is its height in the first
//! frame; the *rebound* is the first frame after the body started moving up again (after its
//! first impact) at which its centre of mass stops rising, and the *rebound height* its height
//! there (refined to the vertex of the parabola through the centre's heights at the three
//! frames around it); a rebound is *near-vertical without spin* when, at its top, the horizontal speed is
//! below `selection` times the take-off speed sqrt(2 g h) and the spin (from the change of
//! orientation between the frames around the top) times the body's bounding radius is below
//! the same share of it (the spin recorded in the frames; in files of format 1, which have
//! none, a clump's from the change of orientation between the frames around the top, and for
//! spheres only the horizontal speed selects).

use std::path::Path;

use dustsim_core::math::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::analyse::AnalysisError;
use crate::frames::{Frame, FramesHeader};
use crate::laboratory::{TestResult, open_test, png};
use crate::plot::{Axis, LinePlot};
use crate::raster::{Image, PictureError};

/// The drop test as the analysis sees it: the plate and the selection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DropSpec {
    /// A point on the plate, m.
    pub plate: [f64; 3],
    /// Unit vector up (the plate's normal, against gravity).
    pub up: [f64; 3],
    /// Gravitational acceleration, m/s^2.
    pub gravity: f64,
    /// The share of the take-off speed below which the horizontal speed and the spin at the
    /// top of a rebound count as near-vertical without spin.
    pub selection: f64,
    /// The run's seed.
    pub seed: u64,
}

/// One body's drop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Drop {
    /// The body's index.
    pub body: usize,
    /// Drop height, m.
    pub drop_height: f64,
    /// Rebound height, m (None: no rebound top in the frames).
    pub rebound_height: Option<f64>,
    /// Time of the rebound's top, s.
    pub rebound_time: Option<f64>,
    /// sqrt(rebound height / drop height).
    pub restitution: Option<f64>,
    /// Horizontal speed at the top, m/s.
    pub horizontal_speed: Option<f64>,
    /// Spin at the top times the bounding radius, m/s (None for spheres).
    pub spin_speed: Option<f64>,
    /// Whether the rebound is near-vertical without spin.
    pub selected: bool,
}

/// Mean and sample standard deviation of some values, with their count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Stats {
    /// Number of values.
    pub n: usize,
    /// Mean.
    pub mean: Option<f64>,
    /// Sample standard deviation (n - 1).
    pub sd: Option<f64>,
}

impl Stats {
    fn of(v: &[f64]) -> Self {
        let n = v.len();
        let mean = (n > 0).then(|| v.iter().sum::<f64>() / n as f64);
        let sd = mean
            .filter(|_| n > 1)
            .map(|m| (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
        Self { n, mean, sd }
    }
}

/// The files a drop test's analysis writes, relative to the run folder.
pub const DROP_FILES: [&str; 3] = [
    "analysis/result.json",
    "analysis/drops.csv",
    "analysis/drop-heights.png",
];

/// The drop test of one run.
#[derive(Debug, Clone)]
pub struct DropAnalysis {
    /// The test.
    pub spec: DropSpec,
    /// Every body's drop.
    pub drops: Vec<Drop>,
    /// Restitution over every rebound.
    pub all: Stats,
    /// Restitution over the near-vertical rebounds without spin.
    pub selected: Stats,
    /// Each body's height over time (s, m), for the plot.
    pub heights: Vec<Vec<(f64, f64)>>,
    /// Particle-particle contacts that began during the run (bodies that met each other).
    pub meetings: u64,
}

/// The lowest point's height above the plate of body `b` in `frame`, m.
fn height(header: &FramesHeader, spec: &DropSpec, frame: &Frame, b: usize) -> f64 {
    let up = DVec3::from_array(spec.up);
    let plate = DVec3::from_array(spec.plate);
    header
        .spheres_of(b, frame.position[b], frame.orientation[b])
        .map(|(x, r)| (x - plate).dot(up) - r)
        .fold(f64::INFINITY, f64::min)
}

/// The angle of the rotation from `a` to `b`, rad.
fn angle_between(a: DQuat, b: DQuat) -> f64 {
    let d = (b * a.conjugate()).normalize();
    2.0 * d.w.abs().min(1.0).acos()
}

/// The drop test of frames `frames` described by `header`.
pub fn drops_of(header: &FramesHeader, spec: &DropSpec, frames: &[Frame]) -> DropAnalysis {
    let up = DVec3::from_array(spec.up);
    let mut drops = Vec::new();
    let mut heights = Vec::new();
    for b in 0..header.bodies() {
        let present: Vec<&Frame> = frames
            .iter()
            .filter(|f| f.position[b].is_finite())
            .collect();
        heights.push(
            present
                .iter()
                .map(|f| (f.time, height(header, spec, f, b)))
                .collect(),
        );
        let Some(first) = present.first() else {
            continue;
        };
        let drop_height = height(header, spec, first, b);
        let vz = |f: &Frame| f.velocity[b].dot(up);
        // The first frame moving up after having moved down (the first impact), then the
        // first frame after it whose centre is not higher than the previous one: the top is
        // the previous frame.
        let down = present.iter().position(|f| vz(f) < 0.0);
        let rising = down.and_then(|d| (d..present.len()).find(|&k| vz(present[k]) > 0.0));
        let top = rising.and_then(|r| {
            (r + 1..present.len())
                .find(|&k| present[k].position[b].dot(up) <= present[k - 1].position[b].dot(up))
                .map(|k| k - 1)
        });
        let mut drop = Drop {
            body: b,
            drop_height,
            rebound_height: None,
            rebound_time: None,
            restitution: None,
            horizontal_speed: None,
            spin_speed: None,
            selected: false,
        };
        if let Some(k) = top {
            let f = present[k];
            // The top between frames: the vertex of the parabola through the centre's heights
            // at the three frames around it (free flight under gravity; frames equally spaced).
            let y = |j: usize| present[j].position[b].dot(up);
            let vertex = if k + 1 < present.len() {
                let curvature = y(k + 1) - 2.0 * y(k) + y(k - 1);
                if curvature < 0.0 {
                    -(y(k + 1) - y(k - 1)).powi(2) / (8.0 * curvature)
                } else {
                    0.0
                }
            } else {
                0.0
            };
            let h = height(header, spec, f, b) + vertex;
            let v = f.velocity[b];
            let horizontal = (v - v.dot(up) * up).length();
            let take_off = (2.0 * spec.gravity * h.max(0.0)).sqrt();
            let shape = &header.shapes[header.shape[b] as usize];
            let reach = header
                .spheres_of(b, DVec3::ZERO, DQuat::IDENTITY)
                .map(|(x, r)| x.length() + r)
                .fold(0.0, f64::max);
            // The spin: recorded in the frames (format 2), or for a clump from the change of
            // orientation between the frames around the top.
            let spin = if header.angular_velocity {
                Some(f.angular_velocity[b].length() * reach)
            } else {
                (!shape.sphere && k > 0 && k + 1 < present.len()).then(|| {
                    let (before, after) = (present[k - 1], present[k + 1]);
                    let dt = after.time - before.time;
                    angle_between(before.orientation[b], after.orientation[b]) / dt * reach
                })
            };
            drop.rebound_height = Some(h);
            drop.rebound_time = Some(f.time);
            drop.restitution = (drop_height > 0.0).then(|| (h.max(0.0) / drop_height).sqrt());
            drop.horizontal_speed = Some(horizontal);
            drop.spin_speed = spin;
            drop.selected = horizontal < spec.selection * take_off
                && spin.is_none_or(|s| s < spec.selection * take_off);
        }
        drops.push(drop);
    }
    let all: Vec<f64> = drops.iter().filter_map(|d| d.restitution).collect();
    let chosen: Vec<f64> = drops
        .iter()
        .filter(|d| d.selected)
        .filter_map(|d| d.restitution)
        .collect();
    DropAnalysis {
        spec: spec.clone(),
        all: Stats::of(&all),
        selected: Stats::of(&chosen),
        drops,
        heights,
        meetings: frames
            .last()
            .and_then(|f| f.impacts.first().copied())
            .unwrap_or(0),
    }
}

/// The drop test of the run folder `dir`.
pub fn analyse_drop(dir: &Path) -> Result<DropAnalysis, AnalysisError> {
    let (mut reader, spec) = open_test(dir, |h| h.drop.clone(), "drop")?;
    let frames = reader.read_all()?;
    Ok(drops_of(&reader.header, &spec, &frames))
}

impl DropAnalysis {
    /// What may make the result wrong.
    pub fn warnings(&self) -> Vec<String> {
        let missing = self
            .drops
            .iter()
            .filter(|d| d.rebound_height.is_none())
            .count();
        let mut out = Vec::new();
        if self.meetings > 0 {
            out.push(format!(
                "bodies met each other ({} particle-particle contacts began): those drops are not single drops (place them farther apart)",
                self.meetings
            ));
        }
        if missing > 0 {
            out.push(format!(
                "{missing} of {} bodies have no rebound top in the frames (run longer, or frames_every shorter)",
                self.drops.len()
            ));
        }
        out
    }

    /// `result.json`.
    pub fn result_json(&self) -> String {
        let json = serde_json::json!({
            "test": "drop",
            "seed": self.spec.seed,
            "values": {
                "restitution_mean": self.all.mean,
                "restitution_sd": self.all.sd,
                "rebounds": self.all.n,
                "selected_restitution_mean": self.selected.mean,
                "selected_restitution_sd": self.selected.sd,
                "selected_rebounds": self.selected.n,
                "drop_height_mean": Stats::of(&self.drops.iter().map(|d| d.drop_height).collect::<Vec<_>>()).mean,
            },
            "units": {
                "restitution_mean": "1", "restitution_sd": "1", "rebounds": "count",
                "selected_restitution_mean": "1", "selected_restitution_sd": "1",
                "selected_rebounds": "count", "drop_height_mean": "m",
            },
            "definitions": {
                "height": "the height of the body's lowest point (its lowest sphere's bottom) above the plate",
                "drop_height": "the height in the first frame",
                "rebound_height": "the height at the top of the first rebound: the last frame at which the centre of mass still rises, after it first moved up again following its first impact",
                "restitution": "sqrt(rebound height / drop height); mean and sample standard deviation over the bodies",
                "selected": "rebounds whose horizontal speed, and spin times bounding radius, at the top are below `selection` times the take-off speed sqrt(2 g rebound height)",
            },
            "settings": self.spec,
            "warnings": self.warnings(),
        });
        serde_json::to_string_pretty(&json).unwrap_or_default() + "\n"
    }

    /// `drops.csv`, one row per body.
    pub fn drops_csv(&self) -> String {
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:e}"));
        let mut out = String::from(
            "body,drop_height_m,rebound_height_m,rebound_time_s,restitution,horizontal_speed_m_s,spin_speed_m_s,selected\n",
        );
        for d in &self.drops {
            out.push_str(&format!(
                "{},{:e},{},{},{},{},{},{}\n",
                d.body,
                d.drop_height,
                opt(d.rebound_height),
                opt(d.rebound_time),
                opt(d.restitution),
                opt(d.horizontal_speed),
                opt(d.spin_speed),
                d.selected as u8
            ));
        }
        out
    }

    /// Every body's height over time.
    pub fn plot(&self) -> Result<Image, PictureError> {
        let title = match self.all.mean {
            Some(e) => format!(
                "Drop test: e = {e:.3} over {} rebounds ({} selected)",
                self.all.n, self.selected.n
            ),
            None => "Drop test: no rebound".into(),
        };
        let mut plot = LinePlot::new(title, Axis::new("time", "s"), Axis::new("height", "mm"));
        for (b, series) in self.heights.iter().enumerate().take(40) {
            plot = plot.series(
                format!("body {b}"),
                series.iter().map(|(t, h)| (*t, 1e3 * h)),
            );
        }
        plot.render()
    }
}

impl TestResult for DropAnalysis {
    fn outputs(&self) -> Result<Vec<(&'static str, Vec<u8>)>, AnalysisError> {
        Ok(vec![
            (DROP_FILES[0], self.result_json().into_bytes()),
            (DROP_FILES[1], self.drops_csv().into_bytes()),
            (DROP_FILES[2], png(self.plot())?),
        ])
    }

    fn summary_text(&self) -> String {
        let f = |s: &Stats| match (s.mean, s.sd) {
            (Some(m), Some(sd)) => format!("{m:.4} (sd {sd:.4}, {} rebounds)", s.n),
            (Some(m), None) => format!("{m:.4} ({} rebound)", s.n),
            _ => "none".into(),
        };
        let mut out = format!(
            "drop test: restitution {}; near-vertical without spin {}",
            f(&self.all),
            f(&self.selected)
        );
        for w in self.warnings() {
            out.push_str(&format!("\nwarning: {w}"));
        }
        out
    }
}
