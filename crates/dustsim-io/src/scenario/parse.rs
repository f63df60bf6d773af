//! Reading a scenario file: every section, every key, every range, every cross-reference, with
//! all problems collected before anything runs.

use dustsim_core::body::clump::{ClumpTemplate, DensityConvention};
use dustsim_core::material::{InteractionProperties, Material, PairCoefficients};
use dustsim_core::math::DVec3;
use dustsim_core::model::select::{ContactLawChoice, ContactModelChoice, RollingChoice};
use dustsim_core::timestep::{RAYLEIGH_FRACTION_LIMIT, TimeStepChoice, rayleigh_time};
use dustsim_core::wall::{Motion, Wall, WallShape};
use toml_edit::Document;

use super::diagnostics::{Diagnostics, Severity, closest};
use super::model::{
    Amount, ClumpShape, Fill, MeshGeometry, MeshSource, Output, Region, Scenario, Shape, ShapeKind,
    Simulation, TemplateSource,
};
use super::model::{Arrangement, MeshPart};
use super::reader::Node;
use crate::stl::{Placement, read_stl};
use crate::units::Dimension::*;
use dustsim_core::wall::mesh::TriangleMesh;
use dustsim_testers::geometry::{Drum, DrumEnds};
use std::path::Path;
use std::sync::Arc;

/// Parses and validates a scenario whose relative file names (meshes) are relative to the
/// current folder. Returns the scenario and its warnings, or every problem.
pub fn parse(source: &str) -> Result<(Scenario, Diagnostics), Diagnostics> {
    parse_in(source, Path::new("."))
}

/// Parses and validates a scenario whose relative file names are relative to `base_dir`.
pub fn parse_in(source: &str, base_dir: &Path) -> Result<(Scenario, Diagnostics), Diagnostics> {
    let mut d = Diagnostics::default();
    let document = match Document::parse(source) {
        Ok(doc) => doc,
        Err(e) => {
            let message = e.message().to_string();
            d.error(
                "(file)",
                e.span(),
                format!("is not valid TOML: {message}"),
                None,
            );
            return Err(d);
        }
    };
    let root = Node::root(document.as_table());
    let scenario = read(&root, &mut d, base_dir);
    root.finish(
        &mut d,
        &[
            "simulation",
            "materials",
            "interactions",
            "shapes",
            "geometry",
            "fill",
            "output",
        ],
    );
    match scenario {
        Some(s) if !d.has_errors() => Ok((s, d)),
        _ => Err(d),
    }
}

fn read(root: &Node<'_>, d: &mut Diagnostics, base_dir: &Path) -> Option<Scenario> {
    let materials = read_materials(root, d);
    let names: Vec<&str> = materials.iter().map(|(n, _)| n.as_str()).collect();
    let interactions = read_interactions(root, d, &names);
    let shapes = read_shapes(root, d, &names, base_dir);
    let (walls, meshes) = read_geometry(root, d, &names, base_dir);
    let simulation = read_simulation(root, d);
    let shape_names: Vec<&str> = shapes.iter().map(|(n, _)| n.as_str()).collect();
    let fills = read_fills(
        root,
        d,
        &shape_names,
        simulation.as_ref().map_or(1, |s| s.seed),
    );
    let output = read_output(root, d, simulation.as_ref().map_or(1.0, |s| s.duration));
    check_fills(root, d, &fills, &shapes, &materials, &walls, &meshes);
    if let Some(sim) = &simulation {
        check_time_step(root, d, sim, &shapes, &materials);
    }
    let scenario = Scenario {
        simulation: simulation?,
        materials,
        interactions,
        shapes,
        walls,
        meshes,
        fills,
        output: output?,
    };
    Some(scenario)
}

