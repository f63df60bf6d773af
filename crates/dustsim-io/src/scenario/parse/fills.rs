//! `[[fill]]`: the shape, the amount (count, mass or bulk volume), the region (box or cylinder,
//! or a named placement in the tester's drum), velocity, seed and arrangement; and the fills
//! against the geometry (inside the walls, room for their particles).

use dustsim_core::material::Material;
use dustsim_core::math::DVec3;
use dustsim_core::wall::{Wall, WallShape};

use super::common::{positive, radius_of, unit_vector};
use crate::scenario::diagnostics::{Diagnostics, Severity, closest};
use crate::scenario::model::{
    Amount, Arrangement, Fill, MeshGeometry, MeshPart, MeshSource, Region, Shape, Tester,
};
use crate::scenario::reader::Node;
use crate::units::Dimension::*;
use dustsim_testers::placement::{DrumFrame, SamplePlacement, region_box};

/// What the fills are read against: the shapes and materials (a placement's size follows from
/// the amount) and the tester's drum (placements).
pub(super) struct FillContext<'a> {
    /// The shapes by name.
    pub shapes: &'a [(String, Shape)],
    /// The materials by name.
    pub materials: &'a [(String, Material)],
    /// The drum tester, if any.
    pub tester: Option<&'a Tester>,
}

/// The share of a region random insertion fills at most, and how much room a placement leaves
/// beyond that, so that insertion never struggles.
const PLACEMENT_ROOM: f64 = 2.0;

/// The `[[fill]]` entries; a fill without a valid shape, amount or region is left out (its
/// problems are reported). `seed` is the simulation's seed, from which each fill's default
/// seed follows.
pub(super) fn read_fills(
    root: &Node<'_>,
    d: &mut Diagnostics,
    context: &FillContext<'_>,
    seed: u64,
) -> Vec<Fill> {
    let shape_list: Vec<&str> = context.shapes.iter().map(|(n, _)| n.as_str()).collect();
    let shapes = shape_list.as_slice();
    let mut out = Vec::new();
    for (k, node) in root.children(d, "fill").into_iter().enumerate() {
        let shape = if node.has("shape") {
            node.string(d, "shape").and_then(|name| {
                let found = node.value("shape");
                let index = shapes.iter().position(|s| *s == name);
                if index.is_none() {
                    let hint = closest(&name, shapes).map_or_else(
                        || format!("shapes defined: {}", shapes.join(", ")),
                        |c| format!("did you mean \"{c}\"?"),
                    );
                    d.error(
                        &node.path_of("shape"),
                        found.and_then(|f| f.span),
                        format!("= \"{name}\" is not a defined shape"),
                        Some(hint),
                    );
                }
                index
            })
        } else {
            node.missing(
                d,
                "shape",
                "add shape = \"NAME\" naming a [shapes.NAME] section",
            );
            None
        };
        let amount = read_amount(&node, d);
        let arrangement = match node
            .choice(d, "arrangement", &["random", "lattice"])
            .as_deref()
        {
            Some("lattice") => Arrangement::Lattice,
            _ => Arrangement::Random,
        };
        let placement = node
            .has("placement")
            .then(|| {
                node.choice(d, "placement", &SamplePlacement::ALL.map(|p| p.name()))
                    .and_then(|n| SamplePlacement::from_name(&n))
            })
            .flatten();
        let region = match (node.has("placement"), node.has("region")) {
            (true, true) => {
                d.error(
                    &node.path_of("placement"),
                    node.value("placement").and_then(|f| f.span),
                    "and region are both given",
                    Some("give placement = \"front\" (a named location in the tester's drum) or a region".into()),
                );
                None
            }
            (true, false) => placement
                .zip(shape)
                .zip(amount)
                .and_then(|((p, shape), amount)| {
                    placement_region(&node, d, context, p, shape, amount, arrangement)
                }),
            _ => read_region(&node, d),
        };
        let velocity = node.vector(d, "velocity", Velocity).unwrap_or(DVec3::ZERO);
        let fill_seed = node
            .count(d, "seed")
            .unwrap_or(seed.wrapping_add(k as u64 * 7919));
        node.finish(
            d,
            &[
                "shape",
                "count",
                "mass",
                "bulk_volume",
                "bulk_density",
                "region",
                "placement",
                "velocity",
                "seed",
                "arrangement",
            ],
        );
        if let (Some(shape), Some(amount), Some(region)) = (shape, amount, region) {
            out.push(Fill {
                shape,
                amount,
                region,
                velocity,
                seed: fill_seed,
                arrangement,
                placement,
            });
        }
    }
    out
}

