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

/// The frames of the run folder `dir` with the spec of its test (`spec` picks it from the
/// header; `test` names the test in the error when the run is another): an error when the
/// run is no such test or has no frame yet.
pub fn open_test<S>(
    dir: &Path,
    spec: impl Fn(&crate::frames::FramesHeader) -> Option<S>,
    test: &str,
) -> Result<(FramesReader, S), AnalysisError> {
    let reader = FramesReader::open(&dir.join(FRAMES_FILE))?;
    let Some(found) = spec(&reader.header) else {
        return Err(AnalysisError::Nothing(format!(
            "{}: the run is no {test} test (add [calibration] test = \"{}\")",
            dir.display(),
            test.replace(' ', "-")
        )));
    };
    if reader.is_empty() {
        return Err(AnalysisError::Nothing(format!(
            "{}: {FRAMES_FILE} holds no frame yet",
            dir.display()
        )));
    }
    Ok((reader, found))
}

/// The numbers a laboratory test's `result.json` holds under `values`, by the test's name in
/// `[calibration] test = ...` (None for a name that is no laboratory test): what a calibration
/// target may name before anything has run. The end-to-end test of each test checks its list
/// against the file it writes.
pub fn value_names(test: &str) -> Option<&'static [&'static str]> {
    match test {
        "slump" => Some(&[
            "angle_of_repose",
            "angle_standard_error",
            "heap_height",
            "flank_from",
            "flank_to",
            "flank_rings",
            "bodies",
            "mass",
        ]),
        "bulk-density" => Some(&[
            "bulk_density",
            "solid_fraction",
            "mass",
            "container_volume",
            "bodies",
            "particle_density",
        ]),
        "drop" => Some(&[
            "drop_height_mean",
            "rebounds",
            "restitution_mean",
            "restitution_sd",
            "selected_rebounds",
            "selected_restitution_mean",
            "selected_restitution_sd",
        ]),
        "tilting-plate" => Some(&[
            "at_rest",
            "largest_angle",
            "moved",
            "onset_angle_mean",
            "onset_angle_sd",
            "onset_tan_mean",
            "rolling",
            "rolling_angle_mean",
            "rolling_tan_mean",
            "sliding",
            "sliding_angle_mean",
            "sliding_tan_mean",
        ]),
        _ => None,
    }
}

/// The last frame of `reader`'s file.
pub fn last_frame(reader: &mut FramesReader) -> Result<crate::frames::Frame, AnalysisError> {
    let mut frame = crate::frames::Frame::default();
    reader.read_into(reader.len().saturating_sub(1), &mut frame)?;
    Ok(frame)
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