fn read_simulation(root: &Node<'_>, d: &mut Diagnostics) -> Option<Simulation> {
    let Some(sim) = root.child(d, "simulation") else {
        root.missing(
            d,
            "simulation",
            "add a [simulation] section with at least duration = \"1 s\"",
        );
        return None;
    };
    let duration = sim.required_quantity(d, "duration", Time, "\"60 s\"");
    if let Some(t) = duration {
        positive(d, &sim, "duration", t, "a positive time");
    }
    let time_step = read_time_step(&sim, d);
    let gravity = sim
        .vector(d, "gravity", Acceleration)
        .unwrap_or(DVec3::new(0.0, 0.0, -9.81));
    let contact = read_contact(&sim, d);
    let skin = sim.quantity(d, "skin", Length);
    if let Some(s) = skin
        && s < 0.0
    {
        d.error(
            &sim.path_of("skin"),
            sim.span.clone(),
            format!("= {s} m is negative"),
            Some("use a skin >= 0, e.g. a quarter of the radius".into()),
        );
    }
    let expected_impact_speed = sim
        .quantity(d, "expected_impact_speed", Velocity)
        .unwrap_or(1.0);
    let seed = sim.count(d, "seed").unwrap_or(1);
    sim.finish(
        d,
        &[
            "duration",
            "time_step",
            "gravity",
            "contact",
            "skin",
            "expected_impact_speed",
            "seed",
        ],
    );
    Some(Simulation {
        duration: duration?,
        time_step: time_step?,
        gravity,
        contact: contact?,
        skin,
        expected_impact_speed,
        seed,
    })
}

fn read_time_step(sim: &Node<'_>, d: &mut Diagnostics) -> Option<TimeStepChoice> {
    if !sim.has("time_step") {
        return Some(TimeStepChoice::RayleighFraction(0.2));
    }
    let found = sim.value("time_step")?;
    if found.item.is_table_like() {
        let node = sim.child(d, "time_step")?;
        let fraction = node.quantity(d, "rayleigh_fraction", Dimensionless);
        node.finish(d, &["rayleigh_fraction"]);
        let f = fraction?;
        if !(f > 0.0 && f <= 1.0) {
            d.error(
                &node.path_of("rayleigh_fraction"),
                found.span,
                format!("= {f} is outside (0, 1]"),
                Some("0.1-0.4 is usual; 0.2 is the default".into()),
            );
            return None;
        }
        return Some(TimeStepChoice::RayleighFraction(f));
    }
    let dt = sim.quantity(d, "time_step", Time)?;
    if dt <= 0.0 {
        d.error(
            &found.path,
            found.span,
            format!("= {dt} s is not positive"),
            Some("give a time step in s, or { rayleigh_fraction = 0.2 }".into()),
        );
        return None;
    }
    Some(TimeStepChoice::Fixed(dt))
}

fn read_contact(sim: &Node<'_>, d: &mut Diagnostics) -> Option<ContactModelChoice> {
    let default = ContactModelChoice {
        law: ContactLawChoice::HertzMindlin,
        rolling: RollingChoice::default(),
        clip_attractive: false,
    };
    if !sim.has("contact") {
        return Some(default);
    }
    let node = sim.child(d, "contact")?;
    let law_name = node
        .choice(d, "law", &["hertz-mindlin", "linear"])
        .unwrap_or_else(|| "hertz-mindlin".into());
    let rolling = read_rolling(&node, d);
    let clip_attractive = node.boolean(d, "clip_attractive").unwrap_or(false);
    let law = if law_name == "linear" {
        let stiffness = node.quantity(d, "normal_stiffness", Stiffness);
        if stiffness.is_none() && !node.has("normal_stiffness") {
            node.missing(
                d,
                "normal_stiffness",
                "the linear law needs normal_stiffness = \"1e4 N/m\"",
            );
        }
        let ratio = node
            .quantity(d, "tangential_stiffness_ratio", Dimensionless)
            .unwrap_or(2.0 / 7.0);
        let k = stiffness.filter(|k| {
            let ok = *k > 0.0;
            if !ok {
                d.error(
                    &node.path_of("normal_stiffness"),
                    node.span.clone(),
                    format!("= {k} N/m is not positive"),
                    None,
                );
            }
            ok
        })?;
        ContactLawChoice::LinearSpringDashpot {
            normal_stiffness: k,
            tangential_stiffness_ratio: ratio,
        }
    } else {
        ContactLawChoice::HertzMindlin
    };
    let allowed: &[&str] = if law_name == "linear" {
        &[
            "law",
            "rolling",
            "clip_attractive",
            "normal_stiffness",
            "tangential_stiffness_ratio",
        ]
    } else {
        &["law", "rolling", "clip_attractive"]
    };
    node.finish(d, allowed);
    Some(ContactModelChoice {
        law,
        rolling,
        clip_attractive,
    })
}

