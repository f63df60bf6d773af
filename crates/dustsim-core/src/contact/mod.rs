//! The pair contact list: candidate pairs from the Verlet list with a parallel array of
//! per-contact history, and the index that lets every particle sum its own contacts in a fixed
//! order (so results do not depend on the thread count).
//!
//! Pairs are sorted by (i, j), so the pairs of particle i are contiguous: the pair stage owns
//! particle i while it evaluates them and sums i's share directly. Only j's share is stored per
//! pair ([`PairOutput`]) and gathered later by j through `j_pairs`.

pub mod history;
pub mod impacts;

use crate::math::DVec3;
use crate::pipeline::step::Chunks;
use crate::team::{Parts, Team};

/// What one pair contact contributed to its particle j in the last force evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairOutput {
    /// Force on particle j, N (particle i received its negative).
    pub force_j: DVec3,
    /// Torque on particle j about its centre, N m.
    pub torque_j: DVec3,
}

/// The parts of [`PairContacts`] the pair stage reads and writes, borrowed apart.
pub struct PairUpdate<'a, H> {
    /// Candidate pairs, sorted by (i, j).
    pub pairs: &'a [[u32; 2]],
    /// Pair-index offsets of every particle's i-pairs (`n + 1` entries).
    pub i_start: &'a [u32],
    /// History per pair.
    pub history: &'a mut [H],
    /// Whether each pair touched in the last force evaluation.
    pub touching: &'a mut [bool],
    /// j's share per pair.
    pub output: &'a mut [PairOutput],
}

/// Candidate pairs (i < j, sorted), their history `H` and their last results.
#[derive(Debug, Clone, Default)]
pub struct PairContacts<H> {
    /// Candidate pairs, sorted by (i, j).
    pub pairs: Vec<[u32; 2]>,
    /// History per pair (default while the pair does not touch).
    pub history: Vec<H>,
    /// Per pair, whether it touched in the last force evaluation (so that the pair stage knows
    /// a first touch: [`impacts`]). Carried over rebuilds with the history.
    pub touching: Vec<bool>,
    /// Results per pair.
    pub output: Vec<PairOutput>,
    /// Pairs where particle p is i: `i_start[p]..i_start[p + 1]`.
    i_start: Vec<u32>,
    /// Pairs where particle p is j: `j_pairs[j_start[p]..j_start[p + 1]]`, ascending.
    j_start: Vec<u32>,
    j_pairs: Vec<u32>,
    j_cursor: Vec<u32>,
    old_pairs: Vec<[u32; 2]>,
    old_history: Vec<H>,
    old_touching: Vec<bool>,
    /// Where each chunk's pairs start in a rebuild's merge (kept between rebuilds).
    merge_bounds: Vec<usize>,
}

impl<H: Copy + Default + PartialEq> PairContacts<H> {
    /// Number of candidate pairs.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// True when there are no candidate pairs.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Moves the current pairs aside and returns the buffer the new pairs are to be written into.
    pub fn begin_rebuild(&mut self) -> &mut Vec<[u32; 2]> {
        std::mem::swap(&mut self.pairs, &mut self.old_pairs);
        std::mem::swap(&mut self.history, &mut self.old_history);
        std::mem::swap(&mut self.touching, &mut self.old_touching);
        &mut self.pairs
    }

