//! The stages of one time step. Each stage borrows only the data it needs, so the signatures
//! show the data flow; [`super::World::step`] calls them in order.

use rayon::prelude::*;

use crate::body::Particles;
use crate::contact::{PairContacts, PairOutput};
use crate::error::DemError;
use crate::geometry::sphere_sphere::{BodyAtContact, sphere_sphere, sphere_surface};
use crate::material::MaterialId;
use crate::math::{DVec3, is_finite};
use crate::model::law::ForceLaw;
use crate::neighbour::VerletList;
use crate::wall::{Wall, WallLoad};

/// Particles per chunk of the per-particle stage. Fixed, so that wall loads are summed in the
/// same order whatever the number of threads.
pub const PARTICLE_CHUNK: usize = 1024;

/// One surface of one wall that a sphere can touch once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WallSlot {
    /// Index of the wall.
    pub wall: usize,
    /// Index of the surface within the wall.
    pub surface: usize,
}

/// Read-only view of the particle state a contact needs.
#[derive(Clone, Copy)]
pub struct BodyView<'a> {
    position: &'a [DVec3],
    velocity: &'a [DVec3],
    angular_velocity: &'a [DVec3],
    radius: &'a [f64],
    mass: &'a [f64],
    material: &'a [MaterialId],
}

impl<'a> BodyView<'a> {
    /// The view of `p`'s state.
    pub fn of(p: &'a Particles) -> Self {
        Self::new(
            &p.position,
            &p.velocity,
            &p.angular_velocity,
            &p.radius,
            &p.mass,
            &p.material,
        )
    }

    /// A view built from the individual particle arrays.
    pub fn new(
        position: &'a [DVec3],
        velocity: &'a [DVec3],
        angular_velocity: &'a [DVec3],
        radius: &'a [f64],
        mass: &'a [f64],
        material: &'a [MaterialId],
    ) -> Self {
        Self {
            position,
            velocity,
            angular_velocity,
            radius,
            mass,
            material,
        }
    }

    #[inline]
    fn body(&self, i: usize) -> BodyAtContact {
        BodyAtContact {
            position: self.position[i],
            velocity: self.velocity[i],
            angular_velocity: self.angular_velocity[i],
            radius: self.radius[i],
            mass: self.mass[i],
        }
    }
}

/// Stage 1: each wall's pose and surface velocity at time `t` (s).
pub fn move_walls(walls: &mut [Wall], t: f64) {
    for wall in walls {
        wall.move_to(t);
    }
}

/// Stage 3: rebuilds the Verlet list when some particle moved more than half the skin (or
/// `force` is set), carrying contact history over. Returns whether it rebuilt.
pub fn refresh_neighbours<H: Copy + Default + PartialEq>(
    neighbours: &mut VerletList,
    contacts: &mut PairContacts<H>,
    particles: &Particles,
    force: bool,
) -> bool {
    if !force && !neighbours.needs_rebuild(&particles.position) {
        return false;
    }
    let buffer = contacts.begin_rebuild();
    neighbours.rebuild(&particles.position, &particles.radius, buffer);
    contacts.finish_rebuild(particles.len());
    true
}

/// Stages 4 and 5 for pairs: contact geometry and force of every candidate pair, in parallel,
/// each pair writing only its own history and output. A pair that does not touch forgets its
/// history.
pub fn compute_pair_forces<L: ForceLaw>(
    law: &L,
    params: &[L::Params],
    n_materials: usize,
    bodies: BodyView<'_>,
    contacts: &mut PairContacts<L::History>,
    dt: f64,
) {
    let PairContacts {
        pairs,
        history,
        output,
        ..
    } = contacts;
    (
        pairs.par_iter(),
        history.par_iter_mut(),
        output.par_iter_mut(),
    )
        .into_par_iter()
        .with_min_len(512)
        .for_each(|(&[i, j], h, out)| {
            let (i, j) = (i as usize, j as usize);
            match sphere_sphere(&bodies.body(i), &bodies.body(j)) {
                Some((k, arm_i, arm_j)) => {
                    let p = &params
                        [bodies.material[i] as usize * n_materials + bodies.material[j] as usize];
                    let c = law.evaluate(p, &k, h, dt);
                    *out = PairOutput {
                        force_i: c.force,
                        torque_i: arm_i.cross(c.force) + c.rolling_torque,
                        torque_j: arm_j.cross(-c.force) - c.rolling_torque,
                        overlap: k.overlap,
                    };
                }
                None => {
                    *h = L::History::default();
                    *out = PairOutput::default();
                }
            }
        });
}

