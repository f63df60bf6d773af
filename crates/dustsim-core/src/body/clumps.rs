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
//! by the exact flow of a symmetric top or the symmetric splitting of
//! [`crate::integrate::rigid`]). Contacts between members of one clump are never formed (the
//! neighbour list leaves them out). Every sum runs over a clump's members in a fixed order, in
//! parallel over clumps, so results do not depend on the thread count.

use rayon::prelude::*;

use super::clump::DensityConvention;
use super::rigid_body;
use super::{NO_CLUMP, Particles};
use crate::material::MaterialId;
use crate::math::{DQuat, DVec3};

/// Clumps per parallel work item (of the force sums outside the time step).
const MIN_LEN: usize = 64;

/// The state of all clumps, one array per quantity. Clumps are numbered in the order of their
/// member spheres, which are consecutive particles: in creation order, until
/// [`crate::pipeline::World::sort_particles_spatially`] reorders the particles (and the clumps
/// with them); a removal, [`crate::pipeline::removal`], renumbers those after it.
///
/// The arrays are the engine's: code outside it reads them through the accessors (slices, one
/// entry per clump, `member_start` one more) and builds a whole set with
/// [`Clumps::from_arrays`], which checks that they agree.
#[derive(Debug, Clone, PartialEq)]
pub struct Clumps {
    /// Centres of mass, m.
    pub(crate) position: Vec<DVec3>,
    /// Velocities of the centres of mass, m/s.
    pub(crate) velocity: Vec<DVec3>,
    /// Orientations: unit quaternions taking the body (principal) frame to the world frame.
    pub(crate) orientation: Vec<DQuat>,
    /// Angular momenta in the body frame, kg m^2/s.
    pub(crate) angular_momentum: Vec<DVec3>,
    /// Angular velocities in the world frame, rad/s (kept equal to q (pi / I)).
    pub(crate) angular_velocity: Vec<DVec3>,
    /// Principal moments of inertia, kg m^2.
    pub(crate) inertia: Vec<DVec3>,
    /// Masses, kg.
    pub(crate) mass: Vec<f64>,
    /// Densities the masses were computed with, kg/m^3 (for the Rayleigh time of the members).
    pub(crate) density: Vec<f64>,
    /// Total force of the last evaluation, gravity included, N.
    pub(crate) force: Vec<DVec3>,
    /// Total torque about the centre of mass of the last evaluation, N m.
    pub(crate) torque: Vec<DVec3>,
    /// Clump c's members are `members[member_start[c]..member_start[c + 1]]`.
    pub(crate) member_start: Vec<u32>,
    /// Particle indices of the members, clump by clump, ascending within a clump.
    pub(crate) members: Vec<u32>,
}

/// Every array of [`Clumps`], owned and unchecked: what [`Clumps::from_arrays`] checks and
/// takes, and what [`Clumps::into_arrays`] gives back. Units as in the accessors of [`Clumps`].
#[derive(Debug, Clone, PartialEq)]
pub struct ClumpArrays {
    /// Centres of mass, m.
    pub position: Vec<DVec3>,
    /// Velocities of the centres of mass, m/s.
    pub velocity: Vec<DVec3>,
    /// Orientations: unit quaternions taking the body (principal) frame to the world frame.
    pub orientation: Vec<DQuat>,
    /// Angular momenta in the body frame, kg m^2/s.
    pub angular_momentum: Vec<DVec3>,
    /// Angular velocities in the world frame, rad/s.
    pub angular_velocity: Vec<DVec3>,
    /// Principal moments of inertia, kg m^2.
    pub inertia: Vec<DVec3>,
    /// Masses, kg.
    pub mass: Vec<f64>,
    /// Densities the masses were computed with, kg/m^3.
    pub density: Vec<f64>,
    /// Total force of the last evaluation, gravity included, N.
    pub force: Vec<DVec3>,
    /// Total torque about the centre of mass of the last evaluation, N m.
    pub torque: Vec<DVec3>,
    /// Clump c's members are `members[member_start[c]..member_start[c + 1]]`.
    pub member_start: Vec<u32>,
    /// Particle indices of the members, clump by clump.
    pub members: Vec<u32>,
}

