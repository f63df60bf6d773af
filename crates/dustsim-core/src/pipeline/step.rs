//! The stages of one time step. Each stage borrows only the data it needs, so the signatures
//! show the data flow; [`super::World::step`] calls them in order.

use std::ops::Range;

use rayon::prelude::*;

use crate::body::{NO_CLUMP, Particles};
use crate::contact::impacts::{ImpactStatistics, KindImpacts, PAIR_KIND};
use crate::contact::{PairContacts, PairOutput, PairUpdate};
use crate::error::DemError;
use crate::geometry::sphere_mesh::{MeshSearch, continued_contact, sphere_mesh_contacts};
use crate::geometry::sphere_sphere::{BodyAtContact, sphere_sphere, sphere_sphere4};
use crate::geometry::sphere_wall::sphere_surface;
use crate::isa::Available;
use crate::lanes::{F4, Quad, Vec3Lane, each};
use crate::material::MaterialId;
use crate::math::{DVec3, is_finite};
use crate::model::law::ForceLaw;
use crate::neighbour::VerletList;
use crate::neighbour::triangle_list::{TriangleList, mesh_runs};
use crate::neighbour::verlet_list::ExtraSkin;
use crate::team::{Parts, Team};
use crate::wall::{DroppedContacts, MESH_SLOTS, MeshSlot, MeshWall, Wall, WallLoad};

/// The most particles in a chunk of the contact stages ([`Chunks`]).
pub const PARTICLE_CHUNK: usize = 256;

/// How the particles are cut into the chunks that are the tasks of every parallel stage (the
/// pair and per-particle stages, the integration's passes, the neighbour rebuild): chunks of
/// equal size (the last one smaller), at most [`PARTICLE_CHUNK`]; as many as the power of two
/// at or above `n / PARTICLE_CHUNK` up to eight, and above that the multiple of eight. The cut
/// depends on the particle count only, so wall loads and impacts are summed in the same order
/// whatever the number of threads; and two, four or eight threads' blocks ([`Team`]) hold
/// equal numbers of chunks and of particles, so that no thread finishes early and takes
/// another's chunk: a chunk's particles stay on one core from stage to stage (the 1 668
/// spheres of the pellet test as eight chunks of 209: chunks of 256 made seven, one of which
/// went to whichever thread was free, its lines passing between the cores job after job).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chunks {
    /// Particles in all.
    n: usize,
    /// Particles per chunk (the last may hold fewer), at least one.
    size: usize,
}

impl Chunks {
    /// The chunks of `n` particles.
    pub fn of(n: usize) -> Self {
        let least = n.div_ceil(PARTICLE_CHUNK).max(1);
        let count = if least <= 8 {
            least.next_power_of_two()
        } else {
            least.next_multiple_of(8)
        };
        Self {
            n,
            size: n.div_ceil(count).max(1),
        }
    }

    /// Particles per chunk (the last may hold fewer).
    pub fn size(self) -> usize {
        self.size
    }

    /// How many chunks (one for no particles).
    pub fn count(self) -> usize {
        self.n.div_ceil(self.size).max(1)
    }

    /// The particles of chunk `c`.
    pub fn range(self, c: usize) -> Range<usize> {
        (c * self.size).min(self.n)..((c + 1) * self.size).min(self.n)
    }
}

/// One surface of one wall that a sphere can touch once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WallSlot {
    /// Index of the wall.
    pub wall: usize,
    /// Index of the surface within the wall.
    pub surface: usize,
}

/// The contact law with its parameters per material pair and the time step: what every contact
/// stage evaluates forces with; and the instruction set its loops run with.
pub struct LawTable<'a, L: ForceLaw> {
    /// The law.
    pub law: &'a L,
    /// Its parameters, `n_materials x n_materials`, row-major.
    pub params: &'a [L::Params],
    /// The number of materials.
    pub n_materials: usize,
    /// Time step, s.
    pub dt: f64,
    /// The instruction set of the contact loops ([`crate::isa`]).
    pub isa: Available,
}

impl<'a, L: ForceLaw> LawTable<'a, L> {
    /// The table of `law` with `params` (a square number of entries: one per ordered pair of
    /// materials), time step `dt` (s) and the loops' instruction set `isa`.
    pub fn new(law: &'a L, params: &'a [L::Params], dt: f64, isa: Available) -> Self {
        let n_materials = params.len().isqrt();
        debug_assert_eq!(n_materials * n_materials, params.len());
        Self {
            law,
            params,
            n_materials,
            dt,
            isa,
        }
    }

    /// The parameters of the contact between materials `a` and `b`.
    #[inline(always)]
    pub fn of(&self, a: MaterialId, b: MaterialId) -> &'a L::Params {
        &self.params[a.index() * self.n_materials + b.index()]
    }
}

/// Read-only view of the particle state a contact needs.
#[derive(Clone, Copy)]
pub struct BodyView<'a> {
    position: &'a [DVec3],
    velocity: &'a [DVec3],
    angular_velocity: &'a [DVec3],
    radius: &'a [f64],
    mass: &'a [f64],
    material: &'a [MaterialId],
    clump: &'a [u32],
}

