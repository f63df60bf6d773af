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
use std::fmt;

/// Stable identity of a particle, unchanged by reordering and removals: particles are numbered
/// 0, 1, 2... in the order they are added, and an id is never given twice. Its own type, so that
/// an id is never taken for the particle's place in the arrays (the dense index, which a sort or
/// a removal changes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
#[repr(transparent)]
pub struct ParticleId(pub u64);

impl fmt::Display for ParticleId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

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

/// The state of all particles, one array per quantity, every array one entry per particle.
///
/// The arrays are the engine's: code outside it reads them through the accessors (slices, one
/// entry per particle in the dense order) and builds a whole set with [`Particles::from_arrays`],
/// which checks that they agree in length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Stable ids.
    pub(crate) id: Vec<ParticleId>,
    /// Centre positions, m.
    pub(crate) position: Vec<DVec3>,
    /// Velocities, m/s.
    pub(crate) velocity: Vec<DVec3>,
    /// Angular velocities, rad/s.
    pub(crate) angular_velocity: Vec<DVec3>,
    /// Total force of the last force evaluation, N.
    pub(crate) force: Vec<DVec3>,
    /// Total torque about the centre of the last force evaluation, N m.
    pub(crate) torque: Vec<DVec3>,
    /// Radii, m.
    pub(crate) radius: Vec<f64>,
    /// Masses, kg.
    pub(crate) mass: Vec<f64>,
    /// Inverse masses, 1/kg.
    pub(crate) inverse_mass: Vec<f64>,
    /// Inverse moments of inertia, 1/(kg m^2).
    pub(crate) inverse_inertia: Vec<f64>,
    /// Material indices.
    pub(crate) material: Vec<MaterialId>,
    /// Index of the clump a member sphere belongs to, [`NO_CLUMP`] for a free sphere.
    pub(crate) clump: Vec<u32>,
    /// Centre of a member sphere in its clump's body (principal) frame relative to the centre
    /// of mass, m (zero for a free sphere).
    pub(crate) clump_offset: Vec<DVec3>,
    /// The id the next added particle will get.
    pub(crate) next_id: ParticleId,
}

/// Every array of [`Particles`], owned and unchecked: what [`Particles::from_arrays`] checks and
/// takes, and what [`Particles::into_arrays`] gives back. Units as in the accessors of
/// [`Particles`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParticleArrays {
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
    /// Centre of a member sphere in its clump's body frame relative to its centre of mass, m.
    pub clump_offset: Vec<DVec3>,
    /// The id the next added particle will get.
    pub next_id: ParticleId,
}

/// Every array of [`Particles`] by reference ([`Particles::arrays`]), for code that must see
/// them all, such as a checkpoint's encoder. Units as in the accessors of [`Particles`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleSlices<'a> {
    /// Stable ids.
    pub id: &'a [ParticleId],
    /// Centre positions, m.
    pub position: &'a [DVec3],
    /// Velocities, m/s.
    pub velocity: &'a [DVec3],
    /// Angular velocities, rad/s.
    pub angular_velocity: &'a [DVec3],
    /// Total force of the last force evaluation, N.
    pub force: &'a [DVec3],
    /// Total torque about the centre of the last force evaluation, N m.
    pub torque: &'a [DVec3],
    /// Radii, m.
    pub radius: &'a [f64],
    /// Masses, kg.
    pub mass: &'a [f64],
    /// Inverse masses, 1/kg.
    pub inverse_mass: &'a [f64],
    /// Inverse moments of inertia, 1/(kg m^2).
    pub inverse_inertia: &'a [f64],
    /// Material indices.
    pub material: &'a [MaterialId],
    /// Index of the clump a member sphere belongs to, [`NO_CLUMP`] for a free sphere.
    pub clump: &'a [u32],
    /// Centre of a member sphere in its clump's body frame relative to its centre of mass, m.
    pub clump_offset: &'a [DVec3],
    /// The id the next added particle will get.
    pub next_id: ParticleId,
}

