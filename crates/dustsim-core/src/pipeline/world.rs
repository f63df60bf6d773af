//! The simulation world: particles, walls, materials, the contact law and the neighbour
//! structures, advanced one time step at a time by [`World::step`]. Here: the world's state, its
//! construction (bodies, walls and meshes added and checked), its preparation and the stepping;
//! the stages of a step are in `stages`, the spatial sort of the particles in `spatial_sort`,
//! the energies, contact counts and diagnosis in `diagnostics`, snapshots in `snapshot`.

use crate::body::clump::ClumpTemplate;
use crate::body::clumps::{ClumpSpec, ClumpState, Clumps};
use crate::body::{ParticleId, Particles, SphereSpec};
use crate::contact::PairContacts;
use crate::contact::impacts::{ImpactStatistics, KindImpacts};
use crate::error::DemError;
use crate::material::{MaterialId, MaterialTable};
use crate::math::{DVec3, is_finite};
use crate::model::law::ForceLaw;
use crate::neighbour::VerletList;
use crate::pipeline::step::{Chunks, PARTICLE_CHUNK, WallSlot};
use crate::pipeline::timings::{Stage, StageTimings};
use crate::timestep::TimeStepChoice;
use crate::wall::mesh::TriangleGrid;
use crate::wall::{DroppedContacts, MESH_SLOTS, MeshSlot, MeshWall, Wall, WallLoad, WallShape};
use std::num::NonZeroU64;
use std::time::Instant;

/// Settings of a world that are not particles, walls or materials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldSettings {
    /// Gravitational acceleration, m/s^2.
    pub gravity: DVec3,
    /// How the time step is chosen.
    pub time_step: TimeStepChoice,
    /// Verlet skin, m; `None` for a quarter of the largest radius.
    pub skin: Option<f64>,
    /// Fastest impact speed expected, m/s, for the contact-time check.
    pub expected_impact_speed: f64,
}

impl Default for WorldSettings {
    fn default() -> Self {
        Self {
            gravity: DVec3::new(0.0, 0.0, -9.81),
            time_step: TimeStepChoice::RayleighFraction(0.2),
            skin: None,
            expected_impact_speed: 1.0,
        }
    }
}

/// A DEM simulation of spheres, rigid clumps of spheres and walls under the contact law `L`.
#[derive(Debug, Clone)]
pub struct World<L: ForceLaw> {
    /// The particles: free spheres and the member spheres of the clumps (read with
    /// [`World::particles`]; added and removed only through the world, which keeps its other
    /// per-particle arrays in step).
    pub(crate) particles: Particles,
    pub(crate) clumps: Clumps,
    pub(crate) walls: Vec<Wall>,
    pub(crate) meshes: Vec<MeshWall>,
    pub(crate) mesh_slots: Vec<MeshSlot<L::History>>,
    /// Per particle, the mesh triangles it may touch before the next proximity check.
    pub(crate) mesh_list: crate::neighbour::TriangleList,
    /// The meshes' poses at the last proximity check.
    pub(crate) mesh_checked_at: Vec<crate::wall::Pose>,
    pub(crate) materials: MaterialTable,
    pub(crate) law: L,
    pub(crate) pair_params: Vec<L::Params>,
    pub(crate) settings: WorldSettings,
    pub(crate) time_step: f64,
    pub(crate) time: f64,
    pub(crate) step_count: u64,
    pub(crate) contacts: PairContacts<L::History>,
    pub(crate) neighbours: VerletList,
    pub(crate) wall_slots: Vec<WallSlot>,
    pub(crate) wall_history: Vec<L::History>,
    /// Per particle and wall surface (as `wall_history`), whether they touched in the last
    /// force evaluation.
    pub(crate) wall_touching: Vec<bool>,
    pub(crate) wall_loads: Vec<WallLoad>,
    pub(crate) chunk_loads: Vec<WallLoad>,
    /// What the mesh contact limits dropped, per chunk of the last force evaluation.
    pub(crate) chunk_dropped: Vec<DroppedContacts>,
    /// What the mesh contact limits dropped over every force evaluation so far.
    pub(crate) dropped_contacts: DroppedContacts,
    /// Impacts (first touches) of the pairs in the last force evaluation, per chunk of
    /// particles; cleared as they are added to `impacts`.
    pub(crate) chunk_pair_impacts: Vec<KindImpacts>,
    /// Impacts on each wall (analytic walls, then meshes) in the last force evaluation, per
    /// chunk of particles; cleared as they are added to `impacts`.
    pub(crate) chunk_wall_impacts: Vec<KindImpacts>,
    /// Impacts since the start of the run, per contact kind.
    pub(crate) impacts: ImpactStatistics,
    pub(crate) timings: StageTimings,
    pub(crate) ready: bool,
    /// The pieces of the integration's passes (`integrate::body_pieces`), made with the other
    /// per-particle arrays.
    pub(crate) body_pieces: Vec<crate::integrate::BodyPiece>,
    /// What each piece of the last integration pass reported (`integrate::Pass`).
    pub(crate) piece_reports: Vec<crate::integrate::Drifted>,
    /// The instruction set of the contact loops (the widest this CPU has, unless chosen).
    pub(crate) instruction_set: crate::isa::Available,
    /// Steps between the spatial sorts of the particles while the world runs (`None`: never).
    pub(crate) sort_every: Option<NonZeroU64>,
}

