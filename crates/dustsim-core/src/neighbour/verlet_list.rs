//! Verlet pair list with a skin (Verlet 1967), built from the cell grid.
//!
//! The list holds every pair whose surfaces are closer than the skin at build time. Two bodies
//! approaching each other close their gap by at most the sum of their displacements since the
//! build, so the list stays valid while the two largest displacements of different bodies add
//! up to no more than the skin ([`LargestMoves`]). (The usual test, every particle within half
//! the skin, is the special case of two equal displacements: where a few particles move fast
//! and the rest slowly, as in a drum's cascade, this test lets the list last up to twice as
//! long.) The members of one rigid clump are never paired and move together, so a clump's
//! displacement counts once, as its members' largest.
//!
//! Where many bodies move fast together (pellets falling off a vane), the two largest are both
//! fast and the test fails at half a skin each, although they moved alike. So the bodies are
//! also split at two fifths of the skin ([`FAST_FRACTION`]) into slow and fast ones: two fast
//! bodies close their gap by at most the difference of their displacement vectors, which the
//! diagonal of the box around the fast particles' displacement vectors bounds; a fast and a
//! slow one by at most the largest displacement plus the largest slow one. The list holds while
//! either test holds. When it fails, it is rebuilt. The rebuild is O(N): cells at least
//! (2 r_max + skin) wide.
//!
//! Each particle may also have an extra skin of its own ([`ExtraSkin`]): a pair is listed when
//! its gap is below the skin plus both particles' extra skins, so a particle's displacement
//! less its extra skin (its reduced displacement, [`reduced_sq`]) is what the tests above
//! weigh. A rebuild gives the particles that move fast (pellets falling off a vane) an extra
//! skin from their speed, so that they do not end the list after a skin of their fall; the
//! slow particles of the bed keep none, and their search and their pairs stay as they were.

use super::cell_grid::CellGrid;
use crate::body::NO_CLUMP;
use crate::math::DVec3;
use crate::pipeline::step::Chunks;
use crate::team::{Parts, Team};

/// The Verlet list: candidate pairs (i < j) sorted by (i, j).
#[derive(Debug, Clone, Default)]
pub struct VerletList {
    /// Skin distance, m.
    pub skin: f64,
    grid: CellGrid,
    reference_positions: Vec<DVec3>,
    /// Each particle's extra skin at the last build, m.
    extra: Vec<f64>,
    /// Working storage of a rebuild: each particle's radius plus its extra skin, m.
    reach_radius: Vec<f64>,
    /// Working storage of a rebuild: the pairs found for earlier particles' rows, and the list
    /// merged with them.
    far_pairs: Vec<[u32; 2]>,
    merged: Vec<[u32; 2]>,
    chunk_pairs: Vec<ChunkPairs>,
    /// Working storage of [`Self::holds_for_fast_pairs`]: the fast particles (x, index).
    fast: Vec<(f64, u32)>,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
}

/// The most fast particles [`VerletList::holds_for_fast_pairs`] looks at; with more, the list
/// is rebuilt. (In the pellet test's cascade at t = 62 s, 8 000 steps: 256 left 362 of the
/// 525 rebuilds and ran 6-15 % faster than without the test; 1 024 left 352, and its steps
/// of many fast particles cost about what the rebuilds they saved did.)
pub const MAX_FAST_PARTICLES: usize = 256;

/// The share of the skin above which a body's displacement since the last build counts as fast
/// ([`LargestMoves`]). (In the pellet test's cascade at t = 60 s, 2 s of it: 0.4 saved 15 % of
/// the rebuilds, 0.25 saved 11 %; any share gives a complete list.)
pub const FAST_FRACTION: f64 = 0.4;

/// The steps a fast particle's extra skin is made to last ([`ExtraSkin::FromVelocities`]): at
/// its speed at the build it moves its extra skin plus half the skin in this many steps.
/// (In the pellet test's cascade at t = 62 s: see docs/performance.md, "An extra skin for the
/// fast particles".)
pub const EXTRA_SKIN_STEPS: f64 = 128.0;

/// The largest extra skin, in skins ([`ExtraSkin::FromVelocities`]).
pub const MAX_EXTRA_SKIN: f64 = 4.0;

/// The extra skin each particle gets at a rebuild of the list (m).
#[derive(Debug, Clone, Copy)]
pub enum ExtraSkin<'a> {
    /// None: every pair within the skin, the classic list.
    None,
    /// These, one per particle (each zero or more).
    Given(&'a [f64]),
    /// From the particles' velocities (m/s) and the time step (s): a particle that would move
    /// more than half the skin in [`EXTRA_SKIN_STEPS`] steps gets the rest as its extra skin,
    /// up to [`MAX_EXTRA_SKIN`] skins.
    FromVelocities {
        /// Each particle's velocity, m/s.
        velocities: &'a [DVec3],
        /// The time step, s.
        time_step: f64,
    },
}

/// The squared displacement (m^2) that the list's tests weigh for a particle displaced by `d`
/// (m) since the build with extra skin `extra` (m): (|d| - extra)^2, zero when it moved no
/// more than its extra skin.
#[inline(always)]
pub fn reduced_sq(d: DVec3, extra: f64) -> f64 {
    if extra > 0.0 {
        let reduced = (d.length() - extra).max(0.0);
        reduced * reduced
    } else {
        d.length_squared()
    }
}

/// What the bodies' displacements since the last build tell [`VerletList::holds_after`]: the
/// two largest squared reduced displacements ([`reduced_sq`]; a clump's: its members' largest)
/// of different bodies; the largest of the slow bodies (those whose reduced displacement is no
/// more than a threshold, [`VerletList::fast_threshold_sq`]); and the box around the
/// displacement vectors (not reduced) of the fast bodies' particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LargestMoves {
    /// The largest squared reduced displacement, m^2.
    pub first_sq: f64,
    /// The second largest (of another body), m^2.
    pub second_sq: f64,
    /// The largest squared reduced displacement of a slow body, m^2.
    pub slow_first_sq: f64,
    /// The low corner of the box around the fast bodies' particles' displacement vectors, m
    /// (above `fast_high` while there is none).
    pub fast_low: DVec3,
    /// The high corner of that box, m.
    pub fast_high: DVec3,
}

