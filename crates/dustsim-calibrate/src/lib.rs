//! dustsim-calibrate: fitting a material's parameters to measured bench-test results. A
//! calibration file ([`plan`]) names the tests (each a scenario with a `[calibration]`
//! section), the scenario keys to fit with their bounds, and the measured targets with their
//! uncertainties; the search ([`search`]) runs an initial Latin hypercube and refinement
//! rounds, fitting a response surface ([`surface`]) to each target and minimising the misfit
//! on them ([`fit`]); the report ([`report`]) gives the fitted values with standard errors,
//! the residuals, the sensitivity table and which parameters the targets leave loose. The
//! runs themselves are the command's job: this crate proposes points and reads their folders
//! ([`evaluation`]).

pub mod evaluation;
pub mod fit;
pub mod plan;
pub mod report;
pub mod search;
pub mod surface;