/// Steps between two spatial sorts of the particles while a world runs, unless set otherwise
/// ([`World::sort_particles_every`]): 0.1 s of the EN 15051 pellet test (dt = 1.3e-5 s), where
/// the sorts take under 0.5 % of the time (docs/performance.md).
pub const SORT_EVERY: u64 = 8192;

impl<L: ForceLaw> World<L> {
    /// An empty world with the given materials, contact law and settings.
    pub fn new(
        materials: MaterialTable,
        law: L,
        settings: WorldSettings,
    ) -> Result<Self, DemError> {
        if !is_finite(settings.gravity) {
            return Err(invalid("gravity", f64::NAN, "finite components"));
        }
        match settings.time_step {
            TimeStepChoice::Fixed(dt) if !(dt > 0.0 && dt.is_finite()) => {
                return Err(invalid("time_step", dt, "(0, inf) s"));
            }
            TimeStepChoice::RayleighFraction(f) if !(f > 0.0 && f <= 1.0) => {
                return Err(invalid("time_step.rayleigh_fraction", f, "(0, 1]"));
            }
            _ => {}
        }
        if let Some(skin) = settings.skin
            && !(skin >= 0.0 && skin.is_finite())
        {
            return Err(invalid("skin", skin, "[0, inf) m"));
        }
        let pair_params = materials.pairs().iter().map(|c| law.params(c)).collect();
        Ok(Self {
            particles: Particles::default(),
            clumps: Clumps::default(),
            walls: Vec::new(),
            meshes: Vec::new(),
            mesh_slots: Vec::new(),
            mesh_list: Default::default(),
            mesh_checked_at: Vec::new(),
            materials,
            law,
            pair_params,
            settings,
            time_step: 0.0,
            time: 0.0,
            step_count: 0,
            contacts: PairContacts::default(),
            neighbours: VerletList::new(0.0),
            wall_slots: Vec::new(),
            wall_history: Vec::new(),
            wall_touching: Vec::new(),
            wall_loads: Vec::new(),
            chunk_loads: Vec::new(),
            chunk_dropped: Vec::new(),
            dropped_contacts: DroppedContacts::default(),
            chunk_pair_impacts: Vec::new(),
            chunk_wall_impacts: Vec::new(),
            impacts: ImpactStatistics::default(),
            timings: StageTimings::default(),
            ready: false,
            body_pieces: Vec::new(),
            piece_reports: Vec::new(),
            instruction_set: crate::isa::Available::for_new_world(),
            sort_every: NonZeroU64::new(SORT_EVERY),
        })
    }

