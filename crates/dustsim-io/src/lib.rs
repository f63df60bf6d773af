//! dustsim-io: the files of dustsim. Scenario files (parse and validate), building a world from
//! a scenario, and (in later modules) VTK output and checkpoints. Returns errors as values; the
//! binary renders them.

pub mod build;
pub mod checkpoint;
pub mod csv;
pub mod scenario;
pub mod units;
