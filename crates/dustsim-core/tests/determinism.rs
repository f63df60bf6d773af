//! Determinism across thread counts: the same input gives bitwise the same particle and clump
//! state, wall loads, contact count and impact statistics (counts, histograms, and the speed
//! and energy sums to the bit) after N steps on 1, 2 and 4 threads. The scene pours
//! 1 000 spheres and 500 two-sphere clumps into a rotating drum, so the neighbour list is rebuilt many times and contact history is
//! carried across rebuilds. Run with the elastic-plastic spring (history, equal and opposite
//! torques) and with the own-spin constant torque (the default: each sphere of a pair gets its
//! own rolling torque, its own term in the fixed-order sums). Steps taken in blocks by
//! `run_steps` (the half-kicks between them fused) are bitwise single steps. The contact loops'
//! copies compiled for each instruction set this CPU has (AVX2, AVX-512) give bitwise the
//! portable copy's state, in that drum and in a mesh drum with lifters.

use dustsim_core::body::SphereSpec;
use dustsim_core::body::clump::DensityConvention;
use dustsim_core::body::clumps::ClumpSpec;
use dustsim_core::isa::InstructionSet;
use dustsim_core::math::DVec3;
use dustsim_core::model::law::{ContactLaw, ForceLaw};
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::{ElasticPlasticSpringDashpot, OwnSpinConstantTorque};
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::neighbour::verlet_list::MAX_FAST_PARTICLES;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::random::{SplitMix64, random_orientation};
use dustsim_core::timestep::TimeStepChoice;
use dustsim_core::wall::{MeshWall, Motion, Wall, WallShape};
use dustsim_testers::geometry::{Drum, DrumEnds, plate};
use dustsim_testers::pellets::pellet_template;
use dustsim_testers::scene::{PE, STEEL, lattice, pellet_materials};
use std::sync::Arc;

type Law = ContactLaw<Hertz, Mindlin, ElasticPlasticSpringDashpot>;
type OwnSpinLaw = ContactLaw<Hertz, Mindlin, OwnSpinConstantTorque>;

fn drum_world<L: ForceLaw + Default>() -> World<L> {
    let mut world = World::new(pellet_materials(), L::default(), WorldSettings::default()).unwrap();
    add_drum_wall(&mut world);
    fill_drum(&mut world);
    world
}

/// [`drum_world`]'s particles in a turning mesh drum with four lifters (120 mm across, 60 mm
/// long: the lifters' inner edges clear the fill's lattice).
fn mesh_drum_world<L: ForceLaw + Default>() -> World<L> {
    let mut world = World::new(pellet_materials(), L::default(), WorldSettings::default()).unwrap();
    let drum = Drum {
        inner_diameter: 0.12,
        length: 0.06,
        lifters: 4,
        lifter_height: 0.007,
        lifter_thickness: 0.002,
        lifter_length: 0.06,
        ends: DrumEnds::Flat,
        segments: 48,
    };
    let motion = Motion::Rotate {
        pivot: DVec3::ZERO,
        axis: DVec3::X,
        angular_speed: 3.0,
        start: 0.0,
        ramp: 0.01,
    };
    world
        .add_mesh(MeshWall::new(Arc::new(drum.mesh().unwrap()), STEEL, motion))
        .unwrap();
    fill_drum(&mut world);
    world
}

/// The analytic drum of [`drum_world`]: a capped cylinder of 50 mm radius turning at 3 rad/s.
fn add_drum_wall<L: ForceLaw>(world: &mut World<L>) {
    world
        .add_wall(Wall::new(
            WallShape::Cylinder {
                base: DVec3::ZERO,
                axis: DVec3::X,
                radius: 0.05,
                length: 0.06,
                capped: true,
            },
            STEEL,
            Motion::Rotate {
                pivot: DVec3::ZERO,
                axis: DVec3::X,
                angular_speed: 3.0,
                start: 0.0,
                ramp: 0.01,
            },
        ))
        .unwrap();
}

/// 1 000 spheres and 500 two-sphere clumps on a lattice in the drum, moving at random, sorted.
fn fill_drum<L: ForceLaw>(world: &mut World<L>) {
    let mut rng = SplitMix64::new(3);
    let r = 1.9e-3;
    let points = lattice(
        DVec3::new(0.0, -0.035, -0.035),
        DVec3::new(0.06, 0.035, 0.035),
        4.4e-3,
        1500,
    );
    assert_eq!(points.len(), 1500);
    let pellet = pellet_template("pellet-2s").unwrap();
    for (k, x) in points.into_iter().enumerate() {
        let velocity = DVec3::new(
            rng.range(-0.1, 0.1),
            rng.range(-0.1, 0.1),
            rng.range(-0.1, 0.1),
        );
        if k % 3 == 2 {
            let mut spec = ClumpSpec::at_rest(
                PE,
                DensityConvention::Material,
                x,
                random_orientation(&mut rng),
            );
            spec.velocity = velocity;
            world.add_clump(&pellet, spec).unwrap();
        } else {
            let mut s = SphereSpec::at_rest(r * rng.range(0.9, 1.0), PE, x);
            s.velocity = velocity;
            world.add_sphere(s).unwrap();
        }
    }
    world.sort_particles_spatially().unwrap();
}