impl Default for ClumpArrays {
    /// The arrays of no clumps (`member_start` = `[0]`).
    fn default() -> Self {
        Clumps::default().into_arrays()
    }
}

/// Every array of [`Clumps`] by reference ([`Clumps::arrays`]), for code that must see them
/// all, such as a checkpoint's encoder. Units as in the accessors of [`Clumps`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpSlices<'a> {
    /// Centres of mass, m.
    pub position: &'a [DVec3],
    /// Velocities of the centres of mass, m/s.
    pub velocity: &'a [DVec3],
    /// Orientations: unit quaternions taking the body (principal) frame to the world frame.
    pub orientation: &'a [DQuat],
    /// Angular momenta in the body frame, kg m^2/s.
    pub angular_momentum: &'a [DVec3],
    /// Angular velocities in the world frame, rad/s.
    pub angular_velocity: &'a [DVec3],
    /// Principal moments of inertia, kg m^2.
    pub inertia: &'a [DVec3],
    /// Masses, kg.
    pub mass: &'a [f64],
    /// Densities the masses were computed with, kg/m^3.
    pub density: &'a [f64],
    /// Total force of the last evaluation, gravity included, N.
    pub force: &'a [DVec3],
    /// Total torque about the centre of mass of the last evaluation, N m.
    pub torque: &'a [DVec3],
    /// Clump c's members are `members[member_start[c]..member_start[c + 1]]`.
    pub member_start: &'a [u32],
    /// Particle indices of the members, clump by clump.
    pub members: &'a [u32],
}

