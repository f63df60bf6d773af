//! The `.vtu` and `.pvd` files read back by independent readers: the Python package `meshio`
//! for the grids and Python's XML parser for the index. Needs `python3` with meshio
//! (`pip install meshio`); without it these tests fail rather than skip.

use std::path::{Path, PathBuf};
use std::process::Command;

use dustsim_core::body::NO_CLUMP;
use dustsim_core::body::clumps::{ClumpArrays, Clumps};
use dustsim_core::body::{Particles, SphereSpec};
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::wall::WallShape;
use dustsim_io::vtk::{CYLINDER_SEGMENTS, PvdIndex, write_particles, write_wall};
use dustsim_testers::scene::{PE, STEEL, pellet_materials};
use serde_json::Value;

/// Prints, for each file named on the command line, its points, cell blocks and point data
/// (every array as rows of components) with the arrays' dtypes.
const READ_WITH_MESHIO: &str = r#"
import json, sys
import meshio
meshes = []
for name in sys.argv[1:]:
    m = meshio.read(name)
    meshes.append({
        "points": m.points.tolist(),
        "cells": [{"type": b.type, "connectivity": b.data.tolist()} for b in m.cells],
        "arrays": {k: v.reshape(len(v), -1).tolist() for k, v in m.point_data.items()},
        "dtypes": {k: str(v.dtype) for k, v in m.point_data.items()},
    })
print(json.dumps(meshes))
"#;

/// Prints the root element's type and the (timestep, file) attributes of each DataSet.
const READ_PVD: &str = r#"
import json, sys
import xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
print(json.dumps({
    "type": root.get("type"),
    "datasets": [[float(d.get("timestep")), d.get("file")] for d in root.iter("DataSet")],
}))
"#;

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dustsim-meshio-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("create the temporary directory");
    dir
}

