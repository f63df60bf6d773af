//! Building a world from a validated scenario: materials, walls, and the fills, whose particles
//! (spheres, or clumps at uniformly random orientations) are placed at seeded random positions
//! or on a lattice without overlapping each other or the walls.

use dustsim_core::DemError;
use dustsim_core::body::SphereSpec;
use dustsim_core::body::clumps::ClumpSpec;
use dustsim_core::material::{MaterialId, MaterialTable};
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::model::law::ForceLaw;
use dustsim_core::neighbour::CellGrid;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::random::{SplitMix64, random_orientation};
use dustsim_core::wall::MeshWall;
use dustsim_core::wall::mesh::{MeshSearch, TriangleGrid, sphere_mesh_contacts};
use thiserror::Error;

use crate::scenario::parse::particle_count;
use crate::scenario::{Arrangement, Fill, Scenario, Shape, ShapeKind};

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

/// The engine's id of the scenario's material `index` (its place in `[materials]`, as the
/// scenario's name lookups give it).
fn material_id(index: usize) -> MaterialId {
    MaterialId(index as u32)
}

/// The material table of a scenario.
pub fn materials(s: &Scenario) -> Result<MaterialTable, DemError> {
    let list = s.materials.iter().map(|(_, m)| *m).collect();
    let pairs: Vec<_> = s
        .interactions
        .iter()
        .map(|&(a, b, p)| (material_id(a), material_id(b), p))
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
            material_id(m.material),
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
    let mut grid = PlacedParticles::new(2.0 * max_radius.max(1e-12));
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
    grid: &mut PlacedParticles,
    mesh_grids: &[TriangleGrid],
    s: &Scenario,
    index: usize,
    fill: &Fill,
) -> Result<(), BuildError> {
    let shape = &s.shapes[fill.shape].1;
    let wanted = particle_count(fill, shape, &s.materials[shape.material].1);
    let mut rng = SplitMix64::new(fill.seed);
    let mut placer = Placer {
        world,
        grid,
        mesh_grids,
        shape,
        velocity: fill.velocity,
        spheres: Vec::new(),
    };
    let placed = match fill.arrangement {
        Arrangement::Lattice => placer.on_lattice(fill, wanted, &mut rng)?,
        Arrangement::Random => placer.at_random(fill, wanted, &mut rng)?,
    };
    if placed < wanted {
        return Err(BuildError::FillFailed {
            fill: index,
            placed,
            wanted,
        });
    }
    Ok(())
}

/// What one drawn particle is: a sphere's radius, or a clump's orientation.
#[derive(Debug, Clone, Copy)]
enum Draw {
    Sphere(f64),
    Clump(DQuat),
}

/// Places the particles of one fill, each without touching a wall, a mesh or a particle
/// placed before.
struct Placer<'a, L: ForceLaw> {
    world: &'a mut World<L>,
    grid: &'a mut PlacedParticles,
    mesh_grids: &'a [TriangleGrid],
    shape: &'a Shape,
    velocity: DVec3,
    /// The spheres (centre, radius) of the candidate particle.
    spheres: Vec<(DVec3, f64)>,
}

