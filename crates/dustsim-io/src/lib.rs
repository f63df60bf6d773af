//! dustsim-io: the files of dustsim. Scenario files (parse and validate), building a world from
//! a scenario, the CSV time series and impact tables, ParaView (VTK XML) output and
//! checkpoints. Returns errors as values; the binary renders them.

pub mod build;
pub mod checkpoint;
pub mod csv;
pub mod impacts;
pub mod run_folder;
pub mod scenario;
pub mod stl;
pub mod study;
pub mod units;
pub mod vtk;
