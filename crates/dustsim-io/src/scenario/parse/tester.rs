//! `[tester]`: which geometry is the drum whose metrics the run records, its description (taken
//! from a generated drum or an analytic cylinder, or given for a drum from an STL file), and
//! the thresholds of the metrics.

use dustsim_analysis::tester::{DrumSpec, MetricSettings};
use dustsim_core::math::DVec3;
use dustsim_core::math::portable::{atan2, cos, sin};
use dustsim_core::wall::{Motion, Wall, WallShape};

use super::common::{positive, radius_of, unit_vector};
use crate::scenario::diagnostics::{Diagnostics, closest};
use crate::scenario::model::{MeshGeometry, MeshPart, MeshSource, Tester};
use crate::scenario::reader::Node;
use crate::units::Dimension::*;

/// The keys of `[tester]`.
const KEYS: [&str; 13] = [
    "drum",
    "metrics",
    "origin",
    "axis",
    "radius",
    "diameter",
    "length",
    "vanes",
    "vane_angles",
    "vane_height",
    "vane_thickness",
    "vane_walls",
    "end_walls",
];

/// The `[tester]` section, or None without one (or with errors, which are reported).
pub(super) fn read_tester(
    root: &Node<'_>,
    d: &mut Diagnostics,
    walls: &[(String, Wall)],
    meshes: &[(String, MeshGeometry)],
    gravity: Option<DVec3>,
) -> Option<Tester> {
    if !root.has("tester") {
        return None;
    }
    let node = root.child(d, "tester")?;
    let tester = describe(&node, d, walls, meshes, gravity);
    node.finish(d, &KEYS);
    tester
}

