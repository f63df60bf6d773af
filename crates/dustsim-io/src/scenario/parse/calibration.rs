//! `[calibration]`: the laboratory test a scenario is, and what its analysis needs. One test
//! now: `test = "slump"`, the translating-tube slump test (the tube an analytic cylinder
//! lifted along its axis, the floor a plane), whose heap profile and angle of repose the run
//! computes when it stops (`dustsim_analysis::heap`).

use dustsim_analysis::heap::SlumpSpec;
use dustsim_core::math::DVec3;
use dustsim_core::wall::{Motion, Wall, WallShape};

use crate::scenario::diagnostics::{Diagnostics, closest};
use crate::scenario::model::{Calibration, Shape};
use crate::scenario::reader::Node;
use crate::units::Dimension::*;

/// The keys of a slump test's `[calibration]`.
const SLUMP_KEYS: [&str; 6] = ["test", "tube", "floor", "profile_bin", "sectors", "flank"];

/// The `[calibration]` section, or None without one (or with errors, which are reported).
pub(super) fn read_calibration(
    root: &Node<'_>,
    d: &mut Diagnostics,
    walls: &[(String, Wall)],
    shapes: &[(String, Shape)],
    gravity: Option<DVec3>,
    seed: u64,
) -> Option<Calibration> {
    if !root.has("calibration") {
        return None;
    }
    let node = root.child(d, "calibration")?;
    if !node.has("test") {
        node.missing(d, "test", "add test = \"slump\"");
        return None;
    }
    let test = node.choice(d, "test", &["slump"])?;
    let out = match test.as_str() {
        "slump" => slump(&node, d, walls, shapes, gravity, seed),
        _ => None,
    };
    node.finish(d, &SLUMP_KEYS);
    out
}

/// A wall named by `key`, of the kind `want` accepts; `kind` names that kind in the messages.
fn named_wall<'w>(
    node: &Node<'_>,
    d: &mut Diagnostics,
    key: &str,
    walls: &'w [(String, Wall)],
    want: impl Fn(&Wall) -> bool,
    kind: &str,
) -> Option<(&'w str, &'w Wall)> {
    let candidates: Vec<&(String, Wall)> = walls.iter().filter(|(_, w)| want(w)).collect();
    let name = match node.string(d, key) {
        Some(n) => n,
        None if node.has(key) => return None,
        None if candidates.len() == 1 => candidates[0].0.clone(),
        None => {
            node.missing(
                d,
                key,
                &format!("add {key} = \"NAME\" naming the [geometry.NAME] {kind}"),
            );
            return None;
        }
    };
    let span = node.value(key).and_then(|f| f.span);
    match walls.iter().find(|(n, _)| *n == name) {
        Some((n, w)) if want(w) => Some((n.as_str(), w)),
        Some(_) => {
            d.error(
                &node.path_of(key),
                span,
                format!("= \"{name}\" is not {kind}"),
                Some(format!("name the [geometry.NAME] entry that is {kind}")),
            );
            None
        }
        None => {
            let names: Vec<&str> = walls.iter().map(|(n, _)| n.as_str()).collect();
            d.error(
                &node.path_of(key),
                span,
                format!("= \"{name}\" is not a [geometry] entry"),
                Some(closest(&name, &names).map_or_else(
                    || format!("analytic walls: {}", names.join(", ")),
                    |c| format!("did you mean \"{c}\"?"),
                )),
            );
            None
        }
    }
}

fn slump(
    node: &Node<'_>,
    d: &mut Diagnostics,
    walls: &[(String, Wall)],
    shapes: &[(String, Shape)],
    gravity: Option<DVec3>,
    seed: u64,
) -> Option<Calibration> {
    let gravity = gravity?;
    if gravity.length() == 0.0 {
        d.error(
            &node.path_of("test"),
            node.value("test").and_then(|f| f.span),
            "= \"slump\" needs gravity, but [simulation] gravity is zero",
            None,
        );
        return None;
    }
    let up = -gravity.normalize();
    let lifted = |w: &Wall| {
        matches!(w.shape, WallShape::Cylinder { axis, .. } if axis.dot(up).abs() > 1.0 - 1e-9)
            && matches!(w.motion, Motion::Translate { velocity, .. } if velocity.dot(up) > 0.0)
    };
    let tube = named_wall(
        node,
        d,
        "tube",
        walls,
        lifted,
        "an upright analytic cylinder (kind = \"cylinder\", axis against gravity) lifted upwards (motion = { translate = { velocity = [0, 0, \"7 mm/s\"], start = \"1 s\" } })",
    );
    let level = |w: &Wall| matches!(w.shape, WallShape::Plane { normal, .. } if normal.dot(up) > 1.0 - 1e-9);
    let floor = named_wall(
        node,
        d,
        "floor",
        walls,
        level,
        "a level plane (kind = \"plane\", normal against gravity)",
    );
    let largest = shapes
        .iter()
        .map(|(_, s)| 2.0 * s.bounding_radius())
        .fold(0.0, f64::max);
    let profile_bin = match node.quantity(d, "profile_bin", Length) {
        Some(b) if b > 0.0 => b,
        Some(b) => {
            d.error(
                &node.path_of("profile_bin"),
                node.value("profile_bin").and_then(|f| f.span),
                format!("= {b} m is not positive"),
                Some("give a ring width about one particle across, e.g. \"4 mm\"".into()),
            );
            return None;
        }
        None if node.has("profile_bin") => return None,
        None => largest.max(1e-6),
    };
    let sectors = match node.count(d, "sectors") {
        Some(n) if (1..=360).contains(&n) => n as u32,
        Some(n) => {
            d.error(
                &node.path_of("sectors"),
                node.value("sectors").and_then(|f| f.span),
                format!("= {n} is outside 1 to 360"),
                Some("8 sectors average the heap around its axis".into()),
            );
            return None;
        }
        None if node.has("sectors") => return None,
        None => 8,
    };
    let flank = match node.quantities(d, "flank", Dimensionless) {
        Some(v) if v.len() == 2 && 0.0 <= v[0] && v[0] < v[1] && v[1] <= 1.0 => [v[0], v[1]],
        Some(v) => {
            d.error(
                &node.path_of("flank"),
                node.value("flank").and_then(|f| f.span),
                format!("= {v:?} is not two shares of the heap height, lower first, within [0, 1]"),
                Some("flank = [0.2, 0.8]".into()),
            );
            return None;
        }
        None if node.has("flank") => return None,
        None => [0.2, 0.8],
    };
    let ((tube_name, tube), (floor_name, floor)) = (tube?, floor?);
    let (WallShape::Cylinder { base, radius, .. }, WallShape::Plane { point, .. }) =
        (tube.shape, floor.shape)
    else {
        return None;
    };
    let Motion::Translate {
        velocity,
        start,
        stop,
    } = tube.motion
    else {
        return None;
    };
    Some(Calibration::Slump {
        tube: tube_name.to_string(),
        floor: floor_name.to_string(),
        spec: SlumpSpec {
            floor: point.to_array(),
            up: up.to_array(),
            axis_point: base.to_array(),
            tube_radius: radius,
            lift_speed: velocity.dot(up),
            lift_start: start,
            lift_stop: stop.is_finite().then_some(stop),
            profile_bin,
            sectors,
            flank,
            seed,
        },
    })
}
