//! Velocity Verlet of one rigid clump: translation of the centre of mass as for a sphere,
//! rotation as [`super::rigid`] does it (half-kick of the body-frame angular
//! momentum, free rotation, half-kick). [`super::kick_drift`] and [`super::kick`] call these for
//! each clump, in the pass that then places or moves its members; each clump's update is its
//! own, so results do not depend on the thread count.

use super::rigid;
use crate::body::rigid_body;
use crate::math::{DMat3, DQuat, DVec3, is_finite};

/// The state of one clump that its integration changes or reads (units as in
/// [`crate::body::clumps::Clumps`]).
pub(crate) struct ClumpMotion<'a> {
    /// Centre of mass, m.
    pub position: &'a mut DVec3,
    /// Velocity of the centre of mass, m/s.
    pub velocity: &'a mut DVec3,
    /// Orientation (body -> world).
    pub orientation: &'a mut DQuat,
    /// Angular momentum in the body frame, kg m^2/s.
    pub angular_momentum: &'a mut DVec3,
    /// Angular velocity in the world frame, rad/s.
    pub angular_velocity: &'a mut DVec3,
    /// Principal moments of inertia, kg m^2.
    pub inertia: DVec3,
    /// Mass, kg.
    pub mass: f64,
}

/// First half-kick with the force `force` (N) and torque `torque` (N m) of the last
/// evaluation, drift of the centre of mass and free rotation over `dt` (s). Returns the new
/// orientation as a rotation matrix (for placing the members: a matrix-vector product costs
/// half a quaternion rotation) and false when the position, velocity or angular velocity is no
/// longer finite.
#[inline(always)]
pub(crate) fn kick_drift(
    c: ClumpMotion<'_>,
    force: DVec3,
    torque: DVec3,
    dt: f64,
) -> (DMat3, bool) {
    let half = 0.5 * dt;
    *c.velocity += (half / c.mass) * force;
    rigid::half_kick(*c.orientation, c.angular_momentum, torque, dt);
    *c.position += dt * *c.velocity;
    let rate = c.inertia.recip();
    rigid::free_rotation_with_rates(c.orientation, c.angular_momentum, rate, dt);
    let rotation = DMat3::from_quat(*c.orientation);
    *c.angular_velocity = rotation * (*c.angular_momentum * rate);
    let finite = is_finite(*c.position) && is_finite(*c.velocity) && is_finite(*c.angular_velocity);
    (rotation, finite)
}

/// Second half-kick over `dt` (s) with the new force `force` (N) and torque `torque` (N m).
/// Returns false when the velocity or angular velocity is no longer finite.
#[inline(always)]
pub(crate) fn kick(mut c: ClumpMotion<'_>, force: DVec3, torque: DVec3, dt: f64) -> bool {
    kick_momenta(&mut c, force, torque, dt);
    *c.angular_velocity =
        rigid_body::angular_velocity_world(*c.orientation, *c.angular_momentum, c.inertia);
    is_finite(*c.velocity) && is_finite(*c.angular_velocity)
}

/// The half-kick of [`kick`] without the angular velocity: the velocity and the body-frame
/// angular momentum only (for a pass that drifts the clump next, which makes the angular
/// velocity from them again).
#[inline(always)]
pub(crate) fn kick_momenta(c: &mut ClumpMotion<'_>, force: DVec3, torque: DVec3, dt: f64) {
    let half = 0.5 * dt;
    *c.velocity += (half / c.mass) * force;
    rigid::half_kick(*c.orientation, c.angular_momentum, torque, dt);
}
