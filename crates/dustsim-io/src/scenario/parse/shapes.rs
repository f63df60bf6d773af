//! `[shapes.NAME]`: spheres (radius or diameter, spread) and clumps (a named template, a sphere
//! list file or a fitted cylinder; the density convention).

use dustsim_testers::pellets::{TEMPLATE_NAMES, pellet_template};
use std::path::Path;

use dustsim_core::body::clump::{ClumpTemplate, DensityConvention};

use super::common::{material_index, radius_of};
use crate::scenario::diagnostics::Diagnostics;
use crate::scenario::model::{ClumpShape, Shape, ShapeKind, TemplateSource};
use crate::scenario::reader::Node;
use crate::units::Dimension::*;

/// The keys a clump source can be given by.
const CLUMP_SOURCES: [&str; 3] = ["template", "template_file", "cylinder"];

/// The `[shapes.NAME]` sections, in file order; a shape with an error stands in as a sphere.
pub(super) fn read_shapes(
    root: &Node<'_>,
    d: &mut Diagnostics,
    materials: &[&str],
    base_dir: &Path,
) -> Vec<(String, Shape)> {
    let Some(section) = root.child(d, "shapes") else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (name, node) in section.named_children(d) {
        let clump_keys = CLUMP_SOURCES.iter().any(|k| node.has(k));
        let kind = if node.has("kind") {
            node.choice(d, "kind", &["sphere", "clump"])
        } else if clump_keys {
            Some("clump".to_string())
        } else {
            Some("sphere".to_string())
        };
        let material = material_index(&node, d, materials);
        // NOTE: as for materials, a shape with a bad value keeps its name (with a stand-in
        // sphere), so that fills naming it do not report a second, misleading error.
        let kind = match kind.as_deref() {
            Some("clump") => read_clump(&node, d, base_dir),
            _ => {
                if kind.is_some()
                    && let Some(key) = CLUMP_SOURCES.iter().find(|k| node.has(k))
                {
                    d.error(
                        &node.path_of(key),
                        node.value(key).and_then(|f| f.span),
                        "belongs to a clump shape, but kind = \"sphere\"",
                        Some("use kind = \"clump\" (or leave kind out)".into()),
                    );
                }
                read_sphere(&node, d)
            }
        };
        node.finish(
            d,
            &[
                "kind",
                "radius",
                "diameter",
                "radius_spread",
                "material",
                "template",
                "template_file",
                "cylinder",
                "particle_mass",
            ],
        );
        let kind = kind.unwrap_or(ShapeKind::Sphere {
            radius: 1.0,
            radius_spread: 0.0,
        });
        out.push((
            name,
            Shape {
                material: material.unwrap_or(0),
                kind,
            },
        ));
    }
    out
}

/// A sphere shape: radius (or diameter) and radius spread.
fn read_sphere(node: &Node<'_>, d: &mut Diagnostics) -> Option<ShapeKind> {
    for key in ["particle_mass"] {
        if node.has(key) {
            d.error(
                &node.path_of(key),
                node.value(key).and_then(|f| f.span),
                "applies to clumps only",
                Some("a sphere's mass follows from its radius and its material's density".into()),
            );
        }
    }
    let radius = radius_of(node, d, "\"3.8 mm\"");
    let spread = node
        .quantity(d, "radius_spread", Dimensionless)
        .unwrap_or(0.0);
    if !(0.0..1.0).contains(&spread) {
        d.error(
            &node.path_of("radius_spread"),
            node.span.clone(),
            format!("= {spread} is outside [0, 1)"),
            Some("a relative half-width, e.g. 0.05 for +- 5 %".into()),
        );
    }
    Some(ShapeKind::Sphere {
        radius: radius?,
        radius_spread: spread.clamp(0.0, 0.99),
    })
}