impl<'a> BodyView<'a> {
    /// The view of `p`'s state, with its force and torque sums borrowed apart for writing.
    pub fn with_sums(p: &'a mut Particles) -> (Self, &'a mut [DVec3], &'a mut [DVec3]) {
        let Particles {
            position,
            velocity,
            angular_velocity,
            radius,
            mass,
            material,
            clump,
            force,
            torque,
            ..
        } = p;
        let view = Self {
            position,
            velocity,
            angular_velocity,
            radius,
            mass,
            material,
            clump,
        };
        (view, force, torque)
    }

    #[inline]
    fn body(&self, i: usize) -> BodyAtContact {
        BodyAtContact {
            position: self.position[i],
            velocity: self.velocity[i],
            angular_velocity: self.angular_velocity[i],
            radius: self.radius[i],
            mass: self.mass[i],
        }
    }
}

/// `move_walls`: each wall's and mesh's pose and surface velocity at time `t` (s).
pub fn move_walls(walls: &mut [Wall], meshes: &mut [MeshWall], t: f64) {
    for wall in walls {
        wall.move_to(t);
    }
    for mesh in meshes {
        mesh.move_to(t);
    }
}

/// `refresh_neighbours`: rebuilds the Verlet list when `rebuild` (two bodies may have closed a
/// gap of a skin, as the drift found, or a rebuild is forced), carrying contact history over;
/// the fast particles get extra skins from their velocities and the time step (s), as
/// [`ExtraSkin::FromVelocities`] gives them. Returns whether it rebuilt.
pub fn refresh_neighbours<H: Copy + Default + PartialEq + Send + Sync>(
    neighbours: &mut VerletList,
    contacts: &mut PairContacts<H>,
    particles: &Particles,
    time_step: f64,
    rebuild: bool,
) -> bool {
    if !rebuild {
        return false;
    }
    let buffer = contacts.begin_rebuild();
    neighbours.rebuild(
        &particles.position,
        &particles.radius,
        &particles.clump,
        ExtraSkin::FromVelocities {
            velocities: &particles.velocity,
            time_step,
        },
        buffer,
    );
    contacts.finish_rebuild(particles.len());
    true
}

/// `pair_contacts`: contact geometry and force of every candidate pair, in parallel over
/// particles i. Particle i owns its pairs (contiguous in the sorted list): it sums its share of
/// force and torque into `force[i]` and `torque[i]`, and stores j's share per pair for j to
/// gather. A pair that does not touch forgets its history. A pair that touches and did not in
/// the last evaluation (its touching flag) is an impact, counted into `impacts` (one tally per
/// chunk of particles i ([`Chunks`]), in pair order within it). The chunks are tasks of the
/// step's [`Team`], run with the code compiled for the table's instruction set.
#[allow(unsafe_code)] // each task takes its own chunk's parts of the arrays (see `Parts`)
pub fn pair_contacts<L: ForceLaw>(
    laws: &LawTable<'_, L>,
    bodies: BodyView<'_>,
    contacts: &mut PairContacts<L::History>,
    force: &mut [DVec3],
    torque: &mut [DVec3],
    impacts: &mut [KindImpacts],
) {
    let n = force.len();
    let PairUpdate {
        pairs,
        i_start,
        history,
        touching,
        output,
    } = contacts.split_for_update();
    debug_assert_eq!(
        i_start.len(),
        n + 1,
        "the pair index is built for these particles"
    );
    let chunks = Chunks::of(n);
    debug_assert!(impacts.len() >= chunks.count());
    let ctx = PairContext {
        laws,
        bodies,
        pairs,
        i_start,
    };
    let (history, touching, output) = (
        Parts::new(history),
        Parts::new(touching),
        Parts::new(output),
    );
    let (force, torque, impacts) = (Parts::new(force), Parts::new(torque), Parts::new(impacts));
    Team::current().run(chunks.count(), &|c| {
        let Range { start: lo, end: hi } = chunks.range(c);
        let pairs = ctx.i_start[lo] as usize..ctx.i_start[hi] as usize;
        // SAFETY: task c takes the parts of chunk c (its particles i, their pairs, its impact
        // tally), no other task's.
        let out = unsafe {
            PairSlices {
                history: history.part(pairs.clone()),
                touching: touching.part(pairs.clone()),
                output: output.part(pairs),
                force: force.part(lo..hi),
                torque: torque.part(lo..hi),
                impacts: impacts.part(c..c + 1),
            }
        };
        match laws.isa.get() {
            // SAFETY (for both): this CPU has the instruction set (`Available`).
            #[cfg(target_arch = "x86_64")]
            crate::isa::InstructionSet::Avx2 => unsafe { pair_chunk_avx2(&ctx, lo, out) },
            #[cfg(target_arch = "x86_64")]
            crate::isa::InstructionSet::Avx512 => unsafe { pair_chunk_avx512(&ctx, lo, out) },
            _ => pair_chunk::<L, F4>(&ctx, lo, out),
        }
    });
}

/// [`pair_chunk`] compiled for AVX2, its four contacts in one register.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn pair_chunk_avx2<L: ForceLaw>(
    ctx: &PairContext<'_, L>,
    lo: usize,
    out: PairSlices<'_, L::History>,
) {
    pair_chunk::<L, crate::lanes::avx::Y4>(ctx, lo, out)
}

/// [`pair_chunk`] compiled for AVX-512 (the AVX2 lanes with 32 vector registers).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx512f,avx512vl,avx512dq,avx512bw,avx512cd")]
fn pair_chunk_avx512<L: ForceLaw>(
    ctx: &PairContext<'_, L>,
    lo: usize,
    out: PairSlices<'_, L::History>,
) {
    pair_chunk::<L, crate::lanes::avx::Y4>(ctx, lo, out)
}

