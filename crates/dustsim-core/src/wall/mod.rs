//! Walls: analytic shapes with a material and a prescribed motion, triangle-mesh walls, and the
//! loads they carry. The contact geometry of each lives in [`crate::geometry`]
//! (`sphere_wall`, `sphere_mesh`); a particle's mesh contact memory ([`MeshSlot`]) is the
//! sphere-mesh rule's, re-exported here.

pub mod analytic;
pub mod mesh;
pub mod motion;

pub use crate::geometry::sphere_mesh::{DroppedContacts, MESH_SLOTS, MeshSlot};
pub use analytic::WallShape;
pub use motion::{Motion, Pose};

use crate::material::MaterialId;
use crate::math::{DMat3, DVec3};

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
///
/// Aligned to a cache line (64 bytes): the chunks of the per-particle stage sum their loads in
/// one array, side by side, and two threads adding to loads in one line would pass the line
/// back and forth at every wall contact.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(align(64))]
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

/// A triangle-mesh wall: a checked mesh in its reference frame, its material, its prescribed
/// motion, its pose now, and the grid of its triangles (in the mesh frame, built once).
#[derive(Debug, Clone)]
pub struct MeshWall {
    /// The mesh in its reference frame.
    pub mesh: std::sync::Arc<mesh::TriangleMesh>,
    /// Material index.
    pub material: MaterialId,
    /// Prescribed motion.
    pub motion: Motion,
    /// Pose at the current time (set by [`MeshWall::move_to`], which also makes its rotation
    /// matrix).
    pub pose: Pose,
    /// Triangle grid; built by the world for its particle sizes.
    pub grid: Option<mesh::TriangleGrid>,
    /// Largest distance of a vertex from the motion's pivot (reference frame), m.
    pivot_reach: f64,
    /// `pose.rotation` as a matrix (its columns the turned axes), made whenever the pose
    /// changes: the contact search's two matrix-vector products per contact (the particle into
    /// the mesh frame, the normal back) cost half the quaternion rotations they replace.
    rotation: DMat3,
}

impl MeshWall {
    /// A mesh wall at its reference pose.
    pub fn new(
        mesh: std::sync::Arc<mesh::TriangleMesh>,
        material: MaterialId,
        motion: Motion,
    ) -> Self {
        let pose = motion.pose_at(0.0);
        let pivot_reach = mesh
            .vertices
            .iter()
            .map(|v| v.distance(pose.pivot))
            .fold(0.0, f64::max);
        Self {
            mesh,
            material,
            motion,
            rotation: DMat3::from_quat(pose.rotation),
            pose,
            grid: None,
            pivot_reach,
        }
    }

    /// Moves the mesh to its pose at time `t`, s.
    pub fn move_to(&mut self, t: f64) {
        self.pose = self.motion.pose_at(t);
        self.rotation = DMat3::from_quat(self.pose.rotation);
    }

    /// The farthest any point of the mesh can be from where it was at pose `then`, m: the
    /// rotation angle between the poses times the largest distance of a vertex from the pivot,
    /// plus the translation between them (infinite when the pivots differ).
    pub fn displacement_bound(&self, then: &Pose) -> f64 {
        if then.pivot != self.pose.pivot {
            return f64::INFINITY;
        }
        crate::math::portable::angle_between(self.pose.rotation, then.rotation) * self.pivot_reach
            + self.pose.translation.distance(then.translation)
    }

    /// A point of the world expressed in the mesh's reference frame (at the pose of the last
    /// [`MeshWall::move_to`]), m.
    #[inline]
    pub fn to_mesh_frame(&self, x: DVec3) -> DVec3 {
        let (r, d) = (&self.rotation, x - self.pose.current_pivot());
        // The transposed rotation: the turned axes' components of d.
        self.pose.pivot + DVec3::new(r.x_axis.dot(d), r.y_axis.dot(d), r.z_axis.dot(d))
    }

    /// A direction of the mesh's reference frame (a contact normal), in the world now.
    #[inline]
    pub fn to_world_direction(&self, d: DVec3) -> DVec3 {
        self.rotation * d
    }
}
