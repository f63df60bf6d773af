//! Where a drum test's sample starts: the source paper's four starting locations (a heap at the
//! front end, at the back end, in the middle, or spread along the length), as the region the
//! particles are poured from, derived from the drum's dimensions.
//!
//! The region is a box in the drum's frame (axial distance s from the front end, sideways u,
//! depth q below the axis along the bottom direction). Its cross-section is u in [-R/2, R/2]
//! and reaches down to where its lower corners are one particle size inside the shell; the
//! particles fall from it to the bottom and settle before the drum turns. A heap's region is
//! four particle sizes long (axially) and as tall as the sample needs to be placed loosely
//! (longer if that would reach more than a fifth of the radius above the axis); the front heap
//! starts one particle size from the front end wall (the back heap ends as far from the back
//! wall, the middle heap is centred). `length` spans the drum from one particle size inside
//! each end, as deep as the sample needs.

use dustsim_core::math::DVec3;

/// A named starting location of the sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SamplePlacement {
    /// A heap against the front (inlet) end wall.
    Front,
    /// A heap against the back (outlet) end wall.
    End,
    /// A heap at mid-length.
    Middle,
    /// Spread evenly along the bottom of the whole length.
    Length,
}

impl SamplePlacement {
    /// Every placement, in the order of the paper.
    pub const ALL: [SamplePlacement; 4] = [
        SamplePlacement::Front,
        SamplePlacement::End,
        SamplePlacement::Middle,
        SamplePlacement::Length,
    ];

    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            SamplePlacement::Front => "front",
            SamplePlacement::End => "end",
            SamplePlacement::Middle => "middle",
            SamplePlacement::Length => "length",
        }
    }

    /// The placement of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// The drum a sample is placed in: its frame and size, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrumFrame {
    /// Centre of the front end of the cylindrical part, m.
    pub origin: DVec3,
    /// Unit axis, front to back.
    pub axis: DVec3,
    /// Unit direction from the axis to the bottom.
    pub down: DVec3,
    /// Inner radius, m.
    pub radius: f64,
    /// Cylindrical length, m.
    pub length: f64,
}

/// The region a placement pours from, as (lower corner, upper corner) in the drum frame's
/// (s, u, q) coordinates, m, for a sample that needs `volume` m^3 of region to be placed
/// without overlap, of particles `size` m across. None when the drum is too small for it.
pub fn region_in_drum_frame(
    drum: &DrumFrame,
    placement: SamplePlacement,
    volume: f64,
    size: f64,
) -> Option<(DVec3, DVec3)> {
    let r = drum.radius;
    let half_width = 0.5 * r;
    let inner = r - size;
    if inner <= half_width {
        return None;
    }
    let q_bottom = (inner * inner - half_width * half_width).sqrt();
    let (s0, s1, q0) = match placement {
        SamplePlacement::Length => {
            let (s0, s1) = (size, drum.length - size);
            let depth = (volume / (2.0 * half_width * (s1 - s0))).max(3.0 * size);
            (s0, s1, q_bottom - depth)
        }
        heap => {
            // Four particle sizes long against the end wall and as tall as the sample needs
            // (falling little before it settles); longer where that would reach more than a
            // fifth of the radius above the axis.
            let tallest = q_bottom + 0.2 * r;
            let mut long = 4.0 * size;
            let mut height = volume / (2.0 * half_width * long);
            if height > tallest {
                height = tallest;
                long = volume / (2.0 * half_width * height);
            }
            let q_top = q_bottom - height;
            match heap {
                SamplePlacement::Front => (size, size + long, q_top),
                SamplePlacement::End => (drum.length - size - long, drum.length - size, q_top),
                _ => {
                    let mid = 0.5 * drum.length;
                    (mid - 0.5 * long, mid + 0.5 * long, q_top)
                }
            }
        }
    };
    if s0 < 0.0 || s1 > drum.length || s1 <= s0 || q0 < -inner {
        return None;
    }
    Some((
        DVec3::new(s0, -half_width, q0),
        DVec3::new(s1, half_width, q_bottom),
    ))
}