/// The tester of a `[tester]` node.
fn describe(
    node: &Node<'_>,
    d: &mut Diagnostics,
    walls: &[(String, Wall)],
    meshes: &[(String, MeshGeometry)],
    gravity: Option<DVec3>,
) -> Option<Tester> {
    let metrics = read_metrics(node, d);
    let generated: Vec<&str> = meshes
        .iter()
        .filter(|(_, m)| m.part == MeshPart::DrumShell)
        .map(|(n, _)| n.as_str())
        .collect();
    let name = match node.string(d, "drum") {
        Some(name) => name,
        None if node.has("drum") => return None,
        None if generated.len() == 1 => generated[0].to_string(),
        None => {
            node.missing(
                d,
                "drum",
                "add drum = \"NAME\" naming the [geometry.NAME] entry that is the drum",
            );
            return None;
        }
    };
    let drum_span = node.value("drum").and_then(|f| f.span);
    let known: Vec<&str> = walls
        .iter()
        .map(|(n, _)| n.as_str())
        .chain(meshes.iter().map(|(n, _)| n.as_str()))
        .collect();
    if !known.contains(&name.as_str()) {
        let hint = closest(&name, &known).map_or_else(
            || "name a [geometry.NAME] entry".to_string(),
            |c| format!("did you mean \"{c}\"?"),
        );
        d.error(
            &node.path_of("drum"),
            drum_span,
            format!("= \"{name}\" is not a geometry entry"),
            Some(hint),
        );
        return None;
    }
    let motion = walls
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, w)| w.motion)
        .or_else(|| {
            meshes
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, m)| m.motion)
        })?;
    let Motion::Rotate {
        axis: turn_axis,
        angular_speed,
        start,
        ramp,
        ..
    } = motion
    else {
        d.error(
            &node.path_of("drum"),
            drum_span,
            format!("= \"{name}\" does not turn: a drum tester's drum needs a rotation"),
            Some(format!(
                "give geometry.{name} motion = {{ rotate = {{ axis = [1, 0, 0], speed = \"4 rpm\" }} }}"
            )),
        );
        return None;
    };
    let mesh = meshes.iter().find(|(n, _)| *n == name).map(|(_, m)| m);
    let own_keys = [
        "origin",
        "axis",
        "radius",
        "diameter",
        "length",
        "vanes",
        "vane_angles",
        "vane_height",
    ];
    let described = match mesh.map(|m| &m.source) {
        Some(MeshSource::Drum { drum, base }) => {
            if let Some(key) = own_keys.iter().find(|k| node.has(k)) {
                d.error(
                    &node.path_of(key),
                    node.value(key).and_then(|f| f.span),
                    format!("is given, but geometry.{name} is a generated drum whose dimensions the tester takes"),
                    Some(format!("change the drum in geometry.{name}, or remove {key} here")),
                );
                return None;
            }
            let vane_dirs: Vec<DVec3> = (0..drum.lifters)
                .map(|k| {
                    let a = drum.lifter_angle(k);
                    DVec3::new(0.0, sin(a), -cos(a))
                })
                .collect();
            let lifters = meshes
                .iter()
                .filter(|(n, m)| m.part == MeshPart::DrumLifters && *n == format!("{name}-vanes"))
                .map(|(n, _)| n.clone())
                .collect();
            let ends = meshes
                .iter()
                .filter(|(n, m)| m.part == MeshPart::DrumEnds && *n == format!("{name}-ends"))
                .map(|(n, _)| n.clone())
                .collect();
            Some(Described {
                origin: *base,
                axis: DVec3::X,
                radius: 0.5 * drum.inner_diameter,
                length: drum.length,
                vanes: Vanes::Directions(vane_dirs),
                vane_height: drum.lifter_height,
                vane_thickness: drum.lifter_thickness,
                vane_walls: lifters,
                end_walls: ends,
                generated: true,
            })
        }
        Some(MeshSource::File { .. } | MeshSource::Vessel { .. }) => {
            read_own(node, d, walls, meshes)
        }
        None => match walls.iter().find(|(n, _)| *n == name).map(|(_, w)| w.shape) {
            Some(WallShape::Cylinder {
                base,
                axis,
                radius,
                length,
                ..
            }) => {
                if let Some(key) = own_keys.iter().find(|k| node.has(k)) {
                    d.error(
                        &node.path_of(key),
                        node.value(key).and_then(|f| f.span),
                        format!("is given, but geometry.{name} is a cylinder whose dimensions the tester takes"),
                        Some(format!("remove {key} here")),
                    );
                    return None;
                }
                Some(Described {
                    origin: base,
                    axis,
                    radius,
                    length,
                    vanes: Vanes::Angles(Vec::new()),
                    vane_height: 0.0,
                    vane_thickness: 0.0,
                    vane_walls: Vec::new(),
                    end_walls: Vec::new(),
                    generated: true,
                })
            }
            _ => {
                d.error(
                    &node.path_of("drum"),
                    drum_span,
                    format!("= \"{name}\" is a plane, not a drum"),
                    Some("name a generated drum, a cylinder or a mesh from a file".into()),
                );
                return None;
            }
        },
    }?;
    if turn_axis.cross(described.axis).length() > 1e-9 {
        d.error(
            &node.path_of("drum"),
            drum_span,
            format!(
                "= \"{name}\" turns about {turn_axis}, not about the drum's axis {}",
                described.axis
            ),
            Some(format!("rotate geometry.{name} about its axis")),
        );
        return None;
    }
    let g = gravity?;
    let across = g - g.dot(described.axis) * described.axis;
    if across.length() <= 1e-9 * g.length().max(1e-300) || g == DVec3::ZERO {
        d.error(
            &node.path,
            node.span.clone(),
            "the drum's axis is along gravity (or gravity is zero): its bottom is not defined",
            Some("a drum tester's axis is horizontal".into()),
        );
        return None;
    }
    let down = across.normalize();
    let sense = (turn_axis.dot(described.axis) * angular_speed).signum();
    let forward = sense * described.axis.cross(down);
    let vane_angles = match &described.vanes {
        Vanes::Directions(dirs) => dirs
            .iter()
            .map(|v| atan2(v.dot(forward), v.dot(down)).rem_euclid(std::f64::consts::TAU))
            .collect(),
        Vanes::Angles(angles) => angles
            .iter()
            .map(|a| a.rem_euclid(std::f64::consts::TAU))
            .collect(),
    };
    Some(Tester {
        geometry: name.clone(),
        drum: DrumSpec {
            origin: described.origin.to_array(),
            axis: described.axis.to_array(),
            down: down.to_array(),
            radius: described.radius,
            length: described.length,
            vane_angles,
            vane_height: described.vane_height,
            vane_thickness: described.vane_thickness,
            sense,
            speed: angular_speed.abs(),
            start,
            ramp,
            shell_walls: vec![name],
            vane_walls: described.vane_walls,
            end_walls: described.end_walls,
        },
        generated: described.generated,
        metrics: metrics?,
    })
}

/// Where the vanes are at rotation angle 0.
enum Vanes {
    /// Unit vectors from the axis to each vane (a generated drum's lifters).
    Directions(Vec<DVec3>),
    /// Angles from the bottom in the direction of rotation, rad.
    Angles(Vec<f64>),
}

/// A drum's description before the bottom and the sense of rotation are known.
struct Described {
    origin: DVec3,
    axis: DVec3,
    radius: f64,
    length: f64,
    vanes: Vanes,
    vane_height: f64,
    vane_thickness: f64,
    vane_walls: Vec<String>,
    end_walls: Vec<String>,
    generated: bool,
}

