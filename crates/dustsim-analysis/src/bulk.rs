//! The loose-poured bulk density test: the particles poured into a container, struck off level
//! with its rim, weighed. From a run folder's last frame: the bulk density (mass of the bodies
//! whose centre lies inside the container / its volume), the solid fraction, and the solid
//! fraction in horizontal slices of the container (wall and floor effects, a void left by the
//! strike-off); the files `analysis/result.json`, `analysis/packing-profile.csv`, the plot
//! `analysis/packing-profile.png` and the picture `analysis/container.png`.

use std::collections::BTreeMap;
use std::path::Path;

use dustsim_core::math::DVec3;
use serde::{Deserialize, Serialize};

use crate::analyse::AnalysisError;
use crate::frames::{Frame, FramesHeader};
use crate::laboratory::{TestResult, last_frame, open_test, png};
use crate::plot::{Axis, LinePlot};
use crate::raster::{Image, PictureError};
use crate::render::{SideView, side_view};

/// The bulk density test as the analysis sees it: the container.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BulkSpec {
    /// Centre of the container's floor, m.
    pub base: [f64; 3],
    /// Unit vector up the container's axis.
    pub up: [f64; 3],
    /// Inner radius, m.
    pub radius: f64,
    /// Height of the rim above the floor, m.
    pub height: f64,
    /// Inside volume, m^3 (of the polygonal mesh).
    pub volume: f64,
    /// Time after which the test may be complete (the last removal, the strike-off), s.
    pub complete_after: f64,
    /// Thickness of the slices of the packing profile, m.
    pub slice: f64,
    /// The run's seed, recorded with the result.
    pub seed: u64,
}

impl BulkSpec {
    fn up(&self) -> DVec3 {
        DVec3::from_array(self.up).normalize()
    }

    /// Whether a body centred at `x` (m) is inside the container.
    pub fn holds(&self, x: DVec3) -> bool {
        let up = self.up();
        let d = x - DVec3::from_array(self.base);
        let h = d.dot(up);
        (0.0..=self.height).contains(&h) && (d - h * up).length() <= self.radius
    }

    /// Whether the test is over at time `t` (s) for bodies (centre, speed; m, m/s): after the
    /// strike-off, every body inside the container slower than `at_rest` (m/s).
    pub fn complete(
        &self,
        t: f64,
        bodies: impl Iterator<Item = (DVec3, f64)>,
        at_rest: f64,
    ) -> bool {
        if t <= self.complete_after {
            return false;
        }
        let mut done = true;
        for (x, speed) in bodies {
            done &= !self.holds(x) || speed < at_rest;
        }
        done
    }
}

/// The files a bulk density test's analysis writes, relative to the run folder.
pub const BULK_FILES: [&str; 4] = [
    "analysis/result.json",
    "analysis/packing-profile.csv",
    "analysis/packing-profile.png",
    "analysis/container.png",
];

/// Volume of a sphere of radius `r` centred at height `c` between the heights `a` < `b`, m^3.
pub fn sphere_slab_volume(c: f64, r: f64, a: f64, b: f64) -> f64 {
    let (lo, hi) = ((a - c).max(-r), (b - c).min(r));
    if hi <= lo {
        return 0.0;
    }
    // Integral of pi (r^2 - z^2) dz.
    let f = |z: f64| std::f64::consts::PI * (r * r * z - z * z * z / 3.0);
    f(hi) - f(lo)
}

/// The bulk density test of one run.
#[derive(Debug, Clone)]
pub struct BulkAnalysis {
    /// The frames' header.
    pub header: FramesHeader,
    /// The test.
    pub spec: BulkSpec,
    /// The frame analysed (the last).
    pub frame: Frame,
    /// Bodies inside the container.
    pub bodies: usize,
    /// Their mass, kg.
    pub mass: f64,
    /// Their volume (volume-equivalent spheres), m^3.
    pub solid_volume: f64,
    /// Bulk density, kg/m^3.
    pub bulk_density: f64,
    /// Solid fraction.
    pub solid_fraction: f64,
    /// Mean density of the particles inside, kg/m^3.
    pub particle_density: f64,
    /// The solid fraction per slice: (slice centre above the floor, m; solid fraction).
    pub profile: Vec<(f64, f64)>,
    /// Largest speed of a body inside, m/s.
    pub max_speed: f64,
}

