//! The simulation world: particles, walls, materials, the contact law and the neighbour
//! structures, advanced one time step at a time by [`World::step`].

use crate::body::clump::ClumpTemplate;
use crate::body::clumps::{ClumpSpec, ClumpState, Clumps};
use crate::body::{NO_CLUMP, ParticleId, Particles, SphereSpec};
use crate::contact::PairContacts;
use crate::contact::impacts::{ImpactStatistics, KindImpacts};
use crate::error::DemError;
use crate::material::{MaterialId, MaterialTable};
use crate::math::{DVec3, is_finite};
use crate::model::law::ForceLaw;
use crate::neighbour::VerletList;
use crate::pipeline::step::{self, PARTICLE_CHUNK, WallSlot};
use crate::pipeline::timings::{Stage, StageTimings};
use crate::timestep::{self, TimeStepChoice, TimeStepReport};
use crate::wall::mesh::TriangleGrid;
use crate::wall::{DroppedContacts, MESH_SLOTS, MeshSlot, MeshWall, Wall, WallLoad, WallShape};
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
    /// The particles: free spheres and the member spheres of the clumps.
    pub particles: Particles,
    pub(crate) clumps: Clumps,
    pub(crate) walls: Vec<Wall>,
    pub(crate) meshes: Vec<MeshWall>,
    pub(crate) mesh_slots: Vec<MeshSlot<L::History>>,
    /// Per particle, the meshes it may touch before the next proximity check (bit m).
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
}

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
        if material as usize >= self.materials.len() {
            return Err(DemError::UnknownMaterial {
                index: material as usize,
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

    /// The clumps.
    pub fn clumps(&self) -> &Clumps {
        &self.clumps
    }

    /// Adds a wall; returns its index.
    pub fn add_wall(&mut self, mut wall: Wall) -> Result<usize, DemError> {
        if wall.material as usize >= self.materials.len() {
            return Err(DemError::UnknownMaterial {
                index: wall.material as usize,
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
        if mesh.material as usize >= self.materials.len() {
            return Err(DemError::UnknownMaterial {
                index: mesh.material as usize,
                count: self.materials.len(),
            });
        }
        mesh.move_to(self.time);
        mesh.grid = None;
        self.meshes.push(mesh);
        self.ready = false;
        Ok(self.meshes.len() - 1)
    }

    /// Reorders the particles along a Morton (Z-order) curve through cells one largest diameter
    /// wide, so that particles close in space are close in memory (neighbour search, contact
    /// loops and wall lookups then hit the cache). Particles placed at random positions are in no
    /// spatial order otherwise. Allowed only before the first step, while no contact has history;
    /// ids stay with their particles.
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
        self.ready = false;
        Ok(())
    }

    /// Advances the world by one time step: the stages below, in order (ARCHITECTURE.md, "The
    /// time step"), each timed into [`Self::stage_timings`].
    pub fn step(&mut self) -> Result<(), DemError> {
        if !self.ready {
            self.prepare()?;
        }
        self.timed(Stage::KickDrift, Self::kick_drift)?;
        self.timed(Stage::MoveWalls, Self::move_walls);
        self.timed(Stage::RefreshNeighbours, |w| w.refresh_neighbours(false));
        self.timed(Stage::PairContacts, Self::pair_contacts);
        self.timed(Stage::SurfaceContacts, |w| w.surface_contacts(true));
        self.timed(Stage::ReduceToBodies, Self::reduce_to_bodies);
        self.timed(Stage::Kick, Self::kick)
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

    /// Advances the world by `steps` time steps.
    pub fn run_steps(&mut self, steps: u64) -> Result<(), DemError> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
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
        let loads = self.walls.len() + self.meshes.len();
        self.wall_loads.resize(loads, WallLoad::default());
        self.chunk_loads.resize(
            n.div_ceil(PARTICLE_CHUNK) * loads.max(1),
            WallLoad::default(),
        );
        self.chunk_dropped
            .resize(n.div_ceil(PARTICLE_CHUNK), DroppedContacts::default());
        // The impact tallies are cleared after every evaluation, so resizing keeps them zero.
        let chunks = n.div_ceil(PARTICLE_CHUNK).max(1);
        self.chunk_pair_impacts
            .resize(chunks, KindImpacts::default());
        self.chunk_wall_impacts
            .resize(chunks * loads.max(1), KindImpacts::default());
        self.impacts.resize(1 + loads);
        let r_max = self.particles.max_radius();
        // Triangles are listed with a margin of the largest radius plus the proximity check's
        // reach (two skins), so a sphere finds all its triangles in the cell of its centre.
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

    /// The error for the first particle whose state is not finite.
    pub(crate) fn non_finite_error(&self) -> DemError {
        let (index, quantity) = step::first_non_finite(&self.particles).unwrap_or((0, "state"));
        step::non_finite_error(
            self.particles.id[index],
            quantity,
            self.time,
            self.step_count,
            self.diagnose(index),
        )
    }

    /// The likely cause of particle `index` going non-finite.
    fn diagnose(&self, index: usize) -> String {
        let report = self.time_step_report();
        if let Ok(report) = report
            && !report.warnings.is_empty()
        {
            return format!("time step too large: {}", report.warnings.join("; "));
        }
        let radius = self.particles.radius[index];
        let p = &self.particles;
        let deepest = self
            .contacts
            .pairs_of(index)
            .map(|c| {
                let [i, j] = self.contacts.pairs[c].map(|k| k as usize);
                p.radius[i] + p.radius[j] - p.position[i].distance(p.position[j])
            })
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max);
        if deepest > 0.05 * radius {
            return format!(
                "overlap too deep: {:.1} % of the radius; particles created overlapping, or contacts too soft for the load",
                100.0 * deepest / radius
            );
        }
        "unknown: check the initial positions, velocities and material parameters".into()
    }

    /// The time step from the settings, s.
    fn resolve_time_step(&self) -> Result<f64, DemError> {
        match self.settings.time_step {
            TimeStepChoice::Fixed(dt) => Ok(dt),
            TimeStepChoice::RayleighFraction(f) => Ok(f * self.rayleigh_time()?),
        }
    }

    /// Smallest Rayleigh time over the particles, s.
    pub fn rayleigh_time(&self) -> Result<f64, DemError> {
        let p = &self.particles;
        let t = (0..p.len())
            .map(|k| {
                let m = self.materials.material(p.material[k]);
                let density = match p.clump[k] {
                    NO_CLUMP => m.density,
                    c => self.clumps.density[c as usize],
                };
                timestep::rayleigh_time(p.radius[k], density, m.shear_modulus, m.poisson_ratio)
            })
            .fold(f64::INFINITY, f64::min);
        if t.is_finite() {
            Ok(t)
        } else {
            Err(invalid(
                "time_step.rayleigh_fraction",
                f64::NAN,
                "a world with particles",
            ))
        }
    }

    /// The time step in use and the Rayleigh and Hertz contact times that judge it. The
    /// contact time is that of the lightest particle against the stiffest partner material at
    /// the expected impact speed.
    pub fn time_step_report(&self) -> Result<TimeStepReport, DemError> {
        let rayleigh = self.rayleigh_time()?;
        let dt = self.resolve_time_step()?;
        let p = &self.particles;
        let lightest = (0..p.len())
            .min_by(|&a, &b| p.mass[a].total_cmp(&p.mass[b]))
            .expect("rayleigh_time checked that particles exist");
        let stiffest = (0..self.materials.len() as u32)
            .map(|m| {
                self.materials
                    .pair(p.material[lightest], m)
                    .effective_youngs_modulus
            })
            .fold(0.0, f64::max);
        let speed = self.settings.expected_impact_speed;
        let contact = timestep::hertz_contact_time(
            0.5 * p.mass[lightest],
            0.5 * p.radius[lightest],
            stiffest,
            speed,
        );
        Ok(TimeStepReport::new(dt, rayleigh, contact, speed))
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

    /// Number of touching particle pairs in the last force evaluation.
    pub fn pair_contact_count(&self) -> usize {
        self.contacts.touching_count()
    }

    /// Number of sphere-wall contacts in the last force evaluation.
    pub fn wall_contact_count(&self) -> usize {
        self.wall_loads.iter().map(|l| l.contacts as usize).sum()
    }

    /// Mesh contacts (and candidate triangles) the fixed limits of the sphere-mesh search
    /// dropped, summed over every force evaluation since the start of the run (carried through
    /// a snapshot), by limit; see [`DroppedContacts`]. Zero unless a sphere touches more than
    /// the limits allow.
    pub fn dropped_contacts(&self) -> DroppedContacts {
        self.dropped_contacts
    }

    /// Impacts since the start of the run (carried through a snapshot): per contact kind
    /// (particle-particle, then each analytic wall, then each mesh), the contacts that began
    /// (first touch) and the distributions of their normal impact speeds and energies; see
    /// [`crate::contact::impacts`]. Sized to the world's kinds once it is prepared.
    pub fn impacts(&self) -> &ImpactStatistics {
        &self.impacts
    }

    /// Candidate pairs in the Verlet list.
    pub fn candidate_pairs(&self) -> &[[u32; 2]] {
        &self.contacts.pairs
    }

    /// The (particle, triangle) entries of the mesh triangle lists: the triangles the contact
    /// stage tests each step.
    pub fn listed_triangles(&self) -> usize {
        self.mesh_list.len()
    }

    /// Number of neighbour list rebuilds so far.
    pub fn neighbour_rebuilds(&self) -> u64 {
        self.neighbours.rebuilds
    }

    /// Total kinetic energy (translational plus rotational, free spheres and clumps), J.
    pub fn kinetic_energy(&self) -> f64 {
        self.translational_kinetic_energy() + self.rotational_kinetic_energy()
    }

    /// Translational kinetic energy of the free spheres and the clumps, J.
    pub fn translational_kinetic_energy(&self) -> f64 {
        self.particles.translational_kinetic_energy() + self.clumps.translational_kinetic_energy()
    }

    /// Rotational kinetic energy of the free spheres and the clumps, J.
    pub fn rotational_kinetic_energy(&self) -> f64 {
        self.particles.rotational_kinetic_energy() + self.clumps.rotational_kinetic_energy()
    }

    /// Gravitational potential energy of the free spheres and the clumps in the current
    /// gravity, J (zero at the origin).
    pub fn potential_energy(&self) -> f64 {
        let g = self.settings.gravity;
        self.particles.potential_energy(g) + self.clumps.potential_energy(g)
    }

    /// Number of rigid bodies: free spheres plus clumps.
    pub fn body_count(&self) -> usize {
        self.particles
            .clump
            .iter()
            .filter(|&&c| c == NO_CLUMP)
            .count()
            + self.clumps.len()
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

fn invalid(name: &str, value: f64, allowed: &str) -> DemError {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::SphereSpec;
    use crate::material::{InteractionProperties, Material, MaterialTable};
    use crate::model::law::ContactLaw;
    use crate::model::normal::Hertz;
    use crate::model::rolling::NoRollingResistance;
    use crate::model::tangential::Mindlin;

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
        let materials = MaterialTable::new(vec![pe], &[(0, 0, pair)]).unwrap();
        let mut world = World::new(materials, law, WorldSettings::default()).unwrap();
        let xs = [0.5, 0.0, 0.25, 0.01, 0.49];
        for (k, x) in xs.iter().enumerate() {
            let mut s = SphereSpec::at_rest(1e-3, 0, DVec3::new(*x, 0.0, 0.0));
            s.velocity = DVec3::X * k as f64;
            world.add_sphere(s).unwrap();
        }
        world.sort_particles_spatially().unwrap();
        let p = &world.particles;
        let order: Vec<f64> = p.position.iter().map(|x| x.x).collect();
        assert_eq!(order, vec![0.0, 0.01, 0.25, 0.49, 0.5]);
        for k in 0..p.len() {
            assert_eq!(
                p.velocity[k].x, p.id[k] as f64,
                "velocity stays with its particle"
            );
        }
        world.step().unwrap();
        assert!(world.sort_particles_spatially().is_err());
    }
}