/// The region of a named placement in the tester's drum, sized for the fill.
fn placement_region(
    node: &Node<'_>,
    d: &mut Diagnostics,
    context: &FillContext<'_>,
    placement: SamplePlacement,
    shape: usize,
    amount: Amount,
    arrangement: Arrangement,
) -> Option<Region> {
    let span = node.value("placement").and_then(|f| f.span);
    let Some(tester) = context.tester else {
        d.error(
            &node.path_of("placement"),
            span,
            format!(
                "= \"{}\" is a place in a drum, but the scenario has no [tester] naming one",
                placement.name()
            ),
            Some(
                "add [tester] with drum = \"NAME\" (the [geometry.NAME] drum), or give a region"
                    .into(),
            ),
        );
        return None;
    };
    let (_, shape) = &context.shapes[shape];
    let material = &context.materials.get(shape.material)?.1;
    let probe = Fill {
        shape: 0,
        amount,
        region: Region::Box {
            min: DVec3::ZERO,
            max: DVec3::ONE,
        },
        velocity: DVec3::ZERO,
        seed: 0,
        arrangement,
        placement: None,
    };
    let solid = match arrangement {
        Arrangement::Random => 0.3,
        Arrangement::Lattice => 0.5,
    };
    let volume =
        PLACEMENT_ROOM * particle_count(&probe, shape, material) as f64 * shape.mean_volume()
            / solid;
    let spec = &tester.drum;
    let frame = DrumFrame {
        origin: DVec3::from_array(spec.origin),
        axis: DVec3::from_array(spec.axis),
        down: DVec3::from_array(spec.down),
        radius: spec.radius,
        length: spec.length,
    };
    match region_box(&frame, placement, volume, 2.0 * shape.bounding_radius()) {
        Some((min, max)) => Some(Region::Box { min, max }),
        None => {
            d.error(
                &node.path_of("placement"),
                span,
                format!(
                    "= \"{}\" cannot be placed in geometry.{}: the drum's axis (or its bottom) does not lie along a coordinate axis, or the drum is too small for {:.3e} m^3 of loose sample",
                    placement.name(),
                    tester.geometry,
                    volume
                ),
                Some("give a region instead".into()),
            );
            None
        }
    }
}

fn read_amount(node: &Node<'_>, d: &mut Diagnostics) -> Option<Amount> {
    let given: Vec<&str> = ["count", "mass", "bulk_volume"]
        .into_iter()
        .filter(|k| node.has(k))
        .collect();
    if given.len() != 1 {
        d.error(
            &node.path,
            node.span.clone(),
            format!(
                "must give exactly one of count, mass, bulk_volume (found {})",
                given.len()
            ),
            Some(
                "e.g. count = 400, or bulk_volume = \"35 cm^3\" with bulk_density = \"560 kg/m^3\""
                    .into(),
            ),
        );
        return None;
    }
    match given[0] {
        "count" => node.count(d, "count").map(Amount::Count),
        "mass" => {
            let m = node.quantity(d, "mass", Mass)?;
            positive(d, node, "mass", m, "a positive mass").then_some(Amount::Mass(m))
        }
        _ => {
            let volume = node.quantity(d, "bulk_volume", Volume);
            let bulk_density = node.required_quantity(d, "bulk_density", Density, "\"560 kg/m^3\"");
            let (volume, bulk_density) = (volume?, bulk_density?);
            (positive(d, node, "bulk_volume", volume, "a positive volume")
                && positive(d, node, "bulk_density", bulk_density, "a positive density"))
            .then_some(Amount::BulkVolume {
                volume,
                bulk_density,
            })
        }
    }
}

pub(super) fn read_region(node: &Node<'_>, d: &mut Diagnostics) -> Option<Region> {
    if !node.has("region") {
        node.missing(
            d,
            "region",
            "add region = { box = { min = [x, y, z], max = [x, y, z] } }",
        );
        return None;
    }
    let r = node.child(d, "region")?;
    let region = region_shape(&r, d);
    r.finish(d, &["box", "cylinder"]);
    region
}

