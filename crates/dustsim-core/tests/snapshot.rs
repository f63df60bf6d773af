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
