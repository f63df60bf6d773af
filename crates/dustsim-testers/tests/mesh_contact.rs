//! Contact with triangle-mesh walls, against the analytic walls.
//! 1. A sphere pressed onto a flat square of 2 and of 2 000 triangles feels the same force as on
//!    the analytic plane (relative difference below 1e-9), on a face, an edge or a vertex.
//! 2. A sphere rolling and one sliding across many triangle edges follow the analytic-plane
//!    trajectory within 1e-6 relative (no impulses at edges).
//! 3. A sphere in the concave corner between the floor and a vane is pushed by both faces; a
//!    sphere on a vane's convex top edge gets one contact.
//! 4. A sphere rolling in a rotating mesh drum, without slip: its contact point moves with the
//!    wall's surface velocity (1 %).
//! 5. The same drum as an analytic cylinder and as a fine mesh: 200 spheres give the same bed
//!    motion (centre-of-mass angle averaged over the second revolution within 2 degrees).
//! 6. Every triangle a sphere touches is in its triangle list: in a fast lifter drum, and for a
//!    sphere that turns back after a check of the lists far from where the pair list was built.

use std::sync::Arc;

use dustsim_core::body::SphereSpec;
use dustsim_core::geometry::sphere_triangle::closest_point_on_triangle;
use dustsim_core::material::{InteractionProperties, MaterialId, MaterialTable};
use dustsim_core::math::DVec3;
use dustsim_core::model::law::{ContactLaw, ForceLaw};
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::ElasticPlasticSpringDashpot;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::random::SplitMix64;
use dustsim_core::timestep::TimeStepChoice;
use dustsim_core::wall::mesh::TriangleMesh;
use dustsim_core::wall::{DroppedContacts, MeshWall, Motion, Wall, WallShape};
use dustsim_testers::geometry::{Drum, DrumEnds, plate};
use dustsim_testers::scene::{POLYETHYLENE, lattice};
use dustsim_validation::hertz_mindlin;

const R: f64 = 1.9e-3;

fn materials(friction: f64, rolling_friction: f64) -> MaterialTable {
    let i = InteractionProperties {
        restitution: 0.5,
        friction,
        rolling_friction,
    };
    MaterialTable::new(vec![POLYETHYLENE], &[(MaterialId(0), MaterialId(0), i)]).unwrap()
}

fn settings(gravity: DVec3) -> WorldSettings {
    WorldSettings {
        gravity,
        time_step: TimeStepChoice::RayleighFraction(0.1),
        skin: None,
        expected_impact_speed: 0.5,
    }
}

fn floor_plane() -> Wall {
    Wall::new(
        WallShape::Plane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        },
        MaterialId(0),
        Motion::Fixed,
    )
}

/// A square of side 0.1 m centred on the origin in z = 0 with `nu` x `nv` cells.
fn floor_mesh(nu: usize, nv: usize) -> MeshWall {
    let mesh = plate(
        DVec3::new(-0.05, -0.05, 0.0),
        DVec3::X * 0.1,
        DVec3::Y * 0.1,
        nu,
        nv,
    )
    .unwrap();
    MeshWall::new(Arc::new(mesh), MaterialId(0), Motion::Fixed)
}

fn world_with<L: ForceLaw>(
    law: L,
    friction: f64,
    gravity: DVec3,
    floor: Option<MeshWall>,
) -> World<L> {
    let mut world = World::new(materials(friction, 0.0), law, settings(gravity)).unwrap();
    match floor {
        Some(mesh) => {
            world.add_mesh(mesh).unwrap();
        }
        None => {
            world.add_wall(floor_plane()).unwrap();
        }
    }
    world
}

