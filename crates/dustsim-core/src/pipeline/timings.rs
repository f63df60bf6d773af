//! Wall-clock time spent in each stage of the time step, for profiling and the benchmark.

use std::time::{Duration, Instant};

/// Accumulated wall-clock time per stage since the world was created or the timings reset.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimings {
    /// `kick_drift`: first half-kick and drift.
    pub kick_drift: Duration,
    /// `move_walls`: wall poses.
    pub move_walls: Duration,
    /// `refresh_neighbours`: displacement check and Verlet list rebuilds.
    pub refresh_neighbours: Duration,
    /// Pair contact geometry and forces.
    pub pair_forces: Duration,
    /// `reduce_to_bodies`: per-particle sums, gravity, wall contacts.
    pub reduce_to_bodies: Duration,
    /// `kick`: second half-kick.
    pub kick: Duration,
}

impl StageTimings {
    /// Total over all stages.
    pub fn total(&self) -> Duration {
        self.kick_drift
            + self.move_walls
            + self.refresh_neighbours
            + self.pair_forces
            + self.reduce_to_bodies
            + self.kick
    }

    /// (stage name, time) for every stage, in step order.
    pub fn stages(&self) -> [(&'static str, Duration); 6] {
        [
            ("kick_drift", self.kick_drift),
            ("move_walls", self.move_walls),
            ("refresh_neighbours", self.refresh_neighbours),
            ("pair_forces", self.pair_forces),
            ("reduce_to_bodies", self.reduce_to_bodies),
            ("kick", self.kick),
        ]
    }
}

/// Adds the time since `*mark` to `slot` and moves the mark to now.
#[inline]
pub fn lap(mark: &mut Instant, slot: &mut Duration) {
    let now = Instant::now();
    *slot += now - *mark;
    *mark = now;
}
