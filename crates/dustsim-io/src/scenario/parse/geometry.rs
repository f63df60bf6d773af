//! `[geometry.NAME]`: analytic walls (plane, cylinder), meshes from STL files, generated drums
//! (with the EN 15051 preset), and each wall's motion.

use std::path::Path;
use std::sync::Arc;

use dustsim_core::math::DVec3;
use dustsim_core::wall::mesh::TriangleMesh;
use dustsim_core::wall::{Motion, Wall, WallShape};
use dustsim_testers::geometry::{Drum, DrumEnds, Vessel};

use super::common::{material_index, positive, radius_of, unit_vector};
use crate::scenario::diagnostics::Diagnostics;
use crate::scenario::model::{MeshGeometry, MeshPart, MeshSource};
use crate::scenario::reader::Node;
use crate::stl::{Placement, read_stl};
use crate::units::Dimension::*;
use dustsim_core::material::MaterialId;

/// The walls of `[geometry.*]`: analytic walls, and meshes (from STL files or generated drums).
pub(super) fn read_geometry(
    root: &Node<'_>,
    d: &mut Diagnostics,
    materials: &[&str],
    base_dir: &Path,
) -> (NamedWalls, NamedMeshes) {
    let Some(section) = root.child(d, "geometry") else {
        return (Vec::new(), Vec::new());
    };
    let mut walls = Vec::new();
    let mut meshes = Vec::new();
    for (name, node) in section.named_children(d) {
        let preset = node.choice(d, "preset", &["en15051"]);
        let kind = if preset.is_some() && !node.has("kind") {
            Some("drum".to_string())
        } else {
            node.choice(
                d,
                "kind",
                &[
                    "plane",
                    "cylinder",
                    "mesh",
                    "drum",
                    "tube",
                    "container",
                    "hopper",
                ],
            )
        };
        if kind.is_none() && !node.has("kind") && !node.has("preset") {
            node.missing(d, "kind", "add kind = \"plane\", \"cylinder\", \"mesh\", \"drum\", \"tube\", \"container\" or \"hopper\" (or preset = \"en15051\")");
        }
        let material = material_index(&node, d, materials);
        let mut allowed: Vec<&str> = vec!["kind", "material", "motion", "preset"];
        let shape = match kind.as_deref() {
            Some("plane") => {
                allowed.extend(["point", "normal"]);
                let point = node.vector(d, "point", Length).unwrap_or(DVec3::ZERO);
                let normal = unit_vector(&node, d, "normal", None);
                normal.map(|normal| Geometry::Analytic(WallShape::Plane { point, normal }))
            }
            Some("cylinder") => {
                allowed.extend(["base", "axis", "radius", "diameter", "length", "capped"]);
                let base = node.vector(d, "base", Length).unwrap_or(DVec3::ZERO);
                let axis = unit_vector(&node, d, "axis", None);
                let radius = radius_of(&node, d, "\"150 mm\"");
                let length = node.required_quantity(d, "length", Length, "\"230 mm\"");
                if let Some(l) = length {
                    positive(d, &node, "length", l, "a positive length");
                }
                let capped = node.boolean(d, "capped").unwrap_or(true);
                match (axis, radius, length) {
                    (Some(axis), Some(radius), Some(length)) if length > 0.0 => {
                        Some(Geometry::Analytic(WallShape::Cylinder {
                            base,
                            axis,
                            radius,
                            length,
                            capped,
                        }))
                    }
                    _ => None,
                }
            }
            Some("mesh") => {
                allowed.extend(["file", "scale", "translate"]);
                read_mesh_file(&node, d, base_dir)
            }
            Some("drum") => {
                allowed.extend(DRUM_KEYS);
                read_drum(&node, d, preset.is_some())
            }
            Some(kind @ ("tube" | "container" | "hopper")) => {
                allowed.extend(VESSEL_KEYS);
                read_vessel(&node, d, kind)
            }
            _ => None,
        };
        let default_pivot = match &shape {
            Some(Geometry::Analytic(WallShape::Cylinder { base, .. })) => *base,
            Some(Geometry::Analytic(WallShape::Plane { point, .. })) => *point,
            Some(Geometry::Mesh(MeshSource::Drum { base, .. }, _)) => *base,
            Some(Geometry::Mesh(MeshSource::Vessel { base, .. }, _)) => *base,
            _ => DVec3::ZERO,
        };
        let motion = read_motion(&node, d, default_pivot);
        node.finish(d, &allowed);
        match (shape, material, motion) {
            (Some(Geometry::Analytic(shape)), Some(material), Some(motion)) => {
                walls.push((name, Wall::new(shape, MaterialId(material as u32), motion)))
            }
            (Some(Geometry::Mesh(source, parts)), Some(material), Some(motion)) => {
                for (part, mesh) in parts {
                    let wall_name = match part {
                        MeshPart::DrumLifters => format!("{name}-vanes"),
                        MeshPart::DrumEnds => format!("{name}-ends"),
                        MeshPart::Whole | MeshPart::DrumShell => name.clone(),
                    };
                    meshes.push((
                        wall_name,
                        MeshGeometry {
                            source: source.clone(),
                            part,
                            material,
                            motion,
                            mesh: Arc::new(mesh),
                        },
                    ));
                }
            }
            _ => {}
        }
    }
    (walls, meshes)
}