/// A clump shape: one template source (`template`, `template_file` or `cylinder`) and the
/// density convention (`particle_mass`, or the material's density).
fn read_clump(node: &Node<'_>, d: &mut Diagnostics, base_dir: &Path) -> Option<ShapeKind> {
    for key in ["radius", "diameter", "radius_spread"] {
        if node.has(key) {
            d.error(
                &node.path_of(key),
                node.value(key).and_then(|f| f.span),
                "applies to spheres only",
                Some("a clump's spheres come from its template".into()),
            );
        }
    }
    let given: Vec<&str> = CLUMP_SOURCES
        .iter()
        .copied()
        .filter(|k| node.has(k))
        .collect();
    let density = if node.has("particle_mass") {
        let mass = node.quantity(d, "particle_mass", Mass)?;
        if mass <= 0.0 {
            d.error(
                &node.path_of("particle_mass"),
                node.value("particle_mass").and_then(|f| f.span),
                format!("= {mass} kg is not positive"),
                Some("the mass of one particle, e.g. \"47 mg\"".into()),
            );
            return None;
        }
        DensityConvention::ParticleMass(mass)
    } else {
        DensityConvention::Material
    };
    let (template, source) = match given.as_slice() {
        [] => {
            node.missing(
                d,
                "template",
                &format!(
                    "add template = \"pellet-4s\" (named: {}), template_file = \"pellet.txt\" (x y z r per line, m) or cylinder = {{ diameter = \"3.7 mm\", length = \"4.54 mm\", spheres = 4 }}",
                    &TEMPLATE_NAMES[..].join(", ")
                ),
            );
            return None;
        }
        ["template"] => {
            let name = node.choice(d, "template", &TEMPLATE_NAMES[..])?;
            let template = pellet_template(&name)?;
            (template, TemplateSource::Named(name))
        }
        ["template_file"] => {
            let file = node.string(d, "template_file")?;
            let path = base_dir.join(&file);
            let found = node.value("template_file");
            let fail = |d: &mut Diagnostics, message: String| {
                d.error(
                    &node.path_of("template_file"),
                    found.as_ref().and_then(|f| f.span.clone()),
                    message,
                    Some("a sphere list: one `x y z r` line per sphere, in metres; # starts a comment".into()),
                );
            };
            let text = match std::fs::read_to_string(&path) {
                Ok(text) => text,
                Err(e) => {
                    fail(
                        d,
                        format!("= \"{file}\" cannot be read ({}): {e}", path.display()),
                    );
                    return None;
                }
            };
            match ClumpTemplate::from_sphere_list(&text) {
                Ok(template) => {
                    let path = path.canonicalize().unwrap_or(path);
                    (template, TemplateSource::File(path))
                }
                Err(e) => {
                    fail(d, format!("= \"{file}\": {e}"));
                    return None;
                }
            }
        }
        ["cylinder"] => {
            let cylinder = node.child(d, "cylinder")?;
            let diameter = cylinder.required_quantity(d, "diameter", Length, "\"3.7 mm\"");
            let length = cylinder.required_quantity(d, "length", Length, "\"4.54 mm\"");
            let spheres = if cylinder.has("spheres") {
                cylinder.count(d, "spheres")
            } else {
                cylinder.missing(
                    d,
                    "spheres",
                    "add spheres = 4 (how many spheres along the axis)",
                );
                None
            };
            cylinder.finish(d, &["diameter", "length", "spheres"]);
            let (diameter, length, spheres) = (diameter?, length?, spheres? as usize);
            match ClumpTemplate::fit_cylinder(diameter, length, spheres) {
                Ok(template) => (
                    template,
                    TemplateSource::Cylinder {
                        diameter,
                        length,
                        spheres,
                    },
                ),
                Err(e) => {
                    d.error(
                        &node.path_of("cylinder"),
                        node.value("cylinder").and_then(|f| f.span),
                        format!("cannot be fitted: {e}"),
                        Some("spheres >= 1, and length >= diameter for 2 or more spheres".into()),
                    );
                    return None;
                }
            }
        }
        several => {
            d.error(
                &node.path_of(several[1]),
                node.value(several[1]).and_then(|f| f.span),
                format!(
                    "is given together with {}: a clump has one template",
                    several[0]
                ),
                Some(format!("keep one of {}", several.join(", "))),
            );
            return None;
        }
    };
    Some(ShapeKind::Clump(Box::new(ClumpShape {
        template,
        source,
        density,
    })))
}
