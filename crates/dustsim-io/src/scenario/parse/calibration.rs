//! `[calibration]`: the laboratory test a scenario is, and what its analysis needs:
//! `test = "slump"`, the translating-tube slump test (the tube an analytic cylinder lifted
//! along its axis, the floor a plane), whose heap profile and angle of repose the run computes
//! when it stops (`dustsim_analysis::heap`); `test = "bulk-density"`, the loose-poured bulk
//! density test (a generated container; `dustsim_analysis::bulk`).

use dustsim_analysis::bulk::BulkSpec;
use dustsim_analysis::drop_test::DropSpec;
use dustsim_analysis::heap::SlumpSpec;
use dustsim_analysis::tilt::TiltSpec;
use dustsim_core::math::DVec3;
use dustsim_core::wall::{Motion, Wall, WallShape};
use dustsim_testers::geometry::Vessel;

use crate::scenario::diagnostics::{Diagnostics, closest};
use crate::scenario::model::{Calibration, MeshGeometry, MeshSource, Removal, Shape};
use crate::scenario::reader::Node;
use crate::units::Dimension::*;

/// The keys of a slump test's `[calibration]`.
const SLUMP_KEYS: [&str; 6] = ["test", "tube", "floor", "profile_bin", "sectors", "flank"];

/// The keys of a tilting plate test's `[calibration]`.
const TILT_KEYS: [&str; 3] = ["test", "plate", "distance"];

/// The keys of a drop test's `[calibration]`.
const DROP_KEYS: [&str; 3] = ["test", "plate", "selection"];

/// The keys of a bulk density test's `[calibration]`.
const BULK_KEYS: [&str; 3] = ["test", "container", "slice"];

/// What the other sections give the tests.
pub(super) struct Context<'a> {
    /// The analytic walls.
    pub walls: &'a [(String, Wall)],
    /// The meshes.
    pub meshes: &'a [(String, MeshGeometry)],
    /// The particle shapes.
    pub shapes: &'a [(String, Shape)],
    /// The removals.
    pub removals: &'a [Removal],
}

impl Context<'_> {
    /// The names of the meshes.
    fn mesh_names(&self) -> Vec<&str> {
        self.meshes.iter().map(|(n, _)| n.as_str()).collect()
    }
}

/// The `[calibration]` section, or None without one (or with errors, which are reported).
pub(super) fn read_calibration(
    root: &Node<'_>,
    d: &mut Diagnostics,
    context: &Context<'_>,
    gravity: Option<DVec3>,
    seed: u64,
) -> Option<Calibration> {
    let shapes = context.shapes;
    if !root.has("calibration") {
        return None;
    }
    let node = root.child(d, "calibration")?;
    if !node.has("test") {
        node.missing(d, "test", "add test = \"slump\"");
        return None;
    }
    let test = node.choice(
        d,
        "test",
        &["slump", "bulk-density", "drop", "tilting-plate"],
    )?;
    let (out, keys): (_, &[&str]) = match test.as_str() {
        "tilting-plate" => (tilting_plate(&node, d, context, gravity, seed), &TILT_KEYS),
        "slump" => (slump(&node, d, context, shapes, gravity, seed), &SLUMP_KEYS),
        "drop" => (drop(&node, d, context, gravity, seed), &DROP_KEYS),
        _ => (bulk_density(&node, d, context, gravity, seed), &BULK_KEYS),
    };
    node.finish(d, keys);
    out
}

fn tilting_plate(
    node: &Node<'_>,
    d: &mut Diagnostics,
    context: &Context<'_>,
    gravity: Option<DVec3>,
    seed: u64,
) -> Option<Calibration> {
    let (walls, mesh_names) = (context.walls, context.mesh_names());
    let meshes = mesh_names.as_slice();
    let up = up_of(node, d, gravity, "tilting-plate")?;
    let tilted = |w: &Wall| level(w, up) && matches!(w.motion, Motion::Tilt { .. });
    let plate = named_wall(
        node,
        d,
        "plate",
        (walls, meshes),
        tilted,
        "a level plane (kind = \"plane\", normal against gravity) that tilts (motion = { tilt = { axis = [1, 0, 0], rate = \"2 deg/s\", start = \"0.3 s\", final_angle = \"45 deg\" } })",
    );
    let distance = optional(
        node,
        d,
        "distance",
        Length,
        5e-4,
        (
            |x| x > 0.0,
            "a positive length (m)",
            "distance = \"0.5 mm\": a body moving farther on the plate has started",
        ),
    )?;
    let (name, wall) = plate?;
    let (
        WallShape::Plane { normal, .. },
        Motion::Tilt {
            pivot,
            axis,
            angular_speed,
            start,
            final_angle,
        },
    ) = (wall.shape, wall.motion)
    else {
        return None;
    };
    Some(Calibration::TiltingPlate {
        plate: name.to_string(),
        spec: TiltSpec {
            pivot: pivot.to_array(),
            axis: axis.to_array(),
            normal: normal.to_array(),
            rate: angular_speed,
            start,
            final_angle,
            distance,
            seed,
        },
    })
}

