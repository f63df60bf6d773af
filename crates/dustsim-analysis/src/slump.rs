//! The slump test's results from a run folder: the heap of the last frame, its profile and
//! angle of repose ([`crate::heap`]), whether the tube had cleared the heap and the bodies had
//! come to rest, and the files: `analysis/result.json`, `analysis/heap-profile.csv`, the plot
//! `analysis/heap-profile.png` (against a measured profile when one is given) and the picture
//! `analysis/heap.png`.

use std::collections::BTreeMap;
use std::path::Path;

use dustsim_core::math::DVec3;
use serde::Serialize;

use crate::analyse::AnalysisError;
use crate::frames::{Frame, FramesHeader};
use crate::heap::{HeapProfile, ReposeFit, SlumpSpec, fit_repose, heap_profile};
use crate::laboratory::{TestResult, last_frame, open_test, png};
use crate::plot::{Axis, LinePlot};
use crate::raster::{Image, PictureError};
use crate::render::{SideView, side_view};

/// The files a slump test's analysis writes, relative to the run folder.
pub const SLUMP_FILES: [&str; 4] = [
    "analysis/result.json",
    "analysis/heap-profile.csv",
    "analysis/heap-profile.png",
    "analysis/heap.png",
];

/// Speed (m/s) below which every body counts as at rest in the last frame.
pub const AT_REST_SPEED: f64 = 0.01;

/// The slump test of one run.
#[derive(Debug, Clone)]
pub struct SlumpAnalysis {
    /// The frames' header.
    pub header: FramesHeader,
    /// The test.
    pub spec: SlumpSpec,
    /// The frame analysed (the last).
    pub frame: Frame,
    /// The heap's profile.
    pub profile: HeapProfile,
    /// The angle of repose, or why it could not be fitted.
    pub fit: Result<ReposeFit, String>,
    /// A measured profile (radial distance, height; m), when given.
    pub measured: Option<Vec<(f64, f64)>>,
    /// Height of the tube's lower end above the floor at the frame, m.
    pub tube_bottom: f64,
    /// Height of the highest sphere top above the floor, m.
    pub heap_top: f64,
    /// Largest body speed in the frame, m/s.
    pub max_speed: f64,
    /// Bodies in the frame (not removed).
    pub bodies: usize,
    /// Their mass, kg.
    pub mass: f64,
}

/// What `result.json` holds.
#[derive(Debug, Clone, Serialize)]
struct ResultFile<'a> {
    test: &'static str,
    time_s: f64,
    seed: u64,
    values: Values,
    units: BTreeMap<&'static str, &'static str>,
    definitions: BTreeMap<&'static str, &'static str>,
    settings: &'a SlumpSpec,
    warnings: Vec<String>,
    fit_error: Option<&'a str>,
}

#[derive(Debug, Clone, Serialize)]
struct Values {
    angle_of_repose: Option<f64>,
    angle_standard_error: Option<f64>,
    heap_height: f64,
    flank_from: Option<f64>,
    flank_to: Option<f64>,
    flank_rings: usize,
    bodies: usize,
    mass: f64,
}

/// Reads a measured profile: one `radial distance, height` pair per line (m), commas or
/// spaces between; a first line that is not numbers (a header) and lines starting with `#`
/// are skipped.
pub fn read_measured_profile(path: &Path) -> Result<Vec<(f64, f64)>, AnalysisError> {
    let text = std::fs::read_to_string(path).map_err(|e| AnalysisError::Write {
        path: path.display().to_string(),
        source: e,
    })?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let numbers: Option<Vec<f64>> = fields.iter().map(|f| f.parse().ok()).collect();
        match numbers {
            Some(v) if v.len() >= 2 && v[0].is_finite() && v[1].is_finite() => {
                out.push((v[0], v[1]))
            }
            _ if k == 0 => continue,
            _ => {
                return Err(AnalysisError::Nothing(format!(
                    "{}:{}: \"{line}\" is not a radial distance and a height in m",
                    path.display(),
                    k + 1
                )));
            }
        }
    }
    if out.is_empty() {
        return Err(AnalysisError::Nothing(format!(
            "{}: no profile points (one \"radial distance, height\" pair per line, m)",
            path.display()
        )));
    }
    Ok(out)
}