/// The rolling resistance model named by `contact.rolling` (docs/scenario.md), the default
/// (the source paper's own-spin form) when it is not given or not valid.
///
/// `"cdt"` keeps the meaning it had before the forms were told apart, the relative form with
/// twisting (`"relative"`), so that scenarios and checkpoints written then run as they did; it
/// warns, since LIGGGHTS' `cdt` is `"relative-rolling"`.
fn read_rolling(node: &Node<'_>, d: &mut Diagnostics) -> RollingChoice {
    let names = [
        "own-spin",
        "relative-rolling",
        "relative",
        "epsd",
        "none",
        "cdt",
    ];
    match node.choice(d, "rolling", &names).as_deref() {
        Some("none") => RollingChoice::None,
        Some("relative-rolling") => RollingChoice::RelativeRolling,
        Some("relative") => RollingChoice::Relative,
        Some("epsd") => RollingChoice::ElasticPlasticSpring,
        Some("cdt") => {
            let span = node.value("rolling").and_then(|found| found.span);
            d.warning(
                &node.path_of("rolling"),
                span,
                "= \"cdt\" is read as \"relative\" (constant torque against w_i - w_j, R*, \
                 twisting included), the meaning it had; LIGGGHTS' cdt (twisting removed) is \
                 \"relative-rolling\", the source paper's and EDEM's form \"own-spin\"",
                Some("write rolling = \"relative\" to keep this model without the warning".into()),
            );
            RollingChoice::Relative
        }
        _ => RollingChoice::default(),
    }
}