    /// Adds a sphere; returns its stable id.
    pub fn add_sphere(&mut self, spec: SphereSpec) -> Result<ParticleId, DemError> {
        if !(spec.radius > 0.0 && spec.radius.is_finite()) {
            return Err(invalid("sphere.radius", spec.radius, "(0, inf) m"));
        }
        self.check_body(
            "sphere",
            spec.material,
            [spec.position, spec.velocity, spec.angular_velocity],
        )?;
        self.ready = false;
        Ok(self.particles.add_sphere(spec, &self.materials))
    }

    /// Refuses a body of an unknown material or with a non-finite position, velocity or angular
    /// velocity (`state`); `what` names it in the error.
    fn check_body(
        &self,
        what: &str,
        material: MaterialId,
        state: [DVec3; 3],
    ) -> Result<(), DemError> {
        if material.index() >= self.materials.len() {
            return Err(DemError::UnknownMaterial {
                index: material.index(),
                count: self.materials.len(),
            });
        }
        if !state.iter().all(|v| is_finite(*v)) {
            return Err(invalid(
                &format!("{what}.position/velocity"),
                f64::NAN,
                "finite components",
            ));
        }
        Ok(())
    }

    /// Adds a rigid clump of `template`'s spheres (in its principal frame) with the state
    /// `spec`; returns the clump's index. The members become particles (ids in the template's
    /// order) with the clump's mass as the mass their contacts see.
    pub fn add_clump(
        &mut self,
        template: &ClumpTemplate,
        spec: ClumpSpec,
    ) -> Result<usize, DemError> {
        self.check_body(
            "clump",
            spec.material,
            [spec.position, spec.velocity, spec.angular_velocity],
        )?;
        let q = spec.orientation;
        if !(q.is_finite() && (q.length() - 1.0).abs() < 1e-6) {
            return Err(invalid(
                "clump.orientation (length)",
                q.length(),
                "a unit quaternion",
            ));
        }
        let material_density = self.materials.material(spec.material).density;
        let density = spec.density.density(template, material_density)?;
        let state = ClumpState {
            position: spec.position,
            velocity: spec.velocity,
            orientation: q.normalize(),
            angular_velocity: spec.angular_velocity,
            mass: template.mass(density),
            inertia: template.principal_moments(density),
            density,
        };
        let index = self.clumps.len() as u32;
        let first = self.particles.len() as u32;
        let members: Vec<u32> = (first..first + template.members().len() as u32).collect();
        for member in template.members() {
            let arm = state.orientation * member.centre;
            let sphere = SphereSpec {
                radius: member.radius,
                material: spec.material,
                position: spec.position + arm,
                velocity: spec.velocity + spec.angular_velocity.cross(arm),
                angular_velocity: spec.angular_velocity,
            };
            self.particles
                .add_member(sphere, index, state.mass, member.centre);
        }
        self.clumps.push(state, &members);
        self.ready = false;
        Ok(index as usize)
    }

    /// The particles: free spheres and the member spheres of the clumps.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The clumps.
    pub fn clumps(&self) -> &Clumps {
        &self.clumps
    }

    /// Adds a wall; returns its index.
    pub fn add_wall(&mut self, mut wall: Wall) -> Result<usize, DemError> {
        if wall.material.index() >= self.materials.len() {
            return Err(DemError::UnknownMaterial {
                index: wall.material.index(),
                count: self.materials.len(),
            });
        }
        check_shape(&wall.shape)?;
        wall.move_to(self.time);
        let index = self.walls.len();
        for surface in 0..wall.shape.surface_count() {
            self.wall_slots.push(WallSlot {
                wall: index,
                surface,
            });
        }
        self.walls.push(wall);
        // The wall's impact kind comes after the other analytic walls', before the meshes'.
        self.impacts.insert_kind(1 + index);
        self.ready = false;
        Ok(index)
    }

