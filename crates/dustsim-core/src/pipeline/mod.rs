//! The simulation world and its time step, as named stages.

pub mod snapshot;
pub mod step;
pub mod timings;
pub mod world;

pub use snapshot::WorldState;
pub use timings::StageTimings;
pub use world::{World, WorldSettings};
