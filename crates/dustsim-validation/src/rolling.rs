//! Rolling resistance, checked per form (docs/models.md sets them side by side).
//!
//! - Stopping distance: a sphere launched rolling (v0, w0 = v0 / R) on a flat plate at rest
//!   decelerates at (5/7) mu_r g under a constant resisting torque mu_r R F_n and stops after
//!   s = 7 v0^2 / (10 mu_r g). Every form agrees here (the plate does not spin, and the sphere
//!   does not spin about the normal): own spin (the source paper's eq. 2, EDEM), relative rolling
//!   (LIGGGHTS' cdt), relative with twisting (Lethe), and the elastic-plastic spring once
//!   saturated. Tolerance 0.1 % (the lever arm R - delta of the own-spin form differs from R by
//!   delta / R = 3e-5 here).
//! - Two equal spheres pressed together (linear spring, F_n = k_n delta), the torques of every
//!   form against hand-computed values: one sphere spinning about the line of centres (pure
//!   twist), and the two rolling on each other (w_j = -w_i), where the own-spin form gives each
//!   sphere twice the torque of the relative forms (lever |a| = R - delta/2 against R* = R/2).

use super::{CaseReport, Check, two_materials};
use dustsim_core::body::SphereSpec;
use dustsim_core::geometry::sphere_sphere::{BodyAtContact, sphere_sphere};
use dustsim_core::material::{InteractionProperties, MaterialId, PairCoefficients};
use dustsim_core::math::DVec3;
use dustsim_core::model::law::{ContactLaw, ForceLaw};
use dustsim_core::model::normal::{Hertz, LinearSpringDashpot};
use dustsim_core::model::rolling::{
    ElasticPlasticSpringDashpot, OwnSpinConstantTorque, RelativeConstantTorque,
    RelativeRollingConstantTorque,
};
use dustsim_core::model::tangential::{LinearTangential, Mindlin};
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::timestep::TimeStepChoice;
use dustsim_testers::scene::POLYETHYLENE;

const G: f64 = 9.81;
const RADIUS: f64 = 1.9e-3;
/// Rolling friction coefficient of the case.
pub const ROLLING_FRICTION: f64 = 0.05;
/// Launch speed, m/s.
pub const LAUNCH_SPEED: f64 = 0.1;
/// Largest relative error of the stopping distances.
pub const STOP_TOLERANCE: f64 = 1e-3;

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
    let mut s = SphereSpec::at_rest(
        RADIUS,
        MaterialId(0),
        DVec3::new(0.0, 0.0, RADIUS - overlap),
    );
    s.velocity = DVec3::new(LAUNCH_SPEED, 0.0, 0.0);
    s.angular_velocity = DVec3::new(0.0, LAUNCH_SPEED / (RADIUS - overlap), 0.0);
    world.add_sphere(s).expect("valid sphere");
    let expected_time = LAUNCH_SPEED / (5.0 / 7.0 * ROLLING_FRICTION * G);
    while world.time() < 3.0 * expected_time {
        world.step().expect("finite");
        if world.particles().velocities()[0].x <= 0.0 {
            break;
        }
    }
    world.particles().positions()[0].x
}

fn hertz_mindlin<R>(rolling: R) -> ContactLaw<Hertz, Mindlin, R> {
    ContactLaw {
        normal: Hertz::default(),
        tangential: Mindlin,
        rolling,
    }
}

/// The rolling-friction case for every rolling model.
pub fn rolling_friction_stop() -> CaseReport {
    let expected = 7.0 * LAUNCH_SPEED * LAUNCH_SPEED / (10.0 * ROLLING_FRICTION * G);
    let check = |name: &str, distance: f64| {
        Check::within(
            format!("{name}: distance (m)"),
            distance,
            expected,
            STOP_TOLERANCE,
        )
    };
    CaseReport {
        title: "Rolling friction: stopping distance, every form".into(),
        description: format!(
            "Polyethylene sphere R = 1.9 mm launched rolling at {LAUNCH_SPEED} m/s on a polyethylene plane, \
             mu_r = {ROLLING_FRICTION}, mu = 0.5, Hertz-Mindlin, dt = 0.1 T_R. Expected 7 v0^2 / (10 mu_r g) \
             for every form (the plane is at rest and the sphere does not spin about the normal)."
        ),
        checks: vec![
            check(
                "own spin (own-spin; source paper eq. 2, EDEM)",
                stopping_distance(hertz_mindlin(OwnSpinConstantTorque)),
            ),
            check(
                "relative rolling (relative-rolling; LIGGGHTS cdt)",
                stopping_distance(hertz_mindlin(RelativeRollingConstantTorque)),
            ),
            check(
                "relative with twisting (relative; Lethe)",
                stopping_distance(hertz_mindlin(RelativeConstantTorque)),
            ),
            check(
                "elastic-plastic spring (epsd)",
                stopping_distance(hertz_mindlin(ElasticPlasticSpringDashpot)),
            ),
        ],
    }
}

/// Radius of the pair case's spheres, m.
pub const PAIR_RADIUS: f64 = 2e-3;
/// Overlap of the pair case, m.
pub const PAIR_OVERLAP: f64 = 1e-5;
/// Normal stiffness of the pair case, N/m (F_n = k_n delta = 0.1 N).
pub const PAIR_STIFFNESS: f64 = 1e4;
/// Rolling friction coefficient of the pair case.
pub const PAIR_ROLLING_FRICTION: f64 = 0.1;