/// The pair stage's output for one chunk of particles and their pairs.
struct PairSlices<'a, H> {
    history: &'a mut [H],
    touching: &'a mut [bool],
    output: &'a mut [PairOutput],
    force: &'a mut [DVec3],
    torque: &'a mut [DVec3],
    /// One impact tally per chunk of particles ([`Chunks`]).
    impacts: &'a mut [KindImpacts],
}

/// Read-only inputs of the pair stage.
struct PairContext<'a, L: ForceLaw> {
    laws: &'a LawTable<'a, L>,
    bodies: BodyView<'a>,
    pairs: &'a [[u32; 2]],
    i_start: &'a [u32],
}

impl<'a, L: ForceLaw> PairContext<'a, L> {
    /// The law's parameters for the pair of particles `i` and `j`.
    #[inline(always)]
    fn params_of(&self, i: usize, j: usize) -> &'a L::Params {
        self.laws
            .of(self.bodies.material[i], self.bodies.material[j])
    }
}

/// Evaluates the pairs of the chunk of particles from `lo` ([`Chunks`]: `out`'s force and
/// torque), whose pairs are `out`'s history, touching flags and outputs (starting at pair
/// `i_start[lo]`) and whose impacts go to its one tally.
/// The lanes are `Q`'s: [`F4`], or `lanes::avx::Y4` in the copies compiled for AVX.
#[inline(always)]
fn pair_chunk<L: ForceLaw, Q: Quad>(
    ctx: &PairContext<'_, L>,
    lo: usize,
    out: PairSlices<'_, L::History>,
) {
    let b = &ctx.bodies;
    let first = ctx.i_start[lo] as usize;
    let PairSlices {
        history,
        touching,
        output,
        force,
        torque,
        impacts,
    } = out;
    let hi = lo + force.len();
    force.fill(DVec3::ZERO);
    torque.fill(DVec3::ZERO);
    // Touching pairs are evaluated four at a time, across particles (most particles have fewer
    // than four pairs as i): the lanes hide the latency of each contact's square roots and
    // divisions. The last few go one by one. Pairs are taken in pair order either way, so each
    // particle's sums add its contacts in the same order, and a lane gives bitwise the scalar
    // result.
    let mut batch = [(0usize, 0usize); 4];
    let mut filled = 0;
    let mut out = PairSums {
        history,
        touching,
        output,
        force,
        torque,
        impacts: &mut impacts[0],
        first,
        lo,
    };
    for i in lo..hi {
        let (x_i, r_i) = (b.position[i], b.radius[i]);
        for c in ctx.i_start[i] as usize..ctx.i_start[i + 1] as usize {
            let j = ctx.pairs[c][1] as usize;
            // NOTE: the distance test (`sphere_sphere`'s own) comes before the other loads of
            // j, which most candidate pairs (not touching) never need.
            let reach = r_i + b.radius[j];
            let dist_sq = x_i.distance_squared(b.position[j]);
            if dist_sq >= reach * reach || dist_sq == 0.0 {
                // A pair that does not touch has no history and no output once its touching
                // flag is down (they are reset together when it separates), so most candidate
                // pairs cost one flag read here and nothing is written.
                let touched = &mut out.touching[c - first];
                if *touched {
                    *touched = false;
                    out.history[c - first] = L::History::default();
                    out.output[c - first] = PairOutput::default();
                }
                continue;
            }
            batch[filled] = (c, i);
            filled += 1;
            if filled == 4 {
                pair_batch::<L, Q>(ctx, batch, &mut out);
                filled = 0;
            }
        }
    }
    for &(c, i) in &batch[..filled] {
        let j = ctx.pairs[c][1] as usize;
        let (h, o) = (&mut out.history[c - first], &mut out.output[c - first]);
        let touched = &mut out.touching[c - first];
        let Some((k, arm_i, arm_j)) = sphere_sphere(&b.body(i), &b.body(j)) else {
            // (Cannot happen: the pair passed the same test above.)
            forget(h);
            forget(touched);
            *o = PairOutput::default();
            continue;
        };
        if !*touched {
            *touched = true;
            out.impacts.record(k.normal_velocity, k.effective_mass);
        }
        let cf = ctx
            .laws
            .law
            .evaluate(ctx.params_of(i, j), &k, h, ctx.laws.dt);
        out.force[i - lo] += cf.force;
        out.torque[i - lo] += arm_i.cross(cf.force) + cf.rolling_torque;
        // j's rolling torque is its own term (the negative of i's for the relative models):
        // each particle's sum takes its own torque, whichever model gives it.
        *o = PairOutput {
            force_j: -cf.force,
            torque_j: arm_j.cross(-cf.force) + cf.rolling_torque_j,
        };
    }
}

/// What the pair stage writes for the particles `lo..` and their pairs (from pair `first`),
/// and the impact tally of their chunk.
struct PairSums<'a, H> {
    history: &'a mut [H],
    touching: &'a mut [bool],
    output: &'a mut [PairOutput],
    force: &'a mut [DVec3],
    torque: &'a mut [DVec3],
    impacts: &'a mut KindImpacts,
    first: usize,
    lo: usize,
}

