//! `[[remove]]`: bodies removed at a time, those whose centre (a clump's centre of mass) lies
//! in a region or above a height, as a fill is struck off level with a cylinder's rim or a
//! column trimmed flat.

use dustsim_core::math::DVec3;

use super::fills::read_region;
use crate::scenario::diagnostics::Diagnostics;
use crate::scenario::model::{Removal, RemovalRegion};
use crate::scenario::reader::Node;
use crate::units::Dimension::*;

/// The `[[remove]]` entries, in time order (an entry with errors is left out, its problems
/// reported).
pub(super) fn read_removals(
    root: &Node<'_>,
    d: &mut Diagnostics,
    duration: f64,
    gravity: Option<DVec3>,
) -> Vec<Removal> {
    let mut out = Vec::new();
    for node in root.children(d, "remove") {
        let at = node.required_quantity(d, "at", Time, "\"1 s\"");
        match at {
            Some(t) if t < 0.0 => {
                d.error(
                    &node.path_of("at"),
                    node.value("at").and_then(|f| f.span),
                    format!("= {t} s is before the run's start"),
                    Some("give a time from 0 s on".into()),
                );
            }
            // After the end: it does not happen (a run shortened, say); said, not refused.
            Some(t) if t > duration => {
                d.warning(
                    &node.path_of("at"),
                    node.value("at").and_then(|f| f.span),
                    format!("= {t} s is after the run's end ({duration} s): nothing is removed"),
                    Some("give a time within [simulation] duration".into()),
                );
            }
            _ => {}
        }
        let region = match (node.has("above"), node.has("region")) {
            (true, true) => {
                d.error(
                    &node.path_of("above"),
                    node.value("above").and_then(|f| f.span),
                    "and region are both given",
                    Some("give above = \"180 mm\" (a height) or a region, not both".into()),
                );
                None
            }
            (true, false) => {
                let height = node.quantity(d, "above", Length);
                let up = gravity.filter(|g| g.length() > 0.0).map(|g| -g.normalize());
                if gravity.is_some() && up.is_none() {
                    d.error(
                        &node.path_of("above"),
                        node.value("above").and_then(|f| f.span),
                        "needs a direction up, but [simulation] gravity is zero",
                        Some("give a region instead".into()),
                    );
                }
                match (height, up) {
                    (Some(height), Some(up)) => Some(RemovalRegion::Above { height, up }),
                    _ => None,
                }
            }
            (false, true) => read_region(&node, d).map(RemovalRegion::Region),
            (false, false) => {
                node.missing(
                    d,
                    "above",
                    "add above = \"180 mm\" (bodies whose centre is higher are removed) or region = { box = { min = [...], max = [...] } }",
                );
                None
            }
        };
        node.finish(d, &["at", "above", "region"]);
        if let (Some(at), Some(region)) = (at, region) {
            out.push(Removal { at, region });
        }
    }
    out.sort_by(|a, b| a.at.total_cmp(&b.at));
    out
}