/// Everything the per-particle stage needs about the walls.
pub struct WallContext<'a, L: ForceLaw> {
    /// The walls at their current pose.
    pub walls: &'a [Wall],
    /// The surfaces a sphere can touch.
    pub slots: &'a [WallSlot],
    /// History per particle and slot (`slots.len().max(1)` entries per particle).
    pub history: &'a mut [L::History],
    /// Loads per chunk and wall (`walls.len().max(1)` entries per chunk).
    pub chunk_loads: &'a mut [WallLoad],
}

/// Stages 4-6 for each particle: sums its pair contacts in a fixed order, adds gravity, and
/// computes its contacts with the walls (whose loads are accumulated per chunk). Writes the
/// total force and torque of every particle.
#[allow(clippy::too_many_arguments)]
pub fn reduce_to_bodies<L: ForceLaw>(
    law: &L,
    params: &[L::Params],
    n_materials: usize,
    bodies: BodyView<'_>,
    contacts: &PairContacts<L::History>,
    gravity: DVec3,
    walls: WallContext<'_, L>,
    force: &mut [DVec3],
    torque: &mut [DVec3],
    dt: f64,
) {
    let stride = walls.slots.len().max(1);
    let wall_stride = walls.walls.len().max(1);
    let (wall_list, slots) = (walls.walls, walls.slots);
    force
        .par_chunks_mut(PARTICLE_CHUNK)
        .zip(torque.par_chunks_mut(PARTICLE_CHUNK))
        .zip(walls.history.par_chunks_mut(PARTICLE_CHUNK * stride))
        .zip(walls.chunk_loads.par_chunks_mut(wall_stride))
        .enumerate()
        .for_each(|(c, (((f_chunk, t_chunk), h_chunk), loads))| {
            loads.fill(WallLoad::default());
            for (k, (f_out, t_out)) in f_chunk.iter_mut().zip(t_chunk.iter_mut()).enumerate() {
                let p = c * PARTICLE_CHUNK + k;
                let (mut f, mut t) = contacts.gather(p);
                f += bodies.mass[p] * gravity;
                let body = bodies.body(p);
                for (s, slot) in slots.iter().enumerate() {
                    let h = &mut h_chunk[k * stride + s];
                    let wall = &wall_list[slot.wall];
                    let hit = wall.current.nearest(slot.surface, body.position).and_then(
                        |(point, normal)| {
                            sphere_surface(
                                &body,
                                point,
                                normal,
                                wall.pose.velocity_at(point),
                                wall.pose.angular_velocity,
                            )
                        },
                    );
                    let Some((kin, arm)) = hit else {
                        *h = L::History::default();
                        continue;
                    };
                    let params =
                        &params[bodies.material[p] as usize * n_materials + wall.material as usize];
                    let cf = law.evaluate(params, &kin, h, dt);
                    let torque_on_sphere = arm.cross(cf.force) + cf.rolling_torque;
                    f += cf.force;
                    t += torque_on_sphere;
                    let lever = body.position + arm - wall.pose.current_pivot();
                    let load = &mut loads[slot.wall];
                    load.force -= cf.force;
                    load.torque += lever.cross(-cf.force) - cf.rolling_torque;
                    load.contacts += 1;
                }
                *f_out = f;
                *t_out = t;
            }
        });
}

/// Sums the per-chunk wall loads in chunk order into `loads`.
pub fn sum_wall_loads(chunk_loads: &[WallLoad], loads: &mut [WallLoad]) {
    loads.fill(WallLoad::default());
    if loads.is_empty() {
        return;
    }
    for chunk in chunk_loads.chunks(loads.len()) {
        for (total, part) in loads.iter_mut().zip(chunk) {
            total.add(part);
        }
    }
}

/// Stage 8 check: the first particle (lowest index) with a non-finite position, velocity or
/// angular velocity, and which quantity it is.
pub fn first_non_finite(p: &Particles) -> Option<(usize, &'static str)> {
    let index = (
        p.position.par_iter(),
        p.velocity.par_iter(),
        p.angular_velocity.par_iter(),
    )
        .into_par_iter()
        .with_min_len(4096)
        .position_first(|(x, v, w)| !(is_finite(*x) && is_finite(*v) && is_finite(*w)))?;
    let quantity = if !is_finite(p.position[index]) {
        "position"
    } else if !is_finite(p.velocity[index]) {
        "velocity"
    } else {
        "angular velocity"
    };
    Some((index, quantity))
}

/// Builds the error for a non-finite particle, with the likely cause.
pub fn non_finite_error(
    particle_id: u64,
    quantity: &'static str,
    time: f64,
    step: u64,
    likely_cause: String,
) -> DemError {
    DemError::NonFiniteState {
        particle_id,
        quantity,
        time,
        step,
        likely_cause,
    }
}
