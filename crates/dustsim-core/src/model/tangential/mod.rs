//! Tangential contact models and the Coulomb-limited spring they share.

pub mod linear;
pub mod mindlin;

pub use linear::LinearTangential;
pub use mindlin::Mindlin;

use crate::lanes::{F4, V4, greater, rotate_into_tangent_plane4};
use crate::math::{DVec3, rotate_into_tangent_plane};

/// Advances a tangential spring and applies the Coulomb limit.
///
/// The stored displacement `xi` is first rotated into the current tangent plane (normal `n`),
/// then grows by `v_t dt`. The trial force is F = -k_t xi - gamma_t v_t. When |F| exceeds
/// `limit` = mu F_n the contact slides: F is scaled to the limit and the spring is truncated to
/// xi = -F / k_t, so that |F_t| <= mu F_n always holds. Returns the force on body i, N.
#[inline(always)]
pub fn coulomb_limited_spring(
    displacement: &mut DVec3,
    normal: DVec3,
    tangential_velocity: DVec3,
    stiffness: f64,
    damping: f64,
    limit: f64,
    dt: f64,
) -> DVec3 {
    let xi = rotate_into_tangent_plane(*displacement, normal) + tangential_velocity * dt;
    let trial = -stiffness * xi - damping * tangential_velocity;
    let trial_sq = trial.length_squared();
    if trial_sq > limit * limit {
        let force = trial * (limit / trial_sq.sqrt());
        *displacement = -force / stiffness;
        force
    } else {
        *displacement = xi;
        trial
    }
}

/// [`coulomb_limited_spring`] for four contacts (lane l is contact l), bitwise equal to it lane
/// by lane: both outcomes of the Coulomb test are computed and the right one selected per lane
/// (the discarded one may be infinite or NaN).
#[inline(always)]
pub fn coulomb_limited_spring4(
    displacement: &mut V4,
    normal: V4,
    tangential_velocity: V4,
    stiffness: F4,
    damping: F4,
    limit: F4,
    dt: f64,
) -> V4 {
    let xi = rotate_into_tangent_plane4(*displacement, normal)
        + tangential_velocity.scale(F4::splat(dt));
    let trial = xi.scale(-stiffness) - tangential_velocity.scale(damping);
    let trial_sq = trial.length_squared();
    let sliding = greater(trial_sq, limit * limit);
    let slid = trial.scale(limit / trial_sq.sqrt());
    *displacement = V4::select(sliding, (-slid).over(stiffness), xi);
    V4::select(sliding, slid, trial)
}
