//! Particles in structure-of-arrays form.
//!
//! One `Vec` per quantity; the dense index (`usize` / `u32`) is used in the hot path and the
//! stable [`ParticleId`] for output and checkpoints. Free spheres: mass m = rho (4/3) pi r^3,
//! moment of inertia I = (2/5) m r^2. A member sphere of a clump ([`clumps::Clumps`]) is a
//! particle too (it has contacts like any sphere), but its motion is the clump's: its
//! inverse mass and inertia are zero, its `mass` is the clump's (the mass a contact sees), and
//! `clump` / `clump_offset` say which clump it belongs to and where it sits in the clump's
//! body frame.

pub mod clump;
pub mod clumps;
pub mod rigid_body;

use crate::material::{MaterialId, MaterialTable};
use crate::math::DVec3;

/// Stable identity of a particle, unchanged by reordering.
pub type ParticleId = u64;

/// The `clump` entry of a free sphere (one that belongs to no clump).
pub const NO_CLUMP: u32 = u32::MAX;

/// A sphere to add: its radius, material and initial state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereSpec {
    /// Radius, m.
    pub radius: f64,
    /// Material index.
    pub material: MaterialId,
    /// Centre position, m.
    pub position: DVec3,
    /// Velocity, m/s.
    pub velocity: DVec3,
    /// Angular velocity, rad/s.
    pub angular_velocity: DVec3,
}

impl SphereSpec {
    /// A sphere at rest.
    pub fn at_rest(radius: f64, material: MaterialId, position: DVec3) -> Self {
        Self {
            radius,
            material,
            position,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
        }
    }
}

/// The state of all particles, one array per quantity.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Stable ids.
    pub id: Vec<ParticleId>,
    /// Centre positions, m.
    pub position: Vec<DVec3>,
    /// Velocities, m/s.
    pub velocity: Vec<DVec3>,
    /// Angular velocities, rad/s.
    pub angular_velocity: Vec<DVec3>,
    /// Total force of the last force evaluation, N.
    pub force: Vec<DVec3>,
    /// Total torque about the centre of the last force evaluation, N m.
    pub torque: Vec<DVec3>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Masses, kg.
    pub mass: Vec<f64>,
    /// Inverse masses, 1/kg.
    pub inverse_mass: Vec<f64>,
    /// Inverse moments of inertia, 1/(kg m^2).
    pub inverse_inertia: Vec<f64>,
    /// Material indices.
    pub material: Vec<MaterialId>,
    /// Index of the clump a member sphere belongs to, [`NO_CLUMP`] for a free sphere.
    pub clump: Vec<u32>,
    /// Centre of a member sphere in its clump's body (principal) frame relative to the centre
    /// of mass, m (zero for a free sphere).
    pub clump_offset: Vec<DVec3>,
    /// The id the next added particle will get.
    pub next_id: ParticleId,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Adds a solid sphere whose mass follows from its material's density; returns its id.
    pub fn add_sphere(&mut self, spec: SphereSpec, materials: &MaterialTable) -> ParticleId {
        let density = materials.material(spec.material).density;
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * spec.radius.powi(3);
        let inertia = 0.4 * mass * spec.radius * spec.radius;
        self.push(
            spec,
            mass,
            [1.0 / mass, 1.0 / inertia],
            NO_CLUMP,
            DVec3::ZERO,
        )
    }

    /// Adds a member sphere of clump `clump`, of `clump_mass` (kg, the mass its contacts see),
    /// centred at `offset` (m) in the clump's body frame, with its current world `spec` (which
    /// the clump overwrites before every force evaluation); returns its id.
    pub(crate) fn add_member(
        &mut self,
        spec: SphereSpec,
        clump: u32,
        clump_mass: f64,
        offset: DVec3,
    ) -> ParticleId {
        self.push(spec, clump_mass, [0.0, 0.0], clump, offset)
    }

    /// Appends one particle: its state, `mass` (kg), inverse mass and inverse moment of inertia
    /// (`inverse`), clump and body-frame offset; returns its id.
    fn push(
        &mut self,
        spec: SphereSpec,
        mass: f64,
        inverse: [f64; 2],
        clump: u32,
        offset: DVec3,
    ) -> ParticleId {
        let id = self.next_id;
        self.next_id += 1;
        self.id.push(id);
        self.position.push(spec.position);
        self.velocity.push(spec.velocity);
        self.angular_velocity.push(spec.angular_velocity);
        self.force.push(DVec3::ZERO);
        self.torque.push(DVec3::ZERO);
        self.radius.push(spec.radius);
        self.mass.push(mass);
        self.inverse_mass.push(inverse[0]);
        self.inverse_inertia.push(inverse[1]);
        self.material.push(spec.material);
        self.clump.push(clump);
        self.clump_offset.push(offset);
        id
    }

    /// True when particle `k` is a free sphere (no clump member).
    #[inline]
    pub fn is_free(&self, k: usize) -> bool {
        self.clump[k] == NO_CLUMP
    }

    /// Reorders every array by `order` (particle `order[k]` becomes particle k); ids stay with
    /// their particles.
    pub fn permute(&mut self, order: &[usize]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
            let reordered: Vec<T> = order.iter().map(|&k| v[k]).collect();
            *v = reordered;
        }
        apply(&mut self.id, order);
        apply(&mut self.position, order);
        apply(&mut self.velocity, order);
        apply(&mut self.angular_velocity, order);
        apply(&mut self.force, order);
        apply(&mut self.torque, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inverse_mass, order);
        apply(&mut self.inverse_inertia, order);
        apply(&mut self.material, order);
        apply(&mut self.clump, order);
        apply(&mut self.clump_offset, order);
    }

    /// Largest radius, m (0 when empty).
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest radius, m (infinity when empty).
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Translational kinetic energy of the free spheres, J (clumps: [`clumps::Clumps`]).
    pub fn translational_kinetic_energy(&self) -> f64 {
        (0..self.len())
            .filter(|&k| self.is_free(k))
            .map(|k| 0.5 * self.mass[k] * self.velocity[k].length_squared())
            .sum()
    }

    /// Rotational kinetic energy of the free spheres, J.
    pub fn rotational_kinetic_energy(&self) -> f64 {
        (0..self.len())
            .filter(|&k| self.is_free(k))
            .map(|k| 0.5 * self.angular_velocity[k].length_squared() / self.inverse_inertia[k])
            .sum()
    }

    /// Gravitational potential energy -m g.x of the free spheres, J (zero at the origin).
    pub fn potential_energy(&self, gravity: DVec3) -> f64 {
        (0..self.len())
            .filter(|&k| self.is_free(k))
            .map(|k| -self.mass[k] * gravity.dot(self.position[k]))
            .sum()
    }
}
