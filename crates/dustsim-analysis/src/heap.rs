//! The slump test's heap: its profile (height against radial distance from the tube's axis,
//! averaged around the axis) and the angle of repose fitted to its flank.
//!
//! Definitions (docs/calibration.md):
//! - the floor is the plane through `floor` normal to `up`; a sphere's height is the height of
//!   its top above it, its radial distance the distance of its centre from the tube's axis
//!   (the line through `axis_point` along `up`);
//! - the plane is cut into rings `profile_bin` wide and `sectors` equal sectors; the surface
//!   height of a cell is the highest sphere top in it (zero for an empty cell); the profile at
//!   a ring is the mean over its sectors, with their standard deviation (near the axis a ring
//!   has fewer sectors, so that none is shorter along the ring than the ring is wide:
//!   [`ring_sectors`]);
//! - the heap height H is the profile's largest value; the flank is the run of rings from the
//!   peak outwards whose profile lies between `flank[0]` H and `flank[1]` H (it ends at the
//!   first ring below `flank[0]` H); the angle of repose is atan(-b) of the least-squares line
//!   h = a + b r through the flank's (ring centre, profile) points, with the standard error of
//!   b from the residuals, carried to the angle (d angle = d b / (1 + b^2)).

use dustsim_core::math::DVec3;
use serde::{Deserialize, Serialize};

/// The slump test as the analysis sees it: the floor, the tube, the profile's bins.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlumpSpec {
    /// A point on the floor, m.
    pub floor: [f64; 3],
    /// Unit vector up (normal to the floor, against gravity).
    pub up: [f64; 3],
    /// A point on the tube's axis, m.
    pub axis_point: [f64; 3],
    /// Inner radius of the tube, m.
    pub tube_radius: f64,
    /// Lift speed of the tube, m/s.
    pub lift_speed: f64,
    /// When the lift starts, s.
    pub lift_start: f64,
    /// When it stops, s (None: it goes on).
    #[serde(default)]
    pub lift_stop: Option<f64>,
    /// Width of the profile's rings, m.
    pub profile_bin: f64,
    /// Sectors the rings are cut into.
    pub sectors: u32,
    /// The flank: the shares of the heap height between which the angle is fitted.
    pub flank: [f64; 2],
    /// The run's seed (of its random set-up), recorded with the result.
    #[serde(default)]
    pub seed: u64,
}

impl SlumpSpec {
    fn up(&self) -> DVec3 {
        DVec3::from_array(self.up).normalize()
    }

    /// Height of the tube's lower end above the floor at time `t` (s), m.
    pub fn tube_bottom(&self, t: f64) -> f64 {
        let lifting = t.min(self.lift_stop.unwrap_or(f64::INFINITY)) - self.lift_start;
        (DVec3::from_array(self.axis_point) - DVec3::from_array(self.floor)).dot(self.up())
            + lifting.max(0.0) * self.lift_speed
    }

    /// Whether the test is over at time `t` (s) for spheres (centre, radius, speed; m, m/s):
    /// the lift has begun, the tube's lower end is above every sphere's top, and every sphere
    /// moves slower than `at_rest` (m/s).
    pub fn complete(
        &self,
        t: f64,
        spheres: impl Iterator<Item = (DVec3, f64, f64)>,
        at_rest: f64,
    ) -> bool {
        if t <= self.lift_start {
            return false;
        }
        let bottom = self.tube_bottom(t);
        let floor = DVec3::from_array(self.floor);
        let up = self.up();
        let mut done = true;
        for (x, r, speed) in spheres {
            done &= (x - floor).dot(up) + r < bottom && speed < at_rest;
        }
        done
    }

    /// Height above the floor (m) and radial distance from the axis (m) of point `x`, and its
    /// angle around the axis (rad, in [0, 2 pi)).
    pub fn cylindrical(&self, x: DVec3) -> (f64, f64, f64) {
        let up = self.up();
        let height = (x - DVec3::from_array(self.floor)).dot(up);
        let d = x - DVec3::from_array(self.axis_point);
        let horizontal = d - d.dot(up) * up;
        let u = up.any_orthonormal_vector();
        let v = up.cross(u);
        let angle = dustsim_core::math::portable::atan2(horizontal.dot(v), horizontal.dot(u))
            .rem_euclid(std::f64::consts::TAU);
        (height, horizontal.length(), angle)
    }
}

/// A heap's profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeapProfile {
    /// Centre of each ring, m from the axis.
    pub radius: Vec<f64>,
    /// Mean surface height over the ring's sectors, m.
    pub height: Vec<f64>,
    /// Standard deviation of the surface height over the sectors, m.
    pub spread: Vec<f64>,
    /// Sectors per ring.
    pub sectors: u32,
    /// Ring width, m.
    pub bin: f64,
}

