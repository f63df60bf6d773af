//! Rolling resistance, per form (own spin: the source paper's eq. 2 and EDEM's; relative
//! rolling: LIGGGHTS' cdt; relative with twisting: Lethe's constant_resistance; the
//! elastic-plastic spring):
//! - a sphere launched rolling at v0 on a plate stops after 7 v0^2 / (10 mu_r g), every form
//!   (tolerance 0.1 %);
//! - two equal spheres, one twisting about the line of centres, and the two rolling on each
//!   other: every component of both torques against hand-computed values (1e-12 relative);
//! - in the world, the own-spin form gives each sphere of a pair its own torque (a sphere that
//!   does not spin gets none), the relative form equal and opposite ones, through the pair
//!   stage's one-by-one and four-at-a-time paths;
//! - a clump's lever arm is its member sphere's (centre to contact point), not the clump
//!   centre's: a two-sphere clump spinning flat on a frictionless plate slows at
//!   mu_r (r - delta) M g / I (0.2 %), not at mu_r |X - contact| M g / I (41 % more).

use dustsim_core::body::SphereSpec;
use dustsim_core::body::clump::{ClumpSphere, ClumpTemplate, DensityConvention};
use dustsim_core::body::clumps::ClumpSpec;
use dustsim_core::material::{InteractionProperties, MaterialId, PairCoefficients};
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::model::RollingModel;
use dustsim_core::model::law::ContactLaw;
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::{
    OwnSpinConstantTorque, RelativeConstantTorque, RelativeRollingConstantTorque,
};
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_testers::scene::POLYETHYLENE;
use dustsim_validation::rolling::{
    pair_rolling_torques, rolling_forms_on_a_pair, rolling_friction_stop,
};
use dustsim_validation::{floor, two_materials};

#[test]
fn rolling_sphere_stops_at_the_analytic_distance_for_every_form() {
    let report = rolling_friction_stop();
    assert_eq!(report.checks.len(), 4);
    assert!(report.passes(), "{:#?}", report.failures());
}

#[test]
fn pair_case_passes() {
    let report = rolling_forms_on_a_pair();
    assert!(report.passes(), "{:#?}", report.failures());
}

/// Every component of `got` within 1e-12 relative (of `expected`'s length) of `expected`.
fn assert_close(got: DVec3, expected: DVec3, what: &str) {
    let scale = expected.length().max(1e-30);
    for (g, e) in got.to_array().into_iter().zip(expected.to_array()) {
        assert!(
            (g - e).abs() <= 1e-12 * scale,
            "{what}: {got:?}, expected {expected:?}"
        );
    }
}

// The pair of `pair_rolling_torques`: R = 2 mm, delta = 10 um, k_n = 1e4 N/m, so F_n = 0.1 N;
// mu_r = 0.1; the normal is +x. Hand-computed:
//   mu_r F_n = 0.01 N;
//   own lever R - delta/2 = 1.995e-3 m -> 1.995e-5 N m;
//   R* = 1e-3 m -> 1e-5 N m.

#[test]
fn twisting_pair_torques_by_hand() {
    let (w_i, w_j) = (DVec3::new(10.0, 0.0, 0.0), DVec3::ZERO);
    // Own spin: i resists its own twist with its own lever; j does not spin and gets nothing.
    let (on_i, on_j) = pair_rolling_torques(OwnSpinConstantTorque, w_i, w_j);
    assert_close(on_i, DVec3::new(-1.995e-5, 0.0, 0.0), "own spin, i");
    assert_eq!(on_j, DVec3::ZERO, "own spin, j");
    // LIGGGHTS: the twist is removed.
    let (on_i, on_j) = pair_rolling_torques(RelativeRollingConstantTorque, w_i, w_j);
    assert_eq!(on_i, DVec3::ZERO, "relative rolling, i");
    assert_eq!(on_j, DVec3::ZERO, "relative rolling, j");
    // Relative with twisting: R*, equal and opposite.
    let (on_i, on_j) = pair_rolling_torques(RelativeConstantTorque, w_i, w_j);
    assert_close(on_i, DVec3::new(-1e-5, 0.0, 0.0), "relative, i");
    assert_close(on_j, DVec3::new(1e-5, 0.0, 0.0), "relative, j");
}

