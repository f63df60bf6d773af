//! Snapshots of a world's full dynamic state, from which a run continues bit for bit: what a
//! checkpoint stores.
//!
//! A restored world rebuilds its neighbour list (the candidate pairs may differ from the
//! original's, but pairs that are not touching contribute exactly zero and carry no history, so
//! the forces and the trajectory are unchanged), takes the forces of the last evaluation from the
//! snapshot (the next half-kick needs them) and does not evaluate them again, which would advance
//! the contact history twice. Which contacts touched in the last evaluation is part of the state
//! (the touching pairs are stored, the wall surfaces have flags, the mesh memory says it), so
//! that a contact that goes on after the restore is not counted as an impact again; the impact
//! statistics themselves go on from the snapshot's.

use crate::body::clumps::Clumps;
use crate::body::{NO_CLUMP, Particles};
use crate::contact::history::HistoryWords;
use crate::contact::impacts::ImpactStatistics;
use crate::error::DemError;
use crate::math::DVec3;
use crate::model::law::ForceLaw;
use crate::pipeline::World;

/// The dynamic state of a world: time, particles, contact history.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldState {
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step_count: u64,
    /// Time step, s.
    pub time_step: f64,
    /// Gravity, m/s^2.
    pub gravity: DVec3,
    /// All particle arrays, including the forces and torques of the last evaluation.
    pub particles: Particles,
    /// All clump arrays, including the forces and torques of the last evaluation.
    pub clumps: Clumps,
    /// f64 words per contact history.
    pub history_words: usize,
    /// The pairs that touched in the last force evaluation (i < j, sorted).
    pub pairs: Vec<[u32; 2]>,
    /// Their histories, `history_words` each, in pair order.
    pub pair_history: Vec<f64>,
    /// Wall surfaces per particle in the wall history.
    pub wall_slots: usize,
    /// Wall history, `wall_slots * history_words` per particle, in particle order.
    pub wall_history: Vec<f64>,
    /// Whether each particle touched each wall surface in the last force evaluation,
    /// `wall_slots` per particle, in particle order.
    pub wall_touching: Vec<bool>,
    /// Mesh contact memory slots per particle (0 without meshes).
    pub mesh_slots: usize,
    /// Mesh contact memory, `mesh_slots` per particle, each as the mesh index (u32::MAX when
    /// free), the normal's three components, then `history_words` words.
    pub mesh_memory: Vec<f64>,
    /// What the mesh contact limits dropped so far ([`World::dropped_contacts`]), counts.
    pub dropped_contacts: crate::wall::DroppedContacts,
    /// The impact statistics so far ([`World::impacts`]); with no kinds (a state from before
    /// they existed) a restored world starts them at zero.
    pub impacts: ImpactStatistics,
}

impl<L: ForceLaw> World<L> {
    /// The world's dynamic state. Prepares the world first if it has not stepped yet (which
    /// evaluates the initial forces).
    pub fn snapshot(&mut self) -> Result<WorldState, DemError> {
        if !self.ready {
            self.prepare()?;
        }
        let words = L::History::WORDS;
        let mut pairs = Vec::new();
        let mut pair_history = Vec::new();
        let mut buffer = vec![0.0; words];
        let contacts = &self.contacts;
        for ((pair, history), touching) in contacts
            .pairs
            .iter()
            .zip(&contacts.history)
            .zip(&contacts.touching)
        {
            // (A pair with history touches; the test keeps the history whatever happens.)
            if *touching || *history != L::History::default() {
                pairs.push(*pair);
                history.write_words(&mut buffer);
                pair_history.extend_from_slice(&buffer);
            }
        }
        let wall_slots = self.wall_slots.len();
        let mut wall_history = vec![0.0; self.particles.len() * wall_slots * words];
        let mut wall_touching = vec![false; self.particles.len() * wall_slots];
        let stride = wall_slots.max(1);
        for p in 0..self.particles.len() {
            for s in 0..wall_slots {
                let at = (p * wall_slots + s) * words;
                self.wall_history[p * stride + s].write_words(&mut wall_history[at..at + words]);
                wall_touching[p * wall_slots + s] = self.wall_touching[p * stride + s];
            }
        }
        let mesh_slots = if self.meshes.is_empty() {
            0
        } else {
            crate::wall::MESH_SLOTS
        };
        let slot_words = 4 + words;
        let mut mesh_memory = vec![0.0; self.particles.len() * mesh_slots * slot_words];
        if mesh_slots > 0 {
            for (k, slot) in self.mesh_slots.iter().enumerate() {
                let w = &mut mesh_memory[k * slot_words..(k + 1) * slot_words];
                w[0] = slot.mesh as f64;
                w[1..4].copy_from_slice(&slot.normal.to_array());
                slot.history.write_words(&mut w[4..]);
            }
        }
        Ok(WorldState {
            time: self.time,
            step_count: self.step_count,
            time_step: self.time_step,
            gravity: self.settings.gravity,
            particles: self.particles.clone(),
            clumps: self.clumps.clone(),
            history_words: words,
            pairs,
            pair_history,
            wall_slots,
            wall_history,
            wall_touching,
            mesh_slots,
            mesh_memory,
            dropped_contacts: self.dropped_contacts,
            impacts: self.impacts.clone(),
        })
    }