/// The sectors ring `ring` (counting from the axis) is cut into: `sectors`, or fewer near the
/// axis, where each sector's arc would be shorter than the ring is wide (2 pi (ring + 1/2)
/// ring widths around: 3 in the innermost ring, 9 in the next).
pub fn ring_sectors(ring: usize, sectors: usize) -> usize {
    let around = (std::f64::consts::TAU * (ring as f64 + 0.5)).floor() as usize;
    around.clamp(1, sectors.max(1))
}

/// The profile of the spheres `spheres` (centre, radius; m) on the floor of `spec`.
pub fn heap_profile(spheres: impl Iterator<Item = (DVec3, f64)>, spec: &SlumpSpec) -> HeapProfile {
    let sectors = spec.sectors.max(1) as usize;
    let mut cells: Vec<f64> = Vec::new();
    for (x, r) in spheres {
        if !x.is_finite() {
            continue;
        }
        let (h, rho, angle) = spec.cylindrical(x);
        let ring = (rho / spec.profile_bin) as usize;
        let parts = ring_sectors(ring, sectors);
        let sector = ((angle / std::f64::consts::TAU * parts as f64) as usize).min(parts - 1);
        if cells.len() < (ring + 1) * sectors {
            cells.resize((ring + 1) * sectors, 0.0);
        }
        let cell = &mut cells[ring * sectors + sector];
        *cell = cell.max(h + r);
    }
    let rings = cells.len() / sectors;
    let mut profile = HeapProfile {
        radius: Vec::with_capacity(rings),
        height: Vec::with_capacity(rings),
        spread: Vec::with_capacity(rings),
        sectors: sectors as u32,
        bin: spec.profile_bin,
    };
    for (k, ring) in cells.chunks_exact(sectors).enumerate() {
        let ring = &ring[..ring_sectors(k, sectors)];
        let n = ring.len() as f64;
        let mean = ring.iter().sum::<f64>() / n;
        let var = ring.iter().map(|h| (h - mean).powi(2)).sum::<f64>() / n;
        profile
            .radius
            .push((profile.radius.len() as f64 + 0.5) * spec.profile_bin);
        profile.height.push(mean);
        profile.spread.push(var.sqrt());
    }
    profile
}

/// The angle of repose fitted to a profile's flank.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReposeFit {
    /// Angle of repose, degrees.
    pub angle_deg: f64,
    /// Its standard error from the fit's residuals, degrees.
    pub standard_error_deg: f64,
    /// Heap height H (the profile's largest value), m.
    pub heap_height: f64,
    /// Radial distance of the peak ring's centre, m.
    pub peak_radius: f64,
    /// The rings fitted: from and to (centres, m), and how many.
    pub flank_from: f64,
    /// Outer end of the flank (ring centre), m.
    pub flank_to: f64,
    /// Rings in the fit.
    pub rings: usize,
    /// The fitted line h = intercept + slope r: intercept, m.
    pub intercept: f64,
    /// Slope (negative on a heap's flank).
    pub slope: f64,
}