#[test]
fn pair_rolling_on_each_other_torques_by_hand() {
    // w_j = -w_i about z: the surfaces move together at the contact (rolling, no slip).
    let (w_i, w_j) = (DVec3::new(0.0, 0.0, 10.0), DVec3::new(0.0, 0.0, -10.0));
    let (on_i, on_j) = pair_rolling_torques(OwnSpinConstantTorque, w_i, w_j);
    assert_close(on_i, DVec3::new(0.0, 0.0, -1.995e-5), "own spin, i");
    assert_close(on_j, DVec3::new(0.0, 0.0, 1.995e-5), "own spin, j");
    for (name, (on_i_rel, on_j_rel)) in [
        (
            "relative rolling",
            pair_rolling_torques(RelativeRollingConstantTorque, w_i, w_j),
        ),
        (
            "relative",
            pair_rolling_torques(RelativeConstantTorque, w_i, w_j),
        ),
    ] {
        assert_close(on_i_rel, DVec3::new(0.0, 0.0, -1e-5), name);
        assert_close(on_j_rel, DVec3::new(0.0, 0.0, 1e-5), name);
        // Twice, up to the lever's delta / R = 0.5 %: 2 (R - delta/2) / R = 1.995.
        let ratio = on_i.length() / on_i_rel.length();
        assert!((ratio - 1.995).abs() < 1e-12, "{name}: ratio {ratio}");
    }
}

#[test]
fn partly_twisting_rotation_as_liggghts_normalises_it() {
    // w_i - w_j = (3, 0, 4) rad/s, |w| = 5, normal +x: LIGGGHTS takes the direction of the whole
    // relative rotation, then removes the normal part of the torque: -mu_r R* F_n (0, 0, 0.8).
    let (on_i, on_j) = pair_rolling_torques(
        RelativeRollingConstantTorque,
        DVec3::new(3.0, 0.0, 4.0),
        DVec3::ZERO,
    );
    assert_close(on_i, DVec3::new(0.0, 0.0, -0.8e-5), "relative rolling, i");
    assert_close(on_j, DVec3::new(0.0, 0.0, 0.8e-5), "relative rolling, j");
    // The relative form keeps all of it: -mu_r R* F_n (0.6, 0, 0.8).
    let (on_i, _) = pair_rolling_torques(
        RelativeConstantTorque,
        DVec3::new(3.0, 0.0, 4.0),
        DVec3::ZERO,
    );
    assert_close(on_i, DVec3::new(-0.6e-5, 0.0, -0.8e-5), "relative, i");
}

fn pe_materials(friction: f64, rolling_friction: f64) -> dustsim_core::material::MaterialTable {
    two_materials(
        POLYETHYLENE,
        POLYETHYLENE,
        InteractionProperties {
            restitution: 0.5,
            friction,
            rolling_friction,
        },
    )
}

/// Five pairs of touching spheres (2 mm, 10 um overlap along x, no gravity), far apart; in the
/// even pairs the first sphere (the pair's i) twists about the line of centres, in the odd ones
/// the second (j). Five pairs, so that four go through the four-lane path and one alone. After
/// one step, the angular velocities.
fn twisting_pairs<R: RollingModel>(rolling: R) -> Vec<DVec3> {
    let law = ContactLaw {
        normal: Hertz::default(),
        tangential: Mindlin,
        rolling,
    };
    let settings = WorldSettings {
        gravity: DVec3::ZERO,
        ..WorldSettings::default()
    };
    let mut world = World::new(pe_materials(0.5, 0.1), law, settings).unwrap();
    let r = 2e-3;
    for p in 0..5 {
        let base = DVec3::new(0.0, 0.05 * p as f64, 0.0);
        let spin = DVec3::new(20.0, 0.0, 0.0);
        let (w_first, w_second) = if p % 2 == 0 {
            (spin, DVec3::ZERO)
        } else {
            (DVec3::ZERO, spin)
        };
        let mut a = SphereSpec::at_rest(r, MaterialId(0), base);
        a.angular_velocity = w_first;
        let mut b = SphereSpec::at_rest(
            r,
            MaterialId(0),
            base + DVec3::new(2.0 * r - 1e-5, 0.0, 0.0),
        );
        b.angular_velocity = w_second;
        world.add_sphere(a).unwrap();
        world.add_sphere(b).unwrap();
    }
    world.step().unwrap();
    world.particles().angular_velocities().to_vec()
}

