//! Velocity Verlet integration of translation and rotation of spheres.
//!
//! v(t + dt/2) = v(t) + dt/2 F(t)/m; x(t + dt) = x(t) + dt v(t + dt/2); forces at t + dt;
//! v(t + dt) = v(t + dt/2) + dt/2 F(t + dt)/m; the same for w with T/I. Second order, time
//! reversible and symplectic for conservative forces.

pub mod clumps;
pub mod rigid;

use crate::body::clumps::Clumps;
use crate::body::{NO_CLUMP, Particles};
use crate::math::DVec3;
use rayon::prelude::*;

/// Particles per parallel work item of the integration: the chunks of the contact stages, so
/// that rayon's halving gives each thread the same particles in every stage (their data stays
/// in that core's cache), and two threads share the passes of a system of a thousand spheres.
pub(crate) const PARTICLE_GRAIN: usize = crate::pipeline::step::PARTICLE_CHUNK;

/// The clumps' state that places their member spheres: centre of mass, orientation, velocity,
/// angular velocity.
struct ClumpFrames<'a> {
    position: &'a [DVec3],
    orientation: &'a [crate::math::DQuat],
    velocity: &'a [DVec3],
    angular_velocity: &'a [DVec3],
}

impl<'a> ClumpFrames<'a> {
    fn of(clumps: &'a Clumps) -> Self {
        Self {
            position: &clumps.position,
            orientation: &clumps.orientation,
            velocity: &clumps.velocity,
            angular_velocity: &clumps.angular_velocity,
        }
    }
}

/// First half-kick of velocities and angular velocities, then drift of positions over `dt`
/// (s), for the free spheres; the member spheres of `clumps` (already moved by
/// [`clumps::kick_drift`]) are placed on their clump with its velocities. One pass, in
/// parallel over pieces of [`PARTICLE_GRAIN`] particles. Returns false when some position,
/// velocity or angular velocity is no longer finite.
pub fn kick_drift(p: &mut Particles, clumps: &Clumps, dt: f64) -> bool {
    let half = 0.5 * dt;
    let frames = ClumpFrames::of(clumps);
    let free_only = clumps.is_empty();
    let (force, torque, inv_m, inv_i) = (&p.force, &p.torque, &p.inverse_mass, &p.inverse_inertia);
    let (clump, offset) = (&p.clump, &p.clump_offset);
    p.position
        .par_chunks_mut(PARTICLE_GRAIN)
        .zip(p.velocity.par_chunks_mut(PARTICLE_GRAIN))
        .zip(p.angular_velocity.par_chunks_mut(PARTICLE_GRAIN))
        .enumerate()
        .map(|(piece, ((x, v), w))| {
            let base = piece * PARTICLE_GRAIN;
            // The sum of every component is not finite when one is not (a NaN or an infinity
            // carries through the sum, and the finite values of a DEM state, positions of
            // metres, speeds of metres per second, do not add up to an overflow): one test
            // per piece instead of nine per particle.
            let mut check = DVec3::ZERO;
            let range = base..base + x.len();
            let (f, t) = (&force[range.clone()], &torque[range.clone()]);
            let (im, ii) = (&inv_m[range.clone()], &inv_i[range.clone()]);
            if free_only {
                for k in 0..x.len() {
                    v[k] += half * im[k] * f[k];
                    w[k] += half * ii[k] * t[k];
                    x[k] += dt * v[k];
                    check += x[k] + v[k] + w[k];
                }
                return check.is_finite();
            }
            let (cl, off) = (&clump[range.clone()], &offset[range]);
            for k in 0..x.len() {
                if cl[k] == NO_CLUMP {
                    v[k] += half * im[k] * f[k];
                    w[k] += half * ii[k] * t[k];
                    x[k] += dt * v[k];
                } else {
                    let c = cl[k] as usize;
                    let arm = frames.orientation[c] * off[k];
                    let omega = frames.angular_velocity[c];
                    x[k] = frames.position[c] + arm;
                    v[k] = frames.velocity[c] + omega.cross(arm);
                    w[k] = omega;
                }
                check += x[k] + v[k] + w[k];
            }
            check.is_finite()
        })
        .reduce(|| true, |a, b| a && b)
}

/// Second half-kick over `dt` (s) with the new forces and torques, for the free spheres; the
/// member spheres of `clumps` (already kicked by [`clumps::kick`]) take their clump's
/// velocities at their place. One pass, in parallel as [`kick_drift`]. Returns false when
/// some velocity or angular velocity is no longer finite.
pub fn kick(p: &mut Particles, clumps: &Clumps, dt: f64) -> bool {
    let half = 0.5 * dt;
    let frames = ClumpFrames::of(clumps);
    let free_only = clumps.is_empty();
    let (force, torque, inv_m, inv_i) = (&p.force, &p.torque, &p.inverse_mass, &p.inverse_inertia);
    let (clump, position) = (&p.clump, &p.position);
    p.velocity
        .par_chunks_mut(PARTICLE_GRAIN)
        .zip(p.angular_velocity.par_chunks_mut(PARTICLE_GRAIN))
        .enumerate()
        .map(|(piece, (v, w))| {
            let base = piece * PARTICLE_GRAIN;
            let mut check = DVec3::ZERO;
            let range = base..base + v.len();
            let (f, t) = (&force[range.clone()], &torque[range.clone()]);
            let (im, ii) = (&inv_m[range.clone()], &inv_i[range.clone()]);
            if free_only {
                for k in 0..v.len() {
                    v[k] += half * im[k] * f[k];
                    w[k] += half * ii[k] * t[k];
                    check += v[k] + w[k];
                }
                return check.is_finite();
            }
            let (cl, x) = (&clump[range.clone()], &position[range]);
            for k in 0..v.len() {
                if cl[k] == NO_CLUMP {
                    v[k] += half * im[k] * f[k];
                    w[k] += half * ii[k] * t[k];
                } else {
                    // The member is already at its place after the drift: its arm is the
                    // difference (no rotation needed).
                    let c = cl[k] as usize;
                    let arm = x[k] - frames.position[c];
                    let omega = frames.angular_velocity[c];
                    v[k] = frames.velocity[c] + omega.cross(arm);
                    w[k] = omega;
                }
                check += v[k] + w[k];
            }
            check.is_finite()
        })
        .reduce(|| true, |a, b| a && b)
}
