//! Rigid clumps in the world: the state of each clump and the two stages that tie it to its
//! member spheres.
//!
//! A clump is a rigid body: centre of mass X (m), velocity V (m/s), orientation q (unit
//! quaternion, body = principal frame -> world), angular momentum in the body frame pi
//! (kg m^2/s), principal moments I (kg m^2), mass M (kg). Its member spheres are particles
//! ([`super::Particles`]) with body-frame offsets p_k; before every force evaluation they are
//! placed at
//!
//! ```text
//! x_k = X + q p_k,   w_k = w = q (pi / I),   v_k = V + w x (q p_k),
//! ```
//!
//! and after it their forces are gathered, with gravity on the whole clump:
//!
//! ```text
//! F = M g + sum_k f_k,   T = sum_k (x_k - X) x f_k + t_k   (t_k: torque about the member's centre).
//! ```
//!
//! They are integrated by [`crate::integrate::clumps`] (translation by velocity Verlet, rotation
//! by the symmetric splitting of [`crate::integrate::rigid`]). Contacts between members of one clump are never formed (the
//! neighbour list leaves them out). Every sum runs over a clump's members in a fixed order, in
//! parallel over clumps, so results do not depend on the thread count.

use rayon::prelude::*;

use super::clump::DensityConvention;
use super::rigid_body;
use super::{NO_CLUMP, Particles};
use crate::material::MaterialId;
use crate::math::{DQuat, DVec3};

/// Clumps per parallel work item.
const MIN_LEN: usize = crate::integrate::clumps::CLUMP_GRAIN;

/// The state of all clumps, one array per quantity. A clump's index is its place in creation
/// order among the clumps that remain (clumps are never reordered; a removal,
/// [`crate::pipeline::removal`], renumbers those after it).
#[derive(Debug, Clone, PartialEq)]
pub struct Clumps {
    /// Centres of mass, m.
    pub position: Vec<DVec3>,
    /// Velocities of the centres of mass, m/s.
    pub velocity: Vec<DVec3>,
    /// Orientations: unit quaternions taking the body (principal) frame to the world frame.
    pub orientation: Vec<DQuat>,
    /// Angular momenta in the body frame, kg m^2/s.
    pub angular_momentum: Vec<DVec3>,
    /// Angular velocities in the world frame, rad/s (kept equal to q (pi / I)).
    pub angular_velocity: Vec<DVec3>,
    /// Principal moments of inertia, kg m^2.
    pub inertia: Vec<DVec3>,
    /// Masses, kg.
    pub mass: Vec<f64>,
    /// Densities the masses were computed with, kg/m^3 (for the Rayleigh time of the members).
    pub density: Vec<f64>,
    /// Total force of the last evaluation, gravity included, N.
    pub force: Vec<DVec3>,
    /// Total torque about the centre of mass of the last evaluation, N m.
    pub torque: Vec<DVec3>,
    /// Clump c's members are `members[member_start[c]..member_start[c + 1]]`.
    pub member_start: Vec<u32>,
    /// Particle indices of the members, clump by clump, ascending within a clump.
    pub members: Vec<u32>,
}

impl Default for Clumps {
    fn default() -> Self {
        Self {
            position: Vec::new(),
            velocity: Vec::new(),
            orientation: Vec::new(),
            angular_momentum: Vec::new(),
            angular_velocity: Vec::new(),
            inertia: Vec::new(),
            mass: Vec::new(),
            density: Vec::new(),
            force: Vec::new(),
            torque: Vec::new(),
            member_start: vec![0],
            members: Vec::new(),
        }
    }
}

/// A clump to add: its template's material, density convention and initial rigid state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpSpec {
    /// Material of every member sphere.
    pub material: MaterialId,
    /// How the clump's mass follows from the material.
    pub density: DensityConvention,
    /// Centre of mass, m.
    pub position: DVec3,
    /// Orientation: the rotation from the template's principal frame to the world frame.
    pub orientation: DQuat,
    /// Velocity of the centre of mass, m/s.
    pub velocity: DVec3,
    /// Angular velocity, world frame, rad/s.
    pub angular_velocity: DVec3,
}

impl ClumpSpec {
    /// A clump at rest.
    pub fn at_rest(
        material: MaterialId,
        density: DensityConvention,
        position: DVec3,
        orientation: DQuat,
    ) -> Self {
        Self {
            material,
            density,
            position,
            orientation,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
        }
    }
}