/// The slump test of the run folder `dir` (its last frame), with a measured profile.
pub fn analyse_slump(
    dir: &Path,
    measured: Option<Vec<(f64, f64)>>,
) -> Result<SlumpAnalysis, AnalysisError> {
    let (mut reader, spec) = open_test(dir, |h| h.slump.clone(), "slump")?;
    let frame = last_frame(&mut reader)?;
    Ok(slump_of(reader.header, spec, frame, measured))
}

/// The slump test of one frame.
pub fn slump_of(
    header: FramesHeader,
    spec: SlumpSpec,
    frame: Frame,
    measured: Option<Vec<(f64, f64)>>,
) -> SlumpAnalysis {
    let spheres = || {
        (0..header.bodies())
            .filter(|&b| frame.position[b].is_finite())
            .flat_map(|b| header.spheres_of(b, frame.position[b], frame.orientation[b]))
    };
    let profile = heap_profile(spheres(), &spec);
    let fit = fit_repose(&profile, spec.flank);
    let heap_top = spheres()
        .map(|(x, r)| spec.cylindrical(x).0 + r)
        .fold(0.0, f64::max);
    let tube_bottom = spec.tube_bottom(frame.time);
    let present: Vec<usize> = (0..header.bodies())
        .filter(|&b| frame.position[b].is_finite())
        .collect();
    let max_speed = present
        .iter()
        .map(|&b| frame.velocity[b].length())
        .fold(0.0, f64::max);
    let mass = present.iter().map(|&b| header.mass[b]).sum();
    SlumpAnalysis {
        bodies: present.len(),
        mass,
        header,
        spec,
        frame,
        profile,
        fit,
        measured,
        tube_bottom,
        heap_top,
        max_speed,
    }
}