/// A drum from a file: the section states its axis, size and vanes.
fn read_own(
    node: &Node<'_>,
    d: &mut Diagnostics,
    walls: &[(String, Wall)],
    meshes: &[(String, MeshGeometry)],
) -> Option<Described> {
    let origin = node.vector(d, "origin", Length);
    if !node.has("origin") {
        node.missing(
            d,
            "origin",
            "add origin = [x, y, z], the centre of the drum's front end",
        );
    }
    let axis = unit_vector(node, d, "axis", None);
    let radius = radius_of(node, d, "\"150 mm\"");
    let length = node.required_quantity(d, "length", Length, "\"230 mm\"");
    if let Some(l) = length {
        positive(d, node, "length", l, "a positive length");
    }
    // Vanes: a count (equally spaced, the first at the bottom) or their angles.
    let angles = match (node.has("vanes"), node.has("vane_angles")) {
        (true, true) => {
            d.error(
                &node.path_of("vane_angles"),
                node.value("vane_angles").and_then(|f| f.span),
                "and vanes are both given",
                Some("give vanes = N (equally spaced, the first at the bottom) or vane_angles = [...]".into()),
            );
            None
        }
        (true, false) => node.count(d, "vanes").map(|n| {
            (0..n)
                .map(|k| std::f64::consts::TAU * k as f64 / n.max(1) as f64)
                .collect::<Vec<_>>()
        }),
        (false, true) => node.quantities(d, "vane_angles", Angle),
        (false, false) => Some(Vec::new()),
    };
    let has_vanes = angles.as_ref().is_some_and(|a| !a.is_empty());
    let vane_height = if has_vanes {
        node.required_quantity(d, "vane_height", Length, "\"25 mm\"")
    } else {
        node.quantity(d, "vane_height", Length).or(Some(0.0))
    };
    let vane_thickness = node.quantity(d, "vane_thickness", Length).unwrap_or(0.002);
    let names: Vec<&str> = walls
        .iter()
        .map(|(n, _)| n.as_str())
        .chain(meshes.iter().map(|(n, _)| n.as_str()))
        .collect();
    let wall_list = |key: &str, d: &mut Diagnostics| -> Option<Vec<String>> {
        let list = if node.has(key) {
            node.strings(d, key)?
        } else {
            Vec::new()
        };
        for w in &list {
            if !names.contains(&w.as_str()) {
                d.error(
                    &node.path_of(key),
                    node.value(key).and_then(|f| f.span),
                    format!("names \"{w}\", which is not a geometry entry"),
                    closest(w, &names).map(|c| format!("did you mean \"{c}\"?")),
                );
                return None;
            }
        }
        Some(list)
    };
    let vane_walls = wall_list("vane_walls", d);
    let end_walls = wall_list("end_walls", d);
    let (origin, axis, radius, length, angles, vane_height) =
        (origin?, axis?, radius?, length?, angles?, vane_height?);
    if has_vanes && !(vane_height > 0.0 && vane_height < radius) {
        d.error(
            &node.path_of("vane_height"),
            node.value("vane_height").and_then(|f| f.span),
            format!("= {vane_height} m does not fit a drum of radius {radius} m"),
            Some("a positive height below the radius".into()),
        );
        return None;
    }
    Some(Described {
        origin,
        axis,
        radius,
        length,
        // A drum from a file states its vanes in the tester's own convention: from the
        // bottom, in the direction of rotation.
        vanes: Vanes::Angles(angles),
        vane_height,
        vane_thickness,
        vane_walls: vane_walls?,
        end_walls: end_walls?,
        generated: false,
    })
}

fn read_metrics(node: &Node<'_>, d: &mut Diagnostics) -> Option<MetricSettings> {
    let mut m = MetricSettings::default();
    if !node.has("metrics") {
        return Some(m);
    }
    let t = node.child(d, "metrics")?;
    let mut ok = true;
    let mut share = |key: &str, d: &mut Diagnostics, into: &mut f64| {
        if let Some(x) = t.quantity(d, key, Dimensionless) {
            if x > 0.0 && x < 1.0 {
                *into = x;
            } else {
                d.error(
                    &t.path_of(key),
                    t.value(key).and_then(|f| f.span),
                    format!("= {x} is not between 0 and 1"),
                    None,
                );
                ok = false;
            }
        }
    };
    share("holdup_speed_tolerance", d, &mut m.holdup_speed_tolerance);
    share("discharge_start", d, &mut m.discharge_start);
    share("discharge_empty", d, &mut m.discharge_empty);
    share("coverage_share", d, &mut m.coverage_share);
    share("flight_gap", d, &mut m.flight_gap);
    if let Some(x) = t.quantity(d, "axial_bin", Length) {
        ok &= positive(d, &t, "axial_bin", x, "a positive length");
        m.axial_bin = x;
    }
    if let Some(x) = t.quantity(d, "holdup_particle_size", Length) {
        ok &= positive(d, &t, "holdup_particle_size", x, "a positive length");
        m.holdup_particle_size = Some(x);
    }
    if m.discharge_empty >= m.discharge_start {
        d.error(
            &t.path_of("discharge_empty"),
            t.value("discharge_empty").and_then(|f| f.span),
            format!(
                "= {} is not below discharge_start = {}",
                m.discharge_empty, m.discharge_start
            ),
            None,
        );
        ok = false;
    }
    t.finish(
        d,
        &[
            "holdup_speed_tolerance",
            "holdup_particle_size",
            "discharge_start",
            "discharge_empty",
            "axial_bin",
            "coverage_share",
            "flight_gap",
        ],
    );
    ok.then_some(m)
}