#[test]
fn pressed_sphere_feels_the_plane_force_on_face_edge_and_vertex() {
    // Positions over a 2 x 1 grid cell (2 triangles) and over a 50 x 20 grid (2 000 triangles):
    // inside a face, on an edge, on a vertex, on the diagonal.
    let spots = [
        (0.013, 0.021),
        (0.0, 0.017),
        (0.0, 0.0),
        (0.01, 0.01),
        (0.002, 0.005),
        (-0.05 + 1e-3, 0.0),
    ];
    for (nu, nv) in [(1, 1), (50, 20)] {
        for &(x, y) in &spots {
            let position = DVec3::new(x, y, R * 0.999);
            let mut spec = SphereSpec::at_rest(R, MaterialId(0), position);
            spec.velocity = DVec3::new(0.01, -0.02, -0.003);
            spec.angular_velocity = DVec3::new(1.0, 2.0, 3.0);
            let mut plane = world_with(hertz_mindlin(false), 0.3, DVec3::ZERO, None);
            let mut mesh = world_with(
                hertz_mindlin(false),
                0.3,
                DVec3::ZERO,
                Some(floor_mesh(nu, nv)),
            );
            plane.add_sphere(spec).unwrap();
            mesh.add_sphere(spec).unwrap();
            plane.prepare().unwrap();
            mesh.prepare().unwrap();
            let (fp, fm) = (plane.particles().forces()[0], mesh.particles().forces()[0]);
            let (tp, tm) = (
                plane.particles().torques()[0],
                mesh.particles().torques()[0],
            );
            assert!(fp.length() > 0.0);
            assert!(
                (fp - fm).length() <= 1e-9 * fp.length(),
                "{nu}x{nv} at ({x}, {y}): {fp} vs {fm}"
            );
            assert!(
                (tp - tm).length() <= 1e-9 * tp.length(),
                "{nu}x{nv} at ({x}, {y}): {tp} vs {tm}"
            );
            assert_eq!(mesh.wall_contact_count(), 1);
            assert_eq!(mesh.dropped_contacts(), DroppedContacts::default());
        }
    }
}

fn trajectory<L: ForceLaw>(world: &mut World<L>, spin: bool) -> Vec<DVec3> {
    let g = 9.81;
    let m = POLYETHYLENE.density * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    let e_star = world
        .materials()
        .pair(MaterialId(0), MaterialId(0))
        .effective_youngs_modulus;
    let overlap = (m * g / (4.0 / 3.0 * e_star * R.sqrt())).powf(2.0 / 3.0);
    let mut spec = SphereSpec::at_rest(R, MaterialId(0), DVec3::new(-0.04, -0.013, R - overlap));
    spec.velocity = DVec3::new(0.3, 0.1, 0.0);
    if spin {
        spec.angular_velocity = DVec3::new(-0.1, 0.3, 0.0) / (R - overlap);
    }
    world.add_sphere(spec).unwrap();
    let mut out = Vec::new();
    for _ in 0..200 {
        world.run_steps(100).unwrap();
        out.push(world.particles().positions()[0]);
    }
    out
}

#[test]
fn rolling_and_sliding_across_edges_follow_the_plane() {
    for spin in [true, false] {
        let g = DVec3::new(0.0, 0.0, -9.81);
        let plane = trajectory(&mut world_with(hertz_mindlin(false), 0.3, g, None), spin);
        let mut mesh_world = world_with(hertz_mindlin(false), 0.3, g, Some(floor_mesh(50, 20)));
        let mesh = trajectory(&mut mesh_world, spin);
        let travelled = (plane[plane.len() - 1] - plane[0]).length();
        // The triangles are 2 mm by 5 mm: 29 mm of travel crosses more than 15 edges.
        assert!(
            travelled > 0.02,
            "the sphere must cross many triangles: {travelled} m"
        );
        let worst = plane
            .iter()
            .zip(&mesh)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f64::max);
        assert!(
            worst <= 1e-6 * travelled,
            "spin {spin}: deviates by {worst:e} m over {travelled} m"
        );
    }
}

/// A floor (a plate) and one vane standing on it along y at x = 0: a drum lifter laid flat.
fn floor_and_vane() -> Vec<MeshWall> {
    let floor = plate(
        DVec3::new(-0.05, -0.05, 0.0),
        DVec3::X * 0.1,
        DVec3::Y * 0.1,
        10,
        10,
    )
    .unwrap();
    // The lifter of a drum of radius 1 km is, near the bottom, a vane on a flat floor.
    let drum = Drum {
        inner_diameter: 2000.0,
        length: 0.1,
        lifters: 1,
        lifter_height: 0.025,
        lifter_thickness: 0.002,
        lifter_length: 0.1,
        ends: DrumEnds::Flat,
        segments: 8,
    };
    let vane = drum.meshes().unwrap().remove(1);
    // Move it from (x along the axis, bottom at z = -1000) to standing on z = 0 along y.
    let moved: Vec<DVec3> = vane
        .vertices
        .iter()
        .map(|v| DVec3::new(v.y, v.x - 0.05, v.z + 1000.0))
        .collect();
    let vane = TriangleMesh::new(
        moved,
        vane.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect(),
    )
    .unwrap()
    .0;
    vec![
        MeshWall::new(Arc::new(floor), MaterialId(0), Motion::Fixed),
        MeshWall::new(Arc::new(vane), MaterialId(0), Motion::Fixed),
    ]
}

