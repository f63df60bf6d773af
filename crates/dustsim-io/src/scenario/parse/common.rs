//! The small readers the sections share: a positive value, a unit vector, a material's name, a
//! radius given as radius or diameter.

use dustsim_core::math::DVec3;

use crate::scenario::diagnostics::{Diagnostics, closest};
use crate::scenario::reader::Node;
use crate::units::Dimension::*;

/// Errors when `value` is not positive; returns whether it is.
pub(super) fn positive(
    d: &mut Diagnostics,
    node: &Node<'_>,
    key: &str,
    value: f64,
    what: &str,
) -> bool {
    if value > 0.0 {
        return true;
    }
    d.error(
        &node.path_of(key),
        node.value(key).and_then(|f| f.span),
        format!("= {value} is not {what}"),
        None,
    );
    false
}

/// The unit vector `key` (normalised), or `default` when it is not given; errors when it is
/// missing without a default or zero.
pub(super) fn unit_vector(
    node: &Node<'_>,
    d: &mut Diagnostics,
    key: &str,
    default: Option<DVec3>,
) -> Option<DVec3> {
    if !node.has(key) {
        if default.is_none() {
            node.missing(d, key, &format!("add {key} = [x, y, z]"));
        }
        return default;
    }
    let v = node.vector(d, key, Dimensionless)?;
    let n = v.normalize_or_zero();
    if n == DVec3::ZERO {
        d.error(
            &node.path_of(key),
            node.value(key).and_then(|f| f.span),
            "is the zero vector",
            Some("give a direction, e.g. [1, 0, 0]".into()),
        );
        return None;
    }
    Some(n)
}

/// The index of the material named by `material`, with the closest defined name as a hint.
pub(super) fn material_index(
    node: &Node<'_>,
    d: &mut Diagnostics,
    materials: &[&str],
) -> Option<usize> {
    if !node.has("material") {
        node.missing(
            d,
            "material",
            &format!(
                "add material = \"NAME\" (defined: {})",
                materials.join(", ")
            ),
        );
        return None;
    }
    let name = node.string(d, "material")?;
    let k = materials.iter().position(|m| *m == name);
    if k.is_none() {
        let found = node.value("material")?;
        let hint = closest(&name, materials).map_or_else(
            || format!("materials defined: {}", materials.join(", ")),
            |c| format!("did you mean \"{c}\"?"),
        );
        d.error(
            &found.path,
            found.span,
            format!("= \"{name}\" is not a defined material"),
            Some(hint),
        );
    }
    k
}

/// A radius given as `radius` or `diameter` (one of them).
pub(super) fn radius_of(node: &Node<'_>, d: &mut Diagnostics, example: &str) -> Option<f64> {
    let (key, factor) = match (node.has("radius"), node.has("diameter")) {
        (true, true) => {
            let found = node.value("radius");
            d.error(
                &node.path_of("radius"),
                found.and_then(|f| f.span),
                "is given together with diameter",
                Some("give the size once: radius or diameter, not both".into()),
            );
            ("diameter", 0.5)
        }
        (false, true) => ("diameter", 0.5),
        (true, false) => ("radius", 1.0),
        (false, false) => {
            node.missing(
                d,
                "diameter",
                &format!("add diameter = {example} (or radius)"),
            );
            return None;
        }
    };
    let r = node.quantity(d, key, Length)? * factor;
    if r <= 0.0 {
        d.error(
            &node.path_of(key),
            node.value(key).and_then(|f| f.span),
            format!("= {} m is not positive", r / factor),
            Some(format!(
                "a particle's {key} is a positive length, e.g. {key} = {example}"
            )),
        );
        return None;
    }
    Some(r)
}
