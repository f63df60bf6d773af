//! f64 vectors and quaternions (glam's `DVec3`, `DQuat`) and the few helpers the engine adds.

pub use glam::{DQuat, DVec3};

/// Rotates a history vector (a tangential displacement or a rolling torque) into the plane
/// perpendicular to the unit `normal`, keeping its length: the component along the normal is
/// removed and the remainder rescaled, so that a contact that turns does not lose or gain
/// stored elastic energy.
#[inline(always)]
pub fn rotate_into_tangent_plane(history: DVec3, normal: DVec3) -> DVec3 {
    let length_sq = history.length_squared();
    if length_sq == 0.0 {
        return history;
    }
    let projected = history - history.dot(normal) * normal;
    let projected_sq = projected.length_squared();
    if projected_sq == 0.0 {
        return DVec3::ZERO;
    }
    projected * (length_sq / projected_sq).sqrt()
}

/// True when every component is finite.
#[inline(always)]
pub fn is_finite(v: DVec3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}