#[test]
fn concave_corner_pushes_from_both_faces_and_convex_tip_gives_one_contact() {
    let make = |position: DVec3| {
        let mut world = World::new(
            materials(0.3, 0.0),
            hertz_mindlin(false),
            settings(DVec3::ZERO),
        )
        .unwrap();
        for mesh in floor_and_vane() {
            world.add_mesh(mesh).unwrap();
        }
        world
            .add_sphere(SphereSpec::at_rest(R, MaterialId(0), position))
            .unwrap();
        world.prepare().unwrap();
        world
    };
    // In the corner: touching the floor and the vane's side face (at x = +1 mm).
    let corner = make(DVec3::new(0.001 + 0.999 * R, 0.0, 0.999 * R));
    assert_eq!(corner.wall_contact_count(), 2);
    let f = corner.particles().forces()[0];
    assert!(
        f.x > 0.0 && f.z > 0.0 && (f.x / f.z - 1.0).abs() < 1e-9,
        "pushed out of the corner along (1, 0, 1): {f}"
    );
    // On the vane's convex top edge (z = 25 mm, x = +1 mm), the centre beyond both faces.
    let tip = DVec3::new(0.001, 0.0, 0.025) + DVec3::new(1.0, 0.0, 1.0).normalize() * 0.999 * R;
    let edge = make(tip);
    assert_eq!(edge.wall_contact_count(), 1);
    let f = edge.particles().forces()[0];
    assert!(
        (f.normalize() - DVec3::new(1.0, 0.0, 1.0).normalize()).length() < 1e-9,
        "{f}"
    );
}

type EpsdLaw = ContactLaw<Hertz, Mindlin, ElasticPlasticSpringDashpot>;

fn drum_motion(speed: f64) -> Motion {
    Motion::Rotate {
        pivot: DVec3::ZERO,
        axis: DVec3::X,
        angular_speed: speed,
        start: 0.0,
        ramp: 0.05,
    }
}

/// A drum of 80 mm diameter and 20 mm length along +x from x = 0, without lifters.
fn small_drum(segments: usize) -> Vec<TriangleMesh> {
    Drum {
        inner_diameter: 0.08,
        length: 0.02,
        lifters: 0,
        lifter_height: 0.0,
        lifter_thickness: 0.0,
        lifter_length: 0.0,
        ends: DrumEnds::Flat,
        segments,
    }
    .meshes()
    .unwrap()
}

#[test]
fn sphere_rolling_in_a_rotating_mesh_drum_does_not_slip() {
    let speed = 2.0;
    let mut world = World::new(
        materials(0.8, 0.0),
        EpsdLaw::default(),
        settings(DVec3::new(0.0, 0.0, -9.81)),
    )
    .unwrap();
    for mesh in small_drum(256) {
        world
            .add_mesh(MeshWall::new(
                Arc::new(mesh),
                MaterialId(0),
                drum_motion(speed),
            ))
            .unwrap();
    }
    world
        .add_sphere(SphereSpec::at_rest(
            R,
            MaterialId(0),
            DVec3::new(0.01, 0.0, -0.04 + R),
        ))
        .unwrap();
    world.run_for(0.5).unwrap();
    let p = world.particles();
    let x = p.positions()[0];
    // The contact point is on the shell, radially outward from the sphere's centre.
    let outward = DVec3::new(0.0, x.y, x.z).normalize();
    let arm = outward * R;
    let contact_velocity = p.velocities()[0] + p.angular_velocities()[0].cross(arm);
    let wall_velocity = (DVec3::X * speed).cross(x + arm);
    assert!(
        (contact_velocity - wall_velocity).length() < 0.01 * wall_velocity.length(),
        "contact point {contact_velocity} vs wall {wall_velocity}"
    );
}