/// The same region in world coordinates as an axis-aligned box (lower and upper corner, m),
/// when the drum's axis and bottom direction lie along coordinate axes; None otherwise or when
/// the drum is too small.
pub fn region_box(
    drum: &DrumFrame,
    placement: SamplePlacement,
    volume: f64,
    size: f64,
) -> Option<(DVec3, DVec3)> {
    let along_a_coordinate = |v: DVec3| v.abs().max_element() > 1.0 - 1e-12;
    if !along_a_coordinate(drum.axis) || !along_a_coordinate(drum.down) {
        return None;
    }
    let (lo, hi) = region_in_drum_frame(drum, placement, volume, size)?;
    let side = drum.axis.cross(drum.down);
    let to_world = |c: DVec3| drum.origin + c.x * drum.axis + c.y * side + c.z * drum.down;
    let (a, b) = (to_world(lo), to_world(hi));
    Some((a.min(b), a.max(b)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn en15051() -> DrumFrame {
        DrumFrame {
            origin: DVec3::ZERO,
            axis: DVec3::X,
            down: -DVec3::Z,
            radius: 0.15,
            length: 0.23,
        }
    }

    #[test]
    fn heaps_sit_at_the_front_back_and_middle_and_length_spans_the_drum() {
        let drum = en15051();
        let (v, d) = (112e-6, 0.0052);
        let front = region_box(&drum, SamplePlacement::Front, v, d).unwrap();
        let end = region_box(&drum, SamplePlacement::End, v, d).unwrap();
        let middle = region_box(&drum, SamplePlacement::Middle, v, d).unwrap();
        let length = region_box(&drum, SamplePlacement::Length, v, d).unwrap();
        assert_eq!(front.0.x, d);
        assert!((end.1.x - (0.23 - d)).abs() < 1e-15);
        assert!((0.5 * (middle.0.x + middle.1.x) - 0.115).abs() < 1e-15);
        assert_eq!((length.0.x, length.1.x), (d, 0.23 - d));
        for (lo, hi) in [front, end, middle, length] {
            // Big enough for the sample, inside the shell (every corner one size from it).
            assert!((hi - lo).element_product() >= v * (1.0 - 1e-12));
            for corner in [DVec3::new(0.0, lo.y, lo.z), DVec3::new(0.0, hi.y, lo.z)] {
                assert!(corner.length() <= 0.15 - d + 1e-12);
            }
            // Below the axis at the bottom: the lowest point is under the axis.
            assert!(lo.z < -0.1);
        }
        // The same heap, its three lengths equal; the spread sample is shallow.
        let long = |b: (DVec3, DVec3)| b.1.x - b.0.x;
        assert!(
            (long(front) - long(end)).abs() < 1e-15 && (long(front) - long(middle)).abs() < 1e-15
        );
        assert!(length.1.z - length.0.z < 0.5 * (front.1.z - front.0.z));
    }

    #[test]
    fn a_drum_along_y_turned_upside_down_maps_its_frame() {
        let drum = DrumFrame {
            origin: DVec3::new(1.0, 2.0, 3.0),
            axis: DVec3::Y,
            down: DVec3::Z,
            ..en15051()
        };
        let (lo, hi) = region_box(&drum, SamplePlacement::Front, 1e-5, 0.004).unwrap();
        assert!((lo.y - 2.004).abs() < 1e-12);
        // The bottom is +z: the region lies above z = 3 (below the axis means larger z).
        assert!(hi.z > 3.1);
        let tilted = DrumFrame {
            axis: DVec3::new(1.0, 1.0, 0.0).normalize(),
            ..en15051()
        };
        assert!(region_box(&tilted, SamplePlacement::Front, 1e-5, 0.004).is_none());
    }
}
