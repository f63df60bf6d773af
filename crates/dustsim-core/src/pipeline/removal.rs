//! Removing bodies from a running world: the "remove the particles in a region at time t"
//! event of the laboratory tests (a fill struck off level with a cylinder's rim, a column
//! trimmed flat before the tube is lifted).
//!
//! A body is removed whole: a free sphere, or a clump with every member sphere. The world's
//! state is taken as a snapshot, the removed bodies' entries are dropped from every array (the
//! particles, the clumps, the touching pairs and their histories, the wall histories and
//! flags, the mesh contact memory), the indices are renumbered in order, and the world is
//! restored from the result. The remaining particles keep their ids, their state and the
//! history of every contact between them, bit for bit; the forces of the last evaluation are
//! kept as they were, so the half kick that follows still includes the removed bodies' last
//! push (one half step, dt/2, of a force that then vanishes: the removal is instantaneous),
//! and the next evaluation has none of it. Impact statistics and dropped-contact counts stay
//! as they were.

use crate::body::NO_CLUMP;
use crate::error::DemError;
use crate::math::DVec3;
use crate::model::law::ForceLaw;
use crate::pipeline::spatial_sort::permute_blocks;
use crate::pipeline::{World, WorldState};

/// What a removal took out.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Removed {
    /// Bodies removed (free spheres and clumps).
    pub bodies: usize,
    /// Spheres removed (a clump counts its members).
    pub spheres: usize,
    /// Their total mass, kg.
    pub mass: f64,
}

impl WorldState {
    /// Drops every body for which `remove(centre)` is true, `centre` being a free sphere's
    /// centre or a clump's centre of mass (m), and renumbers what is left in its order.
    pub fn remove_bodies(&mut self, mut remove: impl FnMut(DVec3) -> bool) -> Removed {
        let n = self.particles.len();
        let clump_gone: Vec<bool> = self.clumps.position.iter().map(|&x| remove(x)).collect();
        let mut keep = vec![true; n];
        let mut removed = Removed::default();
        for (k, kept) in keep.iter_mut().enumerate() {
            let c = self.particles.clump[k];
            let gone = if c == NO_CLUMP {
                remove(self.particles.position[k])
            } else {
                clump_gone[c as usize]
            };
            if gone {
                *kept = false;
                removed.spheres += 1;
                if c == NO_CLUMP {
                    removed.bodies += 1;
                    removed.mass += self.particles.mass[k];
                }
            }
        }
        for (c, _) in clump_gone.iter().enumerate().filter(|(_, g)| **g) {
            removed.bodies += 1;
            removed.mass += self.clumps.mass[c];
        }
        if removed.bodies == 0 {
            return removed;
        }

        // New particle and clump indices (u32::MAX for removed ones).
        let mut new_index = vec![u32::MAX; n];
        for (next, (k, _)) in keep.iter().enumerate().filter(|(_, k)| **k).enumerate() {
            new_index[k] = next as u32;
        }
        let mut new_clump = vec![NO_CLUMP; clump_gone.len()];
        for (next, (c, _)) in clump_gone
            .iter()
            .enumerate()
            .filter(|(_, g)| !**g)
            .enumerate()
        {
            new_clump[c] = next as u32;
        }

        // Particles: every array, in order.
        let order: Vec<usize> = (0..n).filter(|&k| keep[k]).collect();
        self.particles.permute(&order);
        for c in &mut self.particles.clump {
            if *c != NO_CLUMP {
                *c = new_clump[*c as usize];
            }
        }

        // Clumps: every array, in order; the member lists from the particles.
        let clumps = &mut self.clumps;
        fn retain<T: Copy>(v: &mut Vec<T>, gone: &[bool]) {
            let mut k = 0;
            v.retain(|_| {
                k += 1;
                !gone[k - 1]
            });
        }
        retain(&mut clumps.position, &clump_gone);
        retain(&mut clumps.velocity, &clump_gone);
        retain(&mut clumps.orientation, &clump_gone);
        retain(&mut clumps.angular_momentum, &clump_gone);
        retain(&mut clumps.angular_velocity, &clump_gone);
        retain(&mut clumps.inertia, &clump_gone);
        retain(&mut clumps.mass, &clump_gone);
        retain(&mut clumps.density, &clump_gone);
        retain(&mut clumps.force, &clump_gone);
        retain(&mut clumps.torque, &clump_gone);
        clumps.rebuild_members(&self.particles.clump);

        // Touching pairs between kept particles, renumbered (the order is kept, since the
        // renumbering is increasing).
        let words = self.history_words;
        let mut pairs = Vec::with_capacity(self.pairs.len());
        let mut history = Vec::with_capacity(self.pair_history.len());
        for (p, [i, j]) in self.pairs.iter().enumerate() {
            let (a, b) = (new_index[*i as usize], new_index[*j as usize]);
            if a != u32::MAX && b != u32::MAX {
                pairs.push([a, b]);
                history.extend_from_slice(&self.pair_history[p * words..(p + 1) * words]);
            }
        }
        self.pairs = pairs;
        self.pair_history = history;

        // Per-particle blocks: wall history and flags, mesh memory (the kept ones, in order).
        permute_blocks(&mut self.wall_history, self.wall_slots * words, &order);
        permute_blocks(&mut self.wall_touching, self.wall_slots, &order);
        permute_blocks(&mut self.mesh_memory, self.mesh_slots * (4 + words), &order);
        removed
    }
}

impl<L: ForceLaw> World<L> {
    /// Removes every body for which `remove(centre)` is true (`centre`: a free sphere's centre,
    /// a clump's centre of mass, m) and goes on with the rest as described in the module
    /// documentation. Prepares the world first if it has not stepped yet.
    pub fn remove_bodies(
        &mut self,
        remove: impl FnMut(DVec3) -> bool,
    ) -> Result<Removed, DemError> {
        let mut state = self.snapshot()?;
        let removed = state.remove_bodies(remove);
        if removed.bodies > 0 {
            self.restore(state)?;
        }
        Ok(removed)
    }
}