/// Centre-of-mass angle of the bed about +x, rad from -z towards +y, averaged over the second
/// revolution.
fn bed_angle<L: ForceLaw>(mut world: World<L>, speed: f64) -> f64 {
    let period = std::f64::consts::TAU / speed;
    world.run_for(period).unwrap();
    let (mut sum, mut n) = (0.0, 0.0);
    let end = world.time() + period;
    while world.time() < end {
        world.run_steps(20).unwrap();
        let p = world.particles();
        let com = p.positions().iter().fold(DVec3::ZERO, |a, x| a + *x) / p.len() as f64;
        sum += com.y.atan2(-com.z);
        n += 1.0;
    }
    sum / n
}

fn fill<L: ForceLaw>(world: &mut World<L>) {
    fill_drum(world, 0.02, 200);
}

/// `count` spheres of radius 0.95-1 R on a lattice in the lower half of a drum of 80 mm inner
/// diameter and `length` (m) along +x.
fn fill_drum<L: ForceLaw>(world: &mut World<L>, length: f64, count: usize) {
    let mut rng = SplitMix64::new(9);
    let points: Vec<DVec3> = lattice(
        DVec3::new(0.0, -0.04, -0.04),
        DVec3::new(length, 0.04, 0.04),
        2.2 * R,
        usize::MAX,
    )
    .into_iter()
    .filter(|x| x.y.hypot(x.z) < 0.04 - 1.5 * R && x.z < 0.0)
    .take(count)
    .collect();
    assert_eq!(points.len(), count);
    for x in points {
        world
            .add_sphere(SphereSpec::at_rest(
                R * rng.range(0.95, 1.0),
                MaterialId(0),
                x,
            ))
            .unwrap();
    }
}

/// A drum of 80 mm inner diameter and `length` (m) with four full-length lifters of 10 mm,
/// turning at `speed` (rad/s), as mesh walls of `world`.
fn add_lifter_drum<L: ForceLaw>(world: &mut World<L>, length: f64, speed: f64) {
    let drum = Drum {
        inner_diameter: 0.08,
        length,
        lifters: 4,
        lifter_height: 0.01,
        lifter_thickness: 0.002,
        lifter_length: length,
        ends: DrumEnds::Flat,
        segments: 64,
    };
    for mesh in drum.meshes().unwrap() {
        world
            .add_mesh(MeshWall::new(
                Arc::new(mesh),
                MaterialId(0),
                drum_motion(speed),
            ))
            .unwrap();
    }
}

#[test]
fn mesh_drum_moves_the_bed_as_the_analytic_drum() {
    let speed = std::f64::consts::TAU; // one revolution per second
    let gravity = DVec3::new(0.0, 0.0, -9.81);
    let mut analytic =
        World::new(materials(0.5, 0.05), EpsdLaw::default(), settings(gravity)).unwrap();
    analytic
        .add_wall(Wall::new(
            WallShape::Cylinder {
                base: DVec3::ZERO,
                axis: DVec3::X,
                radius: 0.04,
                length: 0.02,
                capped: true,
            },
            MaterialId(0),
            drum_motion(speed),
        ))
        .unwrap();
    fill(&mut analytic);
    let mut mesh = World::new(materials(0.5, 0.05), EpsdLaw::default(), settings(gravity)).unwrap();
    for m in small_drum(256) {
        mesh.add_mesh(MeshWall::new(
            Arc::new(m),
            MaterialId(0),
            drum_motion(speed),
        ))
        .unwrap();
    }
    fill(&mut mesh);
    let (a, m) = (bed_angle(analytic, speed), bed_angle(mesh, speed));
    assert!(
        a.to_degrees() > 5.0,
        "the bed is lifted: {} deg",
        a.to_degrees()
    );
    assert!(
        (a - m).abs().to_degrees() < 2.0,
        "analytic {} deg, mesh {} deg",
        a.to_degrees(),
        m.to_degrees()
    );
}

