//! Impact statistics: a new contact (first touch) is counted once, on its kind, at the speed
//! and energy of the first step of touching.
//!
//! 1. A sphere dropped onto an analytic plate: one impact on the plate's kind at the first touch,
//!    its speed the integrator's own half-step velocity (1e-12 relative) and sqrt(2 g h') for
//!    the fall height h' of the centre (1e-3), its energy m v^2 / 2 (1e-12); each bounce another
//!    impact at e times the previous speed (1 %: gravity acts during the contact; 0.4 % seen),
//!    after a flight of 2 v / g (2 %), not at once.
//! 2. The same on a mesh plate, counted on the mesh's kind.
//! 3. Two spheres head-on: one pair impact at their relative speed (1e-15), energy with the
//!    effective mass; a clump onto a plate: the clump's mass in the energy (1e-12).
//! 4. A settled bed with the neighbour list rebuilt every step (a tiny skin and a fast sphere
//!    far above): 1000 steps add no impact, so contacts carried over rebuilds are not counted.
//! 5. In a turning drum of spheres and clumps, the pair impacts equal a brute-force count of
//!    the pairs that touch after a step and did not before it, exactly.

use std::sync::Arc;

use dustsim_core::body::SphereSpec;
use dustsim_core::body::clump::DensityConvention;
use dustsim_core::body::clumps::ClumpSpec;
use dustsim_core::body::{NO_CLUMP, ParticleId, Particles};
use dustsim_core::contact::impacts::{PAIR_KIND, energy_bin, speed_bin};
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::model::law::ContactLaw;
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::ElasticPlasticSpringDashpot;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::timestep::TimeStepChoice;
use dustsim_core::wall::{MeshWall, Motion, Wall, WallShape};
use dustsim_testers::geometry::plate;
use dustsim_testers::pellets::pellet_template;
use dustsim_testers::scene::{
    PE, PE_STEEL, STEEL, pellet_materials, settled_bed, small_filled_drum,
};

type Law = ContactLaw<Hertz, Mindlin, ElasticPlasticSpringDashpot>;

const R: f64 = 1.9e-3;
const G: f64 = 9.81;
const DT: f64 = 2e-6;

fn settings(gravity: DVec3) -> WorldSettings {
    WorldSettings {
        gravity,
        time_step: TimeStepChoice::Fixed(DT),
        skin: None,
        expected_impact_speed: 1.0,
    }
}

fn plane() -> Wall {
    Wall::new(
        WallShape::Plane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        },
        STEEL,
        Motion::Fixed,
    )
}

fn mesh_plate() -> MeshWall {
    let mesh = plate(
        DVec3::new(-0.05, -0.05, 0.0),
        DVec3::X * 0.1,
        DVec3::Y * 0.1,
        4,
        4,
    )
    .unwrap();
    MeshWall::new(Arc::new(mesh), STEEL, Motion::Fixed)
}

/// One impact as the statistics saw it: the step, its speed (m/s) and energy (J).
#[derive(Debug, Clone, Copy)]
struct Impact {
    step: u64,
    speed: f64,
    energy: f64,
}

/// Steps `world` until `count` impacts of `kind` (at most `max_steps`); each with the velocity
/// of particle 0 before its step and its height after.
fn impacts_of(
    world: &mut World<Law>,
    kind: usize,
    count: usize,
    max_steps: u64,
) -> Vec<(Impact, DVec3, f64)> {
    let mut seen = Vec::new();
    let (mut speed_sum, mut energy_sum) = (0.0, 0.0);
    for _ in 0..max_steps {
        let before = world.particles().velocities()[0];
        let n = world.impacts().total_new_contacts(kind);
        world.step().unwrap();
        let stats = world.impacts().kind(kind);
        assert!(
            stats.new_contacts - n <= 1,
            "one sphere makes one impact per step"
        );
        if stats.new_contacts > n {
            seen.push((
                Impact {
                    step: world.step_count(),
                    speed: stats.speed_sum - speed_sum,
                    energy: stats.energy_sum - energy_sum,
                },
                before,
                world.particles().positions()[0].z,
            ));
            (speed_sum, energy_sum) = (stats.speed_sum, stats.energy_sum);
            if seen.len() == count {
                break;
            }
        }
    }
    assert_eq!(
        seen.len(),
        count,
        "{count} impacts within {max_steps} steps"
    );
    seen
}

