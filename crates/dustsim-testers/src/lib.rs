//! dustsim-testers: builders of the virtual laboratory. Parametric triangle meshes of the
//! standard testers, so that no user needs CAD: drums with lifters (the EN 15051 drum as a
//! preset), plates, tubes, containers with a floor and conical hoppers. SI units.

pub mod geometry;
pub mod pellets;
pub mod placement;
pub mod scene;
