//! Rolling friction: a sphere launched rolling (v0, w0 = v0 / R) on a flat plate decelerates at
//! (5/7) mu_r g under a constant resisting torque mu_r R F_n and stops after
//! s = 7 v0^2 / (10 mu_r g). Checked for the constant directional torque model (the seed's
//! eq. 2) and for the elastic-plastic spring model once its spring is saturated. Tolerance 2 %.

use super::{CaseReport, Check, two_materials};
use crate::body::SphereSpec;
use crate::material::{InteractionProperties, PairCoefficients};
use crate::math::DVec3;
use crate::model::law::{ContactLaw, ForceLaw};
use crate::model::normal::Hertz;
use crate::model::rolling::{ConstantDirectionalTorque, ElasticPlasticSpringDashpot};
use crate::model::tangential::Mindlin;
use crate::pipeline::{World, WorldSettings};
use crate::scene::POLYETHYLENE;
use crate::timestep::TimeStepChoice;

const G: f64 = 9.81;
const RADIUS: f64 = 1.9e-3;
/// Rolling friction coefficient of the case.
pub const ROLLING_FRICTION: f64 = 0.05;
/// Launch speed, m/s.
pub const LAUNCH_SPEED: f64 = 0.1;

/// Distance a sphere launched rolling at `LAUNCH_SPEED` travels until its velocity first
/// reverses or vanishes, m.
pub fn stopping_distance<L: ForceLaw>(law: L) -> f64 {
    let interaction = InteractionProperties {
        restitution: 0.5,
        friction: 0.5,
        rolling_friction: ROLLING_FRICTION,
    };
    let materials = two_materials(POLYETHYLENE, POLYETHYLENE, interaction);
    let e_star =
        PairCoefficients::new(&POLYETHYLENE, &POLYETHYLENE, &interaction).effective_youngs_modulus;
    let settings = WorldSettings {
        gravity: DVec3::new(0.0, 0.0, -G),
        time_step: TimeStepChoice::RayleighFraction(0.1),
        skin: None,
        expected_impact_speed: 0.1,
    };
    let mut world = World::new(materials, law, settings).expect("valid");
    world.add_wall(super::floor(DVec3::Z)).expect("valid wall");
    let mass = POLYETHYLENE.density * 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3);
    let overlap = (mass * G / (4.0 / 3.0 * e_star * RADIUS.sqrt())).powf(2.0 / 3.0);
    let mut s = SphereSpec::at_rest(RADIUS, 0, DVec3::new(0.0, 0.0, RADIUS - overlap));
    s.velocity = DVec3::new(LAUNCH_SPEED, 0.0, 0.0);
    s.angular_velocity = DVec3::new(0.0, LAUNCH_SPEED / (RADIUS - overlap), 0.0);
    world.add_sphere(s).expect("valid sphere");
    let expected_time = LAUNCH_SPEED / (5.0 / 7.0 * ROLLING_FRICTION * G);
    while world.time() < 3.0 * expected_time {
        world.step().expect("finite");
        if world.particles.velocity[0].x <= 0.0 {
            break;
        }
    }
    world.particles.position[0].x
}

/// The rolling-friction case for both torque models.
pub fn rolling_friction_stop() -> CaseReport {
    let expected = 7.0 * LAUNCH_SPEED * LAUNCH_SPEED / (10.0 * ROLLING_FRICTION * G);
    let cdt = ContactLaw {
        normal: Hertz::default(),
        tangential: Mindlin,
        rolling: ConstantDirectionalTorque,
    };
    let epsd = ContactLaw {
        normal: Hertz::default(),
        tangential: Mindlin,
        rolling: ElasticPlasticSpringDashpot,
    };
    CaseReport {
        title: "Rolling friction: stopping distance".into(),
        description: format!(
            "Polyethylene sphere R = 1.9 mm launched rolling at {LAUNCH_SPEED} m/s on a polyethylene plane, \
             mu_r = {ROLLING_FRICTION}, mu = 0.5, Hertz-Mindlin, dt = 0.1 T_R. Expected 7 v0^2 / (10 mu_r g)."
        ),
        checks: vec![
            Check::within(
                "constant directional torque: distance (m)",
                stopping_distance(cdt),
                expected,
                0.02,
            ),
            Check::within(
                "elastic-plastic spring: distance (m)",
                stopping_distance(epsd),
                expected,
                0.02,
            ),
        ],
    }
}