fn read_materials(root: &Node<'_>, d: &mut Diagnostics) -> Vec<(String, Material)> {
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

fn read_interactions(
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

fn material_index(node: &Node<'_>, d: &mut Diagnostics, materials: &[&str]) -> Option<usize> {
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
fn radius_of(node: &Node<'_>, d: &mut Diagnostics, example: &str) -> Option<f64> {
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

/// The keys a clump source can be given by.
const CLUMP_SOURCES: [&str; 3] = ["template", "template_file", "cylinder"];

fn read_shapes(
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
                    ClumpTemplate::names().join(", ")
                ),
            );
            return None;
        }
        ["template"] => {
            let name = node.choice(d, "template", ClumpTemplate::names())?;
            let template = ClumpTemplate::named(&name)?;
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

fn unit_vector(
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

/// The walls of `[geometry.*]`: analytic walls, and meshes (from STL files or generated drums).
fn read_geometry(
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
            node.choice(d, "kind", &["plane", "cylinder", "mesh", "drum"])
        };
        if kind.is_none() && !node.has("kind") && !node.has("preset") {
            node.missing(d, "kind", "add kind = \"plane\", \"cylinder\", \"mesh\" or \"drum\" (or preset = \"en15051\")");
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
            _ => None,
        };
        let default_pivot = match &shape {
            Some(Geometry::Analytic(WallShape::Cylinder { base, .. })) => *base,
            Some(Geometry::Analytic(WallShape::Plane { point, .. })) => *point,
            Some(Geometry::Mesh(MeshSource::Drum { base, .. }, _)) => *base,
            _ => DVec3::ZERO,
        };
        let motion = read_motion(&node, d, default_pivot);
        node.finish(d, &allowed);
        match (shape, material, motion) {
            (Some(Geometry::Analytic(shape)), Some(material), Some(motion)) => {
                walls.push((name, Wall::new(shape, material as u32, motion)))
            }
            (Some(Geometry::Mesh(source, parts)), Some(material), Some(motion)) => {
                for (part, mesh) in parts {
                    let wall_name = if part == MeshPart::DrumLifters {
                        format!("{name}-vanes")
                    } else {
                        name.clone()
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
type NamedWalls = Vec<(String, Wall)>;
/// Mesh walls by name.
type NamedMeshes = Vec<(String, MeshGeometry)>;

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
    let parts = drum.shell_mesh().and_then(moved).and_then(|shell| {
        let mut parts = vec![(MeshPart::DrumShell, shell)];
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

fn read_fills(root: &Node<'_>, d: &mut Diagnostics, shapes: &[&str], seed: u64) -> Vec<Fill> {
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
        let region = read_region(&node, d);
        let velocity = node.vector(d, "velocity", Velocity).unwrap_or(DVec3::ZERO);
        let fill_seed = node
            .count(d, "seed")
            .unwrap_or(seed.wrapping_add(k as u64 * 7919));
        let arrangement = match node
            .choice(d, "arrangement", &["random", "lattice"])
            .as_deref()
        {
            Some("lattice") => Arrangement::Lattice,
            _ => Arrangement::Random,
        };
        node.finish(
            d,
            &[
                "shape",
                "count",
                "mass",
                "bulk_volume",
                "bulk_density",
                "region",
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
            });
        }
    }
    out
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

fn read_region(node: &Node<'_>, d: &mut Diagnostics) -> Option<Region> {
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

fn read_output(root: &Node<'_>, d: &mut Diagnostics, duration: f64) -> Option<Output> {
    let default = Output {
        vtk_every: Some(duration / 100.0),
        csv_every: duration / 1000.0,
        checkpoint_every: Some(duration / 10.0),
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
    node.finish(d, &["vtk_every", "csv_every", "checkpoint_every"]);
    Some(Output {
        vtk_every: vtk,
        csv_every: csv,
        checkpoint_every: checkpoint,
    })
}

/// Errors when `value` is not positive; returns whether it is.
fn positive(d: &mut Diagnostics, node: &Node<'_>, key: &str, value: f64, what: &str) -> bool {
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

/// The time step against the Rayleigh time of the smallest particle: an error above the Rayleigh
/// time, a warning above the usual limit.
fn check_time_step(
    root: &Node<'_>,
    d: &mut Diagnostics,
    sim: &Simulation,
    shapes: &[(String, Shape)],
    materials: &[(String, Material)],
) {
    let TimeStepChoice::Fixed(dt) = sim.time_step else {
        return;
    };
    let rayleigh = shapes
        .iter()
        .filter(|(_, shape)| shape.material < materials.len())
        .map(|(_, shape)| {
            let m = &materials[shape.material].1;
            rayleigh_time(
                shape.min_radius(),
                shape.density(m.density),
                m.shear_modulus,
                m.poisson_ratio,
            )
        })
        .fold(f64::INFINITY, f64::min);
    if !rayleigh.is_finite() {
        return;
    }
    let span = root
        .child(&mut Diagnostics::default(), "simulation")
        .and_then(|n| n.value("time_step"))
        .and_then(|f| f.span);
    let fraction = dt / rayleigh;
    let hint = Some(format!(
        "use time_step = {{ rayleigh_fraction = 0.2 }} or at most \"{:.3e} s\"",
        RAYLEIGH_FRACTION_LIMIT * rayleigh
    ));
    let message = format!(
        "= {dt:.3e} s is {:.0} % of the Rayleigh time ({rayleigh:.3e} s)",
        100.0 * fraction
    );
    if fraction > 1.0 {
        d.error(
            "simulation.time_step",
            span,
            format!("{message}: above the stable limit"),
            hint,
        );
    } else if fraction > RAYLEIGH_FRACTION_LIMIT {
        d.warning(
            "simulation.time_step",
            span,
            format!(
                "{message}; stay below {:.0} %",
                100.0 * RAYLEIGH_FRACTION_LIMIT
            ),
            hint,
        );
    }
}

/// Each fill's region must lie inside the walls, and its particles must fit in it.
fn check_fills(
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
            .and_then(|n| n.value("region"))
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
                    .find(|x| !inside(&shape, *x))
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
                .find(|x| !inside(&wall.shape, *x))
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

/// Whether `x` is on the particle side of a wall (in front of a plane; inside a cylinder).
fn inside(shape: &WallShape, x: DVec3) -> bool {
    match *shape {
        WallShape::Plane { point, normal } => (x - point).dot(normal) >= 0.0,
        WallShape::Cylinder {
            base,
            axis,
            radius,
            length,
            capped,
        } => {
            let rel = x - base;
            let s = rel.dot(axis);
            let rho = (rel - s * axis).length();
            rho <= radius * (1.0 + 1e-12) && (!capped || (s >= 0.0 && s <= length))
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

/// The effective Young's modulus of a pair, for the time-step report.
pub fn effective_modulus(a: &Material, b: &Material) -> f64 {
    let i = InteractionProperties {
        restitution: 1.0,
        friction: 0.0,
        rolling_friction: 0.0,
    };
    PairCoefficients::new(a, b, &i).effective_youngs_modulus
}
