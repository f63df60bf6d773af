//! Walls: analytic shapes with a material and a prescribed motion, and the loads they carry.

pub mod analytic;
pub mod motion;

pub use analytic::WallShape;
pub use motion::{Motion, Pose};

use crate::material::MaterialId;
use crate::math::DVec3;

/// An analytic wall: its shape in the reference pose, its material and its motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// Shape in the reference pose (at time zero).
    pub shape: WallShape,
    /// Material index.
    pub material: MaterialId,
    /// Prescribed motion.
    pub motion: Motion,
    /// Pose at the current time (set by `move_to`).
    pub pose: Pose,
    /// Shape at the current time (set by `move_to`).
    pub current: WallShape,
}

impl Wall {
    /// A wall at its reference pose.
    pub fn new(shape: WallShape, material: MaterialId, motion: Motion) -> Self {
        let pose = motion.pose_at(0.0);
        Self {
            shape,
            material,
            motion,
            pose,
            current: shape.transformed(&pose),
        }
    }

    /// Moves the wall to its pose at time `t`, s.
    pub fn move_to(&mut self, t: f64) {
        self.pose = self.motion.pose_at(t);
        self.current = self.shape.transformed(&self.pose);
    }

    /// The axis the wall's motion turns about, if it rotates or tilts.
    pub fn motion_axis(&self) -> Option<DVec3> {
        match self.motion {
            Motion::Rotate { axis, .. } | Motion::Tilt { axis, .. } => Some(axis),
            _ => None,
        }
    }
}

/// Force and torque the particles exert on one wall during the last force evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WallLoad {
    /// Total force on the wall, N.
    pub force: DVec3,
    /// Total torque on the wall about its current motion pivot (the origin for a fixed or
    /// translating wall), N m.
    pub torque: DVec3,
    /// Number of sphere contacts.
    pub contacts: u32,
}

impl WallLoad {
    /// Adds another load.
    pub fn add(&mut self, other: &WallLoad) {
        self.force += other.force;
        self.torque += other.torque;
        self.contacts += other.contacts;
    }
}