/// Arrays given to [`Particles::from_arrays`] that disagree in length: the first array whose
/// length differs from the positions'.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("{array} has {len} entries for {particles} particles")]
pub struct ParticleArraysError {
    /// The array's name (`radius`, `clump_offset`, ...).
    pub array: &'static str,
    /// Its length.
    pub len: usize,
    /// The number of particles: the length of the positions.
    pub particles: usize,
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

    /// Particles from their arrays, when every array has one entry per position; the first
    /// array of another length otherwise (in the order id, velocity, angular_velocity, force,
    /// torque, radius, mass, inverse_mass, inverse_inertia, material, clump, clump_offset).
    pub fn from_arrays(arrays: ParticleArrays) -> Result<Self, ParticleArraysError> {
        let ParticleArrays {
            id,
            position,
            velocity,
            angular_velocity,
            force,
            torque,
            radius,
            mass,
            inverse_mass,
            inverse_inertia,
            material,
            clump,
            clump_offset,
            next_id,
        } = arrays;
        let particles = position.len();
        let lengths = [
            ("id", id.len()),
            ("velocity", velocity.len()),
            ("angular_velocity", angular_velocity.len()),
            ("force", force.len()),
            ("torque", torque.len()),
            ("radius", radius.len()),
            ("mass", mass.len()),
            ("inverse_mass", inverse_mass.len()),
            ("inverse_inertia", inverse_inertia.len()),
            ("material", material.len()),
            ("clump", clump.len()),
            ("clump_offset", clump_offset.len()),
        ];
        if let Some(&(array, len)) = lengths.iter().find(|(_, len)| *len != particles) {
            return Err(ParticleArraysError {
                array,
                len,
                particles,
            });
        }
        Ok(Self {
            id,
            position,
            velocity,
            angular_velocity,
            force,
            torque,
            radius,
            mass,
            inverse_mass,
            inverse_inertia,
            material,
            clump,
            clump_offset,
            next_id,
        })
    }

    /// The arrays, given back (the inverse of [`Particles::from_arrays`]).
    pub fn into_arrays(self) -> ParticleArrays {
        let Self {
            id,
            position,
            velocity,
            angular_velocity,
            force,
            torque,
            radius,
            mass,
            inverse_mass,
            inverse_inertia,
            material,
            clump,
            clump_offset,
            next_id,
        } = self;
        ParticleArrays {
            id,
            position,
            velocity,
            angular_velocity,
            force,
            torque,
            radius,
            mass,
            inverse_mass,
            inverse_inertia,
            material,
            clump,
            clump_offset,
            next_id,
        }
    }