/// Drops a sphere from `h` (gap under it, m) onto the floor of `world` (kind `kind`) and checks
/// the first impact and three bounces.
fn check_drop(mut world: World<Law>, kind: usize, h: f64) {
    let z0 = R + h;
    world
        .add_sphere(SphereSpec::at_rest(R, PE, DVec3::new(0.013, 0.006, z0)))
        .unwrap();
    world.prepare().unwrap();
    assert_eq!(world.impacts().kinds(), 2, "pairs and the floor");
    let mass = world.particles().masses()[0];
    let impacts = impacts_of(&mut world, kind, 4, 400_000);
    let stats = world.impacts();
    assert_eq!(stats.total_new_contacts(PAIR_KIND), 0);
    assert_eq!(stats.total_new_contacts(kind), 4);

    let (first, before, z) = impacts[0];
    // The contact law sees the half-step velocity: the last one plus half a step of gravity.
    let half_step = -(before.z - 0.5 * DT * G);
    assert!(
        (first.speed / half_step - 1.0).abs() < 1e-12,
        "speed {} vs the integrator's {half_step}",
        first.speed
    );
    let fallen = z0 - z;
    let free_fall = (2.0 * G * fallen).sqrt();
    assert!(
        (first.speed / free_fall - 1.0).abs() < 1e-3,
        "speed {} vs sqrt(2 g h') {free_fall}",
        first.speed
    );
    assert!(z < R, "first counted when touching");
    assert!(
        (first.energy / (0.5 * mass * first.speed * first.speed) - 1.0).abs() < 1e-12,
        "energy {}",
        first.energy
    );
    let k = stats.kind(kind);
    let (s, e) = (speed_bin(first.speed), energy_bin(first.energy));
    assert!(k.speed_histogram[s] >= 1 && k.energy_histogram[e] >= 1);
    assert_eq!(k.speed_histogram.iter().sum::<u64>(), 4);
    assert_eq!(k.energy_histogram.iter().sum::<u64>(), 4);

    let e = PE_STEEL.restitution;
    for pair in impacts.windows(2) {
        let (a, b) = (pair[0].0, pair[1].0);
        let ratio = b.speed / a.speed;
        assert!(
            (ratio / e - 1.0).abs() < 0.01,
            "bounce at {} of the previous speed, e = {e}",
            ratio
        );
        // A flight of 2 v / g between them (not a contact that broke and formed again).
        let flight = (b.step - a.step) as f64 * DT;
        let expected = 2.0 * b.speed / G;
        assert!(
            (flight / expected - 1.0).abs() < 0.02,
            "flight {flight} s, expected {expected} s"
        );
    }
}

#[test]
fn a_sphere_dropped_on_a_plane_counts_each_bounce_once_at_its_speed() {
    let mut world =
        World::new(pellet_materials(), Law::default(), settings(-G * DVec3::Z)).unwrap();
    world.add_wall(plane()).unwrap();
    check_drop(world, 1, 0.02);
}

#[test]
fn a_sphere_dropped_on_a_mesh_plate_counts_on_the_mesh() {
    let mut world =
        World::new(pellet_materials(), Law::default(), settings(-G * DVec3::Z)).unwrap();
    world.add_mesh(mesh_plate()).unwrap();
    check_drop(world, 1, 0.02);
}

