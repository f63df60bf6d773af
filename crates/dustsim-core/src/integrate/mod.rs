//! Velocity Verlet integration of translation and rotation of spheres.
//!
//! v(t + dt/2) = v(t) + dt/2 F(t)/m; x(t + dt) = x(t) + dt v(t + dt/2); forces at t + dt;
//! v(t + dt) = v(t + dt/2) + dt/2 F(t + dt)/m; the same for w with T/I. Second order, time
//! reversible and symplectic for conservative forces.

pub mod clumps;
pub mod rigid;

use crate::body::clumps::{Clumps, MemberLoads, load_from_members};
use crate::body::{NO_CLUMP, Particles};
use crate::isa::Available;
use crate::math::{DQuat, DVec3};
use crate::neighbour::verlet_list::{LargestMoves, reduced_sq};
use crate::pipeline::step::Chunks;
use crate::team::{Parts, Team};
use clumps::ClumpMotion;

/// Where a piece of the integration's passes starts: its first particle and the first clump
/// whose members it holds (a piece runs to the next piece's start).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct BodyPiece {
    /// Index of the piece's first particle.
    pub particle: u32,
    /// Index of the first clump with members in the piece.
    pub clump: u32,
}

/// Cuts the particles into pieces that keep each clump's members whole, for clumps in member
/// order ([`Clumps::in_member_order`]): `pieces` gets each piece's start and, last, the end
/// (the particle and clump counts). A piece starts at the first body that starts in a chunk of
/// the contact stages ([`Chunks`]), so that each thread moves the particles whose contacts it
/// evaluates. A piece is the same work whatever the number of threads, and holds its clumps
/// with their members, so that one pass moves a clump and then places its members while they
/// are in the core's cache.
pub(crate) fn body_pieces(p: &Particles, clumps: &Clumps, pieces: &mut Vec<BodyPiece>) {
    debug_assert!(clumps.in_member_order());
    pieces.clear();
    let size = Chunks::of(p.len()).size();
    let mut clumps_before = 0u32;
    let mut next = 0;
    for (k, &c) in p.clump.iter().enumerate() {
        let first_member =
            c != NO_CLUMP && clumps.members[clumps.member_start[c as usize] as usize] as usize == k;
        if (c == NO_CLUMP || first_member) && k >= next {
            pieces.push(BodyPiece {
                particle: k as u32,
                clump: clumps_before,
            });
            next = (k / size + 1) * size;
        }
        if first_member {
            clumps_before += 1;
        }
    }
    pieces.push(BodyPiece {
        particle: p.len() as u32,
        clump: clumps.len() as u32,
    });
}

/// The particle arrays an integration pass writes, for a run of pieces (from the run's first
/// particle): the positions only in the first half-kick and drift.
struct ParticleMotion<'a> {
    position: Option<&'a mut [DVec3]>,
    velocity: &'a mut [DVec3],
    angular_velocity: &'a mut [DVec3],
}

/// The clump arrays an integration pass writes, for a run of pieces (from the run's first
/// clump).
struct ClumpArraysMut<'a> {
    position: &'a mut [DVec3],
    velocity: &'a mut [DVec3],
    orientation: &'a mut [DQuat],
    angular_momentum: &'a mut [DVec3],
    angular_velocity: &'a mut [DVec3],
    force: &'a mut [DVec3],
    torque: &'a mut [DVec3],
}

impl<'a> ClumpArraysMut<'a> {
    /// Clump `c`'s motion, copied out of the arrays (to integrate in registers, then
    /// [`Self::store`]).
    #[inline(always)]
    fn state(&self, c: usize) -> ClumpState {
        ClumpState {
            position: self.position[c],
            velocity: self.velocity[c],
            orientation: self.orientation[c],
            angular_momentum: self.angular_momentum[c],
            angular_velocity: self.angular_velocity[c],
        }
    }

    /// Writes clump `c`'s motion back.
    #[inline(always)]
    fn store(&mut self, c: usize, s: &ClumpState) {
        self.position[c] = s.position;
        self.velocity[c] = s.velocity;
        self.orientation[c] = s.orientation;
        self.angular_momentum[c] = s.angular_momentum;
        self.angular_velocity[c] = s.angular_velocity;
    }
}