/// Runs `script` under python3 with `files` as arguments and parses what it prints as JSON.
fn python_json(script: &str, files: &[&Path]) -> Value {
    let probe = Command::new("python3")
        .args(["-c", "import meshio"])
        .output();
    match probe {
        Ok(probe) if probe.status.success() => {}
        Ok(probe) => panic!(
            "python3 cannot import meshio ({}); install it with `pip install meshio`",
            String::from_utf8_lossy(&probe.stderr)
                .lines()
                .last()
                .unwrap_or("")
        ),
        Err(error) => {
            panic!("cannot run python3 ({error}); install Python 3 and then `pip install meshio`")
        }
    }
    let output = Command::new("python3")
        .arg("-c")
        .arg(script)
        .args(files)
        .output()
        .expect("run python3");
    assert!(
        output.status.success(),
        "the Python reader failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("the Python reader prints JSON")
}

/// Every number in a (nested) JSON array, in order.
fn numbers(value: &Value) -> Vec<f64> {
    match value {
        Value::Array(items) => items.iter().flat_map(numbers).collect(),
        Value::Number(n) => vec![n.as_f64().expect("a finite number")],
        other => panic!("expected numbers, found {other}"),
    }
}

fn integers(value: &Value) -> Vec<i64> {
    match value {
        Value::Array(items) => items.iter().flat_map(integers).collect(),
        Value::Number(n) => vec![n.as_i64().expect("an integer")],
        other => panic!("expected integers, found {other}"),
    }
}

fn components(vectors: &[DVec3]) -> Vec<f64> {
    vectors.iter().flat_map(|v| v.to_array()).collect()
}

/// Three spheres whose numbers have no short decimal form, so that any rounding shows.
fn three_spheres() -> Particles {
    let materials = pellet_materials();
    let mut particles = Particles::default();
    let specs = [
        SphereSpec {
            radius: 0.002,
            material: PE,
            position: DVec3::new(0.1, -1.0 / 3.0, 2.5e-7),
            velocity: DVec3::new(0.3, 0.0, -9.81),
            angular_velocity: DVec3::new(1e-20, 2.0, -3.0),
        },
        SphereSpec {
            radius: 1.0 / 700.0,
            material: STEEL,
            position: DVec3::new(-0.0123456789012345, 0.2, 1e-300),
            velocity: DVec3::new(std::f64::consts::PI, 1e10, -0.0),
            angular_velocity: DVec3::ZERO,
        },
        SphereSpec::at_rest(0.0025, PE, DVec3::new(123.456, 7.0, -8.0e-3)),
    ];
    for spec in specs {
        particles.add_sphere(spec, &materials);
    }
    particles
}

#[test]
fn particles_read_back_by_meshio_are_exact() {
    let particles = three_spheres();
    let dir = scratch_dir("particles");
    let plain = dir.join("plain.vtu");
    let clumped = dir.join("clumped.vtu");
    // Two clumps, only their orientations matter here: clump 0 holds sphere 2, clump 1 sphere 1.
    let clumps = Clumps::from_arrays(ClumpArrays {
        position: vec![DVec3::ZERO; 2],
        velocity: vec![DVec3::ZERO; 2],
        orientation: vec![
            DQuat::from_axis_angle(DVec3::Z, 0.7),
            DQuat::from_axis_angle(DVec3::new(0.6, 0.0, 0.8), -2.0),
        ],
        angular_momentum: vec![DVec3::ZERO; 2],
        angular_velocity: vec![DVec3::ZERO; 2],
        inertia: vec![DVec3::ZERO; 2],
        mass: vec![0.0; 2],
        density: vec![0.0; 2],
        force: vec![DVec3::ZERO; 2],
        torque: vec![DVec3::ZERO; 2],
        member_start: vec![0, 1, 2],
        members: vec![2, 1],
    })
    .unwrap();
    write_particles(&plain, &particles, &Clumps::default()).expect("write without clumps");
    let with_clumps = |clump: Vec<u32>| {
        let mut arrays = particles.clone().into_arrays();
        arrays.clump = clump;
        Particles::from_arrays(arrays).unwrap()
    };
    let members = with_clumps(vec![NO_CLUMP, 1, 0]);
    write_particles(&clumped, &members, &clumps).expect("write with clumps");
    let members = with_clumps(vec![2, 1, 0]);
    assert!(
        write_particles(&dir.join("bad.vtu"), &members, &clumps).is_err(),
        "a clump index beyond the clumps is refused"
    );

    let meshes = python_json(READ_WITH_MESHIO, &[&plain, &clumped]);
    for mesh in meshes.as_array().expect("one mesh per file") {
        assert_eq!(numbers(&mesh["points"]), components(particles.positions()));
        assert_eq!(mesh["cells"][0]["type"], "vertex");
        assert_eq!(integers(&mesh["cells"][0]["connectivity"]), [0, 1, 2]);
        let arrays = &mesh["arrays"];
        assert_eq!(
            numbers(&arrays["velocity"]),
            components(particles.velocities())
        );
        assert_eq!(
            numbers(&arrays["angular_velocity"]),
            components(particles.angular_velocities())
        );
        assert_eq!(numbers(&arrays["radius"]), particles.radii());
        assert_eq!(integers(&arrays["particle_id"]), [0, 1, 2]);
        assert_eq!(integers(&arrays["material"]), [0, 1, 0]);
        let speed: Vec<f64> = particles.velocities().iter().map(|v| v.length()).collect();
        assert_eq!(numbers(&arrays["speed"]), speed);
        let dtypes = &mesh["dtypes"];
        assert_eq!(dtypes["particle_id"], "uint64");
        assert_eq!(dtypes["material"], "int32");
        assert_eq!(dtypes["clump_id"], "int64");
    }
    let (plain, clumped) = (&meshes[0]["arrays"], &meshes[1]["arrays"]);
    assert_eq!(integers(&plain["clump_id"]), [-1, -1, -1]);
    assert_eq!(
        numbers(&plain["orientation"]),
        [1.0, 0.0, 0.0, 0.0].repeat(3)
    );
    assert_eq!(integers(&clumped["clump_id"]), [-1, 1, 0]);
    let per_sphere = [
        DQuat::IDENTITY,
        clumps.orientations()[1],
        clumps.orientations()[0],
    ];
    let wxyz: Vec<f64> = per_sphere
        .iter()
        .flat_map(|q| [q.w, q.x, q.y, q.z])
        .collect();
    assert_eq!(numbers(&clumped["orientation"]), wxyz);
    let axes: Vec<f64> = [
        DVec3::ZERO,
        clumps.orientations()[1] * DVec3::X,
        clumps.orientations()[0] * DVec3::X,
    ]
    .iter()
    .flat_map(|a| a.to_array())
    .collect();
    assert_eq!(numbers(&clumped["axis"]), axes);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn walls_read_back_by_meshio_are_triangles_on_the_wall() {
    let dir = scratch_dir("walls");
    let plane_file = dir.join("plane.vtu");
    let cylinder_file = dir.join("drum.vtu");
    let (point, normal) = (DVec3::new(0.0, 0.0, -0.1), DVec3::new(0.0, 0.6, 0.8));
    let plane = WallShape::Plane { point, normal };
    let (base, axis, radius, length) = (DVec3::new(-0.115, 0.0, 0.0), DVec3::X, 0.15, 0.23);
    let drum = WallShape::Cylinder {
        base,
        axis,
        radius,
        length,
        capped: true,
    };
    write_wall(&plane_file, &plane, 0.4).expect("write the plane");
    write_wall(&cylinder_file, &drum, 0.4).expect("write the drum");

    let meshes = python_json(READ_WITH_MESHIO, &[&plane_file, &cylinder_file]);
    let (plane_mesh, drum_mesh) = (&meshes[0], &meshes[1]);
    assert_eq!(plane_mesh["cells"][0]["type"], "triangle");
    assert_eq!(
        integers(&plane_mesh["cells"][0]["connectivity"]).len(),
        2 * 3
    );
    for corner in numbers(&plane_mesh["points"]).chunks(3) {
        let offset = DVec3::from_slice(corner) - point;
        assert!(offset.dot(normal).abs() < 1e-15);
        assert!((offset.length() - 0.2 * 2f64.sqrt()).abs() < 1e-15);
    }
    assert_eq!(drum_mesh["cells"][0]["type"], "triangle");
    let triangles = integers(&drum_mesh["cells"][0]["connectivity"]).len() / 3;
    assert_eq!(triangles, 4 * CYLINDER_SEGMENTS);
    let rims = numbers(&drum_mesh["points"]);
    for p in rims.chunks(3).take(2 * CYLINDER_SEGMENTS) {
        let rel = DVec3::from_slice(p) - base;
        let along = rel.dot(axis);
        assert!(along.abs() < 1e-15 || (along - length).abs() < 1e-15);
        assert!(((rel - along * axis).length() - radius).abs() < 1e-15);
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn pvd_index_is_valid_xml_after_every_step() {
    let dir = scratch_dir("pvd");
    let path = dir.join("particles.pvd");
    let mut index = PvdIndex::new(&path);
    let steps = [(0.0, "particles_0.vtu"), (0.005, "particles_1.vtu")];
    for (count, (time, file)) in steps.into_iter().enumerate() {
        index.add(time, file).expect("add a step");
        let read = python_json(READ_PVD, &[&path]);
        assert_eq!(read["type"], "Collection");
        let datasets = read["datasets"].as_array().expect("DataSet list");
        assert_eq!(datasets.len(), count + 1);
        assert_eq!(datasets[count][0].as_f64(), Some(time));
        assert_eq!(datasets[count][1], file);
    }
    let mut resumed = PvdIndex::open(&path).expect("reopen the index");
    resumed
        .add(0.01, "particles_2.vtu")
        .expect("append after reopening");
    let read = python_json(READ_PVD, &[&path]);
    assert_eq!(read["datasets"].as_array().map(Vec::len), Some(3));
    let _ = std::fs::remove_dir_all(dir);
}
