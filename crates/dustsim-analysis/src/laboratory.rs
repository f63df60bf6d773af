//! What the laboratory tests' analyses share: the files a result is written as, and the one
//! call that analyses a run folder of any of them (the slump, bulk density, drop and tilting
//! plate tests; which one, the frames' header says).

use std::path::{Path, PathBuf};

use crate::analyse::{AnalysisError, FRAMES_FILE};
use crate::frames::FramesReader;
use crate::raster::{Image, PictureError};

/// A laboratory test's result.
pub trait TestResult {
    /// The files it is written as: (path relative to the run folder, contents).
    fn outputs(&self) -> Result<Vec<(&'static str, Vec<u8>)>, AnalysisError>;

    /// A few lines for the terminal and `run.log`.
    fn summary_text(&self) -> String;
}

/// A picture as PNG bytes.
pub fn png(image: Result<Image, PictureError>) -> Result<Vec<u8>, AnalysisError> {
    image
        .and_then(|i| i.encode_png())
        .map_err(|e| AnalysisError::Nothing(e.to_string()))
}

/// Writes `outputs` into the run folder `dir` (their folders must exist); returns the paths.
pub fn write_outputs(
    dir: &Path,
    outputs: Vec<(&'static str, Vec<u8>)>,
) -> Result<Vec<PathBuf>, AnalysisError> {
    outputs
        .into_iter()
        .map(|(name, bytes)| {
            let path = dir.join(name);
            std::fs::write(&path, bytes).map_err(|e| AnalysisError::Write {
                path: path.display().to_string(),
                source: e,
            })?;
            Ok(path)
        })
        .collect()
}

/// The laboratory test of the run folder `dir`, with a measured heap profile for a slump test
/// (an error for any other test); an error when the run is no laboratory test.
pub fn analyse_test(
    dir: &Path,
    measured: Option<Vec<(f64, f64)>>,
) -> Result<Box<dyn TestResult>, AnalysisError> {
    let header = FramesReader::open(&dir.join(FRAMES_FILE))?.header;
    if header.slump.is_some() {
        return Ok(Box::new(crate::slump::analyse_slump(dir, measured)?));
    }
    if measured.is_some() {
        return Err(AnalysisError::Nothing(format!(
            "a measured profile goes with a slump test; {} is another test",
            dir.display()
        )));
    }
    if header.bulk.is_some() {
        Ok(Box::new(crate::bulk::analyse_bulk(dir)?))
    } else if header.drop.is_some() {
        Ok(Box::new(crate::drop_test::analyse_drop(dir)?))
    } else if header.tilt.is_some() {
        Ok(Box::new(crate::tilt::analyse_tilt(dir)?))
    } else {
        Err(AnalysisError::Nothing(format!(
            "{}: the run is no laboratory test (add a [calibration] section)",
            dir.display()
        )))
    }
}
