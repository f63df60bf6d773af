//! Renumbering the particles of a running world (`WorldState::renumber`, and the spatial sort
//! that uses it): every particle keeps its state, every contact its history (a pair whose
//! bodies swap places seen from the other side), so that the run goes on as it would have,
//! the sums of each particle's contacts only added in another order.
//!
//! The scene: spheres and two-sphere clumps in a turning mesh drum with lifters and in an
//! analytic drum (wall histories, mesh contact memory, sliding and rolling contacts with
//! springs), the law with the elastic-plastic rolling spring (a history of its own). After a
//! renumbering that reverses the bodies' order (so every pair's i and j swap), one step must
//! give each particle, by id, the force and torque of the world left alone to round-off; a
//! pair history not turned round would give the sliding and rolling springs the wrong sign.

use dustsim_core::body::clump::DensityConvention;
use dustsim_core::body::clumps::ClumpSpec;
use dustsim_core::body::{NO_CLUMP, SphereSpec};
use dustsim_core::contact::history::HistoryWords;
use dustsim_core::math::DVec3;
use dustsim_core::model::law::{ContactLaw, ForceLaw};
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::ElasticPlasticSpringDashpot;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::random::{SplitMix64, random_orientation};
use dustsim_core::wall::{MeshWall, Motion, Wall, WallShape};
use dustsim_testers::geometry::{Drum, DrumEnds};
use dustsim_testers::pellets::pellet_template;
use dustsim_testers::scene::{PE, STEEL, lattice, pellet_materials};
use std::sync::Arc;

type Law = ContactLaw<Hertz, Mindlin, ElasticPlasticSpringDashpot>;

fn turning() -> Motion {
    Motion::Rotate {
        pivot: DVec3::ZERO,
        axis: DVec3::X,
        angular_speed: 3.0,
        start: 0.0,
        ramp: 0.01,
    }
}

/// 300 spheres and 150 two-sphere clumps dropped into a turning drum: a mesh drum with four
/// lifters (`mesh`) or an analytic capped cylinder.
fn drum_world(mesh: bool) -> World<Law> {
    let mut world =
        World::new(pellet_materials(), Law::default(), WorldSettings::default()).unwrap();
    if mesh {
        let drum = Drum {
            inner_diameter: 0.12,
            length: 0.03,
            lifters: 4,
            lifter_height: 0.007,
            lifter_thickness: 0.002,
            lifter_length: 0.03,
            ends: DrumEnds::Flat,
            segments: 48,
        };
        let mesh = MeshWall::new(Arc::new(drum.mesh().unwrap()), STEEL, turning());
        world.add_mesh(mesh).unwrap();
    } else {
        let shape = WallShape::Cylinder {
            base: DVec3::ZERO,
            axis: DVec3::X,
            radius: 0.05,
            length: 0.03,
            capped: true,
        };
        world.add_wall(Wall::new(shape, STEEL, turning())).unwrap();
    }
    let mut rng = SplitMix64::new(11);
    let points = lattice(
        DVec3::new(0.0, -0.03, -0.04),
        DVec3::new(0.03, 0.03, 0.0),
        4.4e-3,
        450,
    );
    assert_eq!(points.len(), 450);
    let pellet = pellet_template("pellet-2s").unwrap();
    for (k, x) in points.into_iter().enumerate() {
        if k % 3 == 2 {
            let spec = ClumpSpec::at_rest(
                PE,
                DensityConvention::Material,
                x,
                random_orientation(&mut rng),
            );
            world.add_clump(&pellet, spec).unwrap();
        } else {
            let s = SphereSpec::at_rest(1.9e-3 * rng.range(0.9, 1.0), PE, x);
            world.add_sphere(s).unwrap();
        }
    }
    world.sort_particles_spatially().unwrap();
    world
}

