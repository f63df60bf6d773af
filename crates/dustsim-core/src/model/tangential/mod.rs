//! Tangential contact models and the Coulomb-limited spring they share.

pub mod linear;
pub mod mindlin;

pub use linear::LinearTangential;
pub use mindlin::Mindlin;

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