impl Default for LargestMoves {
    /// No body yet: no displacement, and an empty box.
    fn default() -> Self {
        Self {
            first_sq: 0.0,
            second_sq: 0.0,
            slow_first_sq: 0.0,
            fast_low: DVec3::splat(f64::INFINITY),
            fast_high: DVec3::splat(f64::NEG_INFINITY),
        }
    }
}

impl LargestMoves {
    /// Takes one more body's squared reduced displacement (m^2; a clump's: its members'
    /// largest), with `fast_sq` (m^2) the threshold above which it is fast. Returns whether it
    /// is: then each of its particles' displacement vectors goes to [`Self::add_fast`].
    #[inline(always)]
    pub fn add(&mut self, body_sq: f64, fast_sq: f64) -> bool {
        self.add_largest(body_sq);
        let fast = body_sq > fast_sq;
        if !fast {
            self.slow_first_sq = self.slow_first_sq.max(body_sq);
        }
        fast
    }

    /// Takes the displacement vector (m) of one particle of a fast body into the box.
    #[inline(always)]
    pub fn add_fast(&mut self, displacement: DVec3) {
        self.fast_low = self.fast_low.min(displacement);
        self.fast_high = self.fast_high.max(displacement);
    }

    /// The two largest so far, with one more body's squared displacement (m^2).
    #[inline(always)]
    fn add_largest(&mut self, body_sq: f64) {
        if body_sq > self.second_sq {
            if body_sq > self.first_sq {
                self.second_sq = self.first_sq;
                self.first_sq = body_sq;
            } else {
                self.second_sq = body_sq;
            }
        }
    }

    /// What both sets of bodies (which must not share a body) tell: the same whatever the
    /// order the sets come in.
    #[inline]
    pub fn merge(mut self, other: LargestMoves) -> LargestMoves {
        self.add_largest(other.first_sq);
        self.add_largest(other.second_sq);
        self.slow_first_sq = self.slow_first_sq.max(other.slow_first_sq);
        self.fast_low = self.fast_low.min(other.fast_low);
        self.fast_high = self.fast_high.max(other.fast_high);
        self
    }
}

/// The bodies of `n` particles, as runs of particle indices: a free particle alone, the
/// members of one clump (contiguous, sharing their `group` entry other than [`NO_CLUMP`])
/// together; `group` empty: every particle its own body.
fn body_runs(group: &[u32], n: usize) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
    let mut k = 0;
    std::iter::from_fn(move || {
        (k < n).then(|| {
            let g = group.get(k).copied().unwrap_or(NO_CLUMP);
            let mut end = k + 1;
            while g != NO_CLUMP && end < n && group[end] == g {
                end += 1;
            }
            let body = k..end;
            k = end;
            body
        })
    })
}

/// One chunk's part of a rebuild: its pairs, room for every particle a search visits, and the
/// pairs its particles found for earlier particles' rows ([`VerletList::merge_far_pairs`]).
#[derive(Debug, Clone, Default)]
struct ChunkPairs {
    pairs: Vec<[u32; 2]>,
    visited: Vec<[u32; 2]>,
    far: Vec<[u32; 2]>,
}

