//! Velocity Verlet of rigid clumps: translation of the centre of mass as for a sphere, rotation
//! by the symmetric splitting of [`super::rigid`] (half-kick of the body-frame angular
//! momentum, free rotation, half-kick). In parallel over clumps; each clump's update is its own,
//! so results do not depend on the thread count.

use rayon::prelude::*;

use super::rigid;
use crate::body::clumps::Clumps;
use crate::body::rigid_body;
use crate::math::is_finite;

/// Clumps per parallel work item (a rotation costs about as much as integrating ten spheres).
pub(crate) const CLUMP_GRAIN: usize = 64;

/// First half-kick with the last forces and torques, drift of the centres of mass and
/// free rotation over `dt` (s). Returns false when some state is no longer finite.
pub fn kick_drift(clumps: &mut Clumps, dt: f64) -> bool {
    let half = 0.5 * dt;
    (
        clumps.position.par_iter_mut(),
        clumps.velocity.par_iter_mut(),
        clumps.orientation.par_iter_mut(),
        clumps.angular_momentum.par_iter_mut(),
        clumps.angular_velocity.par_iter_mut(),
        clumps.inertia.par_iter(),
        clumps.mass.par_iter(),
        (clumps.force.par_iter(), clumps.torque.par_iter()),
    )
        .into_par_iter()
        .with_min_len(CLUMP_GRAIN)
        .map(|(x, v, q, pi, w, inertia, m, (f, t))| {
            *v += (half / *m) * *f;
            rigid::half_kick(*q, pi, *t, dt);
            *x += dt * *v;
            let rate = inertia.recip();
            rigid::free_rotation_with_rates(q, pi, rate, dt);
            *w = *q * (*pi * rate);
            is_finite(*x) && is_finite(*v) && is_finite(*w)
        })
        .reduce(|| true, |a, b| a && b)
}

/// Second half-kick over `dt` (s) with the new forces and torques. Returns false when some
/// velocity is no longer finite.
pub fn kick(clumps: &mut Clumps, dt: f64) -> bool {
    let half = 0.5 * dt;
    (
        clumps.velocity.par_iter_mut(),
        clumps.orientation.par_iter(),
        clumps.angular_momentum.par_iter_mut(),
        clumps.angular_velocity.par_iter_mut(),
        clumps.inertia.par_iter(),
        clumps.mass.par_iter(),
        clumps.force.par_iter(),
        clumps.torque.par_iter(),
    )
        .into_par_iter()
        .with_min_len(CLUMP_GRAIN)
        .map(|(v, q, pi, w, inertia, m, f, t)| {
            *v += (half / *m) * *f;
            rigid::half_kick(*q, pi, *t, dt);
            *w = rigid_body::angular_velocity_world(*q, *pi, *inertia);
            is_finite(*v) && is_finite(*w)
        })
        .reduce(|| true, |a, b| a && b)
}