/// One clump's motion as values (SI units, as [`ClumpMotion`]): a pass integrates a copy and
/// stores it once, so that what it has just written is never read back from memory (a value
/// stored in parts and loaded whole waits for the stores to reach the cache).
#[derive(Clone, Copy)]
struct ClumpState {
    position: DVec3,
    velocity: DVec3,
    orientation: DQuat,
    angular_momentum: DVec3,
    angular_velocity: DVec3,
}

impl ClumpState {
    /// The copy as the integration of one clump sees it.
    #[inline(always)]
    fn motion(&mut self, inertia: DVec3, mass: f64) -> ClumpMotion<'_> {
        ClumpMotion {
            position: &mut self.position,
            velocity: &mut self.velocity,
            orientation: &mut self.orientation,
            angular_momentum: &mut self.angular_momentum,
            angular_velocity: &mut self.angular_velocity,
            inertia,
            mass,
        }
    }
}

/// What the passes read of the particles and clumps (whole arrays, by absolute index).
#[derive(Clone, Copy)]
struct Fixed<'a> {
    /// The particles' centres, in the second half-kick (the first writes them).
    position: &'a [DVec3],
    force: &'a [DVec3],
    torque: &'a [DVec3],
    inverse_mass: &'a [f64],
    inverse_inertia: &'a [f64],
    clump: &'a [u32],
    clump_offset: &'a [DVec3],
    inertia: &'a [DVec3],
    mass: &'a [f64],
    member_start: &'a [u32],
    members: &'a [u32],
}

/// `f` itself: lets `#[inline(always)]` be written on a closure that is stored (the leaf of a
/// pass, so that it is compiled into [`Available::run`]'s copies).
fn inlined<F>(f: F) -> F {
    f
}

/// Runs `leaf` on each piece of the pass's pieces (starts, then the end) with its particles'
/// and clumps' arrays, the pieces as tasks of the step's [`Team`]; returns whether every piece
/// reported a finite state, and the two largest displacements of all pieces' bodies. Each
/// task writes its report into its own entry of the pass's reports (resized to the pieces,
/// kept between passes), summed after the job: no task waits for another or takes a line from
/// another core.
#[allow(unsafe_code)] // each task takes its own piece's parts of the arrays (see `Parts`)
fn for_each_piece<F>(
    pass: Pass<'_>,
    particles: ParticleMotion<'_>,
    clumps: ClumpArraysMut<'_>,
    leaf: &F,
) -> Drifted
where
    F: Fn(BodyPiece, BodyPiece, ParticleMotion<'_>, ClumpArraysMut<'_>) -> Drifted + Sync,
{
    let position = particles.position.map(Parts::new);
    let (velocity, angular_velocity) = (
        Parts::new(particles.velocity),
        Parts::new(particles.angular_velocity),
    );
    let c_position = Parts::new(clumps.position);
    let c_velocity = Parts::new(clumps.velocity);
    let orientation = Parts::new(clumps.orientation);
    let angular_momentum = Parts::new(clumps.angular_momentum);
    let c_angular_velocity = Parts::new(clumps.angular_velocity);
    let (force, torque) = (Parts::new(clumps.force), Parts::new(clumps.torque));
    let Pass {
        pieces,
        isa,
        reports,
    } = pass;
    let tasks = pieces.len().saturating_sub(1);
    reports.resize(tasks, Drifted::default());
    let slots = Parts::new(&mut reports[..]);
    Team::current().run(tasks, &|k| {
        let (start, end) = (pieces[k], pieces[k + 1]);
        let own = start.particle as usize..end.particle as usize;
        let held = start.clump as usize..end.clump as usize;
        // SAFETY: task k takes the parts of piece k (its particles, its clumps), no other
        // task's.
        let (s, c) = unsafe {
            (
                ParticleMotion {
                    position: position.as_ref().map(|x| x.part(own.clone())),
                    velocity: velocity.part(own.clone()),
                    angular_velocity: angular_velocity.part(own),
                },
                ClumpArraysMut {
                    position: c_position.part(held.clone()),
                    velocity: c_velocity.part(held.clone()),
                    orientation: orientation.part(held.clone()),
                    angular_momentum: angular_momentum.part(held.clone()),
                    angular_velocity: c_angular_velocity.part(held.clone()),
                    force: force.part(held.clone()),
                    torque: torque.part(held),
                },
            )
        };
        // The piece's particles' lines the pass writes, asked for at once: the border
        // particles' lines are also in the other threads' caches (their pairs read them).
        if let Some(x) = s.position.as_deref() {
            crate::isa::prefetch_for_write(x);
        }
        crate::isa::prefetch_for_write(s.velocity);
        crate::isa::prefetch_for_write(s.angular_velocity);
        // (Compiled for the world's instruction set: see `isa`.)
        let found = isa.run(
            #[inline(always)]
            || leaf(start, end, s, c),
        );
        // SAFETY: task k writes entry k of the reports, no other task's.
        unsafe { *slots.one(k) = found };
    });
    reports.iter().fold(
        Drifted {
            finite: true,
            moves: LargestMoves::default(),
        },
        // (The two largest of a set do not depend on the order the pieces come in.)
        |all, piece| Drifted {
            finite: all.finite && piece.finite,
            moves: all.moves.merge(piece.moves),
        },
    )
}

