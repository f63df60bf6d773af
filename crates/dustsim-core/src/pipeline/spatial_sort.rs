//! The particles reordered along a Morton (Z-order) curve ([`World::sort_particles_spatially`]),
//! so that particles close in space are close in memory: before the first step, and again
//! while a run goes on, since the flow mixes them.

use crate::body::NO_CLUMP;
use crate::body::Particles;
use crate::body::clumps::Clumps;
use crate::contact::history::HistoryWords;
use crate::error::DemError;
use crate::math::DVec3;
use crate::model::law::ForceLaw;
use crate::pipeline::world::invalid;
use crate::pipeline::{World, WorldState};

impl<L: ForceLaw> World<L> {
    /// Reorders the particles along a Morton (Z-order) curve through cells one largest diameter
    /// wide, so that particles close in space are close in memory (neighbour search, contact
    /// loops and wall lookups then hit the cache, and each thread's share of a stage is one
    /// region of space). Particles placed at random positions are in no spatial order
    /// otherwise, and a flow mixes them. The clumps are renumbered in the new order of their
    /// members; ids stay with their particles. Before the first step the particles are simply
    /// reordered; later the world's state goes through [`WorldState::renumber`] (every contact
    /// keeps its history, a pair whose bodies swap places seeing it from the other side), so
    /// the run goes on with the same contacts: the sums of each particle's contacts are then
    /// added in another order, which changes the trajectories by round-off only.
    pub fn sort_particles_spatially(&mut self) -> Result<(), DemError> {
        if self.particles.is_empty() {
            return Ok(());
        }
        if !self.ready && self.step_count == 0 {
            let order = spatial_order(&self.particles, &self.clumps);
            self.particles.permute(&order);
            self.clumps.rebuild_members(&self.particles.clump);
            self.clumps.order_by_members(&mut self.particles.clump);
            self.ready = false;
            return Ok(());
        }
        let mut state = self.snapshot()?;
        let order = spatial_order(&state.particles, &state.clumps);
        if order.iter().enumerate().all(|(new, &old)| new == old) {
            return Ok(());
        }
        state.renumber(&order, |words| {
            L::History::read_words(words).swapped().write_words(words)
        })?;
        // (The restore fixes the time step it is given; the world keeps its own choice.)
        let time_step = self.settings.time_step;
        self.restore(state)?;
        self.settings.time_step = time_step;
        Ok(())
    }
}

/// The particles' order along a Morton curve through cells one largest diameter wide (`order[new]
/// = old`); a clump's members are placed by their clump's centre and stay together, in
/// member order.
fn spatial_order(p: &Particles, clumps: &Clumps) -> Vec<usize> {
    let cell = (2.0 * p.max_radius()).max(f64::MIN_POSITIVE);
    let lo = p
        .position
        .iter()
        .fold(DVec3::splat(f64::INFINITY), |a, x| a.min(*x));
    let key = |x: DVec3| {
        let c = ((x - lo) / cell)
            .floor()
            .max(DVec3::ZERO)
            .min(DVec3::splat(2_097_151.0));
        morton(c.x as u64) | (morton(c.y as u64) << 1) | (morton(c.z as u64) << 2)
    };
    let centre = |k: usize| match p.clump[k] {
        NO_CLUMP => p.position[k],
        c => clumps.position[c as usize],
    };
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by_key(|&k| (key(centre(k)), p.clump[k], k));
    order
}

