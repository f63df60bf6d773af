//! `[materials.NAME]` and `[[interactions]]`: the materials by name, and one interaction per pair
//! of materials (every pair must have one, none twice).

use dustsim_core::material::{InteractionProperties, Material};

use crate::scenario::diagnostics::{Diagnostics, closest};
use crate::scenario::reader::Node;
use crate::units::Dimension::*;

use super::common::positive;

/// The `[materials.NAME]` sections, in file order.
pub(super) fn read_materials(root: &Node<'_>, d: &mut Diagnostics) -> Vec<(String, Material)> {
    let Some(section) = root.child(d, "materials") else {
        root.missing(
            d,
            "materials",
            "add a [materials.NAME] section with density, poisson_ratio and shear_modulus",
        );
        return Vec::new();
    };
    let mut out = Vec::new();
    for (name, node) in section.named_children(d) {
        let density = node.required_quantity(d, "density", Density, "\"950 kg/m^3\"");
        let poisson = node.required_quantity(d, "poisson_ratio", Dimensionless, "0.4");
        let shear = if node.has("youngs_modulus") && !node.has("shear_modulus") {
            let e = node.quantity(d, "youngs_modulus", Pressure);
            e.zip(poisson).map(|(e, v)| e / (2.0 * (1.0 + v)))
        } else {
            node.required_quantity(
                d,
                "shear_modulus",
                Pressure,
                "\"1e7 Pa\" (or youngs_modulus)",
            )
        };
        node.finish(
            d,
            &[
                "density",
                "poisson_ratio",
                "shear_modulus",
                "youngs_modulus",
            ],
        );
        if let Some(v) = poisson
            && !(0.0..0.5).contains(&v)
        {
            d.error(
                &node.path_of("poisson_ratio"),
                node.value("poisson_ratio").and_then(|f| f.span),
                format!("= {v} is outside [0, 0.5)"),
                Some("most solids lie in 0.2-0.45".into()),
            );
        }
        if let Some(rho) = density {
            positive(d, &node, "density", rho, "a positive density");
        }
        if let Some(g) = shear {
            positive(d, &node, "shear_modulus", g, "a positive modulus");
        }
        // NOTE: a material with a bad value keeps its name (with placeholder values; the scenario
        // will not run), so that references to it do not report a second, misleading problem.
        let material = Material {
            density: density.unwrap_or(1.0),
            poisson_ratio: poisson.unwrap_or(0.0),
            shear_modulus: shear.unwrap_or(1.0),
        };
        out.push((name, material));
    }
    section.finish(d, &[]);
    out
}

/// Where something is in the file, when known.
type Span = Option<std::ops::Range<usize>>;

/// The `[[interactions]]` entries as (material, material, properties); errors for a pair given
/// twice and for every pair of `materials` without an entry.
pub(super) fn read_interactions(
    root: &Node<'_>,
    d: &mut Diagnostics,
    materials: &[&str],
) -> Vec<(usize, usize, InteractionProperties)> {
    let mut out = Vec::new();
    let mut seen: Vec<(usize, usize, Span)> = Vec::new();
    for node in root.children(d, "interactions") {
        let pair = node.value("pair").and_then(|found| {
            let names: Option<Vec<String>> = found
                .item
                .as_array()
                .filter(|a| a.len() == 2)
                .and_then(|a| a.iter().map(|v| v.as_str().map(str::to_string)).collect());
            let Some(names) = names else {
                d.error(
                    &found.path,
                    found.span.clone(),
                    format!("= {} is not a pair of material names", found.text()),
                    Some("write pair = [\"pe\", \"steel\"]".into()),
                );
                return None;
            };
            let index = |n: &str, d: &mut Diagnostics| {
                let k = materials.iter().position(|m| *m == n);
                if k.is_none() {
                    let hint = closest(n, materials).map_or_else(
                        || format!("materials defined: {}", materials.join(", ")),
                        |c| format!("did you mean \"{c}\"?"),
                    );
                    d.error(
                        &found.path,
                        found.span.clone(),
                        format!("names material \"{n}\", which is not defined"),
                        Some(hint),
                    );
                }
                k
            };
            let a = index(&names[0], d);
            let b = index(&names[1], d);
            a.zip(b)
        });
        if !node.has("pair") {
            node.missing(d, "pair", "add pair = [\"a\", \"b\"] naming two materials");
        }
        let restitution = node.required_quantity(d, "restitution", Dimensionless, "0.5");
        let friction = node.required_quantity(d, "friction", Dimensionless, "0.3");
        let rolling_friction = node
            .quantity(d, "rolling_friction", Dimensionless)
            .unwrap_or(0.0);
        node.finish(d, &["pair", "restitution", "friction", "rolling_friction"]);
        if let Some(e) = restitution
            && !(e > 0.0 && e <= 1.0)
        {
            d.error(
                &node.path_of("restitution"),
                node.value("restitution").and_then(|f| f.span),
                format!("= {e} is outside (0, 1]"),
                Some("a coefficient of restitution lies between 0 (exclusive) and 1".into()),
            );
        }
        for (key, value) in [
            ("friction", friction),
            ("rolling_friction", Some(rolling_friction)),
        ] {
            if let Some(v) = value
                && v < 0.0
            {
                d.error(
                    &node.path_of(key),
                    node.value(key).and_then(|f| f.span),
                    format!("= {v} is negative"),
                    Some(format!("{key} must be >= 0")),
                );
            }
        }
        let pair_span = node.value("pair").and_then(|f| f.span);
        if let Some((a, b)) = pair {
            let same = |&(x, y, _): &(usize, usize, Span)| (x, y) == (a, b) || (y, x) == (a, b);
            if let Some((_, _, first_span)) = seen.iter().find(|e| same(e)).cloned() {
                d.error_with_note(
                    &node.path_of("pair"),
                    pair_span.clone(),
                    format!(
                        "= [\"{}\", \"{}\"] is given twice",
                        materials[a], materials[b]
                    ),
                    Some("keep one [[interactions]] entry per pair of materials".into()),
                    first_span,
                    "the first entry for this pair is here",
                );
                continue;
            }
            seen.push((a, b, pair_span));
        }
        if let (Some((a, b)), Some(restitution), Some(friction)) = (pair, restitution, friction) {
            out.push((
                a,
                b,
                InteractionProperties {
                    restitution,
                    friction,
                    rolling_friction,
                },
            ));
        }
    }
    for a in 0..materials.len() {
        for b in a..materials.len() {
            if !out
                .iter()
                .any(|&(x, y, _)| (x, y) == (a, b) || (y, x) == (a, b))
            {
                d.error(
                    "interactions",
                    None,
                    format!(
                        "no interaction for the pair (\"{}\", \"{}\")",
                        materials[a], materials[b]
                    ),
                    Some(format!(
                        "add [[interactions]] with pair = [\"{}\", \"{}\"], restitution, friction",
                        materials[a], materials[b]
                    )),
                );
            }
        }
    }
    out
}
