//! Moving analytic walls.
//! - Surface velocity enters the contact: a sphere at rest on a plane that starts translating in
//!   its own plane at V slides, then rolls without slip at (2/7) V (angular momentum about the
//!   contact point), its contact point moving at V. Tolerance 1 %.
//! - Tilting plate: a sphere with elastic-plastic rolling resistance mu_r on a plate tilted at
//!   0.02 rad/s starts to roll at atan(mu_r). Tolerance 0.5 deg.
//! - Drive torque: in steady rotation the time-averaged torque the bed exerts on the drum about
//!   its axis balances the gravitational torque of the bed about the axis (angular momentum
//!   balance). Tolerance 3 %.

use dustsim_core::body::SphereSpec;
use dustsim_core::material::{InteractionProperties, MaterialId, MaterialTable};
use dustsim_core::math::DVec3;
use dustsim_core::model::law::{ContactLaw, ForceLaw};
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::ElasticPlasticSpringDashpot;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::random::SplitMix64;
use dustsim_core::timestep::TimeStepChoice;
use dustsim_core::wall::{Motion, Wall, WallShape};
use dustsim_testers::scene::{PE, POLYETHYLENE, STEEL, lattice, pellet_materials};
use dustsim_validation::hertz_mindlin;

const R: f64 = 1.9e-3;

fn single_material(friction: f64, rolling_friction: f64) -> MaterialTable {
    let i = InteractionProperties {
        restitution: 0.5,
        friction,
        rolling_friction,
    };
    MaterialTable::new(vec![POLYETHYLENE], &[(MaterialId(0), MaterialId(0), i)]).unwrap()
}

fn settings() -> WorldSettings {
    WorldSettings {
        time_step: TimeStepChoice::RayleighFraction(0.1),
        expected_impact_speed: 0.5,
        ..WorldSettings::default()
    }
}

fn resting_sphere<L: ForceLaw>(world: &mut World<L>) {
    // Settle onto the plane first.
    world
        .add_sphere(SphereSpec::at_rest(
            R,
            MaterialId(0),
            DVec3::new(0.0, 0.0, R),
        ))
        .unwrap();
}

#[test]
fn translating_plane_drags_a_sphere_into_rolling_at_two_sevenths() {
    let speed = 0.1;
    let mut world =
        World::new(single_material(0.5, 0.0), hertz_mindlin(false), settings()).unwrap();
    world
        .add_wall(Wall::new(
            WallShape::Plane {
                point: DVec3::ZERO,
                normal: DVec3::Z,
            },
            MaterialId(0),
            Motion::Translate {
                velocity: DVec3::X * speed,
                start: 0.05,
                stop: f64::INFINITY,
            },
        ))
        .unwrap();
    resting_sphere(&mut world);
    world.run_for(0.3).unwrap();
    let v = world.particles().velocities()[0];
    let w = world.particles().angular_velocities()[0];
    let contact_point_velocity = v.x - R * w.y;
    assert!((v.x / (2.0 / 7.0 * speed) - 1.0).abs() < 0.01, "v = {v}");
    assert!(
        (contact_point_velocity / speed - 1.0).abs() < 0.01,
        "contact point {contact_point_velocity}"
    );
}

#[test]
fn tilting_plate_onset_of_rolling_is_atan_of_rolling_friction() {
    let mu_r = 0.1;
    let rate = 0.02;
    let law: ContactLaw<Hertz, Mindlin, ElasticPlasticSpringDashpot> = ContactLaw::default();
    let mut world = World::new(single_material(0.8, mu_r), law, settings()).unwrap();
    let motion = Motion::Tilt {
        pivot: DVec3::ZERO,
        axis: DVec3::Y,
        angular_speed: rate,
        start: 0.2,
        final_angle: 0.5,
    };
    world
        .add_wall(Wall::new(
            WallShape::Plane {
                point: DVec3::ZERO,
                normal: DVec3::Z,
            },
            MaterialId(0),
            motion,
        ))
        .unwrap();
    resting_sphere(&mut world);
    world.run_for(0.2).unwrap();
    let onset = loop {
        world.run_steps(50).unwrap();
        let pose = world.walls()[0].pose;
        let in_plate_frame =
            pose.rotation.inverse() * (world.particles().positions()[0] - pose.pivot);
        if in_plate_frame.truncate().length() > 0.1 * R {
            break pose.rotation.to_axis_angle().1;
        }
        assert!(world.time() < 10.0, "the sphere never rolled");
    };
    let expected = mu_r.atan();
    assert!(
        (onset - expected).abs() < 0.5f64.to_radians(),
        "onset {:.3} deg, expected {:.3} deg",
        onset.to_degrees(),
        expected.to_degrees()
    );
}

#[test]
fn drive_torque_balances_the_gravitational_torque_of_the_bed() {
    let axis = DVec3::X;
    let law: ContactLaw<Hertz, Mindlin, ElasticPlasticSpringDashpot> = ContactLaw::default();
    let mut world = World::new(pellet_materials(), law, WorldSettings::default()).unwrap();
    world
        .add_wall(Wall::new(
            WallShape::Cylinder {
                base: DVec3::ZERO,
                axis,
                radius: 0.04,
                length: 0.02,
                capped: true,
            },
            STEEL,
            Motion::Rotate {
                pivot: DVec3::ZERO,
                axis,
                angular_speed: 2.0,
                start: 0.0,
                ramp: 0.1,
            },
        ))
        .unwrap();
    let mut rng = SplitMix64::new(11);
    let inside = |x: &DVec3| x.y.hypot(x.z) < 0.04 - 1.5 * R;
    let points: Vec<DVec3> = lattice(
        DVec3::new(0.0, -0.04, -0.04),
        DVec3::new(0.02, 0.04, 0.01),
        2.2 * R,
        usize::MAX,
    )
    .into_iter()
    .filter(inside)
    .take(200)
    .collect();
    assert_eq!(points.len(), 200);
    for x in points {
        world
            .add_sphere(SphereSpec::at_rest(R * rng.range(0.95, 1.0), PE, x))
            .unwrap();
    }
    world.run_for(0.8).unwrap();
    let g = world.settings().gravity;
    let (mut wall_torque, mut gravity_torque, mut samples) = (0.0, 0.0, 0.0);
    let end = world.time() + 1.5;
    while world.time() < end {
        world.step().unwrap();
        let p = world.particles();
        wall_torque += world.wall_loads()[0].torque.dot(axis);
        gravity_torque += (0..p.len())
            .map(|k| (p.positions()[k].cross(p.masses()[k] * g)).dot(axis))
            .sum::<f64>();
        samples += 1.0;
    }
    let (wall_torque, gravity_torque) = (wall_torque / samples, gravity_torque / samples);
    let contained = |x: &DVec3| x.y.hypot(x.z) < 0.04 && x.x > 0.0 && x.x < 0.02;
    assert!(
        world.particles().positions().iter().all(contained),
        "no sphere may leave the drum"
    );
    assert!(
        wall_torque < 0.0,
        "the bed resists the rotation: {wall_torque}"
    );
    assert!(
        (wall_torque / gravity_torque - 1.0).abs() < 0.03,
        "wall torque {wall_torque:.4e} N m, gravity torque {gravity_torque:.4e} N m"
    );
}
