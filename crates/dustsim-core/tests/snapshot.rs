//! A world restored from a snapshot continues bit for bit like the world it was taken from,
//! contact history (tangential springs, rolling springs, wall contacts) and clumps included.

use dustsim_core::math::DVec3;
use dustsim_core::model::law::ContactLaw;
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::ElasticPlasticSpringDashpot;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::World;
use dustsim_testers::scene::{small_drum, small_filled_drum};

type Law = ContactLaw<Hertz, Mindlin, ElasticPlasticSpringDashpot>;

fn empty_drum() -> World<Law> {
    small_drum(Law::default()).unwrap()
}

fn filled_drum() -> World<Law> {
    small_filled_drum(Law::default()).unwrap()
}

#[test]
fn restored_world_continues_bit_for_bit() {
    let mut original = filled_drum();
    original.run_steps(6000).unwrap();
    let state = original.snapshot().unwrap();
    assert!(
        !state.pairs.is_empty(),
        "the snapshot must hold pair history"
    );
    assert!(
        state.wall_history.iter().any(|w| *w != 0.0),
        "and wall history"
    );
    original.run_steps(2000).unwrap();

    let mut resumed = empty_drum();
    resumed.restore(state).unwrap();
    resumed.run_steps(2000).unwrap();

    let bits = |v: &[DVec3]| {
        v.iter()
            .flat_map(|x| x.to_array().map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    let (a, b) = (original.particles(), resumed.particles());
    assert_eq!(bits(a.positions()), bits(b.positions()));
    assert_eq!(bits(a.velocities()), bits(b.velocities()));
    assert_eq!(bits(a.angular_velocities()), bits(b.angular_velocities()));
    assert_eq!(original.time().to_bits(), resumed.time().to_bits());
    assert_eq!(original.wall_loads(), resumed.wall_loads());
    assert!(!original.clumps().is_empty(), "the drum holds clumps");
    assert_eq!(original.clumps(), resumed.clumps());
    // The impact counts go on from the snapshot's, and the contacts that touched at the
    // snapshot are not counted again after it.
    assert!(original.impacts().total_new_contacts(0) > 0);
    assert_eq!(original.impacts(), resumed.impacts());
}

/// A state whose clumps are numbered out of the order of their members (as a checkpoint saved
/// before the clumps were kept in that order) is renumbered when restored and continues bit
/// for bit.
#[test]
fn clumps_out_of_member_order_are_renumbered_on_restore() {
    use dustsim_core::body::Particles;
    use dustsim_core::body::clumps::Clumps;
    let mut original = filled_drum();
    original.run_steps(3000).unwrap();
    let mut state = original.snapshot().unwrap();
    original.run_steps(1000).unwrap();

    // The same clumps in reverse order.
    let mut clumps = state.clumps.clone().into_arrays();
    let n = clumps.position.len();
    assert!(n > 2, "the drum holds clumps");
    let reverse = |v: &mut Vec<DVec3>| v.reverse();
    reverse(&mut clumps.position);
    reverse(&mut clumps.velocity);
    reverse(&mut clumps.angular_momentum);
    reverse(&mut clumps.angular_velocity);
    reverse(&mut clumps.inertia);
    reverse(&mut clumps.force);
    reverse(&mut clumps.torque);
    clumps.orientation.reverse();
    clumps.mass.reverse();
    clumps.density.reverse();
    let mut particles = state.particles.clone().into_arrays();
    for c in particles.clump.iter_mut().filter(|c| **c != u32::MAX) {
        *c = (n - 1) as u32 - *c;
    }
    let (mut start, mut members) = (vec![0u32], Vec::new());
    for c in 0..n {
        members.extend(
            (0..particles.clump.len() as u32).filter(|&k| particles.clump[k as usize] == c as u32),
        );
        start.push(members.len() as u32);
    }
    (clumps.member_start, clumps.members) = (start, members);
    state.clumps = Clumps::from_arrays(clumps).unwrap();
    state.particles = Particles::from_arrays(particles).unwrap();

    let mut resumed = empty_drum();
    resumed.restore(state).unwrap();
    resumed.run_steps(1000).unwrap();
    let bits = |v: &[DVec3]| {
        v.iter()
            .flat_map(|x| x.to_array().map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    let (a, b) = (original.particles(), resumed.particles());
    assert_eq!(bits(a.positions()), bits(b.positions()));
    assert_eq!(bits(a.velocities()), bits(b.velocities()));
    assert_eq!(bits(a.angular_velocities()), bits(b.angular_velocities()));
    assert_eq!(original.clumps(), resumed.clumps(), "renumbered as before");
}