impl<L: ForceLaw> Placer<'_, L> {
    /// A random size (spheres) or a uniformly random orientation (clumps).
    fn draw(&self, rng: &mut SplitMix64) -> Draw {
        match &self.shape.kind {
            ShapeKind::Sphere {
                radius,
                radius_spread,
            } => Draw::Sphere(radius * (1.0 + radius_spread * (2.0 * rng.uniform() - 1.0))),
            ShapeKind::Clump(_) => Draw::Clump(random_orientation(rng)),
        }
    }

    /// Radius of the sphere about the particle's centre that holds it, m.
    fn reach(&self, draw: Draw) -> f64 {
        match draw {
            Draw::Sphere(r) => r,
            Draw::Clump(_) => self.shape.bounding_radius(),
        }
    }

    /// Adds the particle `draw` centred at `x` when none of its spheres touches anything;
    /// returns whether it did.
    fn try_place(&mut self, draw: Draw, x: DVec3) -> Result<bool, BuildError> {
        self.spheres.clear();
        match (draw, &self.shape.kind) {
            (Draw::Clump(q), ShapeKind::Clump(c)) => self.spheres.extend(
                c.template
                    .members()
                    .iter()
                    .map(|m| (x + q * m.centre, m.radius)),
            ),
            (Draw::Sphere(r), _) => self.spheres.push((x, r)),
            (Draw::Clump(_), ShapeKind::Sphere { radius, .. }) => self.spheres.push((x, *radius)),
        }
        let blocked = self.spheres.iter().any(|&(y, r)| {
            touches_a_wall(self.world, self.mesh_grids, y, r)
                || self.grid.overlaps(self.world, y, r)
        });
        if blocked {
            return Ok(false);
        }
        let material = material_id(self.shape.material);
        match (draw, &self.shape.kind) {
            (Draw::Clump(q), ShapeKind::Clump(c)) => {
                let mut spec = ClumpSpec::at_rest(material, c.density, x, q);
                spec.velocity = self.velocity;
                self.world.add_clump(&c.template, spec)?;
            }
            _ => {
                let mut spec = SphereSpec::at_rest(self.spheres[0].1, material, x);
                spec.velocity = self.velocity;
                self.world.add_sphere(spec)?;
            }
        }
        self.grid.added(self.world);
        Ok(true)
    }

    /// Particles at random positions of the region; returns how many were placed.
    fn at_random(
        &mut self,
        fill: &Fill,
        wanted: u64,
        rng: &mut SplitMix64,
    ) -> Result<u64, BuildError> {
        let mut placed = 0;
        let mut attempts = 0;
        while placed < wanted && attempts < ATTEMPTS_PER_PARTICLE * (wanted as usize).max(1) {
            attempts += 1;
            let draw = self.draw(rng);
            let x = fill.region.sample(self.reach(draw), || rng.uniform());
            if self.try_place(draw, x)? {
                placed += 1;
            }
        }
        Ok(placed)
    }

    /// Particles on staggered layers (each above the hollow of four below, 2.3 bounding radii
    /// apart) through the region's bounding box from the lowest layer up, skipping points
    /// outside the region or touching a wall, a mesh or a particle already placed; returns how
    /// many were placed.
    fn on_lattice(
        &mut self,
        fill: &Fill,
        wanted: u64,
        rng: &mut SplitMix64,
    ) -> Result<u64, BuildError> {
        let r_max = self.shape.bounding_radius();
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
                    let draw = self.draw(rng);
                    if fill.region.contains(p, self.reach(draw)) && self.try_place(draw, p)? {
                        placed += 1;
                    }
                }
                y += spacing;
            }
            z += layer_height;
            layer += 1;
        }
        Ok(placed)
    }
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
    let mut search = MeshSearch::default();
    analytic
        || world.meshes().iter().zip(mesh_grids).any(|(m, g)| {
            let y = m.to_mesh_frame(x);
            !sphere_mesh_contacts(&m.mesh, g.near(y), y, radius, &mut search).is_empty()
        })
}

/// The particles placed so far, for overlap tests during insertion: the engine's cell grid over
/// all but the latest few (it is built from a fixed set of positions), rebuilt once
/// `REGRID_EVERY` particles have been added since, and those latest tested one by one.
struct PlacedParticles {
    /// Cell edge length asked for, m: at least the largest sum of two radii.
    cell: f64,
    grid: CellGrid,
    /// Particles `0..gridded` are in the grid.
    gridded: usize,
}

/// How many particles are added between rebuilds of the insertion grid.
const REGRID_EVERY: usize = 128;

impl PlacedParticles {
    fn new(cell: f64) -> Self {
        Self {
            cell,
            grid: CellGrid::default(),
            gridded: 0,
        }
    }

    /// Takes the particles added to `world` since the last call into account.
    fn added<L: ForceLaw>(&mut self, world: &World<L>) {
        let n = world.particles().len();
        if n - self.gridded >= REGRID_EVERY {
            self.grid.build(world.particles().positions(), self.cell);
            self.gridded = n;
        }
    }

    /// Whether a sphere at `x` of `radius` overlaps a particle of `world`.
    fn overlaps<L: ForceLaw>(&self, world: &World<L>, x: DVec3, radius: f64) -> bool {
        let p = world.particles();
        let touches = |j: usize| {
            let reach = radius + p.radii()[j];
            x.distance_squared(p.positions()[j]) < reach * reach
        };
        let mut found = false;
        if self.gridded > 0 {
            self.grid
                .for_each_near(x, |j| found = found || touches(j as usize));
        }
        found || (self.gridded..p.len()).any(touches)
    }
}