/// The bulk density test of the run folder `dir` (its last frame).
pub fn analyse_bulk(dir: &Path) -> Result<BulkAnalysis, AnalysisError> {
    let (mut reader, spec) = open_test(dir, |h| h.bulk.clone(), "bulk density")?;
    let frame = last_frame(&mut reader)?;
    Ok(bulk_of(reader.header, spec, frame))
}

/// The bulk density test of one frame.
pub fn bulk_of(header: FramesHeader, spec: BulkSpec, frame: Frame) -> BulkAnalysis {
    let inside: Vec<usize> = (0..header.bodies())
        .filter(|&b| frame.position[b].is_finite() && spec.holds(frame.position[b]))
        .collect();
    let volume_of = |b: usize| std::f64::consts::PI / 6.0 * header.size[b].powi(3);
    let mass: f64 = inside.iter().map(|&b| header.mass[b]).sum();
    let solid_volume: f64 = inside.iter().map(|&b| volume_of(b)).sum();
    let max_speed = inside
        .iter()
        .map(|&b| frame.velocity[b].length())
        .fold(0.0, f64::max);
    // Slices: each body's spheres cut exactly, scaled to the body's own volume (a clump's
    // members overlap).
    let slices = ((spec.height / spec.slice).round() as usize).max(1);
    let thickness = spec.height / slices as f64;
    let mut solid = vec![0.0; slices];
    let up = spec.up();
    let base = DVec3::from_array(spec.base);
    for &b in &inside {
        let spheres: Vec<(f64, f64)> = header
            .spheres_of(b, frame.position[b], frame.orientation[b])
            .map(|(x, r)| ((x - base).dot(up), r))
            .collect();
        let members: f64 = spheres
            .iter()
            .map(|(_, r)| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
            .sum();
        let scale = volume_of(b) / members;
        for (k, slot) in solid.iter_mut().enumerate() {
            let (a, top) = (k as f64 * thickness, (k + 1) as f64 * thickness);
            *slot += scale
                * spheres
                    .iter()
                    .map(|&(c, r)| sphere_slab_volume(c, r, a, top))
                    .sum::<f64>();
        }
    }
    let slice_volume = spec.volume / spec.height * thickness;
    let profile = solid
        .iter()
        .enumerate()
        .map(|(k, v)| ((k as f64 + 0.5) * thickness, v / slice_volume))
        .collect();
    BulkAnalysis {
        bodies: inside.len(),
        bulk_density: mass / spec.volume,
        solid_fraction: solid_volume / spec.volume,
        particle_density: if solid_volume > 0.0 {
            mass / solid_volume
        } else {
            0.0
        },
        mass,
        solid_volume,
        profile,
        max_speed,
        header,
        spec,
        frame,
    }
}

impl BulkAnalysis {
    /// What may make the result wrong.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.frame.time <= self.spec.complete_after {
            out.push(format!(
                "the last frame (t = {:.2} s) is before the strike-off at {:.2} s",
                self.frame.time, self.spec.complete_after
            ));
        }
        if self.max_speed > crate::slump::AT_REST_SPEED {
            out.push(format!(
                "a body in the container still moves at {:.3} m/s at t = {:.2} s: it may not have settled (run longer)",
                self.max_speed, self.frame.time
            ));
        }
        out
    }

    /// `result.json`.
    pub fn result_json(&self) -> String {
        let values = serde_json::json!({
            "bulk_density": self.bulk_density,
            "solid_fraction": self.solid_fraction,
            "mass": self.mass,
            "container_volume": self.spec.volume,
            "bodies": self.bodies,
            "particle_density": self.particle_density,
        });
        let units = BTreeMap::from([
            ("bulk_density", "kg/m^3"),
            ("solid_fraction", "1"),
            ("mass", "kg"),
            ("container_volume", "m^3"),
            ("bodies", "count"),
            ("particle_density", "kg/m^3"),
        ]);
        let definitions = BTreeMap::from([
            (
                "inside",
                "a body is inside when its centre (a clump's centre of mass) lies within the container's radius and between its floor and rim",
            ),
            (
                "bulk_density",
                "the mass of the bodies inside divided by the container's inside volume",
            ),
            (
                "solid_fraction",
                "the volume of the bodies inside (volume-equivalent spheres) divided by the container's inside volume",
            ),
            (
                "particle_density",
                "the mass of the bodies inside divided by their volume",
            ),
            (
                "packing_profile",
                "per horizontal slice, the volume of the inside bodies' spheres within it (cut exactly, a clump's scaled to its own volume) divided by the slice's volume",
            ),
        ]);
        let json = serde_json::json!({
            "test": "bulk-density",
            "time_s": self.frame.time,
            "seed": self.spec.seed,
            "values": values,
            "units": units,
            "definitions": definitions,
            "settings": self.spec,
            "warnings": self.warnings(),
        });
        serde_json::to_string_pretty(&json).unwrap_or_default() + "\n"
    }

    /// `packing-profile.csv`: `height_m,solid_fraction` per slice.
    pub fn profile_csv(&self) -> String {
        let mut out = String::from("height_m,solid_fraction\n");
        for (h, f) in &self.profile {
            out.push_str(&format!("{h:e},{f:e}\n"));
        }
        out
    }

    /// The packing profile plot (height up the y axis).
    pub fn plot(&self) -> Result<Image, PictureError> {
        LinePlot::new(
            format!(
                "Bulk density {:.1} kg/m^3, solid fraction {:.3}",
                self.bulk_density, self.solid_fraction
            ),
            Axis::new("solid fraction", ""),
            Axis::new("height above the floor", "mm"),
        )
        .series("slices", self.profile.iter().map(|(h, f)| (*f, 1e3 * h)))
        .series(
            "whole container",
            [0.0, self.spec.height].map(|h| (self.solid_fraction, 1e3 * h)),
        )
        .render()
    }

    /// The picture of the container from the side.
    pub fn picture(&self) -> Result<Image, PictureError> {
        let up = self.spec.up();
        let base = DVec3::from_array(self.spec.base);
        let view = SideView {
            centre: base + 0.6 * self.spec.height * up,
            up,
            depth: up.any_orthonormal_vector(),
            width: 4.0 * self.spec.radius,
            height: 1.6 * self.spec.height,
            width_px: 800,
            floor: Some(base.dot(up)),
        };
        side_view(
            &self.header,
            &self.frame,
            &view,
            &format!(
                "Bulk density test at t = {:.2} s: {:.1} kg/m^3",
                self.frame.time, self.bulk_density
            ),
        )
    }
}