/// The arrays of `p` and `clumps` for a pass: what it writes (the particles' positions too
/// when `drift`), and what it reads.
fn split_for_pass<'a>(
    p: &'a mut Particles,
    clumps: &'a mut Clumps,
    drift: bool,
) -> (ParticleMotion<'a>, ClumpArraysMut<'a>, Fixed<'a>) {
    let Particles {
        position,
        velocity,
        angular_velocity,
        force,
        torque,
        inverse_mass,
        inverse_inertia,
        clump,
        clump_offset,
        ..
    } = p;
    let Clumps {
        position: c_position,
        velocity: c_velocity,
        orientation,
        angular_momentum,
        angular_velocity: c_angular_velocity,
        inertia,
        mass,
        force: c_force,
        torque: c_torque,
        member_start,
        members,
        ..
    } = clumps;
    let (position, moved): (&[DVec3], _) = if drift {
        (&[], Some(&mut position[..]))
    } else {
        (&position[..], None)
    };
    let fixed = Fixed {
        position,
        force,
        torque,
        inverse_mass,
        inverse_inertia,
        clump,
        clump_offset,
        inertia,
        mass,
        member_start,
        members,
    };
    let particles = ParticleMotion {
        position: moved,
        velocity,
        angular_velocity,
    };
    let clump_arrays = ClumpArraysMut {
        position: c_position,
        velocity: c_velocity,
        orientation,
        angular_momentum,
        angular_velocity: c_angular_velocity,
        force: c_force,
        torque: c_torque,
    };
    (particles, clump_arrays, fixed)
}

/// A body met by [`walk_bodies`]: a free sphere, or a clump with its members, by their place
/// in the piece (`k`, from the piece's first particle) and in the whole (`at`, `clump`).
enum PieceBody {
    Free {
        k: usize,
        at: usize,
    },
    Clump {
        k: usize,
        clump: usize,
        local: usize,
        members: usize,
    },
}

/// Calls `visit` for each body of the piece from `start` to `end`, in particle order: each free
/// sphere, and each clump at its first member (its members follow it; clumps in member order).
#[inline(always)]
fn walk_bodies(
    start: BodyPiece,
    end: BodyPiece,
    fixed: &Fixed<'_>,
    mut visit: impl FnMut(PieceBody),
) {
    let (base, clump_base) = (start.particle as usize, start.clump as usize);
    let n = (end.particle - start.particle) as usize;
    let mut k = 0;
    while k < n {
        let at = base + k;
        let cl = fixed.clump[at];
        if cl == NO_CLUMP {
            visit(PieceBody::Free { k, at });
            k += 1;
            continue;
        }
        let g = cl as usize;
        let members = (fixed.member_start[g + 1] - fixed.member_start[g]) as usize;
        visit(PieceBody::Clump {
            k,
            clump: g,
            local: g - clump_base,
            members,
        });
        k += members;
    }
}

/// The neighbour list's centres and extra skins at its last build, from which a drift measures
/// each body's reduced displacement ([`crate::neighbour::verlet_list::reduced_sq`]), and the
/// squared reduced displacement above which a body counts as fast ([`LargestMoves`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Reference<'a> {
    /// Each particle's centre at the last build, m.
    pub centres: &'a [DVec3],
    /// Each particle's extra skin at the last build, m (as many as the centres).
    pub extra: &'a [f64],
    /// [`crate::neighbour::VerletList::fast_threshold_sq`], m^2.
    pub fast_sq: f64,
}