/// Evaluates four touching pairs at once (`batch`: pair index and particle i of each, in pair
/// order): updates their histories and j shares and adds each i's force and torque in batch
/// order.
#[inline(always)]
fn pair_batch<L: ForceLaw, Q: Quad>(
    ctx: &PairContext<'_, L>,
    batch: [(usize, usize); 4],
    out: &mut PairSums<'_, L::History>,
) {
    let b = &ctx.bodies;
    let first = out.first;
    let i = each(|l| batch[l].1);
    let c = each(|l| batch[l].0);
    let j = each(|l| ctx.pairs[c[l]][1] as usize);
    let body_i = BodyAtContact::<Q>::gather(&each(|l| b.body(i[l])));
    let body_j = BodyAtContact::<Q>::gather(&each(|l| b.body(j[l])));
    let (k, arm_i, arm_j) = sphere_sphere4(&body_i, &body_j);
    let params = each(|l| ctx.params_of(i[l], j[l]));
    let mut h = each(|l| out.history[c[l] - first]);
    let cf = ctx.laws.law.evaluate4(params, &k, &mut h, ctx.laws.dt);
    let torque_i = arm_i.cross(cf.force) + cf.rolling_torque;
    let force_j = -cf.force;
    let torque_j = arm_j.cross(force_j) + cf.rolling_torque_j;
    let lanes = |v| Q::each_array(Q::scatter_vec(v));
    let (force_i, torque_i) = (lanes(cf.force), lanes(torque_i));
    let (force_j, torque_j) = (lanes(force_j), lanes(torque_j));
    // First touches, in pair order (the lanes'). The kinematics go to arrays only when one
    // lane's pair is new.
    if c.iter().any(|&c| !out.touching[c - first]) {
        let (v_n, m) = (k.normal_velocity.array(), k.effective_mass.array());
        for l in 0..4 {
            let touched = &mut out.touching[c[l] - first];
            if !*touched {
                *touched = true;
                out.impacts.record(v_n[l], m[l]);
            }
        }
    }
    for l in 0..4 {
        out.history[c[l] - first] = h[l];
        out.output[c[l] - first] = PairOutput {
            force_j: force_j[l],
            torque_j: torque_j[l],
        };
        out.force[i[l] - out.lo] += force_i[l];
        out.torque[i[l] - out.lo] += torque_i[l];
    }
}

/// Resets a contact's history once it no longer touches (writing only when it is not already
/// reset: most candidate contacts stay apart, and the write would cost memory traffic).
#[inline(always)]
fn forget<H: Copy + Default + PartialEq>(history: &mut H) {
    if *history != H::default() {
        *history = H::default();
    }
}

/// Everything the per-particle stage needs about the walls.
pub struct WallContext<'a, L: ForceLaw> {
    /// The walls at their current pose.
    pub walls: &'a [Wall],
    /// The surfaces a sphere can touch.
    pub slots: &'a [WallSlot],
    /// History per particle and slot (`slots.len().max(1)` entries per particle).
    pub history: &'a mut [L::History],
    /// Per particle and slot (as `history`), whether the sphere touched the surface in the last
    /// force evaluation.
    pub touching: &'a mut [bool],
    /// The mesh walls at their current pose.
    pub meshes: &'a [MeshWall],
    /// Mesh contact memory per particle (`MESH_SLOTS` per particle when there are meshes, else
    /// one unused entry).
    pub mesh_slots: &'a mut [MeshSlot<L::History>],
    /// Per particle, the triangles that may be within reach ([`mesh_proximity`]).
    pub mesh_list: &'a TriangleList,
    /// Loads per chunk and wall, analytic walls then meshes (at least one entry per chunk).
    pub chunk_loads: &'a mut [WallLoad],
    /// What the mesh contact limits dropped, per chunk (one entry per chunk).
    pub chunk_dropped: &'a mut [DroppedContacts],
    /// Impacts per chunk and wall, analytic walls then meshes (as `chunk_loads`).
    pub chunk_impacts: &'a mut [KindImpacts],
}

