//! Wall-clock time spent in each stage of the time step, for profiling and the benchmark.

use std::time::Duration;

/// The stages of [`super::World::step`], in step order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The particles sorted along a space-filling curve (every
    /// [`super::SORT_EVERY`] steps, by default).
    SortParticles,
    /// First half-kick and drift (spheres and clumps), members placed.
    KickDrift,
    /// Wall and mesh poses at the new time.
    MoveWalls,
    /// Verlet list rebuild when needed, and the mesh proximity check.
    RefreshNeighbours,
    /// Every touching pair: i's share summed, j's stored.
    PairContacts,
    /// Per particle: j's shares, weight, analytic wall contacts, mesh contacts.
    SurfaceContacts,
    /// Member forces to their clumps, and the second half-kick.
    Kick,
    /// The second half-kick of one step and the first half-kick and drift of the next in one
    /// pass (between the steps of [`super::World::run_steps`]).
    KickKickDrift,
}

impl Stage {
    /// Every stage, in step order (the pass between steps last).
    pub const ALL: [Stage; 8] = [
        Stage::SortParticles,
        Stage::KickDrift,
        Stage::MoveWalls,
        Stage::RefreshNeighbours,
        Stage::PairContacts,
        Stage::SurfaceContacts,
        Stage::Kick,
        Stage::KickKickDrift,
    ];

    /// The stage's name, as `World::step` calls it.
    pub fn name(self) -> &'static str {
        match self {
            Stage::SortParticles => "sort_particles",
            Stage::KickDrift => "kick_drift",
            Stage::MoveWalls => "move_walls",
            Stage::RefreshNeighbours => "refresh_neighbours",
            Stage::PairContacts => "pair_contacts",
            Stage::SurfaceContacts => "surface_contacts",
            Stage::Kick => "kick",
            Stage::KickKickDrift => "kick_kick_drift",
        }
    }
}

/// Accumulated wall-clock time per stage since the world was created or the timings reset.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimings {
    spent: [Duration; Stage::ALL.len()],
}

impl StageTimings {
    /// Adds `time` to `stage`.
    pub fn add(&mut self, stage: Stage, time: Duration) {
        self.spent[stage as usize] += time;
    }

    /// Time spent in `stage`.
    pub fn of(&self, stage: Stage) -> Duration {
        self.spent[stage as usize]
    }

    /// Total over all stages.
    pub fn total(&self) -> Duration {
        self.spent.iter().sum()
    }

    /// (stage name, time) for every stage, in step order.
    pub fn stages(&self) -> [(&'static str, Duration); Stage::ALL.len()] {
        Stage::ALL.map(|s| (s.name(), self.of(s)))
    }
}
