//! Building a world from a validated scenario: materials, walls, and the fills, whose particles
//! are placed at seeded random positions without overlapping each other or the walls.

use std::collections::HashMap;

use dustsim_core::DemError;
use dustsim_core::body::SphereSpec;
use dustsim_core::material::{MaterialId, MaterialTable};
use dustsim_core::math::DVec3;
use dustsim_core::model::law::ForceLaw;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::scene::SplitMix64;
use dustsim_core::wall::MeshWall;
use dustsim_core::wall::mesh::{
    MAX_MESH_CONTACTS, MeshContact, TriangleGrid, sphere_mesh_contacts,
};
use thiserror::Error;

use crate::scenario::parse::particle_count;
use crate::scenario::{Arrangement, Fill, Scenario};

/// Attempts per particle before a fill gives up.
const ATTEMPTS_PER_PARTICLE: usize = 2000;

/// Why a world could not be built from a scenario.
#[derive(Debug, Error)]
pub enum BuildError {
    /// The engine refused a value.
    #[error(transparent)]
    Engine(#[from] DemError),
    /// A fill could not place all its particles.
    #[error(
        "fill[{fill}]: placed only {placed} of {wanted} particles without overlap in its region; enlarge the region or reduce the amount"
    )]
    FillFailed {
        /// Index of the fill.
        fill: usize,
        /// Particles placed.
        placed: u64,
        /// Particles asked for.
        wanted: u64,
    },
}

/// The material table of a scenario.
pub fn materials(s: &Scenario) -> Result<MaterialTable, DemError> {
    let list = s.materials.iter().map(|(_, m)| *m).collect();
    let pairs: Vec<_> = s
        .interactions
        .iter()
        .map(|&(a, b, p)| (a as MaterialId, b as MaterialId, p))
        .collect();
    MaterialTable::new(list, &pairs)
}

/// The world settings of a scenario.
pub fn settings(s: &Scenario) -> WorldSettings {
    WorldSettings {
        gravity: s.simulation.gravity,
        time_step: s.simulation.time_step,
        skin: s.simulation.skin,
        expected_impact_speed: s.simulation.expected_impact_speed,
    }
}

/// The world of a scenario with its walls but no particles (what a checkpoint is restored into).
pub fn empty_world<L: ForceLaw>(s: &Scenario, law: L) -> Result<World<L>, BuildError> {
    let mut world = World::new(materials(s)?, law, settings(s))?;
    for (_, wall) in &s.walls {
        world.add_wall(*wall)?;
    }
    for (_, m) in &s.meshes {
        world.add_mesh(MeshWall::new(
            m.mesh.clone(),
            m.material as MaterialId,
            m.motion,
        ))?;
    }
    Ok(world)
}

/// The world of a scenario at time zero: walls and all fills.
pub fn build_world<L: ForceLaw>(s: &Scenario, law: L) -> Result<World<L>, BuildError> {
    let mut world = empty_world(s, law)?;
    let max_radius = s
        .shapes
        .iter()
        .map(|(_, sh)| sh.max_radius())
        .fold(0.0, f64::max);
    let mut grid = InsertionGrid::new(2.0 * max_radius.max(1e-12));
    let mesh_grids: Vec<TriangleGrid> = world
        .meshes()
        .iter()
        .map(|m| TriangleGrid::new(&m.mesh, 4.0 * max_radius.max(1e-9), max_radius))
        .collect();
    for (k, fill) in s.fills.iter().enumerate() {
        place_fill(&mut world, &mut grid, &mesh_grids, s, k, fill)?;
    }
    world.sort_particles_spatially()?;
    Ok(world)
}

fn place_fill<L: ForceLaw>(
    world: &mut World<L>,
    grid: &mut InsertionGrid,
    mesh_grids: &[TriangleGrid],
    s: &Scenario,
    index: usize,
    fill: &Fill,
) -> Result<(), BuildError> {
    let shape = s.shapes[fill.shape].1;
    let wanted = particle_count(fill, &shape, &s.materials[shape.material].1);
    let mut rng = SplitMix64::new(fill.seed);
    if fill.arrangement == Arrangement::Lattice {
        return place_on_lattice(
            world, grid, mesh_grids, &shape, index, fill, wanted, &mut rng,
        );
    }
    let mut placed = 0;
    let mut attempts = 0;
    while placed < wanted {
        if attempts >= ATTEMPTS_PER_PARTICLE * (wanted as usize).max(1) {
            return Err(BuildError::FillFailed {
                fill: index,
                placed,
                wanted,
            });
        }
        attempts += 1;
        let radius = shape.radius * (1.0 + shape.radius_spread * (2.0 * rng.uniform() - 1.0));
        let x = fill.region.sample(radius, || rng.uniform());
        if touches_a_wall(world, mesh_grids, x, radius) || grid.overlaps(world, x, radius) {
            continue;
        }
        let mut spec = SphereSpec::at_rest(radius, shape.material as MaterialId, x);
        spec.velocity = fill.velocity;
        world.add_sphere(spec)?;
        grid.insert(x, world.particles.len() - 1);
        placed += 1;
    }
    Ok(())
}