/// `surface_contacts`, for each particle in one pass (in parallel over fixed chunks): adds to
/// its own pair sums (in `force` and `torque`, from [`pair_contacts`]) the shares stored for it
/// as the j of its pairs, its weight (free spheres only: a clump's weight is added to the
/// clump), its [`wall_contacts`] and its [`mesh_contacts`], in this order. One pass keeps each
/// particle's sums in registers and their order fixed; the loads on the walls, and the impacts
/// (first touches) on them, are accumulated per chunk. The chunks are tasks of the step's
/// [`Team`].
#[allow(unsafe_code)] // each task takes its own chunk's parts of the arrays (see `Parts`)
pub fn surface_contacts<L: ForceLaw>(
    laws: &LawTable<'_, L>,
    bodies: BodyView<'_>,
    contacts: &PairContacts<L::History>,
    gravity: DVec3,
    walls: WallContext<'_, L>,
    force: &mut [DVec3],
    torque: &mut [DVec3],
) {
    let isa = laws.isa;
    let stride = walls.slots.len().max(1);
    let wall_stride = (walls.walls.len() + walls.meshes.len()).max(1);
    let mesh_stride = if walls.meshes.is_empty() {
        1
    } else {
        MESH_SLOTS
    };
    let analytic = AnalyticWalls {
        walls: walls.walls,
        slots: walls.slots,
    };
    let (meshes, mesh_list) = (walls.meshes, walls.mesh_list);
    let n_walls = analytic.walls.len();
    let n = force.len();
    let (force, torque) = (Parts::new(force), Parts::new(torque));
    let (history, touching) = (Parts::new(walls.history), Parts::new(walls.touching));
    let mesh_slots = Parts::new(walls.mesh_slots);
    let (chunk_loads, chunk_impacts) = (
        Parts::new(walls.chunk_loads),
        Parts::new(walls.chunk_impacts),
    );
    let chunk_dropped = Parts::new(walls.chunk_dropped);
    let chunks = Chunks::of(n);
    Team::current().run(chunks.count(), &|c| {
        // (Compiled for the world's instruction set: see `isa`.)
        isa.run(#[inline(always)] || {
        let Range { start: lo, end: hi } = chunks.range(c);
        // SAFETY: task c takes the parts of chunk c (its particles, their wall and mesh
        // memory, its own load, impact and dropped-contact tallies), no other task's.
        let (f_chunk, t_chunk, h_chunk, touching, m_chunk, loads, impacts, dropped) = unsafe {
            (
                force.part(lo..hi),
                torque.part(lo..hi),
                history.part(lo * stride..hi * stride),
                touching.part(lo * stride..hi * stride),
                mesh_slots.part(lo * mesh_stride..hi * mesh_stride),
                chunk_loads.part(c * wall_stride..(c + 1) * wall_stride),
                chunk_impacts.part(c * wall_stride..(c + 1) * wall_stride),
                chunk_dropped.one(c),
            )
        };
        loads.fill(WallLoad::default());
        // Working storage of the mesh contacts, made once per chunk (not per particle).
        let mut scratch = MeshScratch::default();
        for (k, (f_out, t_out)) in f_chunk.iter_mut().zip(t_chunk.iter_mut()).enumerate() {
            let p = lo + k;
            let (f_j, t_j) = contacts.gather_j(p);
            // Gravity acts on a clump as a whole (its members carry the clump's mass).
            let weight = if bodies.clump[p] == NO_CLUMP {
                bodies.mass[p] * gravity
            } else {
                DVec3::ZERO
            };
            let mut sums = (*f_out + f_j + weight, *t_out + t_j);
            if !analytic.slots.is_empty() {
                let memory = WallMemory {
                    history: &mut h_chunk[k * stride..(k + 1) * stride],
                    touching: &mut touching[k * stride..(k + 1) * stride],
                };
                let wall_out = ChunkOut { loads, impacts };
                wall_contacts(laws, bodies, p, &analytic, memory, wall_out, &mut sums);
            }
            let memory = &mut m_chunk[k * mesh_stride..(k + 1) * mesh_stride];
            // NOTE: a particle near no triangle (and so remembering no mesh contact) skips
            // the meshes without touching its contact memory.
            let near = mesh_list.of(p);
            if near.1.is_empty() {
                // (It remembers no mesh contact either: see above.)
            } else if mesh_list.out_of_reach(p, bodies.position[p]) {
                // Near triangles, but still too far to touch any: what the search
                // would find is nothing, so its remembered contacts end.
                if memory[0].mesh != u32::MAX {
                    memory.fill(MeshSlot::default());
                }
            } else {
                let view = MeshesNear { meshes, near };
                let mesh_out = ChunkOut {
                    loads: &mut loads[n_walls..],
                    impacts: &mut impacts[n_walls..],
                };
                let (f_m, t_m) =
                    mesh_contacts(laws, bodies, p, &view, memory, &mut scratch, mesh_out);
                sums.0 += f_m;
                sums.1 += t_m;
            }
            (*f_out, *t_out) = sums;
        }
        *dropped = DroppedContacts {
            contacts_per_particle: scratch.beyond_slots,
            ..scratch.search.take_dropped()
        };
    })
    });
}

/// The analytic walls and the surfaces of them a sphere can touch.
struct AnalyticWalls<'a> {
    walls: &'a [Wall],
    slots: &'a [WallSlot],
}

/// One particle's memory of its analytic wall contacts: per wall surface, the history and
/// whether it touched in the last force evaluation.
struct WallMemory<'a, H> {
    history: &'a mut [H],
    touching: &'a mut [bool],
}

/// What a chunk of the per-particle stage sums per wall (from the first wall the slices cover):
/// the loads and the impacts.
struct ChunkOut<'a> {
    loads: &'a mut [WallLoad],
    impacts: &'a mut [KindImpacts],
}

