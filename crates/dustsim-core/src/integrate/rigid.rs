//! Rotation of a rigid body with diagonal body-frame inertia, by symmetric splitting.
//!
//! State: the orientation q, a unit quaternion taking body-frame vectors to the world frame
//! (v_w = q v_b q^-1, rotation matrix Q), and the angular momentum in the body frame
//! pi = Q^T L (kg m^2/s). Principal moments I = (I1, I2, I3) (kg m^2), body angular velocity
//! w_b = pi / I (componentwise), world angular velocity w = Q w_b, kinetic energy
//! T = sum_k pi_k^2 / (2 I_k). Equations of motion (Euler), with the torque tau (world, N m):
//!
//! ```text
//! dQ/dt = Q S(w_b),   dpi/dt = pi x w_b + Q^T tau   (equivalently dL/dt = tau),
//! ```
//!
//! with S(a) b = a x b.
//!
//! Free rotation is split into H = sum_k H_k, H_k = pi_k^2 / (2 I_k). The flow of H_k over h is
//! exact: a rotation about body axis e_k by phi = h pi_k / I_k, Q <- Q R_k(phi),
//! pi <- R_k(-phi) pi, which keeps L = Q pi and |pi| unchanged. The symmetric composition
//!
//! ```text
//! R_1(h/2) R_2(h/2) R_3(h) R_2(h/2) R_1(h/2)
//! ```
//!
//! (Dullweber, Leimkuhler and McLachlan, J. Chem. Phys. 107 (1997) 5840; the NO_SQUISH scheme
//! of Miller, Eleftheriou, Pattnaik, Ndirango, Newns and Martyna, J. Chem. Phys. 116 (2002)
//! 8649, is the same splitting up to the order of the axes, written for the quaternion and its
//! conjugate momentum instead of Q and pi) is
//! second order, symplectic and time reversible; it conserves L of a torque-free body to
//! round-off and keeps the energy error bounded, O(h^2), with no drift.
//!
//! With torques, velocity Verlet becomes (per step dt, torques about the centre of mass):
//!
//! 1. [`half_kick`] with tau(t): pi += dt/2 Q(t)^T tau(t);
//! 2. [`free_rotation`] over dt (together with the drift of the centre of mass, x += dt v);
//! 3. forces and torques at t + dt, using the new orientation for the member positions;
//! 4. [`half_kick`] with tau(t + dt) and Q(t + dt).
//!
//! [`rotate_step`] does 1, 2 and 4 for a torque that is the same at t and t + dt.

use crate::math::{DQuat, DVec3};

/// Angular momentum update over half a step: pi += (dt/2) Q^T tau, with the orientation
/// `orientation` (body -> world), the body-frame angular momentum `angular_momentum_body`
/// (kg m^2/s), the world-frame torque `torque_world` (N m) and the full step `dt` (s).
#[inline]
pub fn half_kick(
    orientation: DQuat,
    angular_momentum_body: &mut DVec3,
    torque_world: DVec3,
    dt: f64,
) {
    *angular_momentum_body += 0.5 * dt * (orientation.inverse() * torque_world);
}

/// Torque-free rotation over `dt` (s) by the symmetric splitting
/// R_1(dt/2) R_2(dt/2) R_3(dt) R_2(dt/2) R_1(dt/2): updates the unit `orientation` (body ->
/// world, renormalised) and the body angular momentum (kg m^2/s) for the principal moments
/// `inertia` (kg m^2, all > 0).
#[inline]
pub fn free_rotation(
    orientation: &mut DQuat,
    angular_momentum_body: &mut DVec3,
    inertia: DVec3,
    dt: f64,
) {
    let half = 0.5 * dt;
    let mut q = *orientation;
    let pi = angular_momentum_body;
    for (axis, h) in [(0, half), (1, half), (2, dt), (1, half), (0, half)] {
        rotate_about_body_axis(&mut q, pi, axis, h * pi[axis] / inertia[axis]);
    }
    *orientation = q.normalize();
}

/// The exact flow of H_k = pi_k^2 / (2 I_k): turn the body by `angle` (rad) about its own axis
/// `axis` (0, 1, 2), so that the body-frame angular momentum turns by -angle.
#[inline]
fn rotate_about_body_axis(q: &mut DQuat, pi: &mut DVec3, axis: usize, angle: f64) {
    let (sh, ch) = (0.5 * angle).sin_cos();
    // Full-angle cosine and sine from the half angle, so that q and pi turn by the same angle.
    let (c, s) = (ch * ch - sh * sh, 2.0 * sh * ch);
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    let (a, b) = (pi[i], pi[j]);
    pi[i] = c * a + s * b;
    pi[j] = -s * a + c * b;
    let mut v = [0.0; 3];
    v[axis] = sh;
    *q *= DQuat::from_xyzw(v[0], v[1], v[2], ch);
}

/// One velocity-Verlet rotation step of `dt` (s) for a world-frame torque `torque_world`
/// (N m) that is the same at both ends of the step: [`half_kick`], [`free_rotation`],
/// [`half_kick`] (the second with the new orientation).
#[inline]
pub fn rotate_step(
    orientation: &mut DQuat,
    angular_momentum_body: &mut DVec3,
    inertia: DVec3,
    torque_world: DVec3,
    dt: f64,
) {
    half_kick(*orientation, angular_momentum_body, torque_world, dt);
    free_rotation(orientation, angular_momentum_body, inertia, dt);
    half_kick(*orientation, angular_momentum_body, torque_world, dt);
}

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
