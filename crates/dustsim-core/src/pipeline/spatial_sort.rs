//! The particles reordered along a Morton (Z-order) curve before the first step
//! ([`World::sort_particles_spatially`]), so that particles close in space are close in memory.

use crate::body::NO_CLUMP;
use crate::error::DemError;
use crate::math::DVec3;
use crate::model::law::ForceLaw;
use crate::pipeline::World;
use crate::pipeline::world::invalid;

impl<L: ForceLaw> World<L> {
    /// Reorders the particles along a Morton (Z-order) curve through cells one largest diameter
    /// wide, so that particles close in space are close in memory (neighbour search, contact
    /// loops and wall lookups then hit the cache). Particles placed at random positions are in no
    /// spatial order otherwise. The clumps are renumbered in the new order of their members.
    /// Allowed only before the first step, while no contact has history; ids stay with their
    /// particles.
    pub fn sort_particles_spatially(&mut self) -> Result<(), DemError> {
        if self.step_count > 0 {
            return Err(invalid(
                "sort_particles_spatially",
                self.step_count as f64,
                "before the first step",
            ));
        }
        let p = &self.particles;
        if p.is_empty() {
            return Ok(());
        }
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
        // Members of a clump are sorted by their clump's centre and stay together.
        let clumps = &self.clumps;
        let centre = |k: usize| match p.clump[k] {
            NO_CLUMP => p.position[k],
            c => clumps.position[c as usize],
        };
        let mut order: Vec<usize> = (0..p.len()).collect();
        order.sort_by_key(|&k| (key(centre(k)), p.clump[k], k));
        self.particles.permute(&order);
        self.clumps.rebuild_members(&self.particles.clump);
        self.clumps.order_by_members(&mut self.particles.clump);
        self.ready = false;
        Ok(())
    }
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
        world.step().unwrap();
        assert!(world.sort_particles_spatially().is_err());
    }
}