/// `wall_contacts` of particle `p`: its contact with each surface of each analytic wall (one
/// history and touching flag per surface in `memory`), added to `sums` (force, torque) in
/// surface order; each wall's load takes the reaction, and a first touch counts as an impact on
/// the wall.
#[inline(always)]
fn wall_contacts<L: ForceLaw>(
    laws: &LawTable<'_, L>,
    bodies: BodyView<'_>,
    p: usize,
    analytic: &AnalyticWalls<'_>,
    memory: WallMemory<'_, L::History>,
    out: ChunkOut<'_>,
    sums: &mut (DVec3, DVec3),
) {
    let body = bodies.body(p);
    let ChunkOut { loads, impacts } = out;
    for ((slot, h), touched) in analytic
        .slots
        .iter()
        .zip(memory.history.iter_mut())
        .zip(memory.touching.iter_mut())
    {
        let wall = &analytic.walls[slot.wall];
        let hit = wall
            .current
            .nearest(slot.surface, body.position, body.radius)
            .and_then(|(point, normal)| {
                sphere_surface(
                    &body,
                    point,
                    normal,
                    wall.pose.velocity_at(point),
                    wall.pose.angular_velocity,
                )
            });
        let Some((kin, arm)) = hit else {
            // As for pairs: a surface not touched has its history at rest already (both are
            // reset when the contact ends), so a distant surface costs one flag read.
            if *touched {
                *touched = false;
                *h = L::History::default();
            }
            continue;
        };
        if !*touched {
            *touched = true;
            impacts[slot.wall].record(kin.normal_velocity, kin.effective_mass);
        }
        let params = laws.of(bodies.material[p], wall.material);
        let cf = laws.law.evaluate(params, &kin, h, laws.dt);
        let torque_on_sphere = arm.cross(cf.force) + cf.rolling_torque;
        sums.0 += cf.force;
        sums.1 += torque_on_sphere;
        let lever = body.position + arm - wall.pose.current_pivot();
        let load = &mut loads[slot.wall];
        // The wall takes the reaction of the sphere's rolling torque (whatever the model's own
        // torque for j: a wall is not a body with a spin of its own).
        load.force -= cf.force;
        load.torque += lever.cross(-cf.force) - cf.rolling_torque;
        load.contacts += 1;
    }
}

/// The meshes, and the triangles of them one particle may touch (as parallel slices of mesh
/// and triangle indices, from the [`TriangleList`]).
struct MeshesNear<'a> {
    meshes: &'a [MeshWall],
    near: (&'a [u32], &'a [u32]),
}

/// Working storage of [`mesh_contacts`], reused from particle to particle: the mesh search (and
/// its counts of dropped candidates and contacts), the copy of the particle's remembered
/// contacts, and the count of contacts beyond a particle's `MESH_SLOTS`.
struct MeshScratch<H> {
    search: MeshSearch,
    previous: [MeshSlot<H>; MESH_SLOTS],
    beyond_slots: u64,
}

impl<H: Copy + Default> Default for MeshScratch<H> {
    fn default() -> Self {
        Self {
            search: MeshSearch::default(),
            previous: [MeshSlot::default(); MESH_SLOTS],
            beyond_slots: 0,
        }
    }
}

/// The force and torque of particle `p`'s contacts with the meshes; carries each contact's
/// history over from the remembered contact with the same mesh and the nearest normal (within
/// 60 degrees), so that history survives the contact moving onto the next triangle. A contact
/// that continues no remembered one is an impact on its mesh. `out` covers the meshes.
#[inline(always)]
fn mesh_contacts<L: ForceLaw>(
    laws: &LawTable<'_, L>,
    bodies: BodyView<'_>,
    p: usize,
    view: &MeshesNear<'_>,
    memory: &mut [MeshSlot<L::History>],
    scratch: &mut MeshScratch<L::History>,
    out: ChunkOut<'_>,
) -> (DVec3, DVec3) {
    let ChunkOut { loads, impacts } = out;
    let (meshes, (near_meshes, near_triangles)) = (view.meshes, view.near);
    let body = bodies.body(p);
    // The remembered contacts are the leading slots (they are always kept at the front); only
    // those are copied aside and cleared.
    let remembered = memory
        .iter()
        .position(|slot| slot.mesh == u32::MAX)
        .unwrap_or(MESH_SLOTS);
    let MeshScratch {
        search,
        previous,
        beyond_slots,
    } = scratch;
    // NOTE: most particles remember none or one contact; a slice copy of a length known only
    // at run time is a call of the C library's memcpy (and memset), dearer than the copy.
    if remembered == 1 {
        previous[0] = memory[0];
        memory[0] = MeshSlot::default();
    } else if remembered > 1 {
        previous[..remembered].copy_from_slice(&memory[..remembered]);
        memory[..remembered].fill(MeshSlot::default());
    }
    let mut used = 0;
    let (mut f, mut t) = (DVec3::ZERO, DVec3::ZERO);
    for (m, triangles) in mesh_runs(near_meshes, near_triangles) {
        let wall = &meshes[m as usize];
        let x = wall.to_mesh_frame(body.position);
        let found = sphere_mesh_contacts(&wall.mesh, triangles, x, body.radius, search);
        for (k, contact) in found.iter().enumerate() {
            if used == MESH_SLOTS {
                *beyond_slots += (found.len() - k) as u64;
                break;
            }
            // The contact point is the sphere's centre less the distance along the normal: one
            // rotation (of the normal) brings both to the world frame.
            let normal = wall.to_world_direction(contact.normal);
            let point = body.position - contact.distance * normal;
            let Some((kin, arm)) = sphere_surface(
                &body,
                point,
                normal,
                wall.pose.velocity_at(point),
                wall.pose.angular_velocity,
            ) else {
                continue;
            };
            let mut history = L::History::default();
            if let Some(s) = continued_contact(&previous[..remembered], m, contact.normal) {
                history = previous[s].history;
                previous[s].mesh = u32::MAX;
            } else {
                impacts[m as usize].record(kin.normal_velocity, kin.effective_mass);
            }
            let params = laws.of(bodies.material[p], wall.material);
            let cf = laws.law.evaluate(params, &kin, &mut history, laws.dt);
            f += cf.force;
            t += arm.cross(cf.force) + cf.rolling_torque;
            let lever = body.position + arm - wall.pose.current_pivot();
            let load = &mut loads[m as usize];
            load.force -= cf.force;
            load.torque += lever.cross(-cf.force) - cf.rolling_torque;
            load.contacts += 1;
            memory[used] = MeshSlot {
                mesh: m,
                normal: contact.normal,
                history,
            };
            used += 1;
        }
    }
    (f, t)
}

