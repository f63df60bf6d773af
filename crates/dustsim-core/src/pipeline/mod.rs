//! The simulation world and its time step, as named stages.

pub mod removal;
pub mod snapshot;
mod stages;
pub mod step;
pub mod timings;
pub mod world;

pub use removal::Removed;
pub use snapshot::WorldState;
pub use timings::{Stage, StageTimings};
pub use world::{World, WorldSettings};