/// What a drift pass found: whether every state stayed finite, and the bodies' displacements
/// from the reference centres ([`LargestMoves`]; none when there are no reference centres).
/// Aligned to a cache line (64 bytes): the pieces of a pass write theirs side by side.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(align(64))]
pub(crate) struct Drifted {
    /// Every position, velocity and angular velocity is finite.
    pub finite: bool,
    /// The bodies' displacements since the last build.
    pub moves: LargestMoves,
}

/// First half-kick of velocities and angular velocities, then drift of positions over `dt`
/// (s): for each clump ([`clumps::kick_drift`]: centre of mass, orientation, angular momentum)
/// followed at once by its member spheres, placed on it with its velocities; for each free
/// sphere v += dt/2 F/m, w += dt/2 T/I, x += dt v. One pass over `pieces`
/// ([`body_pieces`]), in parallel; each particle's new centre is compared with its centre at
/// the neighbour list's last build in `reference` (`None`: nothing measured) as it is
/// written.
pub(crate) fn kick_drift(
    p: &mut Particles,
    clumps: &mut Clumps,
    pass: Pass<'_>,
    reference: Option<Reference<'_>>,
    dt: f64,
) -> Drifted {
    drift_pass::<false>(p, clumps, pass, reference, DVec3::ZERO, dt)
}

/// The second half-kick of one step ([`kick`], with `gravity`, m/s^2) and the first half-kick
/// and drift of the next ([`kick_drift`]) in one pass: bitwise the two passes one after the
/// other (the same operations on each body in the same order), without what the second
/// overwrites (the clumps' angular velocities and their members' velocities after the kick).
pub(crate) fn kick_kick_drift(
    p: &mut Particles,
    clumps: &mut Clumps,
    pass: Pass<'_>,
    reference: Option<Reference<'_>>,
    gravity: DVec3,
    dt: f64,
) -> Drifted {
    drift_pass::<true>(p, clumps, pass, reference, gravity, dt)
}

/// How an integration pass runs: over `pieces` (as [`body_pieces`] makes them), with the
/// loops compiled for `isa`, each piece reporting into its entry of `reports` (kept between
/// passes: [`for_each_piece`]).
pub(crate) struct Pass<'a> {
    /// The pieces' starts, then the end.
    pub pieces: &'a [BodyPiece],
    /// The instruction set of the pass's loops.
    pub isa: Available,
    /// One report per piece, written by the pass.
    pub reports: &'a mut Vec<Drifted>,
}