/// Analytic walls by name.
pub(super) type NamedWalls = Vec<(String, Wall)>;
/// Mesh walls by name.
pub(super) type NamedMeshes = Vec<(String, MeshGeometry)>;

/// A wall being read: analytic, or a mesh with its source.
enum Geometry {
    Analytic(WallShape),
    Mesh(MeshSource, Vec<(MeshPart, TriangleMesh)>),
}

/// The keys of a generated drum.
const DRUM_KEYS: [&str; 10] = [
    "diameter",
    "length",
    "lifters",
    "lifter_height",
    "lifter_thickness",
    "lifter_length",
    "ends",
    "segments",
    "base",
    "radius",
];

/// The keys of a generated vessel.
const VESSEL_KEYS: [&str; 7] = [
    "diameter",
    "height",
    "top_diameter",
    "outlet_diameter",
    "base",
    "segments",
    "radius",
];

/// A generated vessel (`kind = "tube"`, `"container"` or `"hopper"`): upright around the
/// vertical through `base` (the centre of its bottom), normals inward.
fn read_vessel(node: &Node<'_>, d: &mut Diagnostics, kind: &str) -> Option<Geometry> {
    let base = node.vector(d, "base", Length).unwrap_or(DVec3::ZERO);
    let height = node.required_quantity(d, "height", Length, "\"127 mm\"");
    let segments = match node.count(d, "segments") {
        Some(n) if (8..=4096).contains(&n) => n as usize,
        Some(n) => {
            d.error(
                &node.path_of("segments"),
                node.value("segments").and_then(|f| f.span),
                format!("= {n} is outside 8 to 4096"),
                Some("64 segments around make a smooth wall".into()),
            );
            return None;
        }
        None => 64,
    };
    let positive_length = |key: &str, d: &mut Diagnostics, example: &str| -> Option<f64> {
        let v = node.required_quantity(d, key, Length, example)?;
        positive(d, node, key, v, "a positive length").then_some(v)
    };
    let height = height.filter(|h| positive(d, node, "height", *h, "a positive length"))?;
    let vessel = match kind {
        "hopper" => Vessel::Hopper {
            top_diameter: positive_length("top_diameter", d, "\"150 mm\"")?,
            outlet_diameter: positive_length("outlet_diameter", d, "\"20 mm\"")?,
            height,
        },
        _ => {
            let diameter = radius_of(node, d, "\"50 mm\"")? * 2.0;
            if kind == "tube" {
                Vessel::Tube { diameter, height }
            } else {
                Vessel::Container { diameter, height }
            }
        }
    };
    let mesh = vessel.mesh(segments).and_then(|m| {
        TriangleMesh::new(
            m.vertices.iter().map(|v| *v + base).collect(),
            m.triangles.clone(),
        )
        .map(|(m, _)| m)
    });
    match mesh {
        Ok(mesh) => Some(Geometry::Mesh(
            MeshSource::Vessel {
                vessel,
                base,
                segments,
            },
            vec![(MeshPart::Whole, mesh)],
        )),
        Err(e) => {
            d.error(
                &node.path,
                node.span.clone(),
                format!("cannot be built: {e}"),
                None,
            );
            None
        }
    }
}