impl TestResult for BulkAnalysis {
    fn outputs(&self) -> Result<Vec<(&'static str, Vec<u8>)>, AnalysisError> {
        Ok(vec![
            (BULK_FILES[0], self.result_json().into_bytes()),
            (BULK_FILES[1], self.profile_csv().into_bytes()),
            (BULK_FILES[2], png(self.plot())?),
            (BULK_FILES[3], png(self.picture())?),
        ])
    }

    fn summary_text(&self) -> String {
        let mut out = format!(
            "bulk density test at t = {:.2} s: {:.1} kg/m^3, solid fraction {:.4} ({} bodies, {:.4e} kg in {:.4e} m^3)",
            self.frame.time,
            self.bulk_density,
            self.solid_fraction,
            self.bodies,
            self.mass,
            self.spec.volume
        );
        for w in self.warnings() {
            out.push_str(&format!("\nwarning: {w}"));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sphere_cut_into_slabs_keeps_its_volume() {
        let r = 2e-3;
        let whole = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let cuts = [-1.0, 0.0101, 0.0112, 0.0125, 1.0];
        let sum: f64 = cuts
            .windows(2)
            .map(|w| sphere_slab_volume(0.0115, r, w[0], w[1]))
            .sum();
        assert!((sum / whole - 1.0).abs() < 1e-12);
        // The half below the centre.
        assert!((sphere_slab_volume(0.0, r, -1.0, 0.0) / whole - 0.5).abs() < 1e-12);
        assert_eq!(sphere_slab_volume(0.0, r, 0.01, 0.02), 0.0);
    }

    #[test]
    fn inside_means_between_floor_and_rim_within_the_radius() {
        let spec = BulkSpec {
            base: [0.1, 0.0, 0.0],
            up: [0.0, 0.0, 1.0],
            radius: 0.05,
            height: 0.1,
            volume: 1e-3,
            complete_after: 1.0,
            slice: 0.01,
            seed: 1,
        };
        assert!(spec.holds(DVec3::new(0.14, 0.0, 0.05)));
        assert!(!spec.holds(DVec3::new(0.16, 0.0, 0.05)));
        assert!(!spec.holds(DVec3::new(0.1, 0.0, 0.101)));
        assert!(!spec.complete(0.5, std::iter::empty(), 0.01));
        assert!(spec.complete(1.5, [(DVec3::new(0.3, 0.0, 0.0), 1.0)].into_iter(), 0.01));
        assert!(!spec.complete(1.5, [(DVec3::new(0.1, 0.0, 0.05), 1.0)].into_iter(), 0.01));
    }
}