/// Fits the angle of repose to the flank of `profile` between `flank[0]` and `flank[1]` of
/// the heap height (module documentation); an error when fewer than three rings lie there.
pub fn fit_repose(profile: &HeapProfile, flank: [f64; 2]) -> Result<ReposeFit, String> {
    let (peak, heap_height) =
        profile
            .height
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (k, h)| if h > best.1 { (k, h) } else { best },
            );
    if heap_height <= 0.0 {
        return Err("no particle lies on the floor".into());
    }
    let (lo, hi) = (flank[0] * heap_height, flank[1] * heap_height);
    let points: Vec<(f64, f64)> = (peak..profile.height.len())
        .map(|k| (profile.radius[k], profile.height[k]))
        .skip_while(|(_, h)| *h > hi)
        .take_while(|(_, h)| *h >= lo)
        .collect();
    if points.len() < 3 {
        return Err(format!(
            "{} rings of {:.4} m lie on the flank between {} and {} of the heap height {:.4} m; at least 3 are needed (narrower rings, or wider flank shares)",
            points.len(),
            profile.bin,
            flank[0],
            flank[1],
            heap_height
        ));
    }
    let n = points.len() as f64;
    let mean_r = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_h = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mean_r).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mean_r) * (p.1 - mean_h)).sum();
    let slope = sxy / sxx;
    let intercept = mean_h - slope * mean_r;
    let residual: f64 = points
        .iter()
        .map(|p| (p.1 - intercept - slope * p.0).powi(2))
        .sum();
    let slope_error = (residual / (n - 2.0) / sxx).sqrt();
    Ok(ReposeFit {
        angle_deg: (-slope).atan().to_degrees(),
        standard_error_deg: (slope_error / (1.0 + slope * slope)).to_degrees(),
        heap_height,
        peak_radius: profile.radius[peak],
        flank_from: points[0].0,
        flank_to: points[points.len() - 1].0,
        rings: points.len(),
        intercept,
        slope,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(bin: f64) -> SlumpSpec {
        SlumpSpec {
            floor: [0.0; 3],
            up: [0.0, 0.0, 1.0],
            axis_point: [0.01, -0.02, 0.3],
            tube_radius: 0.03,
            lift_speed: 0.007,
            lift_start: 0.0,
            lift_stop: None,
            profile_bin: bin,
            sectors: 8,
            flank: [0.2, 0.8],
            seed: 1,
        }
    }

    /// Spheres of radius `r` on a hexagonal-ish lattice filling a cone of `angle` degrees and
    /// height `height` about the axis of [`spec`].
    fn cone(angle: f64, height: f64, r: f64) -> Vec<(DVec3, f64)> {
        let slope = angle.to_radians().tan();
        let base = height / slope;
        let mut out = Vec::new();
        let d = 2.0 * r;
        let n = (base / d).ceil() as i64 + 1;
        for iz in 0..=((height / d) as i64) {
            for ix in -n..=n {
                for iy in -n..=n {
                    let shift = if iz % 2 == 1 { r } else { 0.0 };
                    let (x, y, z) = (
                        ix as f64 * d + shift,
                        iy as f64 * d + shift,
                        r + iz as f64 * d,
                    );
                    let rho = (x * x + y * y).sqrt();
                    // The sphere's top under the cone's surface.
                    if z + r <= height - slope * rho {
                        out.push((DVec3::new(x + 0.01, y - 0.02, z), r));
                    }
                }
            }
        }
        out
    }

    #[test]
    fn a_cone_of_spheres_gives_its_angle() {
        for angle in [20.0, 30.0, 40.0] {
            let spheres = cone(angle, 0.06, 1e-3);
            let s = spec(4e-3);
            let profile = heap_profile(spheres.into_iter(), &s);
            let fit = fit_repose(&profile, s.flank).unwrap();
            // The surface of spheres follows the cone within a sphere's diameter: the angle
            // within 1.5 degrees, and the fit's error small.
            assert!((fit.angle_deg - angle).abs() < 1.5, "{angle}: {fit:?}");
            assert!(fit.standard_error_deg < 1.0, "{fit:?}");
            assert!((fit.heap_height - 0.06).abs() < 4e-3, "{fit:?}");
            assert!(fit.rings >= 5, "{fit:?}");
        }
    }

    #[test]
    fn the_profile_is_the_mean_of_the_highest_tops_over_the_sectors() {
        let s = spec(0.01);
        // One sphere at 15 mm from the axis (the second ring, eight sectors), top at 12 mm;
        // another lower in the same cell.
        let at = DVec3::new(0.025, -0.02, 0.01);
        let profile = heap_profile([(at, 2e-3), (at - DVec3::Z * 0.005, 2e-3)].into_iter(), &s);
        assert_eq!(profile.height.len(), 2);
        assert_eq!(profile.height[0], 0.0);
        assert!((profile.height[1] - 0.012 / 8.0).abs() < 1e-15);
        assert!((profile.radius[1] - 0.015).abs() < 1e-15);
        let sd = (0.012f64.powi(2) / 8.0 - (0.012f64 / 8.0).powi(2)).sqrt();
        assert!((profile.spread[1] - sd).abs() < 1e-12);
        // The innermost ring has three sectors.
        assert_eq!(ring_sectors(0, 8), 3);
        assert_eq!(ring_sectors(1, 8), 8);
        let centre = DVec3::new(0.012, -0.02, 0.01);
        let inner = heap_profile([(centre, 2e-3)].into_iter(), &s);
        assert!((inner.height[0] - 0.012 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn too_few_rings_on_the_flank_is_an_error_that_says_why() {
        let s = spec(0.05);
        let profile = heap_profile(cone(30.0, 0.02, 1e-3).into_iter(), &s);
        let e = fit_repose(&profile, s.flank).unwrap_err();
        assert!(e.contains("at least 3"), "{e}");
        let empty = heap_profile(std::iter::empty(), &s);
        assert!(fit_repose(&empty, s.flank).is_err());
    }
}