impl SlumpAnalysis {
    /// What may make the result wrong: the tube still holding the heap, bodies still moving.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.tube_bottom < self.heap_top {
            out.push(format!(
                "the tube's lower end ({:.1} mm) is still below the heap's top ({:.1} mm) at t = {:.2} s: the heap is not free yet (run longer)",
                1e3 * self.tube_bottom,
                1e3 * self.heap_top,
                self.frame.time
            ));
        }
        if self.max_speed > AT_REST_SPEED {
            out.push(format!(
                "a body still moves at {:.3} m/s at t = {:.2} s (at rest is below {AT_REST_SPEED} m/s): the heap may still change (run longer)",
                self.max_speed, self.frame.time
            ));
        }
        out
    }

    /// `result.json`: values (SI, angles in degrees), units, definitions, the settings and
    /// seed, warnings.
    pub fn result_json(&self) -> String {
        let fit = self.fit.as_ref().ok();
        let file = ResultFile {
            test: "slump",
            time_s: self.frame.time,
            seed: self.spec.seed,
            values: Values {
                angle_of_repose: fit.map(|f| f.angle_deg),
                angle_standard_error: fit.map(|f| f.standard_error_deg),
                heap_height: fit.map_or(0.0, |f| f.heap_height),
                flank_from: fit.map(|f| f.flank_from),
                flank_to: fit.map(|f| f.flank_to),
                flank_rings: fit.map_or(0, |f| f.rings),
                bodies: self.bodies,
                mass: self.mass,
            },
            units: BTreeMap::from([
                ("angle_of_repose", "degree"),
                ("angle_standard_error", "degree"),
                ("heap_height", "m"),
                ("flank_from", "m"),
                ("flank_to", "m"),
                ("flank_rings", "count"),
                ("bodies", "count"),
                ("mass", "kg"),
            ]),
            definitions: BTreeMap::from([
                (
                    "profile",
                    "per ring of profile_bin about the tube's axis, the mean over its sectors (`sectors`, fewer near the axis: none shorter along the ring than the ring is wide) of the highest sphere top in each (0 where empty), height above the floor",
                ),
                ("heap_height", "the profile's largest value H"),
                (
                    "flank",
                    "the rings from the peak outwards whose profile lies between flank[0] H and flank[1] H, up to the first ring below flank[0] H; flank_from and flank_to are their centres' radial distances",
                ),
                (
                    "angle_of_repose",
                    "atan(-b) of the least-squares line h = a + b r through the flank's (ring centre, profile) points",
                ),
                (
                    "angle_standard_error",
                    "the standard error of b from the fit's residuals (n - 2 degrees of freedom), as an angle: se(b) / (1 + b^2)",
                ),
            ]),
            settings: &self.spec,
            warnings: self.warnings(),
            fit_error: self.fit.as_ref().err().map(String::as_str),
        };
        serde_json::to_string_pretty(&file).unwrap_or_default() + "\n"
    }

    /// `heap-profile.csv`: `radius_m,height_m,height_sd_m,in_fit` per ring.
    pub fn profile_csv(&self) -> String {
        let mut out = String::from("radius_m,height_m,height_sd_m,in_fit\n");
        let fit = self.fit.as_ref().ok();
        for k in 0..self.profile.radius.len() {
            let r = self.profile.radius[k];
            let inside = fit.is_some_and(|f| r >= f.flank_from - 1e-12 && r <= f.flank_to + 1e-12);
            out.push_str(&format!(
                "{:e},{:e},{:e},{}\n",
                r, self.profile.height[k], self.profile.spread[k], inside as u8
            ));
        }
        out
    }

    /// The profile plot: the simulated profile, the fitted flank line, the measured profile.
    pub fn plot(&self) -> Result<Image, PictureError> {
        let title = match &self.fit {
            Ok(f) => format!(
                "Heap profile: angle of repose {:.1} +- {:.1} deg",
                f.angle_deg, f.standard_error_deg
            ),
            Err(_) => "Heap profile (no angle fitted)".to_string(),
        };
        let mm = |v: f64| 1e3 * v;
        let mut plot = LinePlot::new(
            title,
            Axis::new("radial distance", "mm"),
            Axis::new("height", "mm"),
        )
        .series(
            "simulated",
            self.profile
                .radius
                .iter()
                .zip(&self.profile.height)
                .map(|(r, h)| (mm(*r), mm(*h))),
        );
        if let Ok(f) = &self.fit {
            plot = plot.series(
                "fitted flank",
                [f.flank_from, f.flank_to].map(|r| (mm(r), mm(f.intercept + f.slope * r))),
            );
        }
        if let Some(m) = &self.measured {
            plot = plot.series("measured", m.iter().map(|(r, h)| (mm(*r), mm(*h))));
        }
        plot.render()
    }

    /// The picture of the heap from the side.
    pub fn picture(&self) -> Result<Image, PictureError> {
        let up = DVec3::from_array(self.spec.up).normalize();
        let depth = up.any_orthonormal_vector();
        let floor = DVec3::from_array(self.spec.floor);
        let axis = DVec3::from_array(self.spec.axis_point);
        let foot = axis - (axis - floor).dot(up) * up;
        let reach = self
            .profile
            .radius
            .last()
            .map_or(self.spec.tube_radius, |r| r + self.profile.bin)
            .max(self.spec.tube_radius);
        let height = (1.3 * self.heap_top).max(0.5 * reach);
        let view = SideView {
            centre: foot + 0.45 * height * up,
            up,
            depth,
            width: 2.2 * reach,
            height,
            width_px: 1000,
            floor: Some(floor.dot(up)),
        };
        let title = match &self.fit {
            Ok(f) => format!(
                "Slump test at t = {:.2} s: {} bodies, angle of repose {:.1} deg",
                self.frame.time, self.bodies, f.angle_deg
            ),
            Err(_) => format!(
                "Slump test at t = {:.2} s: {} bodies",
                self.frame.time, self.bodies
            ),
        };
        side_view(&self.header, &self.frame, &view, &title)
    }
}

impl TestResult for SlumpAnalysis {
    fn outputs(&self) -> Result<Vec<(&'static str, Vec<u8>)>, AnalysisError> {
        Ok(vec![
            (SLUMP_FILES[0], self.result_json().into_bytes()),
            (SLUMP_FILES[1], self.profile_csv().into_bytes()),
            (SLUMP_FILES[2], png(self.plot())?),
            (SLUMP_FILES[3], png(self.picture())?),
        ])
    }

    fn summary_text(&self) -> String {
        let mut out = match &self.fit {
            Ok(f) => format!(
                "slump test at t = {:.2} s: angle of repose {:.2} deg (standard error {:.2} deg, {} rings from {:.1} to {:.1} mm), heap height {:.1} mm, {} bodies ({:.4e} kg)",
                self.frame.time,
                f.angle_deg,
                f.standard_error_deg,
                f.rings,
                1e3 * f.flank_from,
                1e3 * f.flank_to,
                1e3 * f.heap_height,
                self.bodies,
                self.mass
            ),
            Err(e) => format!(
                "slump test at t = {:.2} s: no angle of repose: {e}",
                self.frame.time
            ),
        };
        for w in self.warnings() {
            out.push_str(&format!("\nwarning: {w}"));
        }
        out
    }
}