#[test]
fn each_sphere_of_a_pair_gets_its_own_torque_in_the_world() {
    // Own spin: the sphere at rest stays at rest (a twist makes no tangential force either), the
    // spinning one slows.
    let own = twisting_pairs(OwnSpinConstantTorque);
    let relative = twisting_pairs(RelativeConstantTorque);
    for p in 0..5 {
        let (spinning, resting) = if p % 2 == 0 {
            (2 * p, 2 * p + 1)
        } else {
            (2 * p + 1, 2 * p)
        };
        assert_eq!(own[resting], DVec3::ZERO, "own spin, pair {p}");
        assert!(
            own[spinning].x < 20.0 && own[spinning].x > 10.0,
            "pair {p}: {own:?}"
        );
        // As i or as j, one by one or in lanes: the same torque.
        assert_eq!(own[spinning], own[0], "pair {p}: {own:?}");
        assert_eq!(own[spinning].y, 0.0);
        // Relative: the resting sphere is dragged along, by as much as the other is slowed.
        assert!(relative[resting].x > 0.0, "relative, pair {p}");
        let lost = 20.0 - relative[spinning].x;
        assert!(
            (relative[resting].x - lost).abs() < 1e-12 * lost.max(1e-300) + 1e-15,
            "relative, pair {p}: gained {}, lost {lost}",
            relative[resting].x
        );
    }
}

/// A two-sphere clump (r = 2 mm, centres 4 mm apart) lying on a frictionless plate, spinning at
/// `W0` about the vertical: its deceleration over 20 ms, rad/s^2, and the expectations with the
/// member sphere's lever (r - delta) and with the clump centre's (sqrt(d^2 + r^2)).
fn clump_spin_down<R: RollingModel>(rolling: R) -> (f64, f64, f64) {
    const W0: f64 = 20.0;
    let (r, d, mu_r, g) = (2e-3, 2e-3, 0.1, 9.81);
    let template = ClumpTemplate::new(vec![
        ClumpSphere::new(DVec3::new(-d, 0.0, 0.0), r),
        ClumpSphere::new(DVec3::new(d, 0.0, 0.0), r),
    ])
    .unwrap();
    let law = ContactLaw {
        normal: Hertz::default(),
        tangential: Mindlin,
        rolling,
    };
    let materials = pe_materials(0.0, mu_r);
    let settings = WorldSettings {
        gravity: DVec3::new(0.0, 0.0, -g),
        ..WorldSettings::default()
    };
    let mut world = World::new(materials, law, settings).unwrap();
    world.add_wall(floor(DVec3::Z)).unwrap();
    // The principal frame's long axis onto world x, so the clump lies flat along x.
    let members = template.members();
    let long = (members[1].centre - members[0].centre).normalize();
    let orientation = DQuat::from_rotation_arc(long, DVec3::X);
    let density = POLYETHYLENE.density;
    let mass = template.mass(density);
    let moments = template.principal_moments(density);
    let inertia = moments.max_element();
    // Each sphere carries half the weight at the Hertz overlap of a sphere on a plane.
    let e_star = PairCoefficients::new(
        &POLYETHYLENE,
        &POLYETHYLENE,
        &InteractionProperties {
            restitution: 0.5,
            friction: 0.0,
            rolling_friction: mu_r,
        },
    )
    .effective_youngs_modulus;
    let overlap = (0.5 * mass * g / (4.0 / 3.0 * e_star * r.sqrt())).powf(2.0 / 3.0);
    let mut spec = ClumpSpec::at_rest(
        MaterialId(0),
        DensityConvention::Material,
        DVec3::new(0.0, 0.0, r - overlap),
        orientation,
    );
    spec.angular_velocity = DVec3::new(0.0, 0.0, W0);
    world.add_clump(&template, spec).unwrap();
    while world.time() < 0.02 {
        world.step().unwrap();
    }
    let w = world.clumps().angular_velocities()[0];
    assert!(w.x.abs() < 1e-6 * W0 && w.y.abs() < 1e-6 * W0, "{w:?}");
    let measured = (W0 - w.z) / world.time();
    let member_lever = mu_r * (r - overlap) * mass * g / inertia;
    let centre_lever = mu_r * (d * d + r * r).sqrt() * mass * g / inertia;
    (measured, member_lever, centre_lever)
}

#[test]
fn clump_lever_arm_is_the_member_spheres() {
    // Own spin: each member sphere against the clump's spin, lever from the member's centre.
    let (measured, member, centre) = clump_spin_down(OwnSpinConstantTorque);
    assert!(
        (measured / member - 1.0).abs() < 2e-3,
        "own spin: {measured} rad/s^2, member lever {member}, clump-centre lever {centre}"
    );
    // Relative (twisting included): lever R* = r against a wall, the same but for delta / r.
    let (measured, member, _) = clump_spin_down(RelativeConstantTorque);
    assert!(
        (measured / member - 1.0).abs() < 2e-3,
        "relative: {measured} rad/s^2, member lever {member}"
    );
    // LIGGGHTS' form does not resist the twist at all.
    let (measured, member, _) = clump_spin_down(RelativeRollingConstantTorque);
    assert!(
        measured.abs() < 1e-9 * member,
        "relative rolling: {measured} rad/s^2"
    );
}
