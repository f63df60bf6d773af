//! Particles in structure-of-arrays form.
//!
//! One `Vec` per quantity; the dense index (`usize` / `u32`) is used in the hot path and the
//! stable [`ParticleId`] for output and checkpoints. Solid spheres: mass m = rho (4/3) pi r^3,
//! moment of inertia I = (2/5) m r^2.

pub mod clump;

use crate::material::{MaterialId, MaterialTable};
use crate::math::DVec3;

/// Stable identity of a particle, unchanged by reordering.
pub type ParticleId = u64;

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
        self.inverse_mass.push(1.0 / mass);
        self.inverse_inertia.push(1.0 / inertia);
        self.material.push(spec.material);
        id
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
    }

    /// Largest radius, m (0 when empty).
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest radius, m (infinity when empty).
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Translational kinetic energy, J.
    pub fn translational_kinetic_energy(&self) -> f64 {
        self.mass
            .iter()
            .zip(&self.velocity)
            .map(|(m, v)| 0.5 * m * v.length_squared())
            .sum()
    }

    /// Rotational kinetic energy, J.
    pub fn rotational_kinetic_energy(&self) -> f64 {
        self.inverse_inertia
            .iter()
            .zip(&self.angular_velocity)
            .map(|(inv_i, w)| 0.5 * w.length_squared() / inv_i)
            .sum()
    }

    /// Gravitational potential energy -m g.x summed over particles, J (zero at the origin).
    pub fn potential_energy(&self, gravity: DVec3) -> f64 {
        self.mass
            .iter()
            .zip(&self.position)
            .map(|(m, x)| -m * gravity.dot(*x))
            .sum()
    }
}