fn region_shape(r: &Node<'_>, d: &mut Diagnostics) -> Option<Region> {
    if let Some(b) = r.has("box").then(|| r.child(d, "box")).flatten() {
        let min = b.vector(d, "min", Length);
        let max = b.vector(d, "max", Length);
        b.finish(d, &["min", "max"]);
        let (min, max) = (min?, max?);
        if !(max.x > min.x && max.y > min.y && max.z > min.z) {
            d.error(
                &b.path,
                b.span.clone(),
                format!("max {max} is not above min {min} on every axis"),
                None,
            );
            return None;
        }
        return Some(Region::Box { min, max });
    }
    if let Some(c) = r.has("cylinder").then(|| r.child(d, "cylinder")).flatten() {
        let base = c.vector(d, "base", Length).unwrap_or(DVec3::ZERO);
        let axis = unit_vector(&c, d, "axis", None);
        let radius = radius_of(&c, d, "\"50 mm\"");
        let length = c.required_quantity(d, "length", Length, "\"100 mm\"");
        c.finish(d, &["base", "axis", "radius", "diameter", "length"]);
        return Some(Region::Cylinder {
            base,
            axis: axis?,
            radius: radius?,
            length: length?,
        });
    }
    d.error(
        &r.path,
        r.span.clone(),
        "must hold box or cylinder",
        Some("region = { box = { min = [...], max = [...] } }".into()),
    );
    None
}

/// Each fill's region must lie inside the walls, and its particles must fit in it.
pub(super) fn check_fills(
    root: &Node<'_>,
    d: &mut Diagnostics,
    fills: &[Fill],
    shapes: &[(String, Shape)],
    materials: &[(String, Material)],
    walls: &[(String, Wall)],
    meshes: &[(String, MeshGeometry)],
) {
    let fill_nodes = root.children(&mut Diagnostics::default(), "fill");
    for (k, fill) in fills.iter().enumerate() {
        let path = format!("fill[{k}]");
        let span = fill_nodes
            .get(k)
            .and_then(|n| n.value("region").or_else(|| n.value("placement")))
            .and_then(|f| f.span);
        let (shape_name, shape) = &shapes[fill.shape];
        // A shape with an error is a stand-in: checking a fill of it would report a second,
        // misleading problem.
        let shape_path = format!("shapes.{shape_name}");
        if d.problems.iter().any(|p| {
            p.severity == Severity::Error
                && (p.path == shape_path || p.path.starts_with(&format!("{shape_path}.")))
        }) {
            continue;
        }
        let Some((_, material)) = materials.get(shape.material) else {
            continue;
        };
        let count = particle_count(fill, shape, material);
        // Random insertion without overlap fills at most about a third of a region's volume.
        let solid = match fill.arrangement {
            Arrangement::Random => 0.3,
            Arrangement::Lattice => 0.5,
        };
        let needed = count as f64 * shape.mean_volume() / solid;
        if needed > fill.region.volume() {
            d.error(&format!("{path}.region"), span.clone(), format!("holds {:.3e} m^3, but {count} particles need about {needed:.3e} m^3 to be placed without overlap ({:.0} % of the region solid)", fill.region.volume(), 100.0 * solid), Some("enlarge the region (they settle afterwards), use arrangement = \"lattice\", or reduce the amount".into()));
        }
        for (name, mesh) in meshes {
            // A drum is a closed cylinder: the region must lie inside it. (A mesh from a file is
            // not checked: its inside is not known.)
            if let (MeshSource::Drum { drum, base }, MeshPart::DrumShell) =
                (&mesh.source, mesh.part)
            {
                let shape = WallShape::Cylinder {
                    base: *base,
                    axis: DVec3::X,
                    radius: 0.5 * drum.inner_diameter,
                    length: drum.length,
                    capped: true,
                };
                if let Some(point) = fill
                    .region
                    .outline()
                    .into_iter()
                    .find(|x| !shape.contains(*x))
                {
                    d.error(
                        &format!("{path}.region"),
                        span.clone(),
                        format!("reaches outside geometry.{name} (at {point} m)"),
                        Some(format!("keep the region inside geometry.{name}")),
                    );
                }
            }
        }
        for (name, wall) in walls {
            if let Some(point) = fill
                .region
                .outline()
                .into_iter()
                .find(|x| !wall.shape.contains(*x))
            {
                d.error(
                    &format!("{path}.region"),
                    span.clone(),
                    format!("reaches outside geometry.{name} (at {point} m)"),
                    Some(format!("keep the region inside geometry.{name}")),
                );
            }
        }
    }
}

/// The number of particles a fill creates.
pub fn particle_count(fill: &Fill, shape: &Shape, material: &Material) -> u64 {
    let particle_mass = shape.mean_mass(material.density);
    match fill.amount {
        Amount::Count(n) => n,
        Amount::Mass(m) => (m / particle_mass).round() as u64,
        Amount::BulkVolume {
            volume,
            bulk_density,
        } => (volume * bulk_density / particle_mass).round() as u64,
    }
}