/// Arrays given to [`Clumps::from_arrays`] that do not make a set of clumps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ClumpArraysError {
    /// A per-clump array whose length differs from the positions' (the first such).
    #[error("clump {array} has {len} entries for {clumps} clumps")]
    Length {
        /// The array's name (`velocity`, `inertia`, ...).
        array: &'static str,
        /// Its length.
        len: usize,
        /// The number of clumps: the length of the positions.
        clumps: usize,
    },
    /// `member_start` does not have one entry more than there are clumps.
    #[error("clump member_start has {len} entries for {clumps} clumps (one more expected)")]
    MemberStartLength {
        /// Its length.
        len: usize,
        /// The number of clumps: the length of the positions.
        clumps: usize,
    },
    /// `member_start` does not start at 0, decreases somewhere or does not end at the number
    /// of members.
    #[error("clump member_start is not an ascending index of the members")]
    MemberStart,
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

    /// Clumps from their arrays, when every per-clump array has one entry per position and
    /// `member_start` is an index of the members (one entry more than there are clumps, from 0,
    /// non-decreasing, ending at the number of members); the first fault otherwise (the arrays
    /// in the order velocity, orientation, angular_momentum, angular_velocity, inertia, mass,
    /// density, force, torque, then `member_start`'s length, then its entries).
    pub fn from_arrays(arrays: ClumpArrays) -> Result<Self, ClumpArraysError> {
        let ClumpArrays {
            position,
            velocity,
            orientation,
            angular_momentum,
            angular_velocity,
            inertia,
            mass,
            density,
            force,
            torque,
            member_start,
            members,
        } = arrays;
        let clumps = position.len();
        let lengths = [
            ("velocity", velocity.len()),
            ("orientation", orientation.len()),
            ("angular_momentum", angular_momentum.len()),
            ("angular_velocity", angular_velocity.len()),
            ("inertia", inertia.len()),
            ("mass", mass.len()),
            ("density", density.len()),
            ("force", force.len()),
            ("torque", torque.len()),
        ];
        if let Some(&(array, len)) = lengths.iter().find(|(_, len)| *len != clumps) {
            return Err(ClumpArraysError::Length { array, len, clumps });
        }
        if member_start.len() != clumps + 1 {
            return Err(ClumpArraysError::MemberStartLength {
                len: member_start.len(),
                clumps,
            });
        }
        if member_start.first() != Some(&0)
            || member_start.windows(2).any(|w| w[0] > w[1])
            || member_start.last().map(|&k| k as usize) != Some(members.len())
        {
            return Err(ClumpArraysError::MemberStart);
        }
        Ok(Self {
            position,
            velocity,
            orientation,
            angular_momentum,
            angular_velocity,
            inertia,
            mass,
            density,
            force,
            torque,
            member_start,
            members,
        })
    }

    /// The arrays, given back (the inverse of [`Clumps::from_arrays`]).
    pub fn into_arrays(self) -> ClumpArrays {
        let Self {
            position,
            velocity,
            orientation,
            angular_momentum,
            angular_velocity,
            inertia,
            mass,
            density,
            force,
            torque,
            member_start,
            members,
        } = self;
        ClumpArrays {
            position,
            velocity,
            orientation,
            angular_momentum,
            angular_velocity,
            inertia,
            mass,
            density,
            force,
            torque,
            member_start,
            members,
        }
    }

    /// Every array by reference.
    pub fn arrays(&self) -> ClumpSlices<'_> {
        ClumpSlices {
            position: &self.position,
            velocity: &self.velocity,
            orientation: &self.orientation,
            angular_momentum: &self.angular_momentum,
            angular_velocity: &self.angular_velocity,
            inertia: &self.inertia,
            mass: &self.mass,
            density: &self.density,
            force: &self.force,
            torque: &self.torque,
            member_start: &self.member_start,
            members: &self.members,
        }
    }

    /// Centres of mass, m, per clump.
    #[inline]
    pub fn positions(&self) -> &[DVec3] {
        &self.position
    }

    /// Velocities of the centres of mass, m/s, per clump.
    #[inline]
    pub fn velocities(&self) -> &[DVec3] {
        &self.velocity
    }

    /// Orientations, per clump: unit quaternions (dimensionless) taking the body (principal)
    /// frame to the world frame.
    #[inline]
    pub fn orientations(&self) -> &[DQuat] {
        &self.orientation
    }

    /// Angular momenta in the body frame, kg m^2/s, per clump.
    #[inline]
    pub fn angular_momenta(&self) -> &[DVec3] {
        &self.angular_momentum
    }

    /// Angular velocities in the world frame, rad/s, per clump (q (pi / I)).
    #[inline]
    pub fn angular_velocities(&self) -> &[DVec3] {
        &self.angular_velocity
    }

    /// Principal moments of inertia, kg m^2, per clump.
    #[inline]
    pub fn inertias(&self) -> &[DVec3] {
        &self.inertia
    }

    /// Masses, kg, per clump.
    #[inline]
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }

    /// Densities the masses were computed with, kg/m^3, per clump.
    #[inline]
    pub fn densities(&self) -> &[f64] {
        &self.density
    }

    /// Total force on each clump in the last evaluation, gravity included, N.
    #[inline]
    pub fn forces(&self) -> &[DVec3] {
        &self.force
    }

    /// Total torque on each clump about its centre of mass in the last evaluation, N m.
    #[inline]
    pub fn torques(&self) -> &[DVec3] {
        &self.torque
    }

    /// Where each clump's members start in [`Clumps::members`] (indices, no unit), one entry
    /// more than there are clumps: clump c's members are
    /// `members[member_start[c]..member_start[c + 1]]`.
    #[inline]
    pub fn member_start(&self) -> &[u32] {
        &self.member_start
    }

    /// Particle indices (no unit) of the members, clump by clump, ascending within a clump.
    #[inline]
    pub fn members(&self) -> &[u32] {
        &self.members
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
    /// and adds gravity `gravity` (m/s^2) on the clump's mass ([`load_from_members`]). The
    /// time step does this in its second half-kick ([`crate::integrate::kick`]); this is for an
    /// evaluation without a kick.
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
                let of_c = &members[member_start[c] as usize..member_start[c + 1] as usize];
                (*f, *t) = load_from_members(*m, *x, of_c, MemberLoads::of(p), gravity);
            });
    }

    /// Whether every clump's members are consecutive particles and the clumps follow the order
    /// of their members (clump c's before clump c + 1's), with at least one member each: what
    /// the integration's single pass over the bodies needs ([`crate::integrate::body_pieces`]).
    /// Clumps made by [`crate::pipeline::World::add_clump`] are, and stay so through removals
    /// and [`Clumps::order_by_members`] after a reordering of the particles.
    pub(crate) fn in_member_order(&self) -> bool {
        let mut next = 0;
        for c in 0..self.len() {
            let m = self.members_of(c);
            let Some(&first) = m.first() else {
                return false;
            };
            if first < next || m.windows(2).any(|w| w[1] != w[0] + 1) {
                return false;
            }
            next = first + m.len() as u32;
        }
        true
    }

    /// Renumbers the clumps in the order of their first members, with `clump_of` (each
    /// particle's clump, [`NO_CLUMP`] for a free sphere) renumbered alike. Every clump must
    /// have a member.
    pub(crate) fn order_by_members(&mut self, clump_of: &mut [u32]) {
        let first = |c: usize| {
            self.members
                .get(self.member_start[c] as usize)
                .copied()
                .unwrap_or(u32::MAX)
        };
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_by_key(|&c| first(c));
        if order.iter().enumerate().all(|(new, &old)| new == old) {
            return;
        }
        let mut new_index = vec![0u32; self.len()];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new as u32;
        }
        fn permute<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
            *v = order.iter().map(|&k| v[k]).collect();
        }
        permute(&mut self.position, &order);
        permute(&mut self.velocity, &order);
        permute(&mut self.orientation, &order);
        permute(&mut self.angular_momentum, &order);
        permute(&mut self.angular_velocity, &order);
        permute(&mut self.inertia, &order);
        permute(&mut self.mass, &order);
        permute(&mut self.density, &order);
        permute(&mut self.force, &order);
        permute(&mut self.torque, &order);
        for c in clump_of.iter_mut().filter(|c| **c != NO_CLUMP) {
            *c = new_index[*c as usize];
        }
        self.rebuild_members(clump_of);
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