/// The rigid state of a new clump.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpState {
    /// Centre of mass, m.
    pub position: DVec3,
    /// Velocity, m/s.
    pub velocity: DVec3,
    /// Orientation (body -> world), unit quaternion.
    pub orientation: DQuat,
    /// Angular velocity in the world frame, rad/s.
    pub angular_velocity: DVec3,
    /// Mass, kg.
    pub mass: f64,
    /// Principal moments of inertia, kg m^2.
    pub inertia: DVec3,
    /// Density, kg/m^3.
    pub density: f64,
}

impl Clumps {
    /// Number of clumps.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there are no clumps.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Adds a clump whose members are the particles `members` (ascending); returns its index.
    pub(crate) fn push(&mut self, state: ClumpState, members: &[u32]) -> u32 {
        let q = state.orientation.normalize();
        self.position.push(state.position);
        self.velocity.push(state.velocity);
        self.orientation.push(q);
        self.angular_momentum
            .push(rigid_body::angular_momentum_body_from_world_velocity(
                q,
                state.angular_velocity,
                state.inertia,
            ));
        self.angular_velocity.push(state.angular_velocity);
        self.inertia.push(state.inertia);
        self.mass.push(state.mass);
        self.density.push(state.density);
        self.force.push(DVec3::ZERO);
        self.torque.push(DVec3::ZERO);
        self.members.extend_from_slice(members);
        self.member_start.push(self.members.len() as u32);
        (self.len() - 1) as u32
    }

    /// The particle indices of clump `c`'s members.
    pub fn members_of(&self, c: usize) -> &[u32] {
        &self.members[self.member_start[c] as usize..self.member_start[c + 1] as usize]
    }

    /// Rebuilds the member lists from the particles' `clump` entries (after the particles were
    /// reordered).
    pub(crate) fn rebuild_members(&mut self, clump_of: &[u32]) {
        let mut count = vec![0u32; self.len() + 1];
        for &c in clump_of.iter().filter(|&&c| c != NO_CLUMP) {
            count[c as usize + 1] += 1;
        }
        for c in 0..self.len() {
            count[c + 1] += count[c];
        }
        self.member_start.clone_from(&count);
        self.members.resize(count[self.len()] as usize, 0);
        for (k, &c) in clump_of.iter().enumerate() {
            if c != NO_CLUMP {
                let at = &mut count[c as usize];
                self.members[*at as usize] = k as u32;
                *at += 1;
            }
        }
    }

    /// Sums the forces and torques of each clump's members (from the last evaluation, in
    /// `p.force` and `p.torque`) into the clump's force and torque about its centre of mass,
    /// and adds gravity `gravity` (m/s^2) on the clump's mass.
    pub(crate) fn gather_forces(&mut self, p: &Particles, gravity: DVec3) {
        let (member_start, members) = (&self.member_start, &self.members);
        (
            self.force.par_iter_mut(),
            self.torque.par_iter_mut(),
            self.position.par_iter(),
            self.mass.par_iter(),
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(c, (f, t, x, m))| {
                let mut force = *m * gravity;
                let mut torque = DVec3::ZERO;
                for &k in &members[member_start[c] as usize..member_start[c + 1] as usize] {
                    let k = k as usize;
                    force += p.force[k];
                    torque += (p.position[k] - *x).cross(p.force[k]) + p.torque[k];
                }
                *f = force;
                *t = torque;
            });
    }

    /// Translational kinetic energy of the clumps, J.
    pub fn translational_kinetic_energy(&self) -> f64 {
        self.mass
            .iter()
            .zip(&self.velocity)
            .map(|(m, v)| 0.5 * m * v.length_squared())
            .sum()
    }

    /// Rotational kinetic energy of the clumps, sum of pi_k^2 / (2 I_k), J.
    pub fn rotational_kinetic_energy(&self) -> f64 {
        self.angular_momentum
            .iter()
            .zip(&self.inertia)
            .map(|(pi, i)| rigid_body::kinetic_energy(*pi, *i))
            .sum()
    }

    /// Gravitational potential energy -M g.X of the clumps, J (zero at the origin).
    pub fn potential_energy(&self, gravity: DVec3) -> f64 {
        self.mass
            .iter()
            .zip(&self.position)
            .map(|(m, x)| -m * gravity.dot(*x))
            .sum()
    }

    /// Total angular momentum of the clumps about the origin, kg m^2/s.
    pub fn angular_momentum_about_origin(&self) -> DVec3 {
        (0..self.len())
            .map(|c| {
                self.position[c].cross(self.mass[c] * self.velocity[c])
                    + self.orientation[c] * self.angular_momentum[c]
            })
            .sum()
    }
}
