//! Kinematics of a rigid body with diagonal body-frame inertia: the relations between the
//! body-frame angular momentum pi (kg m^2/s), the principal moments I (kg m^2), the orientation
//! q (body -> world) and the angular velocity (rad/s). Their integration in time is in
//! [`crate::integrate::rigid`].

use crate::math::{DQuat, DVec3};

/// Body-frame angular velocity w_b = pi / I, rad/s, for the body angular momentum
/// (kg m^2/s) and principal moments `inertia` (kg m^2).
#[inline]
pub fn angular_velocity_body(angular_momentum_body: DVec3, inertia: DVec3) -> DVec3 {
    angular_momentum_body / inertia
}

/// World-frame angular velocity w = Q (pi / I), rad/s.
#[inline]
pub fn angular_velocity_world(
    orientation: DQuat,
    angular_momentum_body: DVec3,
    inertia: DVec3,
) -> DVec3 {
    orientation * (angular_momentum_body / inertia)
}

/// World-frame angular momentum L = Q pi, kg m^2/s.
#[inline]
pub fn angular_momentum_world(orientation: DQuat, angular_momentum_body: DVec3) -> DVec3 {
    orientation * angular_momentum_body
}

/// Body-frame angular momentum pi = I (Q^T w) for a world angular velocity `angular_velocity`
/// (rad/s), kg m^2/s (to set initial conditions).
#[inline]
pub fn angular_momentum_body_from_world_velocity(
    orientation: DQuat,
    angular_velocity: DVec3,
    inertia: DVec3,
) -> DVec3 {
    inertia * (orientation.inverse() * angular_velocity)
}

/// Rotational kinetic energy T = sum_k pi_k^2 / (2 I_k), J.
#[inline]
pub fn kinetic_energy(angular_momentum_body: DVec3, inertia: DVec3) -> f64 {
    0.5 * (angular_momentum_body * angular_momentum_body / inertia).element_sum()
}
