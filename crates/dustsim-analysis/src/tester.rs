//! The drum tester as the analysis sees it: where the drum is, how it turns, where its vanes
//! are, and which walls of the run are its shell, vanes and end walls. A run writes it into the
//! header of its frames (`frames.bin`), so that the metrics never need the scenario file.

use dustsim_core::math::DVec3;
use serde::{Deserialize, Serialize};

/// A rotating drum with longitudinal vanes (lifters), in SI units.
///
/// Angles about the axis are measured from `down` (the 6 o'clock direction: gravity projected
/// on the plane normal to the axis) in the drum's direction of rotation, so that a vane climbs
/// from 0 through 90 degrees (its face horizontal) towards 180 degrees (the top).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DrumSpec {
    /// Centre of the front (inlet) end of the cylindrical part, m.
    pub origin: [f64; 3],
    /// Unit vector along the axis, from the front end to the back (outlet) end.
    pub axis: [f64; 3],
    /// Unit vector normal to the axis pointing to the bottom of the drum (gravity's direction
    /// projected on the cross-section).
    pub down: [f64; 3],
    /// Inner radius of the shell, m.
    pub radius: f64,
    /// Length of the cylindrical part, m.
    pub length: f64,
    /// Angular position of each vane's centre plane when the drum's rotation angle is 0, rad,
    /// from `down` in the direction of rotation.
    pub vane_angles: Vec<f64>,
    /// Radial height of the vanes, m.
    pub vane_height: f64,
    /// Thickness of a vane, m.
    pub vane_thickness: f64,
    /// +1 when the drum turns positively (right hand) about `axis`, -1 when negatively.
    pub sense: f64,
    /// Nominal speed once the drum has started, rad/s (positive).
    pub speed: f64,
    /// Time at which the drum starts to turn, s.
    pub start: f64,
    /// Time over which its speed ramps linearly up to `speed`, s.
    pub ramp: f64,
    /// Names of the run's walls that are the drum's shell (cylinder).
    pub shell_walls: Vec<String>,
    /// Names of the run's walls that are its vanes.
    pub vane_walls: Vec<String>,
    /// Names of the run's walls that are its end walls.
    pub end_walls: Vec<String>,
}

impl DrumSpec {
    /// The axis as a vector.
    pub fn axis(&self) -> DVec3 {
        DVec3::from_array(self.axis)
    }

    /// The 6 o'clock direction as a vector.
    pub fn down(&self) -> DVec3 {
        DVec3::from_array(self.down)
    }

    /// The direction in which a point at the bottom moves as the drum turns (the 9 o'clock
    /// direction for a drum turning counter-clockwise as seen looking along -axis).
    pub fn forward(&self) -> DVec3 {
        self.sense * self.axis().cross(self.down())
    }

    /// The centre of the front end as a vector, m.
    pub fn origin_vec(&self) -> DVec3 {
        DVec3::from_array(self.origin)
    }

    /// The unit vector from the axis towards angle `theta` (rad, from the bottom in the
    /// direction of rotation).
    pub fn down_at(&self, theta: f64) -> DVec3 {
        theta.cos() * self.down() + theta.sin() * self.forward()
    }

    /// The unit vector along which the drum's wall moves at angle `theta` (rad).
    pub fn forward_at(&self, theta: f64) -> DVec3 {
        -theta.sin() * self.down() + theta.cos() * self.forward()
    }

    /// The nominal angular speed at time `t` (s), rad/s: zero before the start, the linear
    /// ramp, then `speed`.
    pub fn angular_speed(&self, t: f64) -> f64 {
        let t = t - self.start;
        if t <= 0.0 {
            0.0
        } else if t < self.ramp {
            self.speed * t / self.ramp
        } else {
            self.speed
        }
    }

    /// A point in drum coordinates: (axial distance from the front end, m; distance from the
    /// axis, m; angle from the bottom in the direction of rotation, rad, in (-pi, pi]).
    pub fn cylindrical(&self, p: DVec3) -> (f64, f64, f64) {
        let d = p - DVec3::from_array(self.origin);
        let s = d.dot(self.axis());
        let radial = d - s * self.axis();
        let angle = radial.dot(self.forward()).atan2(radial.dot(self.down()));
        (s, radial.length(), angle)
    }

