//! The simulation world and its time step, as named stages.

pub mod step;
pub mod world;

pub use world::{World, WorldSettings};