/// The bodies' order reversed (each clump's members kept together, in their order): every
/// pair's i and j swap places.
fn reversed_bodies<L: ForceLaw>(world: &World<L>) -> Vec<usize> {
    let clump = world.particles().clumps();
    let mut bodies: Vec<Vec<usize>> = Vec::new();
    for k in 0..clump.len() {
        let starts = clump[k] == NO_CLUMP || k == 0 || clump[k - 1] != clump[k];
        if starts {
            bodies.push(vec![k]);
        } else {
            bodies.last_mut().unwrap().push(k);
        }
    }
    bodies.into_iter().rev().flatten().collect()
}

/// The world renumbered by `order` through a snapshot, with the pair histories turned round by
/// `swap`.
fn renumbered(world: &mut World<Law>, order: &[usize], swap: bool) -> World<Law> {
    let mut copy = world.clone();
    let mut state = copy.snapshot().unwrap();
    state
        .renumber(order, |words| {
            if swap {
                <Law as ForceLaw>::History::read_words(words)
                    .swapped()
                    .write_words(words)
            }
        })
        .unwrap();
    copy.restore(state).unwrap();
    copy
}

/// Per particle id: force, torque, velocity and angular velocity.
fn by_id<L: ForceLaw>(world: &World<L>) -> Vec<[DVec3; 4]> {
    let p = world.particles();
    let mut out = vec![[DVec3::ZERO; 4]; p.len()];
    for k in 0..p.len() {
        out[p.ids()[k].0 as usize] = [
            p.forces()[k],
            p.torques()[k],
            p.velocities()[k],
            p.angular_velocities()[k],
        ];
    }
    out
}

/// The largest difference of the forces (relative to the largest force) and of the torques
/// (to the largest torque) of two worlds' particles by id.
fn largest_difference<L: ForceLaw>(a: &World<L>, b: &World<L>) -> (f64, f64) {
    let (a, b) = (by_id(a), by_id(b));
    let scale = |k: usize| a.iter().map(|x| x[k].length()).fold(0.0, f64::max);
    let diff = |k: usize| {
        a.iter()
            .zip(&b)
            .map(|(x, y)| (x[k] - y[k]).length())
            .fold(0.0, f64::max)
            / scale(k)
    };
    (diff(0), diff(1))
}

/// Runs `world` into the turning drum until the bed lies on the wall, sliding and rolling.
fn settled(mesh: bool) -> World<Law> {
    let mut world = drum_world(mesh);
    world.run_for(0.15).unwrap();
    assert!(world.pair_contact_count() > 200, "a bed with contacts");
    assert!(world.wall_contact_count() > 50, "a bed on the wall");
    world
}

#[test]
fn a_renumbered_world_goes_on_with_every_contact_and_its_history() {
    for mesh in [true, false] {
        let mut world = settled(mesh);
        let order = reversed_bodies(&world);
        let mut turned = renumbered(&mut world, &order, true);
        assert_ne!(
            turned.particles().ids(),
            world.particles().ids(),
            "renumbered"
        );
        assert_eq!(
            by_id(&turned),
            by_id(&world),
            "state and forces move with the ids"
        );
        for _ in 0..20 {
            world.step().unwrap();
            turned.step().unwrap();
        }
        let (force, torque) = largest_difference(&world, &turned);
        assert!(
            force < 1e-12 && torque < 1e-12,
            "mesh {mesh}: forces differ by {force:e}, torques by {torque:e} of the largest"
        );
        assert_eq!(world.pair_contact_count(), turned.pair_contact_count());
        assert_eq!(world.wall_contact_count(), turned.wall_contact_count());
        let counts = |w: &World<Law>| {
            let i = w.impacts();
            (0..i.kinds())
                .map(|k| i.total_new_contacts(k))
                .collect::<Vec<_>>()
        };
        assert_eq!(counts(&world), counts(&turned), "no contact counted again");
    }
}

#[test]
fn an_order_that_is_not_a_permutation_is_refused() {
    let mut world = drum_world(false);
    let mut state = world.snapshot().unwrap();
    let n = state.particles.len();
    let mut twice: Vec<usize> = (0..n).collect();
    twice[1] = 0;
    let before = state.clone();
    assert!(state.renumber(&twice, |_| {}).is_err());
    assert!(
        state
            .renumber(&(0..n - 1).collect::<Vec<_>>(), |_| {})
            .is_err()
    );
    assert!(
        state
            .renumber(&(1..=n).collect::<Vec<_>>(), |_| {})
            .is_err()
    );
    assert_eq!(state, before, "left as it was");
}