fn read_mesh_file(node: &Node<'_>, d: &mut Diagnostics, base_dir: &Path) -> Option<Geometry> {
    if !node.has("file") {
        node.missing(
            d,
            "file",
            "add file = \"drum.stl\" (relative to the scenario file)",
        );
        return None;
    }
    let file = node.string(d, "file")?;
    let scale = node.quantity(d, "scale", Dimensionless).unwrap_or(1.0);
    let translation = node.vector(d, "translate", Length).unwrap_or(DVec3::ZERO);
    if scale <= 0.0 {
        d.error(
            &node.path_of("scale"),
            node.value("scale").and_then(|f| f.span),
            format!("= {scale} is not positive"),
            Some("the factor from the file's units to metres, e.g. 0.001 for millimetres".into()),
        );
        return None;
    }
    let path = base_dir.join(&file);
    let placement = Placement {
        scale,
        translation,
        ..Placement::default()
    };
    match read_stl(&path, &placement) {
        Ok((mesh, report)) => {
            if report.open_edges > 0 {
                d.warning(
                    &node.path_of("file"),
                    node.value("file").and_then(|f| f.span),
                    format!("= \"{file}\" is an open mesh: {} edges belong to one triangle only (triangles {})", report.open_edges, report.open_edge_list()),
                    Some("fine for a plate or an open drum end; a closed wall with open edges lets particles escape".into()),
                );
            }
            let path = path.canonicalize().unwrap_or(path);
            Some(Geometry::Mesh(
                MeshSource::File { path, placement },
                vec![(MeshPart::Whole, mesh)],
            ))
        }
        Err(e) => {
            d.error(
                &node.path_of("file"),
                node.value("file").and_then(|f| f.span),
                format!("= \"{file}\": {e}"),
                None,
            );
            None
        }
    }
}

fn read_drum(node: &Node<'_>, d: &mut Diagnostics, preset: bool) -> Option<Geometry> {
    let default = Drum::en15051();
    let diameter = if node.has("diameter") || node.has("radius") || !preset {
        radius_of(node, d, "\"150 mm\"").map(|r| 2.0 * r)
    } else {
        Some(default.inner_diameter)
    };
    let length = if preset {
        node.quantity(d, "length", Length).or(Some(default.length))
    } else {
        node.required_quantity(d, "length", Length, "\"230 mm\"")
    };
    let lifters =
        node.count(d, "lifters")
            .unwrap_or(if preset { default.lifters as u64 } else { 0 }) as usize;
    let lifter_height = node
        .quantity(d, "lifter_height", Length)
        .unwrap_or(if preset { default.lifter_height } else { 0.0 });
    let lifter_thickness = node
        .quantity(d, "lifter_thickness", Length)
        .unwrap_or(default.lifter_thickness);
    let segments = node.count(d, "segments").unwrap_or(default.segments as u64) as usize;
    let base = node.vector(d, "base", Length).unwrap_or(DVec3::ZERO);
    let ends = if node.has("ends") {
        let found = node.value("ends")?;
        if found.item.as_str() == Some("flat") {
            Some(DrumEnds::Flat)
        } else if let Some(cone) = node.child(d, "ends").and_then(|e| {
            let c = e.child(d, "cone");
            e.finish(d, &["cone"]);
            c
        }) {
            let half_angle = cone.required_quantity(d, "half_angle", Angle, "\"45 deg\"");
            let opening = cone.required_quantity(d, "opening_diameter", Length, "\"40 mm\"");
            cone.finish(d, &["half_angle", "opening_diameter"]);
            half_angle
                .zip(opening)
                .map(|(half_angle, opening_diameter)| DrumEnds::Cone {
                    half_angle,
                    opening_diameter,
                })
        } else {
            d.error(
                &found.path,
                found.span.clone(),
                format!(
                    "= {} is neither \"flat\" nor {{ cone = {{ half_angle, opening_diameter }} }}",
                    found.text()
                ),
                None,
            );
            None
        }
    } else {
        Some(DrumEnds::Flat)
    };
    let (diameter, length, ends) = (diameter?, length?, ends?);
    let lifter_length = node.quantity(d, "lifter_length", Length).unwrap_or(length);
    let drum = Drum {
        inner_diameter: diameter,
        length,
        lifters,
        lifter_height,
        lifter_thickness,
        lifter_length,
        ends,
        segments,
    };
    if lifters > 0
        && !(lifter_height > 0.0
            && lifter_height < 0.5 * diameter
            && lifter_thickness > 0.0
            && lifter_length > 0.0
            && lifter_length <= length)
    {
        d.error(&node.path, node.span.clone(), format!("lifters of height {lifter_height} m, thickness {lifter_thickness} m and length {lifter_length} m do not fit a drum of {diameter} m by {length} m"), Some("give lifter_height (below the radius), lifter_thickness and lifter_length (at most the length)".into()));
        return None;
    }
    let moved = |mesh: TriangleMesh| {
        TriangleMesh::new(
            mesh.vertices.iter().map(|v| *v + base).collect(),
            mesh.triangles.clone(),
        )
        .map(|(m, _)| m)
    };
    // The shell, the ends and the lifters are walls of their own, so that the contacts and
    // loads of each are reported apart (they move together).
    let parts = drum.cylinder_mesh().and_then(moved).and_then(|shell| {
        let mut parts = vec![
            (MeshPart::DrumShell, shell),
            (MeshPart::DrumEnds, moved(drum.ends_mesh()?)?),
        ];
        if let Some(lifters) = drum.lifters_mesh()? {
            parts.push((MeshPart::DrumLifters, moved(lifters)?));
        }
        Ok(parts)
    });
    match parts {
        Ok(parts) => Some(Geometry::Mesh(MeshSource::Drum { drum, base }, parts)),
        Err(e) => {
            d.error(
                &node.path,
                node.span.clone(),
                format!("the drum's mesh is invalid: {e}"),
                Some("check the dimensions and segments".into()),
            );
            None
        }
    }
}

