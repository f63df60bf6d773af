//! Scenario files: one readable TOML file describes a simulation (materials, interactions,
//! particle shapes, geometry and motions, fills, contact model, time step, duration, output).
//! Quantities are plain SI numbers or strings with units (`"300 mm"`, `"4 rpm"`). Validation
//! collects every problem, each with the key's path, line and column, the value, what is allowed
//! and a hint.

pub mod continuation;
pub mod diagnostics;
pub mod edit;
pub mod model;
pub mod parse;
pub mod reader;
pub mod write;

pub use diagnostics::{Diagnostics, Problem, Severity};
pub use model::{
    Amount, Arrangement, ClumpShape, Fill, MeshGeometry, MeshPart, MeshSource, Output, Region,
    Scenario, Shape, ShapeKind, Simulation, TemplateSource,
};
pub use parse::{parse, parse_in};
