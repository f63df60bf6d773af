//! The simulation world and its time step, as named stages.

mod diagnostics;
pub mod removal;
pub mod snapshot;
mod spatial_sort;
mod stages;
pub mod step;
pub mod timings;
pub mod world;

pub use removal::Removed;
pub use snapshot::WorldState;
pub use timings::{Stage, StageTimings};
pub use world::{SORT_EVERY, World, WorldSettings};