impl WorldState {
    /// Renumbers the particles: new particle `k` is old particle `order[k]` (a permutation of
    /// the particles; a clump's members must stay consecutive, in their order), with every
    /// array that is kept per particle (the state, the wall histories and flags, the mesh
    /// memory) and the clumps renumbered in the new order of their members. A touching pair
    /// keeps its history; where the renumbering puts its j before its i, the pair is stored
    /// the other way round and `swap_history` turns its history's words into those of the
    /// contact seen from the other body ([`HistoryWords::swapped`]).
    /// An `order` that is not a permutation of the particles is refused (and the state left as
    /// it was); one that splits a clump's members is refused by [`World::restore`].
    pub fn renumber(
        &mut self,
        order: &[usize],
        swap_history: impl Fn(&mut [f64]),
    ) -> Result<(), DemError> {
        let n = self.particles.len();
        if order.len() != n {
            return Err(invalid(
                "renumber.order length",
                order.len() as f64,
                "the particle count",
            ));
        }
        let mut new_index = vec![u32::MAX; n];
        for (new, &old) in order.iter().enumerate() {
            if old >= n || new_index[old] != u32::MAX {
                return Err(invalid("renumber.order", old as f64, "each particle once"));
            }
            new_index[old] = new as u32;
        }
        self.particles.permute(order);
        self.clumps.rebuild_members(&self.particles.clump);
        self.clumps.order_by_members(&mut self.particles.clump);

        let words = self.history_words;
        let mut pairs: Vec<([u32; 2], usize)> = Vec::with_capacity(self.pairs.len());
        for (c, &[i, j]) in self.pairs.iter().enumerate() {
            let (a, b) = (new_index[i as usize], new_index[j as usize]);
            if a < b {
                pairs.push(([a, b], c));
            } else {
                swap_history(&mut self.pair_history[c * words..(c + 1) * words]);
                pairs.push(([b, a], c));
            }
        }
        pairs.sort_unstable_by_key(|&(pair, _)| pair);
        let mut history = Vec::with_capacity(self.pair_history.len());
        for &(_, c) in &pairs {
            history.extend_from_slice(&self.pair_history[c * words..(c + 1) * words]);
        }
        self.pairs = pairs.into_iter().map(|(pair, _)| pair).collect();
        self.pair_history = history;

        permute_blocks(&mut self.wall_history, self.wall_slots * words, order);
        permute_blocks(&mut self.wall_touching, self.wall_slots, order);
        permute_blocks(&mut self.mesh_memory, self.mesh_slots * (4 + words), order);
        Ok(())
    }
}

/// `v` as blocks of `block` entries per particle, taken in `order` (old particle indices: a
/// permutation, or the kept particles in order for a removal).
pub(super) fn permute_blocks<T: Copy>(v: &mut Vec<T>, block: usize, order: &[usize]) {
    if block == 0 {
        return;
    }
    let mut out = Vec::with_capacity(order.len() * block);
    for &old in order {
        out.extend_from_slice(&v[old * block..(old + 1) * block]);
    }
    *v = out;
}

/// Spreads the low 21 bits of `v` to every third bit (for a 3D Morton key).
fn morton(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | (x << 32)) & 0x1f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x1f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::SphereSpec;
    use crate::material::{InteractionProperties, Material, MaterialId, MaterialTable};
    use crate::model::law::ContactLaw;
    use crate::model::normal::Hertz;
    use crate::model::rolling::NoRollingResistance;
    use crate::model::tangential::Mindlin;
    use crate::pipeline::WorldSettings;

    #[test]
    fn morton_spreads_bits() {
        assert_eq!(morton(0b1), 0b1);
        assert_eq!(morton(0b10), 0b1000);
        assert_eq!(morton(0b11), 0b1001);
        assert_eq!(morton(0x1f_ffff).count_ones(), 21);
        assert_eq!(morton(0x1f_ffff), 0x1249_2492_4924_9249);
    }

    #[test]
    fn spatial_sort_keeps_each_particle_whole_and_groups_neighbours() {
        let pe = Material {
            density: 950.0,
            poisson_ratio: 0.4,
            shear_modulus: 1e7,
        };
        let pair = InteractionProperties {
            restitution: 0.5,
            friction: 0.2,
            rolling_friction: 0.0,
        };
        let law = ContactLaw {
            normal: Hertz::default(),
            tangential: Mindlin,
            rolling: NoRollingResistance,
        };
        let materials =
            MaterialTable::new(vec![pe], &[(MaterialId(0), MaterialId(0), pair)]).unwrap();
        let mut world = World::new(materials, law, WorldSettings::default()).unwrap();
        let xs = [0.5, 0.0, 0.25, 0.01, 0.49];
        for (k, x) in xs.iter().enumerate() {
            let mut s = SphereSpec::at_rest(1e-3, MaterialId(0), DVec3::new(*x, 0.0, 0.0));
            s.velocity = DVec3::X * k as f64;
            world.add_sphere(s).unwrap();
        }
        world.sort_particles_spatially().unwrap();
        let p = &world.particles;
        let order: Vec<f64> = p.position.iter().map(|x| x.x).collect();
        assert_eq!(order, vec![0.0, 0.01, 0.25, 0.49, 0.5]);
        for k in 0..p.len() {
            assert_eq!(
                p.velocity[k].x, p.id[k].0 as f64,
                "velocity stays with its particle"
            );
        }
        // Once running, the sort goes through the world's state (tests/spatial_sort.rs).
        world.step().unwrap();
        world.sort_particles_spatially().unwrap();
        assert_eq!(world.particles.position.len(), xs.len());
    }
}