/// [`kick_drift`], preceded for each body by the second half-kick of the step before when
/// `KICK_FIRST` ([`kick_kick_drift`]).
fn drift_pass<const KICK_FIRST: bool>(
    p: &mut Particles,
    clumps: &mut Clumps,
    pass: Pass<'_>,
    reference: Option<Reference<'_>>,
    gravity: DVec3,
    dt: f64,
) -> Drifted {
    let half = 0.5 * dt;
    debug_assert!(
        reference.is_none_or(|r| r.centres.len() == p.len()),
        "one reference centre per particle"
    );
    // (With no reference every displacement reads as zero, and no body is fast.)
    let fast_sq = reference.map_or(f64::INFINITY, |r| r.fast_sq);
    let (particles, clump_arrays, fixed) = split_for_pass(p, clumps, true);
    let leaf = inlined(
        #[inline(always)]
        |start: BodyPiece, end: BodyPiece, s: ParticleMotion<'_>, mut c: ClumpArraysMut<'_>| {
            let Some(x) = s.position else {
                unreachable!("the drift's pass holds the positions")
            };
            let (v, w) = (s.velocity, s.angular_velocity);
            let base = start.particle as usize;
            let range = base..end.particle as usize;
            let extra = reference.map(|r| &r.extra[range.clone()]);
            let reference = reference.map(|r| &r.centres[range]);
            let moved = |k: usize, x: DVec3| reference.map_or(DVec3::ZERO, |r| x - r[k]);
            // The displacement the list's tests weigh (zero without reference centres).
            let reduced = |k: usize, d: DVec3| extra.map_or(0.0, |e| reduced_sq(d, e[k]));
            // The sum of every component is not finite when one is not (a NaN or an infinity
            // carries through the sum, and the finite values of a DEM state, positions of
            // metres, speeds of metres per second, do not add up to an overflow): one test
            // per piece instead of nine per particle.
            let mut check = DVec3::ZERO;
            let mut finite = true;
            let mut moves = LargestMoves::default();
            walk_bodies(
                start,
                end,
                &fixed,
                #[inline(always)]
                |body| match body {
                    PieceBody::Free { k, at } => {
                        let (im, ii) = (fixed.inverse_mass[at], fixed.inverse_inertia[at]);
                        let (force, torque) = (fixed.force[at], fixed.torque[at]);
                        // NOTE: the new state is made in locals and stored once: read back
                        // from the arrays, a velocity just stored in two parts (16 + 8 bytes)
                        // was loaded across both, which the CPU cannot forward from its store
                        // buffer (a stall of some 20 cycles per sphere).
                        let (mut vk, mut wk) = (v[k], w[k]);
                        if KICK_FIRST {
                            vk += half * im * force;
                            wk += half * ii * torque;
                        }
                        vk += half * im * force;
                        wk += half * ii * torque;
                        let xk = x[k] + dt * vk;
                        (x[k], v[k], w[k]) = (xk, vk, wk);
                        check += xk + vk + wk;
                        let d = moved(k, xk);
                        if moves.add(reduced(k, d), fast_sq) {
                            moves.add_fast(d);
                        }
                    }
                    PieceBody::Clump {
                        k,
                        clump: g,
                        local,
                        members,
                    } => {
                        let (mut force, mut torque) = (c.force[local], c.torque[local]);
                        let (inertia, mass) = (fixed.inertia[g], fixed.mass[g]);
                        let mut state = c.state(local);
                        if KICK_FIRST {
                            // The second half-kick of the step before, as `kick` makes it (from
                            // the members at their places before this drift moves them).
                            let of_g = &fixed.members[fixed.member_start[g] as usize
                                ..fixed.member_start[g + 1] as usize];
                            let loads = MemberLoads {
                                position: &x[..],
                                first: base,
                                force: fixed.force,
                                torque: fixed.torque,
                            };
                            (force, torque) =
                                load_from_members(mass, state.position, of_g, loads, gravity);
                            (c.force[local], c.torque[local]) = (force, torque);
                            clumps::kick_momenta(
                                &mut state.motion(inertia, mass),
                                force,
                                torque,
                                dt,
                            );
                        }
                        let motion = state.motion(inertia, mass);
                        let (rotation, ok) = clumps::kick_drift(motion, force, torque, dt);
                        finite &= ok;
                        c.store(local, &state);
                        let (centre, velocity, omega) =
                            (state.position, state.velocity, state.angular_velocity);
                        // The clump is one body for the neighbour list: its members' largest move.
                        let mut clump_sq = 0.0f64;
                        for m in k..k + members {
                            let arm = rotation * fixed.clump_offset[base + m];
                            let xm = centre + arm;
                            (x[m], v[m], w[m]) = (xm, velocity + omega.cross(arm), omega);
                            // (The members need no finiteness test of their own: they are the
                            // clump's centre, velocity and spin, which `clumps::kick_drift` tests,
                            // combined with the rotation those came from.)
                            clump_sq = clump_sq.max(reduced(m, moved(m, xm)));
                        }
                        if moves.add(clump_sq, fast_sq) {
                            (k..k + members).for_each(|m| moves.add_fast(moved(m, x[m])));
                        }
                    }
                },
            );
            Drifted {
                finite: finite && check.is_finite(),
                moves,
            }
        },
    );
    for_each_piece(pass, particles, clump_arrays, &leaf)
}