    /// Adds a triangle-mesh wall; returns its index among the meshes. Its loads follow the
    /// analytic walls' in [`World::wall_loads`].
    pub fn add_mesh(&mut self, mut mesh: MeshWall) -> Result<usize, DemError> {
        if mesh.material.index() >= self.materials.len() {
            return Err(DemError::UnknownMaterial {
                index: mesh.material.index(),
                count: self.materials.len(),
            });
        }
        mesh.move_to(self.time);
        mesh.grid = None;
        self.meshes.push(mesh);
        self.ready = false;
        Ok(self.meshes.len() - 1)
    }

    /// Advances the world by one time step: the stages below, in order (ARCHITECTURE.md, "The
    /// time step"), each timed into [`Self::stage_timings`].
    pub fn step(&mut self) -> Result<(), DemError> {
        if !self.ready {
            self.prepare()?;
        }
        self.sort_if_due()?;
        let rebuild = self.timed(Stage::KickDrift, Self::kick_drift)?;
        self.forces_of_step(rebuild);
        self.timed(Stage::Kick, Self::kick)
    }

    /// Sorts the particles along the space-filling curve ([`Self::sort_particles_spatially`])
    /// at the start of every step whose number of steps before it is a multiple of the sort
    /// interval (not the first): so the sorts fall on the same steps in a run, in its resumes
    /// and on any number of threads. A world of one chunk of the contact stages
    /// ([`PARTICLE_CHUNK`] particles or fewer) is not sorted: one task holds all of it, in one
    /// core's cache.
    fn sort_if_due(&mut self) -> Result<(), DemError> {
        match self.sort_every {
            Some(every)
                if self.step_count > 0
                    && self.step_count.is_multiple_of(every.get())
                    && self.particles.len() > PARTICLE_CHUNK =>
            {
                self.timed(Stage::SortParticles, Self::sort_particles_spatially)
            }
            _ => Ok(()),
        }
    }

    /// Sets the steps between the spatial sorts of the particles while the world runs
    /// (`None`: never; by default [`SORT_EVERY`]). A sort changes no particle's state, and a
    /// run's results by round-off only (each particle's contact sums are added in another
    /// order); it keeps neighbours close in memory (about 4-5 % faster at the pellet test's
    /// t = 5 s state, on one thread and on two alike: docs/performance.md). Sorts fall at the
    /// start of each step whose step count is a multiple of `every`, in worlds of more than
    /// [`PARTICLE_CHUNK`] particles.
    pub fn sort_particles_every(&mut self, every: Option<NonZeroU64>) {
        self.sort_every = every;
    }

    /// The stages of a step between the drift and the second half-kick: the walls moved, the
    /// neighbour list refreshed (rebuilt when `rebuild`), the pair and per-particle contacts.
    fn forces_of_step(&mut self, rebuild: bool) {
        self.timed(Stage::MoveWalls, Self::move_walls);
        self.timed(Stage::RefreshNeighbours, |w| w.refresh_neighbours(rebuild));
        self.timed(Stage::PairContacts, Self::pair_contacts);
        self.timed(Stage::SurfaceContacts, |w| w.surface_contacts(true));
    }

    /// Runs `stage` and adds its wall-clock time to the stage timings.
    #[inline]
    fn timed<T>(&mut self, stage: Stage, run: impl FnOnce(&mut Self) -> T) -> T {
        let start = Instant::now();
        let out = run(self);
        self.timings.add(stage, start.elapsed());
        out
    }

    /// Wall-clock time spent per stage so far.
    pub fn stage_timings(&self) -> &StageTimings {
        &self.timings
    }

    /// Resets the stage timings to zero.
    pub fn reset_stage_timings(&mut self) {
        self.timings = StageTimings::default();
    }