/// Rebuilds `list`: for every particle p, the mesh triangles closer to its surface than
/// `reach(p)` (m), at the meshes' current poses; the particle's remembered contacts with meshes
/// it is not near are forgotten (and the rest moved to the front of its `MESH_SLOTS` slots in
/// `memory`). While the particle's movement and the meshes' add up to less than its reach, it
/// touches only triangles in its list.
#[allow(unsafe_code)] // each task takes its own particles' memory (see `Parts`)
pub fn mesh_proximity<H: Copy + Default + Send>(
    meshes: &[MeshWall],
    particles: &Particles,
    reach: impl Fn(usize) -> f64 + Sync,
    list: &mut TriangleList,
    memory: &mut [MeshSlot<H>],
) {
    list.rebuild(meshes, &particles.position, &particles.radius, reach);
    let list = &*list;
    let n = memory.len() / MESH_SLOTS;
    let memory = Parts::new(memory);
    // (The chunks of the per-particle stage, which writes that memory: each thread compacts
    // the particles it holds there.)
    let chunks = Chunks::of(n);
    Team::current().run(chunks.count(), &|c| {
        let Range { start: lo, end: hi } = chunks.range(c);
        // SAFETY: task c takes the memory of its own particles only.
        let chunk = unsafe { memory.part(lo * MESH_SLOTS..hi * MESH_SLOTS) };
        for (p, slots) in (lo..hi).zip(chunk.chunks_exact_mut(MESH_SLOTS)) {
            // Only the slots up to the last remembered contact are looked at, and only those
            // of moved or forgotten contacts written (the remembered ones lead, as
            // `mesh_contacts` keeps them: a particle that remembers none costs reads only;
            // clearing all six slots of every particle wrote 560 kB per check at 1 668
            // spheres).
            let extent = slots
                .iter()
                .rposition(|slot| slot.mesh != u32::MAX)
                .map_or(0, |k| k + 1);
            let mut used = 0;
            for k in 0..extent {
                if slots[k].mesh != u32::MAX && list.near_mesh(p, slots[k].mesh) {
                    if used != k {
                        slots[used] = slots[k];
                    }
                    used += 1;
                }
            }
            slots[used..extent].fill(MeshSlot::default());
        }
    });
}

/// Adds what the mesh contact limits dropped in each chunk, in chunk order, to `total`.
pub fn sum_dropped(chunk_dropped: &[DroppedContacts], total: &mut DroppedContacts) {
    for chunk in chunk_dropped {
        total.add(chunk);
    }
}

/// Adds the impacts of the last force evaluation, tallied per chunk (`pair_chunks`: one per
/// chunk, pairs; `wall_chunks`: per chunk one per wall, analytic walls then meshes, `walls` of
/// them, at least one entry), chunk by chunk in order into `total` (kind order: pairs, then the
/// walls), and clears the tallies for the next evaluation. With `total` `None` the tallies are
/// only cleared (the evaluation that prepares a world counts no impacts). Only tallies that
/// counted something are read twice or written.
pub fn sum_impacts(
    pair_chunks: &mut [KindImpacts],
    wall_chunks: &mut [KindImpacts],
    walls: usize,
    mut total: Option<&mut ImpactStatistics>,
) {
    let mut take = |tally: &mut KindImpacts, kind: usize| {
        if tally.new_contacts == 0 {
            return;
        }
        if let Some(total) = total.as_deref_mut() {
            total.kind_mut(kind).add(tally);
        }
        *tally = KindImpacts::default();
    };
    for tally in pair_chunks.iter_mut() {
        take(tally, PAIR_KIND);
    }
    for chunk in wall_chunks.chunks_mut(walls.max(1)) {
        for (w, tally) in chunk.iter_mut().take(walls).enumerate() {
            take(tally, PAIR_KIND + 1 + w);
        }
    }
}

/// Sums the per-chunk wall loads in chunk order into `loads`.
pub fn sum_wall_loads(chunk_loads: &[WallLoad], loads: &mut [WallLoad]) {
    loads.fill(WallLoad::default());
    if loads.is_empty() {
        return;
    }
    for chunk in chunk_loads.chunks(loads.len()) {
        for (total, part) in loads.iter_mut().zip(chunk) {
            total.add(part);
        }
    }
}

/// After `kick_drift` or `kick`: the first particle (lowest index) with a non-finite position, velocity or
/// angular velocity, and which quantity it is.
pub fn first_non_finite(p: &Particles) -> Option<(usize, &'static str)> {
    let index = (
        p.position.par_iter(),
        p.velocity.par_iter(),
        p.angular_velocity.par_iter(),
    )
        .into_par_iter()
        .with_min_len(4096)
        .position_first(|(x, v, w)| !(is_finite(*x) && is_finite(*v) && is_finite(*w)))?;
    let quantity = if !is_finite(p.position[index]) {
        "position"
    } else if !is_finite(p.velocity[index]) {
        "velocity"
    } else {
        "angular velocity"
    };
    Some((index, quantity))
}

