//! dustsim-core: the discrete element method (DEM) engine of dustsim.
//!
//! SI units everywhere (m, kg, s, N, Pa, rad). The engine holds spherical particles in
//! structure-of-arrays form ([`body::Particles`]), computes contacts with a cell grid and a
//! Verlet list ([`neighbour`]), evaluates a contact law chosen once per run ([`model`]),
//! moves analytic walls by prescribed motions ([`wall`]) and integrates with velocity Verlet
//! ([`integrate`]). [`pipeline::World`] ties the stages together. The crate does no file I/O and
//! prints nothing.

pub mod body;
pub mod contact;
pub mod error;
pub mod geometry;
pub mod integrate;
pub mod isa;
pub mod lanes;
pub mod material;
pub mod math;
pub mod model;
pub mod neighbour;
pub mod pipeline;
pub mod random;
pub mod team;
pub mod timestep;
pub mod wall;

pub use error::DemError;
pub use math::{DQuat, DVec3};