/// Places a fill's particles on staggered layers (each sphere above the hollow of four below,
/// 2.3 largest radii apart) through the region's bounding box from the lowest layer up, skipping
/// points outside the region or touching a wall, a mesh or a particle already placed.
#[allow(clippy::too_many_arguments)]
fn place_on_lattice<L: ForceLaw>(
    world: &mut World<L>,
    grid: &mut InsertionGrid,
    mesh_grids: &[TriangleGrid],
    shape: &crate::scenario::SphereShape,
    index: usize,
    fill: &Fill,
    wanted: u64,
    rng: &mut SplitMix64,
) -> Result<(), BuildError> {
    let r_max = shape.max_radius();
    let spacing = 2.3 * r_max;
    let layer_height = ((2.0 * 1.06 * r_max).powi(2) - 0.5 * spacing * spacing).sqrt();
    let outline = fill.region.outline();
    let lo = outline
        .iter()
        .fold(DVec3::splat(f64::INFINITY), |a, x| a.min(*x))
        + DVec3::splat(r_max);
    let hi = outline
        .iter()
        .fold(DVec3::splat(f64::NEG_INFINITY), |a, x| a.max(*x))
        - DVec3::splat(r_max);
    let mut placed = 0;
    let mut z = lo.z;
    let mut layer = 0;
    while placed < wanted && z <= hi.z {
        let shift = if layer % 2 == 1 { 0.5 * spacing } else { 0.0 };
        let mut y = lo.y + shift;
        while placed < wanted && y <= hi.y {
            let mut x = lo.x + shift;
            while placed < wanted && x <= hi.x {
                let p = DVec3::new(x, y, z);
                x += spacing;
                let radius =
                    shape.radius * (1.0 + shape.radius_spread * (2.0 * rng.uniform() - 1.0));
                if !fill.region.contains(p, radius)
                    || touches_a_wall(world, mesh_grids, p, radius)
                    || grid.overlaps(world, p, radius)
                {
                    continue;
                }
                let mut spec = SphereSpec::at_rest(radius, shape.material as MaterialId, p);
                spec.velocity = fill.velocity;
                world.add_sphere(spec)?;
                grid.insert(p, world.particles.len() - 1);
                placed += 1;
            }
            y += spacing;
        }
        z += layer_height;
        layer += 1;
    }
    if placed < wanted {
        return Err(BuildError::FillFailed {
            fill: index,
            placed,
            wanted,
        });
    }
    Ok(())
}

/// Whether a sphere at `x` of `radius` would touch an analytic wall or a mesh.
fn touches_a_wall<L: ForceLaw>(
    world: &World<L>,
    mesh_grids: &[TriangleGrid],
    x: DVec3,
    radius: f64,
) -> bool {
    let analytic = world.walls().iter().any(|wall| {
        (0..wall.current.surface_count())
            .any(|surface| wall.current.nearest(surface, x, radius).is_some())
    });
    let mut found = [MeshContact {
        point: DVec3::ZERO,
        normal: DVec3::ZERO,
        distance: 0.0,
    }; MAX_MESH_CONTACTS];
    analytic
        || world.meshes().iter().zip(mesh_grids).any(|(m, g)| {
            sphere_mesh_contacts(&m.mesh, g, m.to_mesh_frame(x), radius, &mut found) > 0
        })
}

/// A hash grid of the particles placed so far, for overlap tests during insertion.
struct InsertionGrid {
    cell: f64,
    cells: HashMap<[i64; 3], Vec<usize>>,
}

impl InsertionGrid {
    fn new(cell: f64) -> Self {
        Self {
            cell,
            cells: HashMap::new(),
        }
    }

    fn key(&self, x: DVec3) -> [i64; 3] {
        (x / self.cell).floor().as_i64vec3().to_array()
    }

    fn insert(&mut self, x: DVec3, index: usize) {
        let key = self.key(x);
        self.cells.entry(key).or_default().push(index);
    }

    fn overlaps<L: ForceLaw>(&self, world: &World<L>, x: DVec3, radius: f64) -> bool {
        let [cx, cy, cz] = self.key(x);
        let p = &world.particles;
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let Some(list) = self.cells.get(&[cx + dx, cy + dy, cz + dz]) else {
                        continue;
                    };
                    for &j in list {
                        let reach = radius + p.radius[j];
                        if x.distance_squared(p.position[j]) < reach * reach {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}