fn drop(
    node: &Node<'_>,
    d: &mut Diagnostics,
    context: &Context<'_>,
    gravity: Option<DVec3>,
    seed: u64,
) -> Option<Calibration> {
    let (walls, mesh_names) = (context.walls, context.mesh_names());
    let meshes = mesh_names.as_slice();
    let up = up_of(node, d, gravity, "drop")?;
    let g = gravity.map_or(0.0, |g| g.length());
    let plate = named_wall(
        node,
        d,
        "plate",
        (walls, meshes),
        |w| level(w, up),
        "a level plane (kind = \"plane\", normal against gravity)",
    );
    let selection = optional(
        node,
        d,
        "selection",
        Dimensionless,
        0.1,
        (
            |x| x > 0.0 && x < 1.0,
            "a share between 0 and 1",
            "selection = 0.1 keeps rebounds whose sideways speed and spin are below a tenth of their vertical speed",
        ),
    )?;
    let (name, wall) = plate?;
    let WallShape::Plane { point, .. } = wall.shape else {
        return None;
    };
    Some(Calibration::Drop {
        plate: name.to_string(),
        spec: DropSpec {
            plate: point.to_array(),
            up: up.to_array(),
            gravity: g,
            selection,
            seed,
        },
    })
}

fn bulk_density(
    node: &Node<'_>,
    d: &mut Diagnostics,
    context: &Context<'_>,
    gravity: Option<DVec3>,
    seed: u64,
) -> Option<Calibration> {
    let up = up_of(node, d, gravity, "bulk-density")?;
    let containers: Vec<&(String, MeshGeometry)> = context
        .meshes
        .iter()
        .filter(|(_, m)| {
            matches!(
                m.source,
                MeshSource::Vessel {
                    vessel: Vessel::Container { .. },
                    ..
                }
            )
        })
        .collect();
    let name = match node.string(d, "container") {
        Some(n) => n,
        None if node.has("container") => return None,
        None if containers.len() == 1 => containers[0].0.clone(),
        None => {
            node.missing(
                d,
                "container",
                "add container = \"NAME\" naming the [geometry.NAME] entry of kind = \"container\"",
            );
            return None;
        }
    };
    let span = node.value("container").and_then(|f| f.span);
    let Some((_, mesh)) = containers.iter().find(|(n, _)| *n == name) else {
        let names: Vec<&str> = containers.iter().map(|(n, _)| n.as_str()).collect();
        d.error(
            &node.path_of("container"),
            span,
            format!("= \"{name}\" is not a [geometry] entry of kind = \"container\""),
            Some(match closest(&name, &names) {
                Some(c) => format!("did you mean \"{c}\"?"),
                None if names.is_empty() => {
                    "add a [geometry.cup] with kind = \"container\", diameter and height".into()
                }
                None => format!("containers: {}", names.join(", ")),
            }),
        );
        return None;
    };
    let MeshSource::Vessel {
        vessel: Vessel::Container { diameter, height },
        base,
        segments,
    } = mesh.source
    else {
        return None;
    };
    if up.dot(DVec3::Z) < 1.0 - 1e-9 || !matches!(mesh.motion, Motion::Fixed) {
        d.error(
            &node.path_of("container"),
            span,
            format!("= \"{name}\" must stand still, upright (gravity along -z)"),
            Some("remove its motion; gravity = [0, 0, -9.81]".into()),
        );
        return None;
    }
    let largest = context
        .shapes
        .iter()
        .map(|(_, s)| 2.0 * s.bounding_radius())
        .fold(0.0, f64::max);
    let slice = optional(
        node,
        d,
        "slice",
        Length,
        largest.clamp(1e-6, height),
        (
            |b| b > 0.0 && b <= height,
            &format!("between 0 and the container's height {height} m"),
            "give a slice about one particle thick, e.g. \"4 mm\"",
        ),
    )?;
    let complete_after = context.removals.iter().map(|r| r.at).fold(0.0, f64::max);
    Some(Calibration::BulkDensity {
        container: name,
        spec: BulkSpec {
            base: base.to_array(),
            up: up.to_array(),
            // The polygon's corners lie on the circle of the diameter.
            radius: 0.5 * diameter,
            height,
            volume: Vessel::Container { diameter, height }.volume(segments),
            complete_after,
            slice,
            seed,
        },
    })
}