#[test]
fn every_touched_triangle_is_in_the_particles_list() {
    // A fast drum with four lifters (20 rad/s: the lifters sweep through the bed), 200 spheres;
    // every few steps, every triangle a sphere touches (brute force over all triangles of all
    // meshes) must be in its triangle list, which is all the contact stage tests.
    let mut world = World::new(
        materials(0.5, 0.0),
        EpsdLaw::default(),
        settings(DVec3::new(0.0, 0.0, -9.81)),
    )
    .unwrap();
    add_lifter_drum(&mut world, 0.02, 20.0);
    fill(&mut world);
    let triangles: usize = world.meshes().iter().map(|m| m.mesh.triangles.len()).sum();
    let (mut touched, mut listed) = (0usize, 0usize);
    for _ in 0..400 {
        world.run_steps(5).unwrap();
        for k in 0..world.particles().len() {
            listed += world.triangles_near(k).1.len();
            for (m, t, in_list) in touched_triangles(&world, k) {
                touched += 1;
                assert!(
                    in_list,
                    "particle {k} touches triangle {t} of mesh {m} but its list is {:?}",
                    world.triangles_near(k)
                );
            }
        }
    }
    let checked = 400 * world.particles().len() * triangles;
    println!("{touched} touching pairs, {listed} listed, of {checked} particle-triangle pairs");
    // The list must matter (a small share of all pairs) and the test must see contacts.
    assert!(touched > 2_000, "{touched}");
    assert!(listed < checked / 20, "{listed} of {checked}");
}

/// Every triangle of every mesh that particle `k` of `world` touches now (brute force), with
/// whether its triangle list holds it.
fn touched_triangles<L: ForceLaw>(world: &World<L>, k: usize) -> Vec<(usize, usize, bool)> {
    let p = world.particles();
    let (meshes, near) = world.triangles_near(k);
    let mut out = Vec::new();
    for (m, wall) in world.meshes().iter().enumerate() {
        let y = wall.to_mesh_frame(p.positions()[k]);
        for t in 0..wall.mesh.triangles.len() {
            let [a, b, c] = wall.mesh.corners(t);
            if closest_point_on_triangle(y, a, b, c).0.distance(y) < p.radii()[k] {
                let listed = meshes
                    .iter()
                    .zip(near)
                    .any(|(&n, &u)| n as usize == m && u as usize == t);
                out.push((m, t, listed));
            }
        }
    }
    out
}

#[test]
fn a_sphere_that_turns_back_after_a_mesh_check_keeps_the_triangles_it_comes_back_to() {
    // A sphere 0.9 skins above a floor, thrown up by 0.8 skins, falls back onto it, all without
    // moving a skin from where the pair list was built (so the list is not rebuilt before it
    // lands). The floor slides in its own plane at 0.5 m/s for 0.6 ms around the top of the
    // flight, 0.63 skins: the triangle lists are checked once, 1.7 skins above the floor, and
    // not again. A reach of one and a half skins from there would list no triangle, and the
    // sphere would land on none. The reach counts the distance from where the pair list was
    // built (the sphere may come back that far and then move its skin): the floor stays listed.
    let skin = R / 4.0;
    let mut settings = settings(DVec3::new(0.0, 0.0, -9.81));
    settings.skin = Some(skin);
    let mut world = World::new(materials(0.3, 0.0), EpsdLaw::default(), settings).unwrap();
    let (gap, rise) = (0.9 * skin, 0.8 * skin);
    let speed = (2.0 * 9.81 * rise).sqrt();
    let top = speed / 9.81;
    let mut floor = floor_mesh(10, 10);
    floor.motion = Motion::Translate {
        velocity: DVec3::new(0.5, 0.0, 0.0),
        start: top - 3e-4,
        stop: top + 3e-4,
    };
    world.add_mesh(floor).unwrap();
    let mut spec = SphereSpec::at_rest(R, MaterialId(0), DVec3::new(0.0, 0.0, R + gap));
    spec.velocity = DVec3::new(0.0, 0.0, speed);
    world.add_sphere(spec).unwrap();
    world.run_steps(1).unwrap();
    let (rebuilds, mut checks) = (world.neighbour_rebuilds(), world.mesh_proximity_checks());
    let (mut highest_check, mut landed_after) = (0.0f64, None);
    for step in 1..20_000 {
        world.run_steps(1).unwrap();
        let height = world.particles().positions()[0].z - R;
        if world.mesh_proximity_checks() > checks {
            checks = world.mesh_proximity_checks();
            highest_check = highest_check.max(height);
        }
        let touched = touched_triangles(&world, 0);
        for &(m, t, listed) in &touched {
            assert!(
                listed,
                "step {step}: the sphere touches triangle {t} of mesh {m} {height} m above the \
                 floor, but its list is {:?} (a check {highest_check} m above the floor)",
                world.triangles_near(0)
            );
        }
        if !touched.is_empty() {
            landed_after = Some(step);
            break;
        }
    }
    let landed = landed_after.expect("the sphere never came back to the floor");
    // What makes the case: no rebuild of the pair list before the landing, and a check of the
    // triangle lists more than one and a half skins above the floor.
    assert_eq!(
        world.neighbour_rebuilds(),
        rebuilds,
        "rebuilt before step {landed}"
    );
    assert!(
        highest_check > 1.5 * skin,
        "highest check {} skins above the floor",
        highest_check / skin
    );
}