/// The rolling torques (on i, on j), N m, of `rolling` for two spheres of `PAIR_RADIUS`
/// overlapping by `PAIR_OVERLAP` along x (i on the +x side, so the normal is +x), at rest but
/// for the angular velocities `w_i` and `w_j` (rad/s), under a linear spring of
/// `PAIR_STIFFNESS`.
pub fn pair_rolling_torques<R: dustsim_core::model::RollingModel>(
    rolling: R,
    w_i: DVec3,
    w_j: DVec3,
) -> (DVec3, DVec3) {
    let law = ContactLaw {
        normal: LinearSpringDashpot {
            normal_stiffness: PAIR_STIFFNESS,
            clip_attractive: false,
        },
        tangential: LinearTangential::default(),
        rolling,
    };
    let interaction = InteractionProperties {
        restitution: 0.5,
        friction: 0.5,
        rolling_friction: PAIR_ROLLING_FRICTION,
    };
    let params = law.params(&PairCoefficients::new(
        &POLYETHYLENE,
        &POLYETHYLENE,
        &interaction,
    ));
    let mass = 3.2e-5;
    let body = |x: f64, w: DVec3| BodyAtContact {
        position: DVec3::new(x, 0.0, 0.0),
        velocity: DVec3::ZERO,
        angular_velocity: w,
        radius: PAIR_RADIUS,
        mass,
    };
    let (k, _, _) = sphere_sphere(
        &body(2.0 * PAIR_RADIUS - PAIR_OVERLAP, w_i),
        &body(0.0, w_j),
    )
    .expect("the spheres overlap");
    let mut history = Default::default();
    let cf = law.evaluate(&params, &k, &mut history, 1e-6);
    (cf.rolling_torque, cf.rolling_torque_j)
}

/// The pair case: the torque on each sphere of a twisting pair and of a pair rolling on each
/// other, per form, against mu_r F_n times the form's lever.
pub fn rolling_forms_on_a_pair() -> CaseReport {
    let f_n = PAIR_STIFFNESS * PAIR_OVERLAP;
    let own_lever = PAIR_RADIUS - 0.5 * PAIR_OVERLAP;
    let effective_radius = 0.5 * PAIR_RADIUS;
    let spin = 10.0;
    let twist = (DVec3::new(spin, 0.0, 0.0), DVec3::ZERO);
    let roll = (DVec3::new(0.0, 0.0, spin), DVec3::new(0.0, 0.0, -spin));
    let size = |(a, b): (DVec3, DVec3)| (a.length(), b.length());
    let torque = PAIR_ROLLING_FRICTION * f_n;
    let mut checks = Vec::new();
    let mut both = |name: &str, (on_i, on_j): (f64, f64), lever_i: f64, lever_j: f64| {
        for (body, measured, lever) in [("i", on_i, lever_i), ("j", on_j, lever_j)] {
            let quantity = format!("{name}: size of M_{body} (N m)");
            checks.push(if lever == 0.0 {
                Check::below(quantity, measured, 1e-20)
            } else {
                Check::within(quantity, measured, torque * lever, 1e-12)
            });
        }
    };
    both(
        "twist, own spin",
        size(pair_rolling_torques(
            OwnSpinConstantTorque,
            twist.0,
            twist.1,
        )),
        own_lever,
        0.0,
    );
    both(
        "twist, relative rolling",
        size(pair_rolling_torques(
            RelativeRollingConstantTorque,
            twist.0,
            twist.1,
        )),
        0.0,
        0.0,
    );
    both(
        "twist, relative",
        size(pair_rolling_torques(
            RelativeConstantTorque,
            twist.0,
            twist.1,
        )),
        effective_radius,
        effective_radius,
    );
    both(
        "rolling on each other, own spin",
        size(pair_rolling_torques(OwnSpinConstantTorque, roll.0, roll.1)),
        own_lever,
        own_lever,
    );
    both(
        "rolling on each other, relative rolling",
        size(pair_rolling_torques(
            RelativeRollingConstantTorque,
            roll.0,
            roll.1,
        )),
        effective_radius,
        effective_radius,
    );
    both(
        "rolling on each other, relative",
        size(pair_rolling_torques(RelativeConstantTorque, roll.0, roll.1)),
        effective_radius,
        effective_radius,
    );
    CaseReport {
        title: "Rolling resistance forms on a pair of spheres".into(),
        description: format!(
            "Two spheres R = {} mm overlapping by {} um (linear spring k_n = {PAIR_STIFFNESS:e} N/m, \
             F_n = {f_n} N), mu_r = {PAIR_ROLLING_FRICTION}. Twist: sphere i spins at {spin} rad/s \
             about the line of centres, j at rest: own spin resists it on i with lever R - delta/2 \
             (j, not spinning, gets nothing), relative rolling (LIGGGHTS cdt) not at all, relative \
             with R* = R/2 on both. Rolling on each other (w_j = -w_i, {spin} rad/s): own spin \
             gives each sphere mu_r (R - delta/2) F_n, twice the mu_r R* F_n of the relative forms.",
            PAIR_RADIUS * 1e3,
            PAIR_OVERLAP * 1e6
        ),
        checks,
    }
}