    /// Advances the world by `steps` time steps: bitwise `steps` calls of [`Self::step`], with
    /// the second half-kick of each step but the last and the first half-kick and drift of the
    /// next made in one pass over the bodies ([`Stage::KickKickDrift`]), except around the
    /// spatial sorts that fall due (between whole steps, as in `step`). Between the steps the
    /// state is not one of a whole step (velocities at the half step), so outputs come after
    /// this returns.
    pub fn run_steps(&mut self, steps: u64) -> Result<(), DemError> {
        if steps == 0 {
            return Ok(());
        }
        if !self.ready {
            self.prepare()?;
        }
        let mut left = steps;
        while left > 0 {
            // The steps up to the next sort (which comes between whole steps) in one block.
            self.sort_if_due()?;
            let to_sort = self.sort_every.map_or(u64::MAX, |every| {
                every.get() - self.step_count % every.get()
            });
            let block = left.min(to_sort);
            self.run_block(block)?;
            left -= block;
        }
        Ok(())
    }

    /// [`Self::run_steps`] of `steps` (at least one) without a sort between them.
    fn run_block(&mut self, steps: u64) -> Result<(), DemError> {
        let mut rebuild = self.timed(Stage::KickDrift, Self::kick_drift)?;
        for _ in 1..steps {
            self.forces_of_step(rebuild);
            rebuild = self.timed(Stage::KickKickDrift, Self::kick_kick_drift)?;
        }
        self.forces_of_step(rebuild);
        self.timed(Stage::Kick, Self::kick)
    }

    /// Advances the world by at least `duration` s (a whole number of steps).
    pub fn run_for(&mut self, duration: f64) -> Result<(), DemError> {
        if !self.ready {
            self.prepare()?;
        }
        let steps = (duration / self.time_step - 1e-9).ceil().max(0.0) as u64;
        self.run_steps(steps)
    }

    /// Resolves the time step, sizes the wall arrays, builds the neighbour list and evaluates
    /// the forces of the initial state. Called by the first `step` after any change.
    pub fn prepare(&mut self) -> Result<(), DemError> {
        self.time_step = self.resolve_time_step()?;
        self.size_arrays();
        self.move_walls();
        self.refresh_neighbours(true);
        self.evaluate_forces();
        self.ready = true;
        Ok(())
    }

    /// Sizes the skin, wall history and load arrays for the current particles and walls.
    pub(crate) fn size_arrays(&mut self) {
        let n = self.particles.len();
        self.neighbours.skin = self
            .settings
            .skin
            .unwrap_or(0.25 * self.particles.max_radius());
        let stride = self.wall_slots.len().max(1);
        self.wall_history.resize(n * stride, L::History::default());
        self.wall_touching.resize(n * stride, false);
        let mesh_stride = if self.meshes.is_empty() {
            1
        } else {
            MESH_SLOTS
        };
        self.mesh_slots.resize(n * mesh_stride, MeshSlot::default());
        self.mesh_checked_at.clear();
        crate::integrate::body_pieces(&self.particles, &self.clumps, &mut self.body_pieces);
        let loads = self.walls.len() + self.meshes.len();
        self.wall_loads.resize(loads, WallLoad::default());
        let chunks = Chunks::of(n).count();
        self.chunk_loads
            .resize(chunks * loads.max(1), WallLoad::default());
        self.chunk_dropped
            .resize(chunks, DroppedContacts::default());
        // The impact tallies are cleared after every evaluation, so resizing keeps them zero.
        self.chunk_pair_impacts
            .resize(chunks, KindImpacts::default());
        self.chunk_wall_impacts
            .resize(chunks * loads.max(1), KindImpacts::default());
        self.impacts.resize(1 + loads);
        let r_max = self.particles.max_radius();
        // Triangles are listed with a margin of the largest radius plus two skins, the proximity
        // check's reach for a particle without an extra skin up to half a skin from its centre
        // at the rebuild, so such a sphere finds all its triangles in the cell of its centre (one
        // that reaches further reads the cells around it).
        let margin = r_max + 2.0 * self.neighbours.skin;
        for mesh in &mut self.meshes {
            // Cells twice the largest diameter.
            if mesh.grid.as_ref().is_none_or(|g| g.margin() < margin) {
                mesh.grid = Some(TriangleGrid::new(
                    &mesh.mesh,
                    (2.0 * r_max).max(1e-6),
                    margin,
                ));
            }
        }
    }