#[test]
fn a_sphere_at_the_centre_of_a_drum_end_feels_the_plane_force() {
    // The end discs of a generated drum are fans: all 96 triangles of the EN 15051 drum meet at
    // the disc's centre, more than the candidate list of one sphere holds. A sphere pressed on
    // the front end near its centre must still feel exactly the plane's force.
    let shell = Drum::en15051().meshes().unwrap().remove(0);
    let end_plane = Wall::new(
        WallShape::Plane {
            point: DVec3::ZERO,
            normal: DVec3::X,
        },
        MaterialId(0),
        Motion::Fixed,
    );
    // Pressed 1 % of its radius into the disc, a sphere reaches 0.27 mm across it: every wedge
    // of the fan is within reach when the sphere is 0.05 mm from the centre.
    let spots = (0..12).map(|k| {
        let a = k as f64 * std::f64::consts::TAU / 12.0 + 0.1;
        (5e-5 * a.cos(), 5e-5 * a.sin())
    });
    for (y, z) in spots.chain([(3e-4, 2e-4), (-1e-3, 5e-4)]) {
        let spec = SphereSpec::at_rest(R, MaterialId(0), DVec3::new(R * 0.99, y, z));
        let mut plane = World::new(
            materials(0.3, 0.0),
            hertz_mindlin(false),
            settings(DVec3::ZERO),
        )
        .unwrap();
        plane.add_wall(end_plane).unwrap();
        let mut mesh = World::new(
            materials(0.3, 0.0),
            hertz_mindlin(false),
            settings(DVec3::ZERO),
        )
        .unwrap();
        mesh.add_mesh(MeshWall::new(
            Arc::new(shell.clone()),
            MaterialId(0),
            Motion::Fixed,
        ))
        .unwrap();
        plane.add_sphere(spec).unwrap();
        mesh.add_sphere(spec).unwrap();
        plane.prepare().unwrap();
        mesh.prepare().unwrap();
        let (fp, fm) = (plane.particles().forces()[0], mesh.particles().forces()[0]);
        assert!(fp.length() > 0.0);
        assert!(
            (fp - fm).length() <= 1e-9 * fp.length(),
            "at ({y}, {z}): {fp} vs {fm}"
        );
        assert_eq!(mesh.wall_contact_count(), 1, "at ({y}, {z})");
        // More triangles than the candidate list holds, but no contact lost.
        assert_eq!(mesh.dropped_contacts().total(), 0, "at ({y}, {z})");
    }
}

/// Six separate triangles facing the point `centre` from +-x, +-y, +-z at distance `d` (m).
fn six_faces_around(centre: DVec3, d: f64) -> TriangleMesh {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
        for sign in [1.0, -1.0] {
            let n = axis * sign;
            let (u, v) = n.any_orthonormal_pair();
            let c = centre + n * d;
            let k = vertices.len() as u32;
            vertices.extend([c - d * (u + v), c + 2.0 * d * u, c + 2.0 * d * v - d * u]);
            let [a, b, e] = [k, k + 1, k + 2].map(|i| vertices[i as usize]);
            // Normals towards the centre.
            let facing = (b - a).cross(e - a).dot(n) < 0.0;
            triangles.push(if facing {
                [k, k + 1, k + 2]
            } else {
                [k, k + 2, k + 1]
            });
        }
    }
    TriangleMesh::new(vertices, triangles).unwrap().0
}

