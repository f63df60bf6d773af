//! Verlet pair list with a skin (Verlet 1967), built from the cell grid.
//!
//! The list holds every pair whose surfaces are closer than the skin at build time. It stays
//! valid while no particle has moved more than half the skin since the build (two particles
//! approaching each other close the gap by at most the sum of their displacements), so it is
//! rebuilt only then. The rebuild is O(N): cells at least (2 r_max + skin) wide.

use super::cell_grid::CellGrid;
use crate::body::NO_CLUMP;
use crate::math::DVec3;
use crate::team::{Parts, Team};
use std::sync::atomic::{AtomicBool, Ordering};

/// Particles per work chunk of the pair search.
const CHUNK: usize = 512;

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

    /// The square of half the skin, m^2: a particle farther than that from its centre at the
    /// last build may have missed a pair.
    pub fn half_skin_sq(&self) -> f64 {
        0.25 * self.skin * self.skin
    }

    /// True when some particle has moved more than half the skin since the last build, or the
    /// particle count changed. (A step makes this test in its drift pass, as it moves the
    /// particles.)
    pub fn needs_rebuild(&self, positions: &[DVec3]) -> bool {
        if positions.len() != self.reference_positions.len() {
            return true;
        }
        let limit_sq = self.half_skin_sq();
        let moved = AtomicBool::new(false);
        let n = positions.len();
        // In pieces of CHUNK particles, as tasks of the step's team (no stage of a step uses
        // rayon, whose workers would have to be woken for it).
        Team::current().run(n.div_ceil(CHUNK), &|c| {
            let range = c * CHUNK..((c + 1) * CHUNK).min(n);
            let far = positions[range.clone()]
                .iter()
                .zip(&self.reference_positions[range])
                .any(|(x, x0)| x.distance_squared(*x0) > limit_sq);
            if far {
                moved.store(true, Ordering::Relaxed);
            }
        });
        moved.into_inner()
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
        let n_chunks = n.div_ceil(CHUNK);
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
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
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
    fn rebuild_needed_after_half_skin() {
        let mut positions = vec![DVec3::ZERO, DVec3::X];
        let radii = vec![0.1, 0.1];
        let mut list = VerletList::new(0.1);
        let mut pairs = Vec::new();
        list.rebuild(&positions, &radii, &[], &mut pairs);
        assert!(!list.needs_rebuild(&positions));
        positions[1].x += 0.049;
        assert!(!list.needs_rebuild(&positions));
        positions[1].x += 0.002;
        assert!(list.needs_rebuild(&positions));
    }
}