    /// Replaces the dynamic state with `state`, so that stepping on continues exactly as the
    /// world it was taken from. The world must have the same walls, materials and law.
    pub fn restore(&mut self, state: WorldState) -> Result<(), DemError> {
        let words = L::History::WORDS;
        let mismatch = |what: &str, value: usize, expected: usize| DemError::InvalidParameter {
            name: format!("checkpoint.{what}"),
            value: value as f64,
            allowed: format!("{expected} (as in the scenario)"),
        };
        if state.history_words != words {
            return Err(mismatch("history_words", state.history_words, words));
        }
        if state.wall_slots != self.wall_slots.len() {
            return Err(mismatch(
                "wall_slots",
                state.wall_slots,
                self.wall_slots.len(),
            ));
        }
        let n = state.particles.len();
        if state.wall_history.len() != n * state.wall_slots * words
            || state.wall_touching.len() != n * state.wall_slots
            || state.pair_history.len() != state.pairs.len() * words
        {
            return Err(mismatch(
                "history length",
                state.wall_history.len(),
                n * state.wall_slots * words,
            ));
        }
        if let Some(bad) = state.pairs.iter().find(|[i, j]| i >= j || *j as usize >= n) {
            return Err(mismatch("pair", bad[1] as usize, n));
        }
        let kinds = 1 + self.walls.len() + self.meshes.len();
        if state.impacts.kinds() != 0 && state.impacts.kinds() != kinds {
            return Err(mismatch("impact kinds", state.impacts.kinds(), kinds));
        }
        let clumps = state.clumps.len();
        if let Some(&bad) = state
            .particles
            .clump
            .iter()
            .find(|&&c| c != NO_CLUMP && c as usize >= clumps)
        {
            return Err(mismatch("clump index", bad as usize, clumps));
        }
        let mut members = state.clumps.clone();
        members.rebuild_members(&state.particles.clump);
        if members.member_start != state.clumps.member_start
            || members.members != state.clumps.members
            || state.particles.clump_offset.len() != n
        {
            return Err(mismatch("clump members", state.clumps.members.len(), n));
        }
        self.particles = state.particles;
        self.clumps = state.clumps;
        // A state saved before clumps were kept in the order of their members is renumbered so
        // (nothing else in the world refers to a clump by its index).
        self.clumps.order_by_members(&mut self.particles.clump);
        if !self.clumps.in_member_order() {
            return Err(DemError::InvalidParameter {
                name: "checkpoint.clump members".into(),
                value: self.clumps.members.len() as f64,
                allowed: "each clump's members consecutive particles".into(),
            });
        }
        self.time = state.time;
        self.step_count = state.step_count;
        self.settings.gravity = state.gravity;
        self.settings.time_step = crate::timestep::TimeStepChoice::Fixed(state.time_step);
        self.size_arrays();
        self.time_step = state.time_step;
        crate::pipeline::step::move_walls(&mut self.walls, &mut self.meshes, self.time);
        crate::pipeline::step::refresh_neighbours(
            &mut self.neighbours,
            &mut self.contacts,
            &self.particles,
            self.time_step,
            true,
        );
        // Only the snapshot's pairs touched (pairs carried over from this world's own earlier
        // list do not).
        self.contacts.forget_all();
        let mut k = 0;
        for (c, pair) in self.contacts.pairs.iter().enumerate() {
            while k < state.pairs.len() && state.pairs[k] < *pair {
                k += 1;
            }
            if k < state.pairs.len() && state.pairs[k] == *pair {
                self.contacts.history[c] =
                    L::History::read_words(&state.pair_history[k * words..(k + 1) * words]);
                self.contacts.touching[c] = true;
            }
        }
        let stride = self.wall_slots.len().max(1);
        for p in 0..n {
            for s in 0..state.wall_slots {
                let at = (p * state.wall_slots + s) * words;
                self.wall_history[p * stride + s] =
                    L::History::read_words(&state.wall_history[at..at + words]);
                self.wall_touching[p * stride + s] = state.wall_touching[p * state.wall_slots + s];
            }
        }
        let expected_slots = if self.meshes.is_empty() {
            0
        } else {
            crate::wall::MESH_SLOTS
        };
        if state.mesh_slots != expected_slots
            || state.mesh_memory.len() != n * state.mesh_slots * (4 + words)
        {
            return Err(mismatch("mesh_slots", state.mesh_slots, expected_slots));
        }
        let slot_words = 4 + words;
        for (k, slot) in self
            .mesh_slots
            .iter_mut()
            .enumerate()
            .take(n * state.mesh_slots)
        {
            let w = &state.mesh_memory[k * slot_words..(k + 1) * slot_words];
            *slot = crate::wall::MeshSlot {
                mesh: w[0] as u32,
                normal: DVec3::new(w[1], w[2], w[3]),
                history: L::History::read_words(&w[4..]),
            };
        }
        self.dropped_contacts = state.dropped_contacts;
        self.impacts = if state.impacts.kinds() == 0 {
            ImpactStatistics::new(kinds)
        } else {
            state.impacts
        };
        self.ready = true;
        Ok(())
    }
}
