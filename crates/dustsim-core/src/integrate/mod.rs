//! Velocity Verlet integration of translation and rotation of spheres.
//!
//! v(t + dt/2) = v(t) + dt/2 F(t)/m; x(t + dt) = x(t) + dt v(t + dt/2); forces at t + dt;
//! v(t + dt) = v(t + dt/2) + dt/2 F(t + dt)/m; the same for w with T/I. Second order, time
//! reversible and symplectic for conservative forces.

pub mod clumps;
pub mod rigid;

use crate::body::Particles;
use crate::math::is_finite;
use rayon::prelude::*;

/// Particles per parallel work item.
const MIN_LEN: usize = 2048;

/// First half-kick of velocities and angular velocities, then drift of positions over `dt` (s).
/// Returns false when some position, velocity or angular velocity is no longer finite.
pub fn kick_drift(p: &mut Particles, dt: f64) -> bool {
    let half = 0.5 * dt;
    (
        p.position.par_iter_mut(),
        p.velocity.par_iter_mut(),
        p.angular_velocity.par_iter_mut(),
        p.force.par_iter(),
        p.torque.par_iter(),
        p.inverse_mass.par_iter(),
        p.inverse_inertia.par_iter(),
    )
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|(x, v, w, f, t, inv_m, inv_i)| {
            *v += half * *inv_m * *f;
            *w += half * *inv_i * *t;
            *x += dt * *v;
            is_finite(*x) && is_finite(*v) && is_finite(*w)
        })
        .reduce(|| true, |a, b| a && b)
}

/// Second half-kick over `dt` (s) with the new forces and torques. Returns false when some
/// velocity or angular velocity is no longer finite.
pub fn kick(p: &mut Particles, dt: f64) -> bool {
    let half = 0.5 * dt;
    (
        p.velocity.par_iter_mut(),
        p.angular_velocity.par_iter_mut(),
        p.force.par_iter(),
        p.torque.par_iter(),
        p.inverse_mass.par_iter(),
        p.inverse_inertia.par_iter(),
    )
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|(v, w, f, t, inv_m, inv_i)| {
            *v += half * *inv_m * *f;
            *w += half * *inv_i * *t;
            is_finite(*v) && is_finite(*w)
        })
        .reduce(|| true, |a, b| a && b)
}