impl VerletList {
    /// An empty list with the given skin, m.
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            ..Default::default()
        }
    }

    /// Each particle's centre at the last build, m.
    pub fn reference_positions(&self) -> &[DVec3] {
        &self.reference_positions
    }

    /// Each particle's extra skin at the last build, m ([`ExtraSkin`]): a particle moves at
    /// most the skin plus its extra skin from its reference centre while the list holds.
    pub fn extra_skins(&self) -> &[f64] {
        &self.extra
    }

    /// The squared displacement (m^2) above which a body counts as fast in [`LargestMoves`]:
    /// two fifths of the skin ([`FAST_FRACTION`]), squared.
    #[inline]
    pub fn fast_threshold_sq(&self) -> f64 {
        let threshold = FAST_FRACTION * self.skin;
        threshold * threshold
    }

    /// Whether the list is still complete after bodies moved by `moves` since the last build:
    /// the two largest reduced displacements of different bodies add up to no more than the
    /// skin; or the largest and the largest slow one do, and the fast particles' displacement
    /// vectors differ by no more than the skin (the diagonal of their box). Under either test
    /// no particle moved more than the skin plus its extra skin.
    #[inline]
    pub fn holds_after(&self, moves: LargestMoves) -> bool {
        let first = moves.first_sq.sqrt();
        if first + moves.second_sq.sqrt() <= self.skin {
            return true;
        }
        // (An empty box has no extent: its corners' difference is negative infinity.)
        let spread = (moves.fast_high - moves.fast_low).max(DVec3::ZERO);
        first + moves.slow_first_sq.sqrt() <= self.skin
            && spread.length_squared() <= self.skin * self.skin
    }

    /// The third test, for when [`Self::holds_after`] fails: whether every pair that touches
    /// now (centres closer than the sum of the radii) is in the list. While no body's reduced
    /// displacement exceeds the skin, a body whose reduced displacement is no more than the
    /// skin less the largest cannot have closed its gap with any other; so only pairs of two
    /// bodies beyond that (fast here) can be missing, and each of those that touches now is
    /// looked up in `pairs` (sorted by (i, j), i's from `i_start[i]`). False, and the list is
    /// rebuilt, when a body's reduced displacement exceeds the skin (the triangle list needs
    /// no more), when more than
    /// [`MAX_FAST_PARTICLES`] particles are fast, or when a touching pair is not listed.
    /// `particles`: the positions (m), radii (m) and `group` (as in [`Self::rebuild`], members
    /// of a clump contiguous) now. The list holds by this test for this step's contacts only:
    /// the step after makes the tests again.
    pub fn holds_for_fast_pairs(
        &mut self,
        moves: LargestMoves,
        particles: (&[DVec3], &[f64], &[u32]),
        (pairs, i_start): (&[[u32; 2]], &[u32]),
    ) -> bool {
        let (positions, radii, group) = particles;
        let first = moves.first_sq.sqrt();
        if positions.len() != self.reference_positions.len() || first > self.skin {
            return false;
        }
        // A body whose reduced displacement is no more than the skin less the largest closes
        // its gap with no other; the others are fast (a clump by its members' largest).
        let room = self.skin - first;
        let fast_sq = room * room;
        let (reference, extra) = (&self.reference_positions, &self.extra);
        self.fast.clear();
        let mut r_max = 0.0f64;
        for body in body_runs(group, positions.len()) {
            let body_sq = body
                .clone()
                .map(|m| reduced_sq(positions[m] - reference[m], extra[m]))
                .fold(0.0, f64::max);
            if body_sq > fast_sq {
                if self.fast.len() + body.len() > MAX_FAST_PARTICLES {
                    return false;
                }
                for m in body {
                    self.fast.push((positions[m].x, m as u32));
                    r_max = r_max.max(radii[m]);
                }
            }
        }
        // A sweep along x: two particles touch only within the sum of their radii in x.
        self.fast.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let same_body = |a: usize, b: usize| {
            let g = group.get(a).copied().unwrap_or(NO_CLUMP);
            g != NO_CLUMP && group.get(b).copied() == Some(g)
        };
        // (A little beyond touching, so that rounding can only ask for a rebuild.)
        let beyond = 1.0 + 1e-9;
        for (n, &(x_a, a)) in self.fast.iter().enumerate() {
            let a = a as usize;
            for &(x_b, b) in &self.fast[n + 1..] {
                if x_b - x_a >= (radii[a] + r_max) * beyond {
                    break;
                }
                let b = b as usize;
                let reach = (radii[a] + radii[b]) * beyond;
                if same_body(a, b) || positions[a].distance_squared(positions[b]) >= reach * reach {
                    continue;
                }
                let (i, j) = (a.min(b), a.max(b));
                let listed = &pairs[i_start[i] as usize..i_start[i + 1] as usize];
                if listed.binary_search(&[i as u32, j as u32]).is_err() {
                    return false;
                }
            }
        }
        true
    }

    /// True when the list may have missed a pair at `positions` (m): the two largest reduced
    /// displacements since the last build of particles of different bodies add up to more than
    /// the skin (members of one clump share their `group` entry other than [`NO_CLUMP`], as in
    /// [`Self::rebuild`]; `group` empty: every particle its own body), or the particle count
    /// changed. (A step makes this test in its drift pass, as it moves the particles, and the
    /// third, [`Self::holds_for_fast_pairs`], where it fails; this is the two first on their
    /// own, one particle after the other.)
    pub fn needs_rebuild(&self, positions: &[DVec3], group: &[u32]) -> bool {
        if positions.len() != self.reference_positions.len() {
            return true;
        }
        !self.holds_after(self.moves_of(positions, group))
    }

    /// The displacements since the last build of the particles now at `positions` (m), as the
    /// drift pass measures them (`group` as in [`Self::needs_rebuild`]).
    fn moves_of(&self, positions: &[DVec3], group: &[u32]) -> LargestMoves {
        let mut moves = LargestMoves::default();
        let fast_sq = self.fast_threshold_sq();
        let displacement = |m: usize| positions[m] - self.reference_positions[m];
        for body in body_runs(group, positions.len()) {
            let body_sq = body
                .clone()
                .map(|m| reduced_sq(displacement(m), self.extra[m]))
                .fold(0.0, f64::max);
            if moves.add(body_sq, fast_sq) {
                body.for_each(|m| moves.add_fast(displacement(m)));
            }
        }
        moves
    }

    /// Rebuilds the pair list into `pairs` (cleared first), sorted by (i, j): every pair whose
    /// gap is below the skin plus both particles' extra skins (`extra`). Two particles with
    /// the same `group` entry other than [`NO_CLUMP`] (members of one rigid clump) are never
    /// paired; `group` is empty (no groups) or holds one entry per particle.
    #[allow(unsafe_code)] // each task takes its own chunk's buffer (see `Parts`)
    pub fn rebuild(
        &mut self,
        positions: &[DVec3],
        radii: &[f64],
        group: &[u32],
        extra: ExtraSkin<'_>,
        pairs: &mut Vec<[u32; 2]>,
    ) {
        let n = positions.len();
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let skin = self.skin;
        self.grid.build(positions, 2.0 * r_max + skin);
        self.reference_positions.clear();
        self.reference_positions.extend_from_slice(positions);
        self.set_extra_skins(extra, n);
        self.reach_radius.clear();
        self.reach_radius
            .extend(radii.iter().zip(&self.extra).map(|(r, e)| r + e));
        let reach_radius = &self.reach_radius;
        // The work chunks of the pair search are the chunks of the contact stages, so that the
        // team gives each thread the particles it holds in the other stages.
        let chunks = Chunks::of(n);
        let n_chunks = chunks.count();
        self.chunk_pairs.resize_with(n_chunks, ChunkPairs::default);
        let grid = &self.grid;
        let grouped = !group.is_empty();
        let extra = &self.extra;
        // The farthest any particle's pairs reach from its centre, beyond its own radius and
        // extra skin and the skin.
        let reach_max = reach_radius.iter().copied().fold(0.0, f64::max);
        let buffers = Parts::new(&mut self.chunk_pairs);
        // The chunks are tasks of the step's team (rayon's workers would have to be woken for a
        // rebuild, which comes every few tens of steps in a turning drum).
        Team::current().run(n_chunks, &|c| {
            // SAFETY: task c takes chunk c's buffers only.
            let ChunkPairs {
                pairs: buf,
                visited: scratch,
                far,
            } = unsafe { buffers.one(c) };
            buf.clear();
            far.clear();
            let group_of = |j: usize| if grouped { group[j] } else { NO_CLUMP };
            let particles = grid.cell_particles();
            for i in chunks.range(c) {
                let (xi, ri) = (positions[i], reach_radius[i]);
                let gi = group_of(i);
                if extra[i] > 0.0 {
                    // Every cell within its reach: its pairs with later particles, and those
                    // with earlier ones that have no extra skin and whose search (the cells next
                    // to their own) does not come to its cell (an earlier one with an extra skin
                    // finds the pair itself). Each pair once.
                    let start = buf.len();
                    grid.for_each_within(xi, ri + reach_max + skin, |j| {
                        let ju = j as usize;
                        let reach = ri + reach_radius[ju] + skin;
                        if ju == i
                            || (gi != NO_CLUMP && group_of(ju) == gi)
                            || xi.distance_squared(positions[ju]) >= reach * reach
                        {
                            return;
                        }
                        if ju > i {
                            buf.push([i as u32, j]);
                        } else if extra[ju] <= 0.0 && !grid.adjacent(positions[ju], xi) {
                            far.push([j, i as u32]);
                        }
                    });
                    buf[start..].sort_unstable();
                    continue;
                }
                let near = grid.runs_near(xi);
                // NOTE: whether a visited particle is kept is as good as random, so it is kept
                // without a branch: each is written after the last kept one, which moves on
                // only for a kept one (a branch per test mispredicted about half the time, and
                // the search was a tenth of a turning drum's step).
                let visits = near.len();
                if scratch.len() < visits {
                    scratch.resize(visits, [0, 0]);
                }
                let mut kept = 0;
                for run in near.ranges() {
                    for &j in &particles[run] {
                        let ju = j as usize;
                        let reach = ri + reach_radius[ju] + skin;
                        let keep = (ju > i)
                            & ((gi == NO_CLUMP) | (group_of(ju) != gi))
                            & (xi.distance_squared(positions[ju]) < reach * reach);
                        scratch[kept] = [i as u32, j];
                        kept += usize::from(keep);
                    }
                }
                let start = buf.len();
                buf.extend_from_slice(&scratch[..kept]);
                buf[start..].sort_unstable();
            }
        });
        pairs.clear();
        for chunk in &self.chunk_pairs {
            pairs.extend_from_slice(&chunk.pairs);
        }
        self.merge_far_pairs(pairs);
        self.rebuilds += 1;
    }

    /// Each particle's extra skin for a build of `n` particles.
    fn set_extra_skins(&mut self, extra: ExtraSkin<'_>, n: usize) {
        self.extra.clear();
        match extra {
            ExtraSkin::None => self.extra.resize(n, 0.0),
            ExtraSkin::Given(given) => {
                assert_eq!(given.len(), n, "one extra skin per particle");
                self.extra.extend(given.iter().map(|&e| e.max(0.0)));
            }
            ExtraSkin::FromVelocities {
                velocities,
                time_step,
            } => {
                assert_eq!(velocities.len(), n, "one velocity per particle");
                let (skin, steps) = (self.skin, EXTRA_SKIN_STEPS * time_step);
                let most = MAX_EXTRA_SKIN * skin;
                self.extra.extend(velocities.iter().map(|v| {
                    let e = v.length() * steps - 0.5 * skin;
                    // (Not `clamp`: a non-finite speed gives no extra skin, and the step reports
                    // the state.)
                    if e > 0.0 { e.min(most) } else { 0.0 }
                }));
            }
        }
    }

    /// The pairs the chunks found for earlier particles' rows (of a particle with no extra skin
    /// and one with an extra skin beyond the cells next to its own), merged into `pairs` in
    /// order.
    fn merge_far_pairs(&mut self, pairs: &mut Vec<[u32; 2]>) {
        self.far_pairs.clear();
        for chunk in &self.chunk_pairs {
            self.far_pairs.extend_from_slice(&chunk.far);
        }
        if self.far_pairs.is_empty() {
            return;
        }
        self.far_pairs.sort_unstable();
        // Both sorted, no pair in both: one merge.
        self.merged.clear();
        self.merged.reserve(pairs.len() + self.far_pairs.len());
        let mut rest = &pairs[..];
        for &far in &self.far_pairs {
            let before = rest.partition_point(|&p| p < far);
            self.merged.extend_from_slice(&rest[..before]);
            self.merged.push(far);
            rest = &rest[before..];
        }
        self.merged.extend_from_slice(rest);
        std::mem::swap(pairs, &mut self.merged);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbour::brute_force::pairs_within;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn verlet_list_equals_brute_force(
            spheres in prop::collection::vec(
                ((-0.05f64..0.05, -0.05f64..0.05, -0.05f64..0.05), 0.001f64..0.004), 0..600),
            skin in 0.0f64..0.003,
        ) {
            let positions: Vec<DVec3> = spheres.iter().map(|((x, y, z), _)| DVec3::new(*x, *y, *z)).collect();
            let radii: Vec<f64> = spheres.iter().map(|(_, r)| *r).collect();
            let (_, pairs) = built(&positions, &radii, &[], skin);
            prop_assert_eq!(pairs, pairs_within(&positions, &radii, skin));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// With extra skins (a third of the particles, up to four skins), the list holds every
        /// pair closer than the skin plus both extra skins, and no other: those beyond the
        /// cells next to a particle's own too. Members of one clump are never paired.
        #[test]
        fn a_list_with_extra_skins_equals_brute_force(
            spheres in prop::collection::vec(
                ((-0.03f64..0.03, -0.03f64..0.03, -0.03f64..0.03), 0.001f64..0.004,
                 0.0f64..3.0, 0u32..40), 0..400),
            skin in 0.0002f64..0.002,
        ) {
            let positions: Vec<DVec3> =
                spheres.iter().map(|((x, y, z), ..)| DVec3::new(*x, *y, *z)).collect();
            let radii: Vec<f64> = spheres.iter().map(|(_, r, ..)| *r).collect();
            // (A share of 0 to 1 is no extra skin; 1 to 3, up to four skins.)
            let extra: Vec<f64> =
                spheres.iter().map(|(_, _, e, _)| 2.0 * (e - 1.0).max(0.0) * skin).collect();
            // Particles 2m and 2m + 1 are one clump now and then (as the first of them says).
            let n = spheres.len();
            let group: Vec<u32> = (0..n)
                .map(|k| {
                    let first = k & !1;
                    if spheres[first].3 < 8 && first + 1 < n { (k / 2) as u32 } else { NO_CLUMP }
                })
                .collect();
            let (list, pairs) = built_with(&positions, &radii, &group, (skin, &extra));
            let reach: Vec<f64> = radii.iter().zip(&extra).map(|(r, e)| r + e).collect();
            let expected: Vec<[u32; 2]> = pairs_within(&positions, &reach, skin)
                .into_iter()
                .filter(|&[i, j]| {
                    let g = group[i as usize];
                    g == NO_CLUMP || group[j as usize] != g
                })
                .collect();
            prop_assert_eq!(pairs, expected);
            prop_assert_eq!(list.extra_skins(), &extra[..]);
        }
    }

    #[test]
    fn a_far_outlier_does_not_blow_up_the_grid() {
        let mut positions: Vec<DVec3> = (0..100)
            .map(|k| DVec3::new(k as f64 * 0.002, 0.0, 0.0))
            .collect();
        positions.push(DVec3::new(1e6, 1e6, 1e6));
        let radii = vec![0.001; positions.len()];
        let mut list = VerletList::new(0.0005);
        let mut pairs = Vec::new();
        list.rebuild(&positions, &radii, &[], ExtraSkin::None, &mut pairs);
        assert_eq!(pairs, pairs_within(&positions, &radii, 0.0005));
    }

    #[test]
    fn members_of_one_clump_are_never_paired() {
        let positions: Vec<DVec3> = (0..6)
            .map(|k| DVec3::new(k as f64 * 0.0015, 0.0, 0.0))
            .collect();
        let radii = vec![0.001; 6];
        let group = [0, 0, 0, NO_CLUMP, 1, 1];
        let mut list = VerletList::new(0.0);
        let mut pairs = Vec::new();
        list.rebuild(&positions, &radii, &group, ExtraSkin::None, &mut pairs);
        assert_eq!(pairs, vec![[2, 3], [3, 4]]);
    }

    #[test]
    fn rebuild_needed_when_two_bodies_together_moved_a_skin() {
        let mut positions = vec![DVec3::ZERO, DVec3::X, 2.0 * DVec3::X];
        let radii = vec![0.1; 3];
        let mut list = VerletList::new(0.1);
        let mut pairs = Vec::new();
        list.rebuild(&positions, &radii, &[], ExtraSkin::None, &mut pairs);
        assert!(!list.needs_rebuild(&positions, &[]));
        // One particle alone may move almost the whole skin (no other has moved to meet it).
        positions[1].x += 0.09;
        assert!(!list.needs_rebuild(&positions, &[]));
        // Two together: 0.09 + 0.009 is within the skin, 0.09 + 0.011 not.
        positions[2].x += 0.009;
        assert!(!list.needs_rebuild(&positions, &[]));
        positions[2].x += 0.002;
        assert!(list.needs_rebuild(&positions, &[]));
        // Alone beyond the skin.
        let mut alone = vec![DVec3::ZERO, DVec3::X, 2.0 * DVec3::X];
        list.rebuild(&alone, &radii, &[], ExtraSkin::None, &mut pairs);
        alone[0].y += 0.101;
        assert!(list.needs_rebuild(&alone, &[]));
    }

    #[test]
    fn the_members_of_one_clump_count_as_one_body() {
        let radii = vec![0.1; 3];
        let mut positions = vec![DVec3::ZERO, DVec3::new(0.15, 0.0, 0.0), DVec3::X];
        let mut list = VerletList::new(0.1);
        let mut pairs = Vec::new();
        let group = [0, 0, NO_CLUMP];
        list.rebuild(&positions, &radii, &group, ExtraSkin::None, &mut pairs);
        // The clump (particles 0 and 1) turns, its members moving 0.06 each in opposite
        // directions: as two free particles they could have closed a gap by 0.12, beyond the
        // skin; as one body it moved 0.06, within.
        positions[0].z += 0.06;
        positions[1].z -= 0.06;
        assert!(!list.needs_rebuild(&positions, &group));
        assert!(list.needs_rebuild(&positions, &[]));
        positions[2].z -= 0.05;
        assert!(list.needs_rebuild(&positions, &group));
    }

    #[test]
    fn largest_moves_keep_the_two_largest_in_any_order() {
        // Squared displacements; above 4.5 a body is fast, and its displacement vector is
        // (v, -v, 0) for v its squared displacement.
        let values = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
        let fast_sq = 4.5;
        let take = |moves: &mut LargestMoves, v: f64| {
            if moves.add(v, fast_sq) {
                moves.add_fast(DVec3::new(v, -v, 0.0));
            }
        };
        let mut forward = LargestMoves::default();
        values.iter().for_each(|&v| take(&mut forward, v));
        let mut halves = (LargestMoves::default(), LargestMoves::default());
        values[..3].iter().for_each(|&v| take(&mut halves.0, v));
        values[3..]
            .iter()
            .rev()
            .for_each(|&v| take(&mut halves.1, v));
        let expected = LargestMoves {
            first_sq: 9.0,
            second_sq: 6.0,
            slow_first_sq: 4.0,
            fast_low: DVec3::new(5.0, -9.0, 0.0),
            fast_high: DVec3::new(9.0, -5.0, 0.0),
        };
        assert_eq!(forward, expected);
        assert_eq!(halves.0.merge(halves.1), expected);
        assert_eq!(halves.1.merge(halves.0), expected);
        // With no fast body the box stays empty.
        let mut slow = LargestMoves::default();
        take(&mut slow, 1.0);
        assert_eq!(slow.fast_low, DVec3::splat(f64::INFINITY));
        assert_eq!(slow.merge(LargestMoves::default()), slow);
    }

    /// Six spheres 0.1 apart in a row, skin 0.1: the list holds the neighbours' pairs only.
    fn row() -> (Vec<DVec3>, Vec<f64>, VerletList) {
        let positions: Vec<DVec3> = (0..6)
            .map(|k| DVec3::new(0.25 * k as f64, 0.0, 0.0))
            .collect();
        let radii = vec![0.1; 6];
        let mut list = VerletList::new(0.1);
        let mut pairs = Vec::new();
        list.rebuild(&positions, &radii, &[], ExtraSkin::None, &mut pairs);
        (positions, radii, list)
    }

    #[test]
    fn bodies_moving_together_keep_the_list_beyond_half_a_skin_each() {
        // Three spheres fall together by 0.08 (0.16 for the two largest: beyond the skin of
        // 0.1), the others stay: the list holds, as no gap closed by more than 0.08.
        let (mut positions, _, list) = row();
        for x in &mut positions[3..] {
            x.z -= 0.08;
        }
        assert!(!list.needs_rebuild(&positions, &[]));
        // One of the still ones moves up by a quarter skin (still slow): two spheres
        // may now have closed their gap by 0.08 + 0.024.
        positions[0].z += 0.024;
        assert!(list.needs_rebuild(&positions, &[]));
        // Two fast ones moving apart in opposite directions: their vectors differ by 0.12.
        let (mut positions, _, list) = row();
        positions[4].z -= 0.06;
        positions[5].z += 0.06;
        assert!(list.needs_rebuild(&positions, &[]));
        // Alone, a fast body may move up to a skin; not beyond.
        let (mut positions, _, list) = row();
        positions[2].y += 0.099;
        assert!(!list.needs_rebuild(&positions, &[]));
        positions[2].y += 0.002;
        assert!(list.needs_rebuild(&positions, &[]));
    }

    /// A list with `skin` (m) built for particles at `positions` (m) with `radii` (m) and
    /// `group` (as in [`VerletList::rebuild`]), and its pairs.
    fn built(
        positions: &[DVec3],
        radii: &[f64],
        group: &[u32],
        skin: f64,
    ) -> (VerletList, Vec<[u32; 2]>) {
        let mut list = VerletList::new(skin);
        let mut pairs = Vec::new();
        list.rebuild(positions, radii, group, ExtraSkin::None, &mut pairs);
        (list, pairs)
    }

    /// As [`built`], with an extra skin for each particle (m).
    fn built_with(
        positions: &[DVec3],
        radii: &[f64],
        group: &[u32],
        (skin, extra): (f64, &[f64]),
    ) -> (VerletList, Vec<[u32; 2]>) {
        let mut list = VerletList::new(skin);
        let mut pairs = Vec::new();
        list.rebuild(positions, radii, group, ExtraSkin::Given(extra), &mut pairs);
        (list, pairs)
    }

    #[test]
    fn extra_skins_come_from_the_speed_at_the_build() {
        // Skin 1 mm, dt 1e-5 s: in 128 steps (1.28 ms) a particle at 0.39 m/s moves half a
        // skin (no extra); at 1 m/s, 1.28 mm (0.78 mm extra); at 10 m/s, 12.8 mm (4 mm, the
        // most); a non-finite speed gets none.
        let skin = 0.001;
        let velocities = [
            DVec3::ZERO,
            DVec3::new(0.0, 0.39, 0.0),
            DVec3::new(0.6, 0.0, -0.8),
            DVec3::new(0.0, 0.0, -10.0),
            DVec3::new(f64::NAN, 0.0, 0.0),
        ];
        let positions: Vec<DVec3> = (0..5).map(|k| DVec3::new(k as f64, 0.0, 0.0)).collect();
        let mut list = VerletList::new(skin);
        let mut pairs = Vec::new();
        let extra = ExtraSkin::FromVelocities {
            velocities: &velocities,
            time_step: 1e-5,
        };
        list.rebuild(&positions, &[0.001; 5], &[], extra, &mut pairs);
        let expected = [0.0, 0.0, 1.28e-3 - 0.5e-3, 4e-3, 0.0];
        for (e, want) in list.extra_skins().iter().zip(expected) {
            assert!((e - want).abs() < 1e-15, "{e} against {want}");
        }
    }

    #[test]
    fn a_particle_moves_its_extra_skin_before_it_counts() {
        // Radius 1, skin 1; sphere 0 has an extra skin of 2: its pair with sphere 1 (a gap of
        // 2.5) is listed, and it may move 2 before any of the list's tests weighs it.
        let radii = vec![1.0; 3];
        let positions = vec![
            DVec3::ZERO,
            DVec3::new(4.5, 0.0, 0.0),
            DVec3::new(0.0, 9.0, 0.0),
        ];
        let (mut list, pairs) = built_with(&positions, &radii, &[], (1.0, &[2.0, 0.0, 0.0]));
        assert_eq!(pairs, vec![[0, 1]]);
        let mut moved = positions.clone();
        moved[0].y += 2.9;
        assert!(!list.needs_rebuild(&moved, &[]));
        moved[0].y += 0.2;
        assert!(list.needs_rebuild(&moved, &[]));
        // By the third test: beyond the skin plus its extra skin, rebuilt.
        assert!(!third_test(&mut list, &moved, &radii, &[], &pairs));
    }

    /// Where each particle's pairs start in `pairs` (sorted by (i, j)), for `n` particles: the
    /// index the pair stage keeps (`PairContacts::i_starts`).
    fn i_starts(pairs: &[[u32; 2]], n: usize) -> Vec<u32> {
        (0..=n)
            .map(|p| pairs.partition_point(|pair| (pair[0] as usize) < p) as u32)
            .collect()
    }

    /// The third test on `list` built at its reference positions, with the particles now at
    /// `positions` (the displacements measured as the drift measures them).
    fn third_test(
        list: &mut VerletList,
        positions: &[DVec3],
        radii: &[f64],
        group: &[u32],
        pairs: &[[u32; 2]],
    ) -> bool {
        let moves = list.moves_of(positions, group);
        let starts = i_starts(pairs, positions.len());
        list.holds_for_fast_pairs(moves, (positions, radii, group), (pairs, &starts))
    }

    #[test]
    fn the_third_test_holds_until_an_unlisted_pair_touches() {
        // Radius 1, skin 1: spheres 0 and 1 are 1.2 skins apart (not listed), sphere 2 far off.
        let skin = 1.0;
        let radii = vec![1.0; 3];
        let mut positions = vec![
            DVec3::ZERO,
            DVec3::new(3.2, 0.0, 0.0),
            DVec3::new(0.0, 50.0, 0.0),
        ];
        let (mut list, pairs) = built(&positions, &radii, &[], skin);
        assert!(pairs.is_empty());
        // Each moves towards the other by 0.55 skin: the two first tests fail (1.1 skins of
        // displacement, their vectors 1.1 skins apart), and they do not touch yet.
        positions[0].x += 0.55;
        positions[1].x -= 0.55;
        assert!(list.needs_rebuild(&positions, &[]));
        assert!(third_test(&mut list, &positions, &radii, &[], &pairs));
        // Another 0.1 each: they touch and are not listed.
        positions[0].x += 0.1;
        positions[1].x -= 0.1;
        assert!(!third_test(&mut list, &positions, &radii, &[], &pairs));
        // Moving apart instead, by 0.7 each: far apart, but a body moved more than the skin
        // would allow the triangle list.
        let mut apart = list.reference_positions().to_vec();
        apart[0].x -= 0.7;
        apart[1].x += 0.7;
        assert!(third_test(&mut list, &apart, &radii, &[], &pairs));
        apart[1].x += 0.31;
        assert!(!third_test(&mut list, &apart, &radii, &[], &pairs));
    }

    #[test]
    fn the_third_test_skips_a_clumps_own_members_and_counts_its_fast_particles() {
        // A clump of two overlapping spheres (0, 1) and a sphere (2), all moving 0.6 skin
        // apart: the members touch each other, as always, and are never listed.
        let skin = 1.0;
        let radii = vec![1.0; 3];
        let mut positions = vec![
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(10.0, 0.0, 0.0),
        ];
        let group = [7, 7, NO_CLUMP];
        let (mut list, pairs) = built(&positions, &radii, &group, skin);
        assert!(pairs.is_empty());
        positions[0].z += 0.6;
        positions[1].z += 0.6;
        positions[2].z -= 0.6;
        assert!(list.needs_rebuild(&positions, &group));
        assert!(third_test(&mut list, &positions, &radii, &group, &pairs));
        // More fast particles than the test looks at: rebuilt.
        let n = MAX_FAST_PARTICLES + 1;
        let mut positions: Vec<DVec3> = (0..n)
            .map(|k| DVec3::new(5.0 * k as f64, 0.0, 0.0))
            .collect();
        let radii = vec![1.0; n];
        let (mut list, pairs) = built(&positions, &radii, &[], skin);
        for (k, x) in positions.iter_mut().enumerate() {
            x.y += if k % 2 == 0 { 0.6 } else { -0.6 };
        }
        assert!(!third_test(&mut list, &positions, &radii, &[], &pairs));
        positions.pop();
        let start: Vec<DVec3> = (0..n - 1)
            .map(|k| DVec3::new(5.0 * k as f64, 0.0, 0.0))
            .collect();
        let (mut list, pairs) = built(&start, &radii[1..], &[], skin);
        assert!(third_test(&mut list, &positions, &radii[1..], &[], &pairs));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// Spheres and two-sphere clumps in a dense bed, each body moved by up to `largest`
        /// skins (0.3 to 1.05) along +x, along -x or in its own direction: whenever the third
        /// test says the list holds, every touching pair of different bodies is in it, and no
        /// body moved more than the skin.
        #[test]
        fn the_third_test_holds_only_with_every_touching_pair(
            bodies in prop::collection::vec(
                ((0.0f64..0.012, 0.0f64..0.012, 0.0f64..0.012), 0.001f64..0.002, any::<bool>(),
                 (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), 0.0f64..1.0, 0usize..3), 2..120),
            largest in 0.3f64..1.05,
        ) {
            let skin = 0.001;
            // A clump: two members a radius apart along x, moved together.
            let (mut positions, mut radii, mut group, mut moved) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for (b, ((x, y, z), r, clump, (p, q, s), by, way)) in bodies.iter().enumerate() {
                // Along +x, along -x (head on: gaps close by the sum of two displacements), or
                // in a direction of its own.
                let direction = match way {
                    0 => DVec3::X,
                    1 => -DVec3::X,
                    _ => DVec3::new(*p, *q, *s).normalize_or_zero(),
                };
                let d = direction * (*by * largest * skin);
                let centre = DVec3::new(*x, *y, *z);
                let members: &[DVec3] =
                    if *clump { &[DVec3::ZERO, DVec3::new(*r, 0.0, 0.0)] } else { &[DVec3::ZERO] };
                for offset in members {
                    positions.push(centre + *offset);
                    moved.push(centre + *offset + d);
                    radii.push(*r);
                    group.push(if *clump { b as u32 } else { NO_CLUMP });
                }
            }
            let (mut list, pairs) = built(&positions, &radii, &group, skin);
            if third_test(&mut list, &moved, &radii, &group, &pairs) {
                for pair in pairs_within(&moved, &radii, 0.0) {
                    let (i, j) = (pair[0] as usize, pair[1] as usize);
                    if group[i] != NO_CLUMP && group[i] == group[j] {
                        continue;
                    }
                    prop_assert!(pairs.contains(&pair), "pair {pair:?} touches but is not listed");
                }
                for (x, x0) in moved.iter().zip(&positions) {
                    prop_assert!(x.distance(*x0) <= skin * (1.0 + 1e-12));
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// With extra skins: bodies (spheres and two-sphere clumps) of which some have an
        /// extra skin (up to three skins, a clump's members each their own), each moved by its
        /// members' smallest extra skin plus up to 1.05 skins, along +x, -x or its own
        /// direction. Whenever one of the three tests says the list holds, every touching
        /// pair is in it and no particle moved more than the skin plus its extra skin.
        #[test]
        fn with_extra_skins_a_list_that_holds_has_every_touching_pair(
            bodies in prop::collection::vec(
                ((0.0f64..0.012, 0.0f64..0.012, 0.0f64..0.012), 0.001f64..0.002, any::<bool>(),
                 (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), 0.0f64..1.0, 0usize..3,
                 (0.0f64..2.0, 0.0f64..2.0)), 2..120),
            largest in 0.3f64..1.05,
        ) {
            let skin = 0.001;
            let (mut positions, mut radii, mut group, mut moved, mut extra) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for (b, ((x, y, z), r, clump, (p, q, s), by, way, (e0, e1))) in
                bodies.iter().enumerate()
            {
                let direction = match way {
                    0 => DVec3::X,
                    1 => -DVec3::X,
                    _ => DVec3::new(*p, *q, *s).normalize_or_zero(),
                };
                // (A share of 0 to 1 is no extra skin; 1 to 2, up to three skins.)
                let extra_of = |e: f64| 3.0 * (e - 1.0).max(0.0) * skin;
                let members: &[(DVec3, f64)] = if *clump {
                    &[(DVec3::ZERO, extra_of(*e0)), (DVec3::new(*r, 0.0, 0.0), extra_of(*e1))]
                } else {
                    &[(DVec3::ZERO, extra_of(*e0))]
                };
                let least = members.iter().map(|m| m.1).fold(f64::INFINITY, f64::min);
                let d = direction * (least + *by * largest * skin);
                let centre = DVec3::new(*x, *y, *z);
                for (offset, e) in members {
                    positions.push(centre + *offset);
                    moved.push(centre + *offset + d);
                    radii.push(*r);
                    extra.push(*e);
                    group.push(if *clump { b as u32 } else { NO_CLUMP });
                }
            }
            let (mut list, pairs) = built_with(&positions, &radii, &group, (skin, &extra));
            let holds = !list.needs_rebuild(&moved, &group)
                || third_test(&mut list, &moved, &radii, &group, &pairs);
            if holds {
                for pair in pairs_within(&moved, &radii, 0.0) {
                    let (i, j) = (pair[0] as usize, pair[1] as usize);
                    if group[i] != NO_CLUMP && group[i] == group[j] {
                        continue;
                    }
                    prop_assert!(pairs.contains(&pair), "pair {pair:?} touches but is not listed");
                }
                for ((x, x0), e) in moved.iter().zip(&positions).zip(&extra) {
                    prop_assert!(x.distance(*x0) <= (skin + e) * (1.0 + 1e-12));
                }
            }
        }

        /// A group moving as one by up to a skin among spheres each shaken by less than two
        /// fifths of a skin (slow): whenever the test says the list holds, every touching
        /// pair is in it (the fast bodies against the slow ones).
        #[test]
        fn a_group_moving_among_slow_spheres_keeps_every_touching_pair(
            spheres in prop::collection::vec(
                ((0.0f64..0.012, 0.0f64..0.012, 0.0f64..0.012), 0.001f64..0.002, prop::bool::ANY,
                 (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)), 2..200),
            drift in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
            drift_length in 0.3f64..1.0,
            shake in 0.0f64..0.39,
        ) {
            let skin = 0.001;
            let positions: Vec<DVec3> =
                spheres.iter().map(|((x, y, z), ..)| DVec3::new(*x, *y, *z)).collect();
            let radii: Vec<f64> = spheres.iter().map(|(_, r, ..)| *r).collect();
            let (list, pairs) = built(&positions, &radii, &[], skin);
            let drift = DVec3::new(drift.0, drift.1, drift.2).normalize_or_zero()
                * (drift_length * skin);
            let moved: Vec<DVec3> = spheres
                .iter()
                .zip(&positions)
                .map(|((_, _, in_group, (a, b, c)), x)| {
                    let shake = DVec3::new(*a, *b, *c).clamp_length_max(1.0) * (shake * skin);
                    if *in_group { *x + drift } else { *x + shake }
                })
                .collect();
            if !list.needs_rebuild(&moved, &[]) {
                for pair in pairs_within(&moved, &radii, 0.0) {
                    prop_assert!(pairs.contains(&pair), "pair {pair:?} touches but is not listed");
                }
            }
        }

        /// Whenever the test says the list holds, it holds every pair that touches: spheres in
        /// a box, one, two or three of three groups each moved by one random vector (of up to a
        /// skin), plus a small random displacement of each sphere.
        #[test]
        fn a_list_that_holds_has_every_touching_pair(
            spheres in prop::collection::vec(
                ((0.0f64..0.015, 0.0f64..0.015, 0.0f64..0.015), 0.001f64..0.002, 0usize..3,
                 (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)), 2..200),
            drifts in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), 3),
            jitter in 0.0f64..0.4,
            moving in 1usize..4,
        ) {
            let skin = 0.001;
            let positions: Vec<DVec3> =
                spheres.iter().map(|((x, y, z), ..)| DVec3::new(*x, *y, *z)).collect();
            let radii: Vec<f64> = spheres.iter().map(|(_, r, ..)| *r).collect();
            let (list, pairs) = built(&positions, &radii, &[], skin);
            let moved: Vec<DVec3> = spheres
                .iter()
                .zip(&positions)
                .map(|((_, _, g, (a, b, c)), x)| {
                    // (The groups from `moving` on move by their spheres' shake only.)
                    let (p, q, r) = if *g < moving { drifts[*g] } else { (0.0, 0.0, 0.0) };
                    *x + 0.6 * skin * DVec3::new(p, q, r) + jitter * skin * DVec3::new(*a, *b, *c)
                })
                .collect();
            if !list.needs_rebuild(&moved, &[]) {
                for pair in pairs_within(&moved, &radii, 0.0) {
                    prop_assert!(pairs.contains(&pair), "pair {pair:?} touches but is not listed");
                }
            }
        }
    }
}