    /// Completes a rebuild for `n_particles`: carries the history and the touching flag of
    /// every pair present before and after over (both lists are sorted, so one merge walk per
    /// chunk of particles i, the chunks tasks of the step's [`Team`]), and rebuilds the pair
    /// offsets of every particle as i (in the same tasks) and as j.
    #[allow(unsafe_code)] // each task takes its own chunk's pairs and offsets (see `Parts`)
    pub fn finish_rebuild(&mut self, n_particles: usize)
    where
        H: Send + Sync,
    {
        let len = self.pairs.len();
        // Every entry of these is written by the tasks below: resizing only adds or drops the
        // tail, so no pass clears them first.
        self.history.resize(len, H::default());
        self.touching.resize(len, false);
        self.output.resize(len, PairOutput::default());
        self.i_start.resize(n_particles + 1, 0);
        self.i_start[0] = 0;
        let (pairs, old_pairs) = (&self.pairs, &self.old_pairs);
        let (old_history, old_touching) = (&self.old_history, &self.old_touching);
        let history = Parts::new(&mut self.history);
        let touching = Parts::new(&mut self.touching);
        let output = Parts::new(&mut self.output);
        let i_end = Parts::new(&mut self.i_start[1..]);
        // The chunks of the contact stages, so that a thread merges the pairs it found and the
        // histories its pair stage wrote. Chunk c's pairs are bounds[c]..bounds[c + 1] (the
        // pairs are sorted by i; the running maximum keeps the ranges apart whatever the order).
        let chunks = Chunks::of(n_particles);
        let bounds = &mut self.merge_bounds;
        bounds.clear();
        for c in 0..=chunks.count() {
            let lo = chunks.range(c).start;
            let at = pairs.partition_point(|p| (p[0] as usize) < lo);
            bounds.push(at.max(bounds.last().copied().unwrap_or(0)));
        }
        let bounds = &*bounds;
        Team::current().run(chunks.count(), &|c| {
            let std::ops::Range { start: lo, end: hi } = chunks.range(c);
            let (first, last) = (bounds[c], bounds[c + 1]);
            // SAFETY: task c takes the pairs first..last and the offsets of its particles
            // lo..hi, no other task's (the bounds never decrease).
            let (history, touching, output, ends) = unsafe {
                (
                    history.part(first..last),
                    touching.part(first..last),
                    output.part(first..last),
                    i_end.part(lo..hi),
                )
            };
            output.fill(PairOutput::default());
            let mut k = old_pairs.partition_point(|p| (p[0] as usize) < lo);
            for ((pair, h), t) in pairs[first..last].iter().zip(history).zip(touching) {
                while k < old_pairs.len() && old_pairs[k] < *pair {
                    k += 1;
                }
                (*h, *t) = if k < old_pairs.len() && old_pairs[k] == *pair {
                    (old_history[k], old_touching[k])
                } else {
                    (H::default(), false)
                };
            }
            // Each particle's pairs as i end where the next particle's begin.
            let mut at = first;
            for (p, end) in (lo..hi).zip(ends) {
                while at < last && pairs[at][0] as usize == p {
                    at += 1;
                }
                *end = at as u32;
            }
        });

        self.j_start.clear();
        self.j_start.resize(n_particles + 1, 0);
        for &[_, j] in &self.pairs {
            self.j_start[j as usize + 1] += 1;
        }
        for p in 0..n_particles {
            self.j_start[p + 1] += self.j_start[p];
        }
        // Fill j_pairs in ascending pair order, so that each particle's list is sorted.
        self.j_pairs.clear();
        self.j_pairs.resize(self.pairs.len(), 0);
        self.j_cursor.clear();
        self.j_cursor
            .extend_from_slice(&self.j_start[..n_particles]);
        for (c, &[_, j]) in self.pairs.iter().enumerate() {
            let cursor = &mut self.j_cursor[j as usize];
            self.j_pairs[*cursor as usize] = c as u32;
            *cursor += 1;
        }
        self.old_pairs.clear();
        self.old_history.clear();
        self.old_touching.clear();
    }

    /// Forgets every pair's history and touching flag (as if no pair had touched).
    pub fn forget_all(&mut self) {
        self.history.fill(H::default());
        self.touching.fill(false);
    }

