//! dustsim's analysis of runs. It reads what a run wrote (the frames of `frames.bin`, described
//! by the tester and body records in their header; `timeseries.csv`; `impacts.csv`) and computes
//! the drum tester's results: vane holdup and discharge angles, axial spreading, the bed's
//! angles, impact spectra; and it draws them (renderings, plots, the HTML report). It never
//! reads a scenario file: everything it needs is in the run's own output, so `dustsim analyse`
//! recomputes the results of any finished or stopped run.

pub mod frames;
mod numbers;
pub mod plot;
pub mod raster;
pub mod render;
pub mod report;
pub mod tester;
mod text;