    /// The time step from the settings, s.
    pub(super) fn resolve_time_step(&self) -> Result<f64, DemError> {
        match self.settings.time_step {
            TimeStepChoice::Fixed(dt) => Ok(dt),
            TimeStepChoice::RayleighFraction(f) => Ok(f * self.rayleigh_time()?),
        }
    }

    /// The instruction set the contact loops run with ([`crate::isa`]): the widest this CPU
    /// has, unless [`crate::isa::use_for_new_worlds`] or [`World::use_instruction_set`] chose
    /// another.
    pub fn instruction_set(&self) -> crate::isa::InstructionSet {
        self.instruction_set.get()
    }

    /// Runs the contact loops with the code compiled for `isa` from now on (the results are
    /// bitwise the same with each; for measuring one against another). An error when this
    /// CPU does not have it.
    pub fn use_instruction_set(&mut self, isa: crate::isa::InstructionSet) -> Result<(), DemError> {
        let Some(available) = crate::isa::Available::new(isa) else {
            return Err(invalid(
                "instruction_set",
                f64::NAN,
                &format!(
                    "one this CPU has ({isa} is not; the widest it has is {})",
                    crate::isa::InstructionSet::detected()
                ),
            ));
        };
        self.instruction_set = available;
        Ok(())
    }

    /// The time step, s (resolved at the first step; 0 before).
    pub fn time_step(&self) -> f64 {
        self.time_step
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// The walls at their current pose.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// Loads on each wall from the last force evaluation: the analytic walls in order, then the
    /// meshes in order.
    pub fn wall_loads(&self) -> &[WallLoad] {
        &self.wall_loads
    }

    /// The mesh walls at their current pose.
    pub fn meshes(&self) -> &[MeshWall] {
        &self.meshes
    }

    /// The mesh triangles particle `p` may touch until the next proximity check, as parallel
    /// slices of mesh and triangle indices (sorted by mesh, then triangle); the contact stage
    /// tests only these.
    pub fn triangles_near(&self, p: usize) -> (&[u32], &[u32]) {
        self.mesh_list.of(p)
    }

    /// The materials.
    pub fn materials(&self) -> &MaterialTable {
        &self.materials
    }

    /// The settings.
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    /// Gravity, m/s^2 (may be changed between steps, e.g. to tilt the frame).
    pub fn set_gravity(&mut self, gravity: DVec3) {
        self.settings.gravity = gravity;
    }
}

/// The error for a parameter `name` of `value` outside the range `allowed`.
pub(super) fn invalid(name: &str, value: f64, allowed: &str) -> DemError {
    DemError::InvalidParameter {
        name: name.into(),
        value,
        allowed: allowed.into(),
    }
}

fn check_shape(shape: &WallShape) -> Result<(), DemError> {
    match *shape {
        WallShape::Plane { point, normal } => {
            if !is_finite(point) {
                return Err(invalid("plane.point", f64::NAN, "finite components"));
            }
            if (normal.length() - 1.0).abs() > 1e-9 {
                return Err(invalid(
                    "plane.normal (length)",
                    normal.length(),
                    "a unit vector",
                ));
            }
        }
        WallShape::Cylinder {
            base,
            axis,
            radius,
            length,
            ..
        } => {
            if !is_finite(base) {
                return Err(invalid("cylinder.base", f64::NAN, "finite components"));
            }
            if (axis.length() - 1.0).abs() > 1e-9 {
                return Err(invalid(
                    "cylinder.axis (length)",
                    axis.length(),
                    "a unit vector",
                ));
            }
            if !(radius > 0.0 && radius.is_finite()) {
                return Err(invalid("cylinder.radius", radius, "(0, inf) m"));
            }
            if !(length > 0.0 && length.is_finite()) {
                return Err(invalid("cylinder.length", length, "(0, inf) m"));
            }
        }
    }
    Ok(())
}
