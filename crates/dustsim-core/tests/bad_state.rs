//! A state that blows up (time step far too large for the stiffness) stops the run with an
//! error naming the particle and the likely cause, never a panic; bad inputs are refused with
//! the parameter named.

use dustsim_core::DemError;
use dustsim_core::body::SphereSpec;
use dustsim_core::material::{InteractionProperties, Material, MaterialId, MaterialTable};
use dustsim_core::math::DVec3;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::timestep::TimeStepChoice;
use dustsim_validation::hertz_mindlin;

fn steel_world(dt: f64) -> World<dustsim_validation::HertzMindlin> {
    let steel = Material {
        density: 7800.0,
        poisson_ratio: 0.3,
        shear_modulus: 7e10,
    };
    let i = InteractionProperties {
        restitution: 0.9,
        friction: 0.3,
        rolling_friction: 0.0,
    };
    let materials = MaterialTable::new(vec![steel], &[(MaterialId(0), MaterialId(0), i)]).unwrap();
    let settings = WorldSettings {
        gravity: DVec3::ZERO,
        time_step: TimeStepChoice::Fixed(dt),
        skin: None,
        expected_impact_speed: 10.0,
    };
    World::new(materials, hertz_mindlin(false), settings).unwrap()
}

#[test]
fn blow_up_names_particle_and_cause() {
    // A step of 1e10 s on steel spheres moving at 1e300 m/s: the positions overflow.
    let mut world = steel_world(1e10);
    world
        .add_sphere(SphereSpec::at_rest(1e-3, MaterialId(0), DVec3::ZERO))
        .unwrap();
    let mut fast = SphereSpec::at_rest(1e-3, MaterialId(0), DVec3::X * 0.01);
    fast.velocity = DVec3::X * 1e300;
    world.add_sphere(fast).unwrap();
    let error = world.step().expect_err("the state must overflow");
    match &error {
        DemError::NonFiniteState {
            particle_id,
            quantity,
            likely_cause,
            ..
        } => {
            assert_eq!(*particle_id, 1);
            assert_eq!(*quantity, "position");
            assert!(
                likely_cause.contains("time step too large"),
                "{likely_cause}"
            );
        }
        other => panic!("unexpected error {other:?}"),
    }
    assert!(error.to_string().contains("particle 1"), "{error}");
}

#[test]
fn bad_inputs_are_refused_with_the_parameter_named() {
    let mut world = steel_world(1e-7);
    let e = world
        .add_sphere(SphereSpec::at_rest(-1.0, MaterialId(0), DVec3::ZERO))
        .unwrap_err();
    assert!(e.to_string().contains("radius"), "{e}");
    let e = world
        .add_sphere(SphereSpec::at_rest(1e-3, MaterialId(5), DVec3::ZERO))
        .unwrap_err();
    assert!(matches!(e, DemError::UnknownMaterial { index: 5, .. }));
    let e = world
        .add_sphere(SphereSpec::at_rest(
            1e-3,
            MaterialId(0),
            DVec3::splat(f64::NAN),
        ))
        .unwrap_err();
    assert!(e.to_string().contains("position"), "{e}");
}