    /// The pair list and i-offsets (read-only) with the history and outputs (mutable), borrowed
    /// apart so that the pair stage can split them between threads.
    pub fn split_for_update(&mut self) -> PairUpdate<'_, H> {
        PairUpdate {
            pairs: &self.pairs,
            i_start: &self.i_start,
            history: &mut self.history,
            touching: &mut self.touching,
            output: &mut self.output,
        }
    }

    /// The pairs where particle `p` is i: a contiguous range of pair indices.
    #[inline(always)]
    pub fn i_range(&self, p: usize) -> std::ops::Range<usize> {
        self.i_start[p] as usize..self.i_start[p + 1] as usize
    }

    /// Pair-index offsets of every particle's i-pairs (`n + 1` entries).
    pub fn i_starts(&self) -> &[u32] {
        &self.i_start
    }

    /// Sum of the force and torque stored for particle `p` as the j of its pairs, added in
    /// ascending pair order.
    #[inline(always)]
    pub fn gather_j(&self, p: usize) -> (DVec3, DVec3) {
        let mut force = DVec3::ZERO;
        let mut torque = DVec3::ZERO;
        // A pair that does not touch has a zero output (zeroed when it separates, new pairs
        // start at zero), and a sum that starts at +0 is never -0 (x + (-x) is +0), so adding
        // +0 never changes it: only the touching pairs are read (their flags are a byte each,
        // and a turning drum has about ten candidates per touching pair), with the same sums.
        for &c in &self.j_pairs[self.j_start[p] as usize..self.j_start[p + 1] as usize] {
            if self.touching[c as usize] {
                let out = &self.output[c as usize];
                force += out.force_j;
                torque += out.torque_j;
            }
        }
        (force, torque)
    }

    /// Indices of the pairs particle `p` takes part in (as i, then as j).
    pub fn pairs_of(&self, p: usize) -> impl Iterator<Item = usize> + '_ {
        self.i_range(p).chain(
            self.j_pairs[self.j_start[p] as usize..self.j_start[p + 1] as usize]
                .iter()
                .map(|&c| c as usize),
        )
    }

    /// Number of pairs that touched in the last force evaluation.
    pub fn touching_count(&self) -> usize {
        self.touching.iter().filter(|&&t| t).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_is_carried_across_a_rebuild_and_gather_is_complete() {
        let mut c: PairContacts<u32> = PairContacts::default();
        c.begin_rebuild().extend([[0, 1], [0, 2], [1, 2]]);
        c.finish_rebuild(3);
        c.history = vec![10, 20, 30];
        c.touching = vec![true, false, true];
        c.begin_rebuild().extend([[0, 2], [1, 2], [1, 3], [2, 3]]);
        c.finish_rebuild(4);
        assert_eq!(c.history, vec![20, 30, 0, 0]);
        assert_eq!(c.touching, vec![false, true, false, false]);
        assert_eq!(c.pairs_of(2).collect::<Vec<_>>(), vec![3, 0, 1]);
        assert_eq!(c.pairs_of(3).collect::<Vec<_>>(), vec![2, 3]);
        assert_eq!(c.i_range(2), 3..4);
        // Touching pairs have outputs (the pair stage writes them and sets the flags).
        c.touching = vec![true, true, true, false];
        c.output[0].force_j = DVec3::X;
        c.output[1].force_j = DVec3::Y;
        c.output[2].force_j = DVec3::Z;
        // Pairs 0 and 1 hold particle 2 as their j; pair 2 (particles 1 and 3) is not its.
        let (f2, _) = c.gather_j(2);
        assert_eq!(f2, DVec3::X + DVec3::Y);
        // A pair that does not touch is not read (its output is zero in the engine).
        c.touching[1] = false;
        assert_eq!(c.gather_j(2).0, DVec3::X);
    }

    /// Over many chunks of particles (the merge runs per chunk): every pair present before and
    /// after keeps its history and flag, a new pair starts at rest, every output starts at
    /// zero, and each particle's pairs as i are its own.
    #[test]
    fn a_rebuild_over_many_chunks_carries_every_history_over() {
        let n = 3 * crate::pipeline::step::PARTICLE_CHUNK + 17;
        let pairs_with = |step: usize| -> Vec<[u32; 2]> {
            (0..n)
                .flat_map(|i| {
                    (1..4).filter_map(move |d| {
                        let j = i + d * step;
                        (j < n).then_some([i as u32, j as u32])
                    })
                })
                .collect()
        };
        let mut c: PairContacts<u32> = PairContacts::default();
        let old = pairs_with(1);
        c.begin_rebuild().extend(&old);
        c.finish_rebuild(n);
        c.history = (0..old.len() as u32).map(|k| k + 1).collect();
        c.touching = (0..old.len()).map(|k| k % 3 == 0).collect();
        c.output.fill(PairOutput {
            force_j: DVec3::X,
            torque_j: DVec3::Y,
        });
        let new = {
            let mut all = pairs_with(2);
            all.extend(pairs_with(1).into_iter().step_by(2));
            all.sort_unstable();
            all.dedup();
            all
        };
        c.begin_rebuild().extend(&new);
        c.finish_rebuild(n);
        assert_eq!(c.pairs, new);
        for (k, pair) in new.iter().enumerate() {
            let before = old.binary_search(pair).ok();
            assert_eq!(c.history[k], before.map_or(0, |b| b as u32 + 1), "{pair:?}");
            assert_eq!(
                c.touching[k],
                before.is_some_and(|b| b % 3 == 0),
                "{pair:?}"
            );
            assert_eq!(c.output[k], PairOutput::default());
        }
        for p in 0..n {
            let range = c.i_range(p);
            assert!(new[range.clone()].iter().all(|pair| pair[0] as usize == p));
            let count = new.iter().filter(|pair| pair[0] as usize == p).count();
            assert_eq!(range.len(), count, "particle {p}");
        }
    }
}