/// Second half-kick over `dt` (s) with the new forces and torques: each clump first takes its
/// members' forces and torques and its weight under `gravity` (m/s^2) ([`load_from_members`],
/// into the clump's force and torque) and is kicked ([`clumps::kick`]), then its member spheres
/// take its velocities at their places; a free sphere v += dt/2 F/m, w += dt/2 T/I. One pass
/// over `pieces`, in parallel, as [`kick_drift`]. Returns false when some velocity or angular
/// velocity is no longer finite.
pub(crate) fn kick(
    p: &mut Particles,
    clumps: &mut Clumps,
    pass: Pass<'_>,
    gravity: DVec3,
    dt: f64,
) -> bool {
    let half = 0.5 * dt;
    let (particles, clump_arrays, fixed) = split_for_pass(p, clumps, false);
    let loads = MemberLoads {
        position: fixed.position,
        first: 0,
        force: fixed.force,
        torque: fixed.torque,
    };
    let leaf = inlined(
        #[inline(always)]
        |start: BodyPiece, end: BodyPiece, s: ParticleMotion<'_>, mut c: ClumpArraysMut<'_>| {
            let (v, w) = (s.velocity, s.angular_velocity);
            let base = start.particle as usize;
            let mut check = DVec3::ZERO;
            let mut finite = true;
            walk_bodies(
                start,
                end,
                &fixed,
                #[inline(always)]
                |body| match body {
                    PieceBody::Free { k, at } => {
                        let (im, ii) = (fixed.inverse_mass[at], fixed.inverse_inertia[at]);
                        let vk = v[k] + half * im * fixed.force[at];
                        let wk = w[k] + half * ii * fixed.torque[at];
                        (v[k], w[k]) = (vk, wk);
                        check += vk + wk;
                    }
                    PieceBody::Clump {
                        k,
                        clump: g,
                        local,
                        members,
                    } => {
                        let of_g = &fixed.members
                            [fixed.member_start[g] as usize..fixed.member_start[g + 1] as usize];
                        let (inertia, mass) = (fixed.inertia[g], fixed.mass[g]);
                        let mut state = c.state(local);
                        let centre = state.position;
                        let (force, torque) = load_from_members(mass, centre, of_g, loads, gravity);
                        (c.force[local], c.torque[local]) = (force, torque);
                        finite &= clumps::kick(state.motion(inertia, mass), force, torque, dt);
                        c.store(local, &state);
                        let (velocity, omega) = (state.velocity, state.angular_velocity);
                        for m in k..k + members {
                            // The member is already at its place after the drift: its arm is the
                            // difference (no rotation needed).
                            let arm = fixed.position[base + m] - centre;
                            let vm = velocity + omega.cross(arm);
                            (v[m], w[m]) = (vm, omega);
                            check += vm + omega;
                        }
                    }
                },
            );
            Drifted {
                finite: finite && check.is_finite(),
                moves: LargestMoves::default(),
            }
        },
    );
    for_each_piece(pass, particles, clump_arrays, &leaf).finite
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::SphereSpec;
    use crate::material::MaterialId;

    /// Pieces keep each clump's members whole, start at the first body of each chunk of the
    /// contact stages, and count the clumps before them.
    #[test]
    fn pieces_cut_between_bodies_and_count_the_clumps_before_them() {
        let mut p = Particles::default();
        let mut clumps = Clumps::default();
        let state = crate::body::clumps::ClumpState {
            position: DVec3::ZERO,
            velocity: DVec3::ZERO,
            orientation: DQuat::IDENTITY,
            angular_velocity: DVec3::ZERO,
            mass: 1e-6,
            inertia: DVec3::splat(1e-12),
            density: 950.0,
        };
        // 100 free spheres (as a piece sees them), then clumps of 3 members up to particle 700,
        // then 50 free spheres.
        let sphere = SphereSpec::at_rest(1e-3, MaterialId(0), DVec3::ZERO);
        for _ in 0..100 {
            p.add_member(sphere, NO_CLUMP, 1e-6, DVec3::ZERO);
        }
        while p.len() < 700 {
            let first = p.len() as u32;
            let c = clumps.len() as u32;
            for _ in 0..3 {
                p.add_member(sphere, c, 1e-6, DVec3::ZERO);
            }
            clumps.push(state, &[first, first + 1, first + 2]);
        }
        for _ in 0..50 {
            p.add_member(sphere, NO_CLUMP, 1e-6, DVec3::ZERO);
        }
        let mut pieces = Vec::new();
        body_pieces(&p, &clumps, &mut pieces);
        let last = *pieces.last().unwrap();
        assert_eq!(last.particle as usize, p.len());
        assert_eq!(last.clump as usize, clumps.len());
        assert_eq!(pieces[0], BodyPiece::default());
        let chunks = Chunks::of(p.len());
        assert_eq!(pieces.len(), chunks.count() + 1);
        for (c, w) in pieces.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            // Each piece starts in its chunk, within a clump's length of the chunk's start.
            let start = chunks.range(c).start;
            assert!(
                (start..start + 3).contains(&(a.particle as usize)),
                "{c} {a:?}"
            );
            assert!(b.particle > a.particle, "{a:?} {b:?}");
            // A piece starts at a free sphere or at a clump's first member.
            let k = a.particle as usize;
            let c = p.clump[k];
            assert!(c == NO_CLUMP || clumps.members_of(c as usize)[0] as usize == k);
            let before = (0..clumps.len())
                .filter(|&c| (clumps.members_of(c)[0] as usize) < k)
                .count();
            assert_eq!(a.clump as usize, before);
        }
    }
}