    /// Every array by reference.
    pub fn arrays(&self) -> ParticleSlices<'_> {
        ParticleSlices {
            id: &self.id,
            position: &self.position,
            velocity: &self.velocity,
            angular_velocity: &self.angular_velocity,
            force: &self.force,
            torque: &self.torque,
            radius: &self.radius,
            mass: &self.mass,
            inverse_mass: &self.inverse_mass,
            inverse_inertia: &self.inverse_inertia,
            material: &self.material,
            clump: &self.clump,
            clump_offset: &self.clump_offset,
            next_id: self.next_id,
        }
    }

    /// Stable ids, per particle.
    #[inline]
    pub fn ids(&self) -> &[ParticleId] {
        &self.id
    }

    /// Centre positions, m, per particle.
    #[inline]
    pub fn positions(&self) -> &[DVec3] {
        &self.position
    }

    /// Velocities of the centres, m/s, per particle.
    #[inline]
    pub fn velocities(&self) -> &[DVec3] {
        &self.velocity
    }

    /// Angular velocities, rad/s, per particle (a clump member's is its clump's).
    #[inline]
    pub fn angular_velocities(&self) -> &[DVec3] {
        &self.angular_velocity
    }

    /// Total force on each particle in the last force evaluation, N.
    #[inline]
    pub fn forces(&self) -> &[DVec3] {
        &self.force
    }

    /// Total torque on each particle about its centre in the last force evaluation, N m.
    #[inline]
    pub fn torques(&self) -> &[DVec3] {
        &self.torque
    }

    /// Radii, m, per particle.
    #[inline]
    pub fn radii(&self) -> &[f64] {
        &self.radius
    }

    /// Masses, kg, per particle: a free sphere's own, a clump member's its clump's (the mass
    /// its contacts see).
    #[inline]
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }

    /// Inverse masses, 1/kg, per particle (zero for a clump member).
    #[inline]
    pub fn inverse_masses(&self) -> &[f64] {
        &self.inverse_mass
    }

    /// Inverse moments of inertia, 1/(kg m^2), per particle (zero for a clump member).
    #[inline]
    pub fn inverse_inertias(&self) -> &[f64] {
        &self.inverse_inertia
    }

    /// Material indices, per particle.
    #[inline]
    pub fn materials(&self) -> &[MaterialId] {
        &self.material
    }

    /// Index of the clump each particle belongs to, [`NO_CLUMP`] for a free sphere.
    #[inline]
    pub fn clumps(&self) -> &[u32] {
        &self.clump
    }

    /// Centre of each member sphere in its clump's body (principal) frame relative to the
    /// clump's centre of mass, m (zero for a free sphere).
    #[inline]
    pub fn clump_offsets(&self) -> &[DVec3] {
        &self.clump_offset
    }

    /// The id the next added particle will get.
    #[inline]
    pub fn next_id(&self) -> ParticleId {
        self.next_id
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
        self.next_id.0 += 1;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{InteractionProperties, Material};

    fn two_spheres() -> Particles {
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
        let materials =
            MaterialTable::new(vec![pe], &[(MaterialId(0), MaterialId(0), pair)]).unwrap();
        let mut particles = Particles::default();
        for x in [0.0, 0.01] {
            let spec = SphereSpec::at_rest(1e-3, MaterialId(0), DVec3::new(x, 0.0, 0.0));
            particles.add_sphere(spec, &materials);
        }
        particles
    }

    #[test]
    fn arrays_round_trip_and_a_short_one_is_named() {
        let particles = two_spheres();
        let arrays = particles.clone().into_arrays();
        assert_eq!(arrays.next_id, ParticleId(2));
        assert_eq!(
            Particles::from_arrays(arrays.clone()),
            Ok(particles.clone())
        );
        assert_eq!(particles.arrays().radius, particles.radii());

        type Shorten = fn(&mut ParticleArrays);
        let shorten: [(&str, Shorten); 12] = [
            ("id", |a| a.id.truncate(1)),
            ("velocity", |a| a.velocity.truncate(1)),
            ("angular_velocity", |a| a.angular_velocity.truncate(1)),
            ("force", |a| a.force.truncate(1)),
            ("torque", |a| a.torque.truncate(1)),
            ("radius", |a| a.radius.truncate(1)),
            ("mass", |a| a.mass.truncate(1)),
            ("inverse_mass", |a| a.inverse_mass.truncate(1)),
            ("inverse_inertia", |a| a.inverse_inertia.truncate(1)),
            ("material", |a| a.material.truncate(1)),
            ("clump", |a| a.clump.truncate(1)),
            ("clump_offset", |a| a.clump_offset.truncate(1)),
        ];
        for (name, shorten) in shorten {
            let mut short = arrays.clone();
            shorten(&mut short);
            assert_eq!(
                Particles::from_arrays(short),
                Err(ParticleArraysError {
                    array: name,
                    len: 1,
                    particles: 2,
                })
            );
        }
        let mut no_positions = arrays;
        no_positions.position.clear();
        let error = Particles::from_arrays(no_positions).unwrap_err();
        assert_eq!(error.to_string(), "id has 2 entries for 0 particles");
    }
}
