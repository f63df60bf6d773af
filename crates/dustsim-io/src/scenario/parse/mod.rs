//! Reading a scenario file: every section, every key, every range, every cross-reference, with
//! all problems collected before anything runs.
//!
//! One module per section, each with its checks beside it: `simulation` (the time step, the
//! contact model, the time step against the Rayleigh time), `materials` (materials and
//! interactions), `shapes` (spheres and clumps), `geometry` (analytic walls, meshes from files,
//! drums, motions), `fills` (amounts, regions, the fills against the geometry) and `output`;
//! `common` holds the small readers they share.

mod calibration;
mod common;
mod fills;
mod geometry;
mod materials;
mod output;
mod removals;
mod shapes;
mod simulation;
mod tester;

use std::path::Path;

use toml_edit::Document;

use super::diagnostics::Diagnostics;
use super::model::Scenario;
use super::reader::Node;

pub use fills::particle_count;
pub use simulation::effective_modulus;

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
            "tester",
            "remove",
            "calibration",
        ],
    );
    match scenario {
        Some(s) if !d.has_errors() => Ok((s, d)),
        _ => Err(d),
    }
}

fn read(root: &Node<'_>, d: &mut Diagnostics, base_dir: &Path) -> Option<Scenario> {
    let materials = materials::read_materials(root, d);
    let names: Vec<&str> = materials.iter().map(|(n, _)| n.as_str()).collect();
    let interactions = materials::read_interactions(root, d, &names);
    let shapes = shapes::read_shapes(root, d, &names, base_dir);
    let (walls, meshes) = geometry::read_geometry(root, d, &names, base_dir);
    let simulation = simulation::read_simulation(root, d);
    let tester = tester::read_tester(
        root,
        d,
        &walls,
        &meshes,
        simulation.as_ref().map(|s| s.gravity),
    );
    let fills = fills::read_fills(
        root,
        d,
        &fills::FillContext {
            shapes: &shapes,
            materials: &materials,
            tester: tester.as_ref(),
        },
        simulation.as_ref().map_or(1, |s| s.seed),
    );
    let output = output::read_output(
        root,
        d,
        simulation.as_ref().map_or(1.0, |s| s.duration),
        root.has("tester") || root.has("calibration"),
    );
    let removals = removals::read_removals(
        root,
        d,
        simulation.as_ref().map_or(f64::INFINITY, |s| s.duration),
        simulation.as_ref().map(|s| s.gravity),
    );
    let calibration = calibration::read_calibration(
        root,
        d,
        &calibration::Context {
            walls: &walls,
            meshes: &meshes,
            shapes: &shapes,
            removals: &removals,
        },
        simulation.as_ref().map(|s| s.gravity),
        simulation.as_ref().map_or(1, |s| s.seed),
    );
    fills::check_fills(root, d, &fills, &shapes, &materials, &walls, &meshes);
    if let Some(sim) = &simulation {
        simulation::check_time_step(root, d, sim, &shapes, &materials);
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
        tester,
        removals,
        calibration,
    };
    Some(scenario)
}