#[test]
fn a_pair_history_left_as_it_was_would_turn_the_springs_round() {
    // The check of the test above: without the swap, the springs of the swapped pairs point
    // the wrong way and the forces differ at once.
    let mut world = settled(false);
    let order = reversed_bodies(&world);
    let mut unturned = renumbered(&mut world, &order, false);
    world.step().unwrap();
    unturned.step().unwrap();
    let (force, torque) = largest_difference(&world, &unturned);
    assert!(
        force > 1e-4 || torque > 1e-4,
        "forces differ by {force:e}, torques by {torque:e}"
    );
}

#[test]
fn sorting_a_running_world_keeps_each_particle_and_the_run_close() {
    let mut world = settled(true);
    let mut sorted = world.clone();
    // The bed has turned since the fill was sorted: the order is no longer the curve's.
    sorted.sort_particles_spatially().unwrap();
    assert_ne!(sorted.particles().ids(), world.particles().ids());
    assert_eq!(by_id(&sorted), by_id(&world));
    let mut again = sorted.clone();
    again.sort_particles_spatially().unwrap();
    assert_eq!(
        again.particles().ids(),
        sorted.particles().ids(),
        "a sorted world stays"
    );
    for _ in 0..20 {
        world.step().unwrap();
        sorted.step().unwrap();
    }
    let (force, torque) = largest_difference(&world, &sorted);
    assert!(force < 1e-12 && torque < 1e-12, "{force:e} {torque:e}");
}

/// `world` sorted every 100 steps, run `steps` steps on `threads` threads (in blocks of
/// `run_steps`, or step by step).
fn run_sorting(mut world: World<Law>, threads: usize, steps: u64, blocks: bool) -> World<Law> {
    world.sort_particles_every(std::num::NonZeroU64::new(100));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        if blocks {
            world.run_steps(steps).unwrap();
        } else {
            for _ in 0..steps {
                world.step().unwrap();
            }
        }
    });
    world
}

/// Every particle array, the wall loads and the impact statistics, for bitwise comparison.
fn fingerprint(world: &World<Law>) -> String {
    let p = world.particles();
    format!(
        "{:?} {:?} {:?} {:?} {:?} {:?} {:?}",
        p.ids(),
        p.positions(),
        p.velocities(),
        p.angular_velocities(),
        world.clumps().orientations(),
        world.wall_loads(),
        world.impacts()
    )
}

#[test]
fn runs_that_sort_as_they_go_are_bitwise_the_same_on_any_thread_count_in_blocks_and_resumed() {
    let start = settled(true);
    let steps = 350; // three sorts, the first after 100 steps (the settled world's count is not a multiple)
    let reference = run_sorting(start.clone(), 1, steps, true);
    assert_ne!(
        reference.particles().ids(),
        start.particles().ids(),
        "the run sorted"
    );
    for threads in [2, 4] {
        assert_eq!(
            fingerprint(&run_sorting(start.clone(), threads, steps, true)),
            fingerprint(&reference),
            "{threads} threads"
        );
    }
    assert_eq!(
        fingerprint(&run_sorting(start.clone(), 2, steps, false)),
        fingerprint(&reference),
        "step by step"
    );
    // Stopped at a sort's step (before it), saved, restored into a new world, run on.
    let mut first = run_sorting(start.clone(), 2, 0, true);
    let to_sort = 100 - first.step_count() % 100;
    first = run_sorting(first, 2, to_sort, true);
    let state = first.snapshot().unwrap();
    let mut resumed = drum_world(true);
    resumed.restore(state).unwrap();
    let resumed = run_sorting(resumed, 2, steps - to_sort, true);
    assert_eq!(fingerprint(&resumed), fingerprint(&reference), "resumed");
}
