//! dustsim's analysis of runs. It reads what a run wrote (the frames of `frames.bin`, described
//! by the tester and body records in their header; `timeseries.csv`; `impacts.csv`) and computes
//! the drum tester's results: vane holdup and discharge angles, axial spreading, the bed's
//! angles, impact spectra; and it draws them (renderings, plots, the HTML report). It never
//! reads a scenario file: everything it needs is in the run's own output, so `dustsim analyse`
//! recomputes the results of any finished or stopped run.
//!
//! Drawing: [`render`] makes pictures of frames (and contact sheets of them), [`plot`] line
//! plots and histograms, [`report`] the HTML page that embeds them; all draw into a
//! [`raster::Image`] saved as PNG, with text in a font bundled with the crate.
//!
//! ```no_run
//! use std::path::Path;
//! use dustsim_analysis::frames::FramesReader;
//! use dustsim_analysis::plot::{Axis, LinePlot};
//! use dustsim_analysis::render::{render, Colouring, RenderOptions, Scene, View};
//! use dustsim_analysis::report::Report;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut frames = FramesReader::open(Path::new("runs/en15051/frames.bin"))?;
//! let all = frames.read_all()?;
//! let last = all.last().ok_or("no frame")?;
//! let scene = Scene::of_run(&frames.header, last)?;
//! let picture = render(&scene, &RenderOptions { view: View::Axial, colouring: Colouring::Speed,
//!     ..RenderOptions::default() })?;
//! picture.save_png(Path::new("drum.png"))?;
//! let drum = frames.header.drum.as_ref().ok_or("no drum")?;
//! let angle = LinePlot::new("Drum", Axis::new("time", "s"), Axis::new("rotation", "rad"))
//!     .series("measured", all.iter().map(|f| (f.time, f.drum_angle)))
//!     .series("nominal", all.iter().map(|f| (f.time, drum.nominal_angle(f.time))))
//!     .render()?;
//! let mut report = Report::new("EN 15051 drum");
//! report.parameter("drum speed", 4, "rpm")
//!     .summary("final rotation", last.drum_angle, "rad", None, "");
//! report.section("Pictures").figure(&picture, format!("t = {:.2} s", last.time))?;
//! report.section("Plots").figure(&angle, "The drum's rotation angle.")?;
//! report.write(Path::new("report.html"))?;
//! # Ok(())
//! # }
//! ```

pub mod analyse;
pub mod bulk;
pub mod collisions;
pub mod drop_test;
pub mod drum;
pub mod energy;
pub mod figures;
pub mod frames;
pub mod heap;
pub mod heat_map;
pub mod laboratory;
mod numbers;
pub mod plot;
pub mod raster;
pub mod render;
pub mod report;
pub mod slump;
pub mod tester;
mod text;
pub mod tilt;
pub mod timeline;
