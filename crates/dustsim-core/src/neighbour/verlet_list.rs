//! Verlet pair list with a skin (Verlet 1967), built from the cell grid.
//!
//! The list holds every pair whose surfaces are closer than the skin at build time. Two bodies
//! approaching each other close their gap by at most the sum of their displacements since the
//! build, so the list stays valid while the two largest displacements of different bodies add
//! up to no more than the skin ([`LargestMoves`]); it is rebuilt only then. (The usual test,
//! every particle within half the skin, is the special case of two equal displacements: where
//! a few particles move fast and the rest slowly, as in a drum's cascade, this test lets the
//! list last up to twice as long.) The members of one rigid clump are never paired and move
//! together, so a clump's displacement counts once, as its members' largest. The rebuild is
//! O(N): cells at least (2 r_max + skin) wide.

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
    chunk_pairs: Vec<ChunkPairs>,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
}

/// The two largest squared displacements (m^2) of different bodies since the last build, from
/// which [`VerletList::holds_after`] tells whether the list is still complete.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LargestMoves {
    /// The largest squared displacement, m^2.
    pub first_sq: f64,
    /// The second largest (of another body), m^2.
    pub second_sq: f64,
}

impl LargestMoves {
    /// Takes one more body's squared displacement (m^2; a clump's: its members' largest).
    #[inline(always)]
    pub fn add(&mut self, body_sq: f64) {
        if body_sq > self.second_sq {
            if body_sq > self.first_sq {
                self.second_sq = self.first_sq;
                self.first_sq = body_sq;
            } else {
                self.second_sq = body_sq;
            }
        }
    }

    /// The two largest of both sets of bodies (which must not share a body).
    #[inline]
    pub fn merge(mut self, other: LargestMoves) -> LargestMoves {
        self.add(other.first_sq);
        self.add(other.second_sq);
        self
    }
}

/// One chunk's part of a rebuild: its pairs, and room for every particle a search visits.
#[derive(Debug, Clone, Default)]
struct ChunkPairs {
    pairs: Vec<[u32; 2]>,
    visited: Vec<[u32; 2]>,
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

    /// Whether the list is still complete after bodies moved by `moves` since the last build:
    /// the two largest displacements of different bodies add up to no more than the skin.
    #[inline]
    pub fn holds_after(&self, moves: LargestMoves) -> bool {
        moves.first_sq.sqrt() + moves.second_sq.sqrt() <= self.skin
    }

    /// True when the list may have missed a pair at `positions` (m): the two largest
    /// displacements since the last build of particles of different bodies add up to more than
    /// the skin (members of one clump share their `group` entry other than [`NO_CLUMP`], as in
    /// [`Self::rebuild`]; `group` empty: every particle its own body), or the particle count
    /// changed. (A step makes this test in its drift pass, as it moves the particles; this is
    /// the test on its own, one particle after the other.)
    pub fn needs_rebuild(&self, positions: &[DVec3], group: &[u32]) -> bool {
        if positions.len() != self.reference_positions.len() {
            return true;
        }
        let mut moves = LargestMoves::default();
        let mut k = 0;
        while k < positions.len() {
            // A body: one free particle, or the run of members of one clump.
            let g = group.get(k).copied().unwrap_or(NO_CLUMP);
            let mut end = k + 1;
            while g != NO_CLUMP && end < positions.len() && group[end] == g {
                end += 1;
            }
            let body_sq = (k..end)
                .map(|m| positions[m].distance_squared(self.reference_positions[m]))
                .fold(0.0, f64::max);
            moves.add(body_sq);
            k = end;
        }
        !self.holds_after(moves)
    }

    /// Rebuilds the pair list into `pairs` (cleared first), sorted by (i, j). Two particles
    /// with the same `group` entry other than [`NO_CLUMP`] (members of one rigid clump) are
    /// never paired; `group` is empty (no groups) or holds one entry per particle.
    #[allow(unsafe_code)] // each task takes its own chunk's buffer (see `Parts`)
    pub fn rebuild(
        &mut self,
        positions: &[DVec3],
        radii: &[f64],
        group: &[u32],
        pairs: &mut Vec<[u32; 2]>,
    ) {
        let n = positions.len();
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let skin = self.skin;
        self.grid.build(positions, 2.0 * r_max + skin);
        self.reference_positions.clear();
        self.reference_positions.extend_from_slice(positions);
        // The work chunks of the pair search are the chunks of the contact stages, so that the
        // team gives each thread the particles it holds in the other stages.
        let chunks = Chunks::of(n);
        let n_chunks = chunks.count();
        self.chunk_pairs.resize_with(n_chunks, ChunkPairs::default);
        let grid = &self.grid;
        let grouped = !group.is_empty();
        let buffers = Parts::new(&mut self.chunk_pairs);
        // The chunks are tasks of the step's team (rayon's workers would have to be woken for a
        // rebuild, which comes every few tens of steps in a turning drum).
        Team::current().run(n_chunks, &|c| {
            // SAFETY: task c takes chunk c's buffers only.
            let ChunkPairs {
                pairs: buf,
                visited: scratch,
            } = unsafe { buffers.one(c) };
            buf.clear();
            let group_of = |j: usize| if grouped { group[j] } else { NO_CLUMP };
            let particles = grid.cell_particles();
            for i in chunks.range(c) {
                let (xi, ri) = (positions[i], radii[i]);
                let gi = group_of(i);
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
                        let reach = ri + radii[ju] + skin;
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
        self.rebuilds += 1;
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
            let mut list = VerletList::new(skin);
            let mut pairs = Vec::new();
            list.rebuild(&positions, &radii, &[], &mut pairs);
            prop_assert_eq!(pairs, pairs_within(&positions, &radii, skin));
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
        list.rebuild(&positions, &radii, &[], &mut pairs);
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
        list.rebuild(&positions, &radii, &group, &mut pairs);
        assert_eq!(pairs, vec![[2, 3], [3, 4]]);
    }

    #[test]
    fn rebuild_needed_when_two_bodies_together_moved_a_skin() {
        let mut positions = vec![DVec3::ZERO, DVec3::X, 2.0 * DVec3::X];
        let radii = vec![0.1; 3];
        let mut list = VerletList::new(0.1);
        let mut pairs = Vec::new();
        list.rebuild(&positions, &radii, &[], &mut pairs);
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
        list.rebuild(&alone, &radii, &[], &mut pairs);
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
        list.rebuild(&positions, &radii, &group, &mut pairs);
        // The clump (particles 0 and 1) moves 0.06: as two free particles that would be 0.12,
        // beyond the skin; as one body it is within.
        positions[0].z += 0.06;
        positions[1].z += 0.06;
        assert!(!list.needs_rebuild(&positions, &group));
        assert!(list.needs_rebuild(&positions, &[]));
        positions[2].z -= 0.05;
        assert!(list.needs_rebuild(&positions, &group));
    }

    #[test]
    fn largest_moves_keep_the_two_largest_in_any_order() {
        let values = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
        let mut forward = LargestMoves::default();
        values.iter().for_each(|&v| forward.add(v));
        let mut halves = (LargestMoves::default(), LargestMoves::default());
        values[..3].iter().for_each(|&v| halves.0.add(v));
        values[3..].iter().rev().for_each(|&v| halves.1.add(v));
        let expected = LargestMoves {
            first_sq: 9.0,
            second_sq: 6.0,
        };
        assert_eq!(forward, expected);
        assert_eq!(halves.0.merge(halves.1), expected);
        assert_eq!(halves.1.merge(halves.0), expected);
    }
}