/// Builds the error for a non-finite particle, with the likely cause.
pub fn non_finite_error(
    particle_id: u64,
    quantity: &'static str,
    time: f64,
    step: u64,
    likely_cause: String,
) -> DemError {
    DemError::NonFiniteState {
        particle_id,
        quantity,
        time,
        step,
        likely_cause,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::SphereSpec;
    use crate::wall::Motion;
    use crate::wall::mesh::{TriangleGrid, TriangleMesh};
    use std::sync::Arc;

    /// The chunks cover the particles in order, none larger than `PARTICLE_CHUNK`; up to
    /// 32 768 particles their count is a power of two up to eight and a multiple of eight
    /// above, so that two, four and eight threads' blocks of chunks hold as many particles as
    /// each other, up to the last chunk's shortfall. The pellet test's 1 668 spheres: 8 of 209.
    #[test]
    fn chunks_of_equal_size_split_evenly_between_two_four_and_eight_threads() {
        for n in (0..2_000).chain((2_000..=40_000).step_by(37)) {
            let chunks = Chunks::of(n);
            let count = chunks.count();
            let mut end = 0;
            for c in 0..count {
                let r = chunks.range(c);
                assert_eq!(r.start, end, "n = {n}, chunk {c}");
                assert!(
                    r.len() <= PARTICLE_CHUNK && (!r.is_empty() || n == 0),
                    "n = {n}"
                );
                end = r.end;
            }
            assert_eq!(end, n);
            if (1..=32_768).contains(&n) {
                let expected = if count <= 8 {
                    count.is_power_of_two()
                } else {
                    count.is_multiple_of(8)
                };
                assert!(expected, "n = {n}: {count} chunks");
                for threads in [2, 4, 8].into_iter().filter(|&t| t <= count) {
                    let held = |b: usize| {
                        let (lo, hi) = (b * count / threads, (b + 1) * count / threads);
                        chunks.range(lo).start..chunks.range(hi - 1).end
                    };
                    let sizes: Vec<usize> = (0..threads).map(|b| held(b).len()).collect();
                    let (min, max) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                    assert!(
                        max - min < chunks.size(),
                        "n = {n}, {threads} threads: {sizes:?}"
                    );
                }
            }
        }
        assert_eq!(
            (Chunks::of(1_668).count(), Chunks::of(1_668).size()),
            (8, 209)
        );
        assert_eq!(
            (Chunks::of(10_000).count(), Chunks::of(10_000).size()),
            (40, 250)
        );
        assert_eq!(Chunks::of(0).count(), 1);
    }

    /// A square of two triangles 0.1 m wide in the plane z = 0, centred at (x, 0, 0).
    fn square_at(x: f64) -> MeshWall {
        let vertices = [(-0.05, -0.05), (0.05, -0.05), (0.05, 0.05), (-0.05, 0.05)]
            .map(|(a, b)| DVec3::new(x + a, b, 0.0))
            .to_vec();
        let (mesh, _) = TriangleMesh::new(vertices, vec![[0, 1, 2], [0, 2, 3]]).unwrap();
        let mut wall = MeshWall::new(Arc::new(mesh), Default::default(), Motion::Fixed);
        wall.grid = Some(TriangleGrid::new(&wall.mesh, 0.01, 0.01));
        wall
    }

    fn slot(mesh: u32, history: u8) -> MeshSlot<u8> {
        MeshSlot {
            mesh,
            normal: DVec3::Z,
            history,
        }
    }

    /// A proximity check keeps a particle's contacts with the meshes it is near, in their
    /// order and moved to the front, and forgets the others; a particle near no mesh forgets
    /// all (whatever the slots' layout).
    #[test]
    fn a_proximity_check_keeps_the_contacts_with_near_meshes_at_the_front() {
        let meshes = [square_at(0.0), square_at(1.0)];
        let mut particles = Particles::default();
        let material = crate::material::MaterialId(0);
        for x in [
            DVec3::new(0.0, 0.0, 0.0015),
            DVec3::new(1.0, 0.0, 0.0015),
            DVec3::new(0.5, 0.0, 0.0015),
        ] {
            let sphere = SphereSpec::at_rest(1e-3, material, x);
            particles.add_member(sphere, NO_CLUMP, 1e-6, DVec3::ZERO);
        }
        let free = MeshSlot::<u8>::default();
        let mut memory = vec![free; 3 * MESH_SLOTS];
        // Near mesh 0 only: remembers mesh 1, a gap, then two contacts with mesh 0.
        memory[1] = slot(1, 1);
        memory[3] = slot(0, 2);
        memory[4] = slot(0, 3);
        // Near mesh 1 only: remembers it, and mesh 0 before it.
        memory[MESH_SLOTS] = slot(0, 4);
        memory[MESH_SLOTS + 1] = slot(1, 5);
        // Near no mesh.
        memory[2 * MESH_SLOTS] = slot(0, 6);
        let mut list = TriangleList::default();
        mesh_proximity(&meshes, &particles, |_| 0.002, &mut list, &mut memory);
        let expected = |kept: &[MeshSlot<u8>]| {
            let mut all = vec![free; MESH_SLOTS];
            all[..kept.len()].copy_from_slice(kept);
            all
        };
        assert_eq!(memory[..MESH_SLOTS], expected(&[slot(0, 2), slot(0, 3)]));
        assert_eq!(memory[MESH_SLOTS..2 * MESH_SLOTS], expected(&[slot(1, 5)]));
        assert_eq!(memory[2 * MESH_SLOTS..], expected(&[]));
    }
}