#[test]
fn a_plane_and_a_mesh_are_kinds_in_wall_order() {
    // The mesh lies 10 cm below the plane: the sphere touches only the plane, kind 1.
    let mut world =
        World::new(pellet_materials(), Law::default(), settings(-G * DVec3::Z)).unwrap();
    world.add_mesh(mesh_plate_at(-0.1)).unwrap();
    world.add_wall(plane()).unwrap();
    world
        .add_sphere(SphereSpec::at_rest(R, PE, DVec3::new(0.0, 0.0, R + 1e-3)))
        .unwrap();
    world.run_steps(20_000).unwrap();
    let stats = world.impacts();
    assert_eq!(stats.kinds(), 3);
    let on_plane = stats.total_new_contacts(1);
    assert!(on_plane >= 1, "the plane (analytic walls first)");
    assert_eq!(stats.total_new_contacts(2), 0, "the mesh");
    // A wall added later takes its place among the analytic walls: the counts stay with their
    // walls.
    world
        .add_wall(Wall::new(
            WallShape::Plane {
                point: DVec3::new(0.0, 0.0, 1.0),
                normal: -DVec3::Z,
            },
            STEEL,
            Motion::Fixed,
        ))
        .unwrap();
    world.step().unwrap();
    let stats = world.impacts();
    assert_eq!(stats.kinds(), 4);
    assert_eq!(stats.total_new_contacts(1), on_plane);
    assert_eq!(stats.total_new_contacts(2), 0, "the new plane");
    assert_eq!(stats.total_new_contacts(3), 0, "the mesh");
}

/// [`mesh_plate`] moved to height `z` (m).
fn mesh_plate_at(z: f64) -> MeshWall {
    let mesh = plate(
        DVec3::new(-0.05, -0.05, z),
        DVec3::X * 0.1,
        DVec3::Y * 0.1,
        4,
        4,
    )
    .unwrap();
    MeshWall::new(Arc::new(mesh), STEEL, Motion::Fixed)
}

#[test]
fn two_spheres_head_on_count_one_pair_impact_at_their_relative_speed() {
    let mut world = World::new(pellet_materials(), Law::default(), settings(DVec3::ZERO)).unwrap();
    let (r1, r2) = (R, 1.5e-3);
    let mut a = SphereSpec::at_rest(r1, PE, DVec3::new(-r1 - 1e-4, 0.0, 0.0));
    a.velocity = DVec3::new(0.3, 0.0, 0.0);
    let mut b = SphereSpec::at_rest(r2, PE, DVec3::new(r2 + 1e-4, 0.0, 0.0));
    b.velocity = DVec3::new(-0.2, 0.0, 0.0);
    world.add_sphere(a).unwrap();
    world.add_sphere(b).unwrap();
    world.prepare().unwrap();
    let p = world.particles();
    let m_eff = p.masses()[0] * p.masses()[1] / (p.masses()[0] + p.masses()[1]);
    world.run_steps(2000).unwrap();
    let v = world.particles().velocities();
    assert!(
        v[0].x < v[1].x && world.pair_contact_count() == 0,
        "they collided and separated"
    );
    let stats = world.impacts();
    assert_eq!(stats.kinds(), 1, "no walls: pairs only");
    assert_eq!(stats.total_new_contacts(PAIR_KIND), 1);
    let k = stats.kind(PAIR_KIND);
    // No force before the touch, so the velocities are the initial ones, and the normal is x.
    let v = 0.5;
    assert!((k.speed_sum - v).abs() < 1e-15, "speed {}", k.speed_sum);
    assert!(
        (k.energy_sum / (0.5 * m_eff * v * v) - 1.0).abs() < 1e-12,
        "energy {} vs {}",
        k.energy_sum,
        0.5 * m_eff * v * v
    );
    assert_eq!(k.speed_histogram[speed_bin(k.speed_sum)], 1);
}