/// An optional quantity `key` of `dimension`: `default` when absent; with `rule` = (valid,
/// what, hint), an error saying it is not `what` (with `hint`) when `valid` refuses it.
fn optional(
    node: &Node<'_>,
    d: &mut Diagnostics,
    key: &str,
    dimension: crate::units::Dimension,
    default: f64,
    (valid, what, hint): (impl Fn(f64) -> bool, &str, &str),
) -> Option<f64> {
    match node.quantity(d, key, dimension) {
        Some(x) if valid(x) => Some(x),
        Some(x) => {
            d.error(
                &node.path_of(key),
                node.value(key).and_then(|f| f.span),
                format!("= {x} is not {what}"),
                Some(hint.into()),
            );
            None
        }
        None if node.has(key) => None,
        None => Some(default),
    }
}

/// Whether `w` is a plane whose normal points `up` (a level floor or plate).
fn level(w: &Wall, up: DVec3) -> bool {
    matches!(w.shape, WallShape::Plane { normal, .. } if normal.dot(up) > 1.0 - 1e-9)
}

/// The unit vector up (against gravity) for test `test`; an error when gravity is zero.
fn up_of(
    node: &Node<'_>,
    d: &mut Diagnostics,
    gravity: Option<DVec3>,
    test: &str,
) -> Option<DVec3> {
    match gravity {
        Some(g) if g.length() > 0.0 => Some(-g.normalize()),
        Some(_) => {
            d.error(
                &node.path_of("test"),
                node.value("test").and_then(|f| f.span),
                format!("= \"{test}\" needs gravity, but [simulation] gravity is zero"),
                None,
            );
            None
        }
        None => None,
    }
}

/// A wall named by `key`, of the kind `want` accepts; `kind` names that kind in the messages.
fn named_wall<'w>(
    node: &Node<'_>,
    d: &mut Diagnostics,
    key: &str,
    (walls, meshes): (&'w [(String, Wall)], &[&str]),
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
        None if meshes.contains(&name.as_str()) => {
            d.error(
                &node.path_of(key),
                span,
                format!("= \"{name}\" is a mesh; the test needs {kind}"),
                Some(format!("make [geometry.{name}] {kind}")),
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
    context: &Context<'_>,
    shapes: &[(String, Shape)],
    gravity: Option<DVec3>,
    seed: u64,
) -> Option<Calibration> {
    let (walls, mesh_names) = (context.walls, context.mesh_names());
    let meshes = mesh_names.as_slice();
    let up = up_of(node, d, gravity, "slump")?;
    let lifted = |w: &Wall| {
        matches!(w.shape, WallShape::Cylinder { axis, .. } if axis.dot(up).abs() > 1.0 - 1e-9)
            && matches!(w.motion, Motion::Translate { velocity, .. } if velocity.dot(up) > 0.0)
    };
    let tube = named_wall(
        node,
        d,
        "tube",
        (walls, meshes),
        lifted,
        "an upright analytic cylinder (kind = \"cylinder\", axis against gravity) lifted upwards (motion = { translate = { velocity = [0, 0, \"7 mm/s\"], start = \"1 s\" } })",
    );
    let floor = named_wall(
        node,
        d,
        "floor",
        (walls, meshes),
        |w| level(w, up),
        "a level plane (kind = \"plane\", normal against gravity)",
    );
    let largest = shapes
        .iter()
        .map(|(_, s)| 2.0 * s.bounding_radius())
        .fold(0.0, f64::max);
    let profile_bin = optional(
        node,
        d,
        "profile_bin",
        Length,
        largest.max(1e-6),
        (
            |b| b > 0.0,
            "a positive length (m)",
            "give a ring width about one particle across, e.g. \"4 mm\"",
        ),
    )?;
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
