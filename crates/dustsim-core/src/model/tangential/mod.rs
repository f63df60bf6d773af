//! Tangential contact models and the Coulomb-limited spring they share.

pub mod linear;
pub mod mindlin;

pub use linear::LinearTangential;
pub use mindlin::Mindlin;

use crate::lanes::{Lane, Vec3Lane, rotate_into_tangent_plane};

/// Advances a tangential spring and applies the Coulomb limit, for one contact (`S = f64`) or
/// four (`S = F4`).
///
/// The stored displacement `xi` is first rotated into the current tangent plane (normal `n`),
/// then grows by `v_t dt`. The trial force is F = -k_t xi - gamma_t v_t. When |F| exceeds
/// `limit` = mu F_n the contact slides: F is scaled to the limit and the spring is truncated to
/// xi = -F / k_t, so that |F_t| <= mu F_n always holds. Units: displacement in m, velocity in
/// m/s, stiffness in N/m, damping in N s/m, limit in N, dt in s. Returns the force on body i, N.
#[inline(always)]
pub fn coulomb_limited_spring<S: Lane>(
    displacement: &mut S::Vec3,
    normal: S::Vec3,
    tangential_velocity: S::Vec3,
    stiffness: S,
    damping: S,
    limit: S,
    dt: f64,
) -> S::Vec3 {
    let xi = rotate_into_tangent_plane::<S>(*displacement, normal)
        + tangential_velocity.scale(S::splat(dt));
    let trial = xi.scale(-stiffness) - tangential_velocity.scale(damping);
    let trial_sq = trial.length_squared();
    let (force, spring) = S::branch(
        trial_sq.greater(limit * limit),
        #[inline(always)]
        || {
            let force = trial.scale(limit / trial_sq.sqrt());
            (force, (-force).over(stiffness))
        },
        #[inline(always)]
        || (trial, xi),
    );
    *displacement = spring;
    force
}