#[test]
fn a_clump_s_impact_energy_takes_the_clump_s_mass() {
    let mut world =
        World::new(pellet_materials(), Law::default(), settings(-G * DVec3::Z)).unwrap();
    world.add_wall(plane()).unwrap();
    let pellet = pellet_template("pellet-2s").unwrap();
    let spec = ClumpSpec::at_rest(
        PE,
        DensityConvention::Material,
        DVec3::new(0.0, 0.0, 0.01),
        DQuat::from_rotation_y(0.3),
    );
    world.add_clump(&pellet, spec).unwrap();
    world.prepare().unwrap();
    let mass = world.clumps().masses()[0];
    let mut n = 0;
    while world.impacts().total_new_contacts(1) == 0 {
        world.step().unwrap();
        n += 1;
        assert!(n < 100_000, "the clump reaches the plate");
    }
    let k = world.impacts().kind(1);
    assert_eq!(k.new_contacts, 1, "tilted: one member touches first");
    assert!(
        (k.energy_sum / (0.5 * mass * k.speed_sum * k.speed_sum) - 1.0).abs() < 1e-12,
        "energy {} with the clump's mass {mass} kg",
        k.energy_sum
    );
}

#[test]
fn a_settled_bed_adds_no_impacts_while_its_list_is_rebuilt_every_step() {
    // Half a micrometre of motion rebuilds the list.
    let s = WorldSettings {
        skin: Some(1e-6),
        ..WorldSettings::default()
    };
    let mut world = settled_bed(Law::default(), 300, s, 0.25, 7).unwrap();
    // A sphere high above the bed, moving fast: it rebuilds the list at every step.
    let mut fast = SphereSpec::at_rest(R, PE, world.particles().positions()[0] + DVec3::Z);
    fast.velocity = DVec3::new(0.0, 1.0, 0.0);
    world.add_sphere(fast).unwrap();
    world.run_steps(100).unwrap();
    let before = world.impacts().clone();
    let rebuilds = world.neighbour_rebuilds();
    world.run_steps(1000).unwrap();
    assert!(
        world.neighbour_rebuilds() - rebuilds >= 1000,
        "rebuilt at every step"
    );
    assert!(world.pair_contact_count() > 300, "a bed with contacts");
    assert!(world.wall_contact_count() > 30, "on its box");
    assert!(before.all_new_contacts() > 300, "the bed formed by impacts");
    assert_eq!(
        world.impacts(),
        &before,
        "no contact began in 1000 steps of rest"
    );
}

/// The pairs of `p` that touch (the pair stage's test; not two members of one clump), by id:
/// every pair closer in x than two largest radii is tested (sort and sweep).
fn touching_pairs(p: &Particles) -> Vec<[ParticleId; 2]> {
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by(|&a, &b| p.positions()[a].x.total_cmp(&p.positions()[b].x));
    let reach_max = 2.0 * p.max_radius();
    let mut out = Vec::new();
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if p.positions()[j].x - p.positions()[i].x > reach_max {
                break;
            }
            if p.clumps()[i] != NO_CLUMP && p.clumps()[i] == p.clumps()[j] {
                continue;
            }
            let reach = p.radii()[i] + p.radii()[j];
            let d = p.positions()[i].distance_squared(p.positions()[j]);
            if d < reach * reach && d != 0.0 {
                let (a, b) = (p.ids()[i], p.ids()[j]);
                out.push([a.min(b), a.max(b)]);
            }
        }
    }
    out.sort_unstable();
    out
}

#[test]
fn pair_impacts_equal_a_brute_force_count_of_first_touches() {
    let mut world = small_filled_drum(Law::default()).unwrap();
    world.prepare().unwrap();
    let mut previous = touching_pairs(world.particles());
    let mut new = 0;
    // 50 ms: the spheres and clumps fall onto the shell and each other.
    for _ in 0..15_000 {
        world.step().unwrap();
        let now = touching_pairs(world.particles());
        new += now
            .iter()
            .filter(|pair| previous.binary_search(pair).is_err())
            .count() as u64;
        previous = now;
    }
    assert!(world.neighbour_rebuilds() > 5);
    assert!(new > 100, "the drum's bed forms: {new} first touches");
    assert_eq!(world.impacts().total_new_contacts(PAIR_KIND), new);
    assert!(world.impacts().total_new_contacts(1) > 50, "on the drum");
}