#[test]
fn contacts_beyond_the_mesh_limits_are_counted() {
    // A sphere boxed in by six faces of one mesh touches six: four are kept (the per-mesh
    // limit), two dropped. Two such meshes give eight kept per mesh, of which the particle
    // remembers six (its slots): two more dropped.
    let centre = DVec3::new(0.01, 0.02, 0.03);
    let spec = SphereSpec::at_rest(R, MaterialId(0), centre);
    let world_of = |meshes: usize| {
        let mut world = World::new(
            materials(0.3, 0.0),
            hertz_mindlin(false),
            settings(DVec3::ZERO),
        )
        .unwrap();
        for _ in 0..meshes {
            let mesh = six_faces_around(centre, 0.999 * R);
            world
                .add_mesh(MeshWall::new(Arc::new(mesh), MaterialId(0), Motion::Fixed))
                .unwrap();
        }
        world.add_sphere(spec).unwrap();
        world.prepare().unwrap();
        world
    };
    let mut one = world_of(1);
    assert_eq!(one.wall_contact_count(), 4);
    assert_eq!(
        one.dropped_contacts(),
        DroppedContacts {
            contacts_per_mesh: 2,
            ..Default::default()
        }
    );
    // Counted at every force evaluation, summed since the start.
    one.step().unwrap();
    assert_eq!(one.dropped_contacts().contacts_per_mesh, 4);
    let two = world_of(2);
    assert_eq!(two.wall_contact_count(), 6);
    assert_eq!(
        two.dropped_contacts(),
        DroppedContacts {
            triangle_candidates: 0,
            contacts_per_mesh: 4,
            contacts_per_particle: 2,
        }
    );
    assert_eq!(two.dropped_contacts().total(), 6);
    // The count goes through a snapshot.
    let mut copy = world_of(2);
    let mut original = world_of(2);
    copy.restore(original.snapshot().unwrap()).unwrap();
    assert_eq!(copy.dropped_contacts(), original.dropped_contacts());
}

#[test]
fn a_mesh_drum_runs_bitwise_identically_on_1_2_and_4_threads() {
    // 800 spheres (several chunks of the per-particle stage and blocks of the triangle list) in
    // a four-lifter mesh drum turning fast enough to tumble them; positions, velocities, spins
    // and the loads on each mesh after 0.12 s (about 20 000 steps: the bed has fallen onto the
    // shell and the lifters) must not depend on the thread count.
    let run_on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut world = World::new(
                materials(0.5, 0.05),
                EpsdLaw::default(),
                settings(DVec3::new(0.0, 0.0, -9.81)),
            )
            .unwrap();
            add_lifter_drum(&mut world, 0.05, 10.0);
            fill_drum(&mut world, 0.05, 800);
            world.run_for(0.12).unwrap();
            world
        })
    };
    let reference = run_on(1);
    let contacts: Vec<u32> = reference.wall_loads().iter().map(|l| l.contacts).collect();
    // The bed lies on the shell and the lifters (199 contacts, 43 of them on the lifters).
    assert!(contacts[0] > 100 && contacts[1] > 10, "{contacts:?}");
    // Impacts on the shell and on the lifters (the meshes' kinds, after the pairs').
    let impacts = reference.impacts();
    assert!(
        impacts.total_new_contacts(1) > 100 && impacts.total_new_contacts(2) > 10,
        "{} on the shell, {} on the lifters",
        impacts.total_new_contacts(1),
        impacts.total_new_contacts(2)
    );
    for threads in [2, 4] {
        let other = run_on(threads);
        let (a, b) = (reference.particles(), other.particles());
        assert!(
            a.positions() == b.positions(),
            "positions differ on {threads} threads"
        );
        assert!(
            a.velocities() == b.velocities(),
            "velocities differ on {threads} threads"
        );
        assert!(
            a.angular_velocities() == b.angular_velocities(),
            "spins differ on {threads} threads"
        );
        assert!(
            reference.wall_loads() == other.wall_loads(),
            "mesh loads differ on {threads} threads"
        );
        let bits = |w: &World<EpsdLaw>| {
            w.impacts()
                .per_kind()
                .iter()
                .map(|k| [k.speed_sum.to_bits(), k.energy_sum.to_bits()])
                .collect::<Vec<_>>()
        };
        assert!(
            reference.impacts() == other.impacts() && bits(&reference) == bits(&other),
            "impact statistics differ on {threads} threads"
        );
    }
}
