//! Errors of the engine. Each carries the offending data; only the binary renders them.

use thiserror::Error;

/// What went wrong in setting up or stepping a simulation.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum DemError {
    /// A physical parameter is outside the range the model allows.
    #[error("{name} = {value} is outside {allowed}")]
    InvalidParameter {
        /// Which parameter (e.g. `materials[0].poisson_ratio`).
        name: String,
        /// The value given.
        value: f64,
        /// The range or rule it must satisfy, in words.
        allowed: String,
    },
    /// A material index refers to no material.
    #[error("material index {index} does not exist (there are {count} materials)")]
    UnknownMaterial {
        /// The index asked for.
        index: usize,
        /// How many materials exist.
        count: usize,
    },
    /// A material pair has no interaction properties.
    #[error("no interaction properties for material pair ({a}, {b})")]
    MissingInteraction {
        /// First material index.
        a: usize,
        /// Second material index.
        b: usize,
    },
    /// A particle's position or velocity became non-finite during a step.
    #[error(
        "particle {particle_id} has a non-finite {quantity} at t = {time} s (step {step}); likely cause: {likely_cause}"
    )]
    NonFiniteState {
        /// Stable id of the particle.
        particle_id: u64,
        /// `position`, `velocity` or `angular velocity`.
        quantity: &'static str,
        /// Simulated time at which it was found, s.
        time: f64,
        /// Step number at which it was found.
        step: u64,
        /// The diagnosis: time step too large, overlap too deep, or unknown.
        likely_cause: String,
    },
}
