//! Removing bodies from a running world (`World::remove_bodies`): the rest goes on exactly as
//! a world that never held the removed bodies, clumps go whole, every array stays consistent,
//! and a removal is part of the state a snapshot carries on.

use dustsim_core::body::SphereSpec;
use dustsim_core::body::clump::DensityConvention;
use dustsim_core::body::clumps::ClumpSpec;
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::model::law::ContactLaw;
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::ElasticPlasticSpringDashpot;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::wall::{Motion, Wall, WallShape};
use dustsim_testers::pellets::pellet_template;
use dustsim_testers::scene::{PE, STEEL, lattice, pellet_materials};

type Law = ContactLaw<Hertz, Mindlin, ElasticPlasticSpringDashpot>;

const R: f64 = 1.9e-3;

/// A steel floor and a column of spheres over x in [0, 30 mm]; with `second`, a second column
/// over x in [100, 130 mm], added after the first (so the first keeps its ids and order).
fn columns(second: bool) -> World<Law> {
    let mut world =
        World::new(pellet_materials(), Law::default(), WorldSettings::default()).unwrap();
    world
        .add_wall(Wall::new(
            WallShape::Plane {
                point: DVec3::ZERO,
                normal: DVec3::Z,
            },
            STEEL,
            Motion::Fixed,
        ))
        .unwrap();
    let offsets: &[f64] = if second { &[0.0, 0.1] } else { &[0.0] };
    for &x0 in offsets {
        for x in lattice(
            DVec3::new(x0, 0.0, 0.0),
            DVec3::new(x0 + 0.03, 0.03, 0.05),
            4.1e-3,
            300,
        ) {
            world
                .add_sphere(SphereSpec::at_rest(R, PE, x + DVec3::new(0.0, 0.0, R)))
                .unwrap();
        }
    }
    world
}

fn bits(v: &[DVec3]) -> Vec<u64> {
    v.iter()
        .flat_map(|x| x.to_array().map(f64::to_bits))
        .collect()
}

#[test]
fn the_rest_goes_on_as_if_the_removed_bodies_never_were() {
    let mut alone = columns(false);
    let mut both = columns(true);
    let n = alone.particles().len();
    assert_eq!(both.particles().len(), 2 * n);
    // While the columns settle they touch each other and the floor: history to carry.
    alone.run_steps(3000).unwrap();
    both.run_steps(3000).unwrap();
    let removed = both.remove_bodies(|x| x.x > 0.05).unwrap();
    assert_eq!(removed.bodies, n);
    assert_eq!(removed.spheres, n);
    let mass: f64 = both.particles().masses().iter().sum();
    assert!((removed.mass - mass).abs() <= 1e-12 * mass, "{removed:?}");
    assert_eq!(both.particles().len(), n);
    alone.run_steps(2000).unwrap();
    both.run_steps(2000).unwrap();
    assert_eq!(alone.particles().ids(), both.particles().ids());
    assert_eq!(
        bits(alone.particles().positions()),
        bits(both.particles().positions())
    );
    assert_eq!(
        bits(alone.particles().velocities()),
        bits(both.particles().velocities())
    );
    assert_eq!(
        bits(alone.particles().angular_velocities()),
        bits(both.particles().angular_velocities())
    );
    assert_eq!(alone.time().to_bits(), both.time().to_bits());
}

#[test]
fn removing_nothing_changes_nothing() {
    let mut a = columns(false);
    let mut b = columns(false);
    a.run_steps(1000).unwrap();
    b.run_steps(1000).unwrap();
    let removed = b.remove_bodies(|x| x.z > 1.0).unwrap();
    assert_eq!(removed.bodies, 0);
    a.run_steps(500).unwrap();
    b.run_steps(500).unwrap();
    assert_eq!(
        bits(a.particles().positions()),
        bits(b.particles().positions())
    );
}

/// Pellet-4s above a floor, half of them high up.
fn pellets() -> World<Law> {
    let mut world =
        World::new(pellet_materials(), Law::default(), WorldSettings::default()).unwrap();
    world
        .add_wall(Wall::new(
            WallShape::Cylinder {
                base: DVec3::ZERO,
                axis: DVec3::Z,
                radius: 0.03,
                length: 0.2,
                capped: true,
            },
            STEEL,
            Motion::Fixed,
        ))
        .unwrap();
    let template = pellet_template("pellet-4s").unwrap();
    let sites = lattice(
        DVec3::new(-0.02, -0.02, 0.005),
        DVec3::new(0.02, 0.02, 0.19),
        8e-3,
        200,
    );
    for (k, x) in sites.into_iter().enumerate() {
        let q = DQuat::from_rotation_y(0.3 * k as f64) * DQuat::from_rotation_z(0.7 * k as f64);
        let mut spec = ClumpSpec::at_rest(PE, DensityConvention::Material, x, q);
        spec.velocity = DVec3::new(0.0, 0.0, -0.1);
        world.add_clump(&template, spec).unwrap();
    }
    world
}

#[test]
fn clumps_go_whole_by_their_centre_of_mass() {
    let mut world = pellets();
    world.run_steps(4000).unwrap();
    let mut heights: Vec<f64> = world.clumps().positions().iter().map(|x| x.z).collect();
    heights.sort_by(f64::total_cmp);
    let height = heights[heights.len() * 2 / 3];
    let before = world.clumps().len();
    let above = world
        .clumps()
        .positions()
        .iter()
        .filter(|x| x.z > height)
        .count();
    assert!(above > 20 && above < before - 20, "{above} of {before}");
    let removed = world.remove_bodies(|x| x.z > height).unwrap();
    assert_eq!(removed.bodies, above);
    assert_eq!(removed.spheres, 4 * above);
    let clumps = world.clumps();
    assert_eq!(clumps.len(), before - above);
    assert_eq!(world.particles().len(), 4 * clumps.len());
    assert!(clumps.positions().iter().all(|x| x.z <= height));
    // Every member points at its clump and sits where the clump puts it.
    for c in 0..clumps.len() {
        let members = clumps.members_of(c);
        assert_eq!(members.len(), 4);
        for &k in members {
            let k = k as usize;
            assert_eq!(world.particles().clumps()[k] as usize, c);
            let placed = clumps.positions()[c]
                + clumps.orientations()[c] * world.particles().clump_offsets()[k];
            assert!((placed - world.particles().positions()[k]).length() < 1e-12);
        }
    }
    // It goes on, and a snapshot after the removal carries on bit for bit.
    world.run_steps(500).unwrap();
    let state = world.snapshot().unwrap();
    world.run_steps(1000).unwrap();
    let mut resumed = pellets();
    resumed.restore(state).unwrap();
    resumed.run_steps(1000).unwrap();
    assert_eq!(world.clumps(), resumed.clumps());
    assert_eq!(
        bits(world.particles().positions()),
        bits(resumed.particles().positions())
    );
    assert!(world.clumps().positions().iter().all(|x| x.is_finite()));
}
