//! `[output]`: the VTK, CSV, checkpoint and frames intervals (each a time, or `false` for none),
//! with defaults from the duration (frames: 0.05 s with a `[tester]`).

use crate::scenario::diagnostics::Diagnostics;
use crate::scenario::model::Output;
use crate::scenario::reader::Node;
use crate::units::Dimension::*;

/// The default interval of the frames of a drum tester, s.
pub const DEFAULT_FRAMES_EVERY: f64 = 0.05;

/// The `[output]` section, or its defaults (a hundredth, a thousandth and a tenth of
/// `duration`; frames every 0.05 s when the scenario has a tester) when it is not given.
pub(super) fn read_output(
    root: &Node<'_>,
    d: &mut Diagnostics,
    duration: f64,
    tester: bool,
) -> Option<Output> {
    let default = Output {
        vtk_every: Some(duration / 100.0),
        csv_every: duration / 1000.0,
        checkpoint_every: Some(duration / 10.0),
        frames_every: tester.then_some(DEFAULT_FRAMES_EVERY),
    };
    if !root.has("output") {
        return Some(default);
    }
    let node = root.child(d, "output")?;
    let interval = |key: &str, d: &mut Diagnostics| -> Option<Option<f64>> {
        if node
            .value(key)
            .is_some_and(|f| f.item.as_bool() == Some(false))
        {
            return Some(None);
        }
        match node.quantity(d, key, Time) {
            Some(t) if t > 0.0 => Some(Some(t)),
            Some(t) => {
                d.error(
                    &node.path_of(key),
                    node.span.clone(),
                    format!("= {t} s is not positive"),
                    Some(format!("give an interval, or {key} = false")),
                );
                None
            }
            None => Some(None),
        }
    };
    let vtk = if node.has("vtk_every") {
        interval("vtk_every", d)?
    } else {
        default.vtk_every
    };
    let csv = if node.has("csv_every") {
        interval("csv_every", d)?.unwrap_or(default.csv_every)
    } else {
        default.csv_every
    };
    let checkpoint = if node.has("checkpoint_every") {
        interval("checkpoint_every", d)?
    } else {
        default.checkpoint_every
    };
    let frames = if node.has("frames_every") {
        interval("frames_every", d)?
    } else {
        default.frames_every
    };
    node.finish(
        d,
        &["vtk_every", "csv_every", "checkpoint_every", "frames_every"],
    );
    Some(Output {
        vtk_every: vtk,
        csv_every: csv,
        checkpoint_every: checkpoint,
        frames_every: frames,
    })
}