/// What [`load_from_members`] reads of the particles: their centres (m; `position[0]` is
/// particle `first`'s), and every particle's force (N) and torque about its centre (N m).
#[derive(Clone, Copy)]
pub(crate) struct MemberLoads<'a> {
    pub position: &'a [DVec3],
    pub first: usize,
    pub force: &'a [DVec3],
    pub torque: &'a [DVec3],
}

impl<'a> MemberLoads<'a> {
    /// The loads of `p`'s particles.
    pub(crate) fn of(p: &'a Particles) -> Self {
        Self {
            position: &p.position,
            first: 0,
            force: &p.force,
            torque: &p.torque,
        }
    }
}

/// The force (N) and torque about the centre of mass `centre` (m, N m) of a clump of mass
/// `mass` (kg) from its `members` (particle indices, in member order): its weight under
/// `gravity` (m/s^2) plus each member's force, and each member's lever arm crossed with its
/// force plus its own torque, summed in member order.
#[inline(always)]
pub(crate) fn load_from_members(
    mass: f64,
    centre: DVec3,
    members: &[u32],
    p: MemberLoads<'_>,
    gravity: DVec3,
) -> (DVec3, DVec3) {
    let mut force = mass * gravity;
    let mut torque = DVec3::ZERO;
    for &k in members {
        let k = k as usize;
        force += p.force[k];
        torque += (p.position[k - p.first] - centre).cross(p.force[k]) + p.torque[k];
    }
    (force, torque)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_clumps() -> Clumps {
        let mut clumps = Clumps::default();
        for (x, members) in [(0.0, &[0u32, 1][..]), (0.01, &[2u32][..])] {
            let state = ClumpState {
                position: DVec3::new(x, 0.0, 0.0),
                velocity: DVec3::new(0.0, 0.0, -1.0),
                orientation: DQuat::IDENTITY,
                angular_velocity: DVec3::new(0.0, 1.0, 0.0),
                mass: 1e-6,
                inertia: DVec3::new(1e-12, 2e-12, 3e-12),
                density: 950.0,
            };
            clumps.push(state, members);
        }
        clumps
    }

    #[test]
    fn clumps_are_renumbered_in_the_order_of_their_members() {
        // Clump 0 holds particles 0 and 1, clump 1 particle 2: in member order.
        let mut clumps = two_clumps();
        assert!(clumps.in_member_order());
        // The particles reordered (as by a spatial sort): clump 1's member now comes first,
        // then a free sphere, then clump 0's members.
        let mut clump_of = vec![1, NO_CLUMP, 0, 0];
        clumps.rebuild_members(&clump_of);
        assert!(!clumps.in_member_order());
        let x1 = clumps.position[1];
        clumps.order_by_members(&mut clump_of);
        assert!(clumps.in_member_order());
        assert_eq!(clump_of, [0, NO_CLUMP, 1, 1]);
        assert_eq!(clumps.position[0], x1, "the state moves with its clump");
        assert_eq!(clumps.members_of(0), [0]);
        assert_eq!(clumps.members_of(1), [2, 3]);
        // Members that are not consecutive particles cannot be put in order.
        let mut split = vec![0, 1, 0];
        clumps.rebuild_members(&split);
        clumps.order_by_members(&mut split);
        assert!(!clumps.in_member_order());
    }

    #[test]
    fn arrays_round_trip_and_a_short_one_or_a_bad_member_start_is_named() {
        let clumps = two_clumps();
        let arrays = clumps.clone().into_arrays();
        assert_eq!(arrays.member_start, [0, 2, 3]);
        assert_eq!(Clumps::from_arrays(arrays.clone()), Ok(clumps.clone()));
        assert_eq!(clumps.arrays().inertia, clumps.inertias());
        assert_eq!(clumps.arrays().member_start, clumps.member_start());
        assert_eq!(
            Clumps::from_arrays(ClumpArrays::default()),
            Ok(Clumps::default())
        );

        type Shorten = fn(&mut ClumpArrays);
        let shorten: [(&str, Shorten); 9] = [
            ("velocity", |a| a.velocity.truncate(1)),
            ("orientation", |a| a.orientation.truncate(1)),
            ("angular_momentum", |a| a.angular_momentum.truncate(1)),
            ("angular_velocity", |a| a.angular_velocity.truncate(1)),
            ("inertia", |a| a.inertia.truncate(1)),
            ("mass", |a| a.mass.truncate(1)),
            ("density", |a| a.density.truncate(1)),
            ("force", |a| a.force.truncate(1)),
            ("torque", |a| a.torque.truncate(1)),
        ];
        for (name, shorten) in shorten {
            let mut short = arrays.clone();
            shorten(&mut short);
            assert_eq!(
                Clumps::from_arrays(short),
                Err(ClumpArraysError::Length {
                    array: name,
                    len: 1,
                    clumps: 2,
                })
            );
        }
        let mut no_positions = arrays.clone();
        no_positions.position.clear();
        let error = Clumps::from_arrays(no_positions).unwrap_err();
        assert_eq!(
            error.to_string(),
            "clump velocity has 2 entries for 0 clumps"
        );

        let mut short_start = arrays.clone();
        short_start.member_start.truncate(2);
        assert_eq!(
            Clumps::from_arrays(short_start),
            Err(ClumpArraysError::MemberStartLength { len: 2, clumps: 2 })
        );
        let with_start = |member_start: Vec<u32>| {
            let mut a = arrays.clone();
            a.member_start = member_start;
            Clumps::from_arrays(a)
        };
        // Not from 0, decreasing, not ending at the number of members (3).
        for bad in [vec![1, 2, 3], vec![0, 4, 3], vec![0, 2, 2], vec![0, 2, 4]] {
            let error = with_start(bad).unwrap_err();
            assert_eq!(error, ClumpArraysError::MemberStart);
            assert_eq!(
                error.to_string(),
                "clump member_start is not an ascending index of the members"
            );
        }
        let mut no_members = arrays;
        no_members.members.pop();
        assert_eq!(
            Clumps::from_arrays(no_members),
            Err(ClumpArraysError::MemberStart)
        );
    }
}