fn run_on<L: ForceLaw + Default>(threads: usize, steps: u64) -> World<L> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut world = drum_world::<L>();
        world.run_steps(steps).unwrap();
        world
    })
}

#[test]
fn state_is_bitwise_identical_for_1_2_and_4_threads() {
    same_on_1_2_and_4_threads::<Law>(8000);
}

#[test]
fn own_spin_rolling_torque_is_bitwise_identical_for_1_2_and_4_threads() {
    same_on_1_2_and_4_threads::<OwnSpinLaw>(6000);
}

/// Each instruction set's copy of the contact loops and the integration gives bitwise the
/// portable copy's state after many steps (rebuilds, impacts, sliding and rolling contacts):
/// the analytic drum with the elastic-plastic spring and with the own-spin torque, and the mesh
/// drum (lifters, edges and corners) with the own-spin torque; on two threads.
#[test]
fn every_instruction_set_gives_bitwise_the_same_state() {
    let available: Vec<InstructionSet> = InstructionSet::ALL
        .into_iter()
        .filter(|isa| isa.is_available())
        .collect();
    if available.len() == 1 {
        eprintln!("this CPU has only the portable instruction set: nothing to compare");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    fn check<L: ForceLaw + Default>(
        pool: &rayon::ThreadPool,
        available: &[InstructionSet],
        make: fn() -> World<L>,
        steps: u64,
        scene: &str,
    ) {
        let run = |isa: InstructionSet| {
            pool.install(|| {
                let mut world = make();
                world.use_instruction_set(isa).unwrap();
                world.run_steps(steps).unwrap();
                assert_eq!(world.instruction_set(), isa);
                world
            })
        };
        let reference = run(InstructionSet::Baseline);
        assert!(
            reference.neighbour_rebuilds() > 5 && reference.pair_contact_count() > 300,
            "{scene}: many rebuilds and contacts ({} and {})",
            reference.neighbour_rebuilds(),
            reference.pair_contact_count()
        );
        for &isa in &available[1..] {
            assert_same(&reference, &run(isa), &format!("with {isa}, {scene}"));
        }
    }
    check(
        &pool,
        &available,
        drum_world::<Law>,
        8000,
        "analytic drum, EPSD",
    );
    check(
        &pool,
        &available,
        drum_world::<OwnSpinLaw>,
        8000,
        "analytic drum, own spin",
    );
    let mesh = |w: &World<OwnSpinLaw>| w.impacts().total_new_contacts(1);
    let reference = {
        let mut w = mesh_drum_world::<OwnSpinLaw>();
        w.run_steps(8000).unwrap();
        w
    };
    assert!(
        mesh(&reference) > 100,
        "the mesh drum's fill touches the mesh"
    );
    check(
        &pool,
        &available,
        mesh_drum_world::<OwnSpinLaw>,
        8000,
        "mesh drum, own spin",
    );
}

/// `run_steps` makes the second half-kick of a step and the first of the next in one pass:
/// the same state, bit for bit, as single steps, with the drum turning, clumps and spheres,
/// rebuilds and impacts (checked at several block lengths, the state compared after each).
#[test]
fn steps_in_blocks_are_bitwise_single_steps() {
    let mut single = drum_world::<OwnSpinLaw>();
    let mut blocks = drum_world::<OwnSpinLaw>();
    for (k, block) in [1u64, 2, 7, 256, 1000, 734, 4000].into_iter().enumerate() {
        for _ in 0..block {
            single.step().unwrap();
        }
        blocks.run_steps(block).unwrap();
        assert_eq!(single.step_count(), blocks.step_count());
        assert_eq!(single.time().to_bits(), blocks.time().to_bits());
        assert_same(
            &single,
            &blocks,
            &format!("after block {k} of {block} steps"),
        );
    }
    assert!(
        single.neighbour_rebuilds() > 5
            && single.neighbour_rebuilds() == blocks.neighbour_rebuilds(),
        "the same rebuilds, and many: {} and {}",
        single.neighbour_rebuilds(),
        blocks.neighbour_rebuilds()
    );
    let impacts = single.impacts();
    assert!(
        impacts.total_new_contacts(0) > 1000 && impacts.total_new_contacts(1) > 100,
        "many impacts, of pairs and on the drum"
    );
}

/// The drift measures the displacements the neighbour list's tests need: the list is rebuilt
/// once a body has moved more than the skin plus its extra skin, or, with more fast particles
/// than the third test looks at, once the two largest reduced displacements of different
/// bodies since the last build add up to more than the skin, by single steps and in blocks
/// alike.
#[test]
fn the_list_is_rebuilt_when_two_bodies_together_have_moved_a_skin() {
    // Bodies at 1.1 m/s, 11 um per step of 10 us, with a 0.25 mm skin: each has the largest
    // extra skin, four skins (1 mm; at its speed it would move 1.408 mm in 128 steps). Alone a
    // body may move the skin and its extra skin (rebuilt after 114 steps, 1.254 mm); two far
    // apart, moving apart, too (the third test finds no touching pair missing); many, half of
    // them moving the other way, their extra skins and half the skin each (after 103 steps,
    // 1.133 mm: more fast particles than the third test looks at). A pellet's four members are
    // one body. By single steps and in blocks.
    let pellet = pellet_template("pellet-4s").unwrap();
    for blocks in [false, true] {
        let cases = [
            ("one sphere", 114),
            ("two spheres", 114),
            ("one pellet", 114),
            ("many spheres", 103),
        ];
        for (bodies, every) in cases {
            let settings = WorldSettings {
                gravity: DVec3::ZERO,
                time_step: TimeStepChoice::Fixed(1e-5),
                skin: Some(0.25e-3),
                ..WorldSettings::default()
            };
            let mut world =
                World::new(pellet_materials(), OwnSpinLaw::default(), settings).unwrap();
            let speed = DVec3::new(1.1, 0.0, 0.0);
            if bodies == "one pellet" {
                let mut c = ClumpSpec::at_rest(
                    PE,
                    DensityConvention::Material,
                    DVec3::ZERO,
                    random_orientation(&mut SplitMix64::new(3)),
                );
                c.velocity = speed;
                world.add_clump(&pellet, c).unwrap();
            } else if bodies == "many spheres" {
                // On a grid 5 mm apart, every other one moving the other way.
                let n = MAX_FAST_PARTICLES + 4;
                for k in 0..n {
                    let at = DVec3::new(0.0, 0.005 * (k % 20) as f64, 0.005 * (k / 20) as f64);
                    let mut s = SphereSpec::at_rest(1e-3, PE, at);
                    s.velocity = if k % 2 == 0 { speed } else { -speed };
                    world.add_sphere(s).unwrap();
                }
            } else {
                let mut s = SphereSpec::at_rest(1e-3, PE, DVec3::ZERO);
                s.velocity = speed;
                world.add_sphere(s).unwrap();
                if bodies == "two spheres" {
                    // Far apart, moving apart: the test counts displacements, not gaps.
                    let mut t = SphereSpec::at_rest(1e-3, PE, DVec3::new(0.0, 0.05, 0.0));
                    t.velocity = -speed;
                    world.add_sphere(t).unwrap();
                }
            }
            world.prepare().unwrap();
            let built = world.neighbour_rebuilds();
            let steps = |world: &mut World<OwnSpinLaw>, n: u64| {
                if blocks {
                    world.run_steps(n).unwrap();
                } else {
                    (0..n).for_each(|_| world.step().unwrap());
                }
            };
            steps(&mut world, every - 1);
            assert_eq!(
                world.neighbour_rebuilds(),
                built,
                "{bodies}, {} steps ({blocks})",
                every - 1
            );
            steps(&mut world, 1);
            assert_eq!(
                world.neighbour_rebuilds(),
                built + 1,
                "{bodies}, {every} steps ({blocks})"
            );
            steps(&mut world, every * 9);
            assert_eq!(
                world.neighbour_rebuilds(),
                built + 10,
                "{bodies} ({blocks})"
            );
        }
    }
}

/// A proximity check of the mesh triangles between rebuilds (the mesh moved half a skin) needs
/// no rebuild of the pair list: it looks as far as each particle may still go (the skin, its
/// extra skin and its distance from its centre at the rebuild) and the meshes' half a skin.
/// A sphere at 1.1 m/s alone (an extra skin of 1 mm) keeps its list 114 steps of 10 us (0.25
/// mm skin) while a plate moving at 2 m/s is checked every 7 steps: 16 checks between two
/// rebuilds, and one with each. (`mesh_contact.rs` checks that no touched triangle is missing
/// from a list.)
#[test]
fn a_mesh_check_between_rebuilds_keeps_the_pair_list() {
    for blocks in [false, true] {
        let settings = WorldSettings {
            gravity: DVec3::ZERO,
            time_step: TimeStepChoice::Fixed(1e-5),
            skin: Some(0.25e-3),
            ..WorldSettings::default()
        };
        let mut world = World::new(pellet_materials(), OwnSpinLaw::default(), settings).unwrap();
        let mut s = SphereSpec::at_rest(1e-3, PE, DVec3::ZERO);
        s.velocity = DVec3::new(1.1, 0.0, 0.0);
        world.add_sphere(s).unwrap();
        let plate = plate(
            DVec3::new(-0.05, -0.05, -0.1),
            DVec3::new(0.1, 0.0, 0.0),
            DVec3::new(0.0, 0.1, 0.0),
            2,
            2,
        )
        .unwrap();
        let motion = Motion::Translate {
            velocity: DVec3::new(0.0, 2.0, 0.0),
            start: 0.0,
            stop: f64::INFINITY,
        };
        world
            .add_mesh(MeshWall::new(Arc::new(plate), STEEL, motion))
            .unwrap();
        world.prepare().unwrap();
        let (built, checked) = (world.neighbour_rebuilds(), world.mesh_proximity_checks());
        let steps = |world: &mut World<OwnSpinLaw>, n: u64| {
            if blocks {
                world.run_steps(n).unwrap();
            } else {
                (0..n).for_each(|_| world.step().unwrap());
            }
        };
        steps(&mut world, 113);
        assert_eq!(world.neighbour_rebuilds(), built, "113 steps ({blocks})");
        assert_eq!(world.mesh_proximity_checks(), checked + 16, "({blocks})");
        steps(&mut world, 1);
        assert_eq!(
            world.neighbour_rebuilds(),
            built + 1,
            "114 steps ({blocks})"
        );
        assert_eq!(world.mesh_proximity_checks(), checked + 17, "({blocks})");
        steps(&mut world, 114 * 9);
        assert_eq!(world.neighbour_rebuilds(), built + 10, "({blocks})");
        assert_eq!(world.mesh_proximity_checks(), checked + 170, "({blocks})");
    }
}

fn same_on_1_2_and_4_threads<L: ForceLaw + Default>(steps: u64) {
    let reference = run_on::<L>(1, steps);
    assert!(
        reference.neighbour_rebuilds() > 5,
        "the scene must rebuild the list"
    );
    assert!(
        reference.pair_contact_count() > 300,
        "the scene must have many contacts"
    );
    let impacts = reference.impacts();
    assert!(
        impacts.total_new_contacts(0) > 1000 && impacts.total_new_contacts(1) > 100,
        "and many impacts, of pairs and on the drum: {} and {}",
        impacts.total_new_contacts(0),
        impacts.total_new_contacts(1)
    );
    for threads in [2, 4] {
        let other = run_on::<L>(threads, steps);
        assert_same(&reference, &other, &format!("on {threads} threads"));
    }
}

/// Asserts that `other` is bitwise `reference`: particle and clump state, wall loads, contact
/// count, impact statistics and their sums (`case` names the difference in the message).
fn assert_same<L: ForceLaw>(reference: &World<L>, other: &World<L>, case: &str) {
    let (a, b) = (reference.particles(), other.particles());
    let bits = |v: &[DVec3]| {
        v.iter()
            .flat_map(|x| x.to_array().map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        bits(a.positions()),
        bits(b.positions()),
        "positions differ {case}"
    );
    assert_eq!(
        bits(a.velocities()),
        bits(b.velocities()),
        "velocities differ {case}"
    );
    assert_eq!(
        bits(a.angular_velocities()),
        bits(b.angular_velocities()),
        "spins differ {case}"
    );
    assert_eq!(
        reference.wall_loads(),
        other.wall_loads(),
        "wall loads differ {case}"
    );
    assert_eq!(reference.pair_contact_count(), other.pair_contact_count());
    assert_eq!(reference.clumps(), other.clumps(), "clumps differ {case}");
    assert_eq!(
        reference.impacts(),
        other.impacts(),
        "impact statistics differ {case}"
    );
    let sums = |w: &World<L>| {
        w.impacts()
            .per_kind()
            .iter()
            .map(|k| [k.speed_sum.to_bits(), k.energy_sum.to_bits()])
            .collect::<Vec<_>>()
    };
    assert_eq!(
        sums(reference),
        sums(other),
        "impact sums differ in their bits {case}"
    );
}
