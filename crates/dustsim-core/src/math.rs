//! f64 vectors and quaternions (glam's `DVec3`, `DQuat`) and the few helpers the engine adds
//! (the history rotation into the tangent plane is `lanes::rotate_into_tangent_plane`, written
//! once for one contact and four).

pub use glam::{DQuat, DVec3};

/// True when every component is finite.
#[inline(always)]
pub fn is_finite(v: DVec3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}