fn read_motion(wall: &Node<'_>, d: &mut Diagnostics, default_pivot: DVec3) -> Option<Motion> {
    if !wall.has("motion") {
        return Some(Motion::Fixed);
    }
    let node = wall.child(d, "motion")?;
    let kinds = ["rotate", "translate", "tilt"];
    let present: Vec<&str> = kinds.iter().copied().filter(|k| node.has(k)).collect();
    if present.len() != 1 {
        node.finish(d, &kinds);
        d.error(
            &node.path,
            node.span.clone(),
            format!(
                "must hold exactly one of rotate, translate, tilt (found {})",
                present.len()
            ),
            Some("e.g. motion = { rotate = { axis = [1, 0, 0], speed = \"4 rpm\" } }".into()),
        );
        return None;
    }
    let m = node.child(d, present[0]);
    node.finish(d, &kinds);
    let m = m?;
    let start = m.quantity(d, "start", Time).unwrap_or(0.0);
    let motion = match present[0] {
        "rotate" => {
            let axis = unit_vector(&m, d, "axis", None);
            let pivot = m.vector(d, "pivot", Length).unwrap_or(default_pivot);
            let speed = m.required_quantity(d, "speed", AngularVelocity, "\"4 rpm\"");
            let ramp = m.quantity(d, "ramp", Time).unwrap_or(0.0);
            m.finish(d, &["axis", "pivot", "speed", "start", "ramp"]);
            Motion::Rotate {
                pivot,
                axis: axis?,
                angular_speed: speed?,
                start,
                ramp: ramp.max(0.0),
            }
        }
        "translate" => {
            let velocity = m.vector(d, "velocity", Velocity);
            if !m.has("velocity") {
                m.missing(d, "velocity", "add velocity = [0, 0, \"7 mm/s\"]");
            }
            let stop = m.quantity(d, "stop", Time).unwrap_or(f64::INFINITY);
            m.finish(d, &["velocity", "start", "stop"]);
            Motion::Translate {
                velocity: velocity?,
                start,
                stop,
            }
        }
        _ => {
            let axis = unit_vector(&m, d, "axis", None);
            let pivot = m.vector(d, "pivot", Length).unwrap_or(default_pivot);
            let rate = m.required_quantity(d, "rate", AngularVelocity, "\"1 deg/s\"");
            let final_angle = m
                .quantity(d, "final_angle", Angle)
                .unwrap_or(std::f64::consts::FRAC_PI_2);
            m.finish(d, &["axis", "pivot", "rate", "start", "final_angle"]);
            Motion::Tilt {
                pivot,
                axis: axis?,
                angular_speed: rate?,
                start,
                final_angle,
            }
        }
    };
    Some(motion)
}