    /// Angular position of vane `k` at drum rotation angle `phi` (rad, positive in the direction
    /// of rotation), rad, wrapped to [0, 2 pi).
    pub fn vane_angle(&self, k: usize, phi: f64) -> f64 {
        (self.vane_angles[k] + phi).rem_euclid(std::f64::consts::TAU)
    }

    /// The nominal rotation angle at time `t` (s): zero before the start, a linear speed ramp,
    /// then the constant speed, rad.
    pub fn nominal_angle(&self, t: f64) -> f64 {
        let t = t - self.start;
        if t <= 0.0 {
            0.0
        } else if t < self.ramp {
            0.5 * self.speed * t * t / self.ramp
        } else {
            self.speed * (t - 0.5 * self.ramp)
        }
    }

    /// Time between two vanes passing one angle at full speed, s.
    pub fn vane_period(&self) -> f64 {
        std::f64::consts::TAU / (self.speed * self.vane_angles.len().max(1) as f64)
    }

    /// Whether a wall (by name) belongs to the drum, and which part of it.
    pub fn part_of(&self, wall: &str) -> Option<DrumPart> {
        let has = |v: &[String]| v.iter().any(|w| w == wall);
        if has(&self.shell_walls) {
            Some(DrumPart::Shell)
        } else if has(&self.vane_walls) {
            Some(DrumPart::Vanes)
        } else if has(&self.end_walls) {
            Some(DrumPart::Ends)
        } else {
            None
        }
    }
}

/// The thresholds of the drum metrics (docs/drum-test.md defines each metric).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MetricSettings {
    /// A particle is held by a vane when its tangential speed is within this share of the
    /// wall's speed at its radius (0.3: within 30 %).
    pub holdup_speed_tolerance: f64,
    /// Size of a particle in the holdup annulus r > R - h - d, m (None: each body's
    /// volume-equivalent diameter).
    pub holdup_particle_size: Option<f64>,
    /// Discharge starts when a vane's holdup falls below this share of its passage's peak.
    pub discharge_start: f64,
    /// A vane is empty when its holdup falls below this share of its passage's peak.
    pub discharge_empty: f64,
    /// Width of the axial bins, m.
    pub axial_bin: f64,
    /// A bin is covered when it holds at least this share of the particles.
    pub coverage_share: f64,
    /// A particle is in flight when it touches nothing: no other particle's sphere and no wall
    /// of the drum within this share of its size (the frames hold positions, not contacts).
    pub flight_gap: f64,
}

impl Default for MetricSettings {
    fn default() -> Self {
        Self {
            holdup_speed_tolerance: 0.3,
            holdup_particle_size: None,
            discharge_start: 0.9,
            discharge_empty: 0.05,
            axial_bin: 0.01,
            coverage_share: 0.01,
            flight_gap: 0.05,
        }
    }
}

/// A part of the drum, for sorting its walls' loads and contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DrumPart {
    /// The cylindrical shell.
    Shell,
    /// The vanes (lifters).
    Vanes,
    /// The end walls.
    Ends,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The EN 15051 drum of the metric tests, with a 0.5 s ramp.
    fn en15051() -> DrumSpec {
        DrumSpec {
            ramp: 0.5,
            ..crate::drum::tests::en15051()
        }
    }

    #[test]
    fn angles_grow_in_the_direction_of_rotation() {
        let d = en15051();
        // Turning positively about +x, the bottom point (0, 0, -R) moves along x cross (-z) = +y,
        // so the point at +y level with the axis is at 90 degrees.
        let (s, r, a) = d.cylindrical(DVec3::new(0.1, 0.15, 0.0));
        assert_eq!((s, r), (0.1, 0.15));
        assert!((a - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        let (_, _, a) = d.cylindrical(DVec3::new(0.0, 0.0, -0.1));
        assert_eq!(a, 0.0);
        let mut reversed = d.clone();
        reversed.sense = -1.0;
        let (_, _, a) = reversed.cylindrical(DVec3::new(0.1, -0.15, 0.0));
        assert!((a - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn the_vane_period_at_4_rpm_with_8_vanes_is_1_875_s() {
        let d = en15051();
        assert!((d.vane_period() - 1.875).abs() < 1e-12);
        // After the ramp the angle grows at exactly the speed.
        let (a, b) = (
            d.nominal_angle(10.0),
            d.nominal_angle(10.0 + d.vane_period()),
        );
        assert!((b - a - std::f64::consts::TAU / 8.0).abs() < 1e-12);
        assert_eq!(d.nominal_angle(0.5), 0.0);
    }
}
