//! Four contacts at once give bitwise the results of four contacts one by one: the lane
//! kinematics (`sphere_sphere4`) and every contact law's `evaluate4` (each model's one kernel,
//! at `F4` against `f64`: Hertz and linear normal forces, clipped or not, Mindlin and linear
//! tangential springs, the three constant rolling torques (own spin, relative rolling,
//! relative), the elastic-plastic spring and no rolling resistance), over random touching pairs
//! with random velocities, spins and histories, sticking and sliding, new contacts and old. The
//! torques on i and on j are compared apart (the own-spin form gives j a torque of its own).
//! Both four-lane types are checked: `F4` (the portable build's SSE2 halves) and, on a CPU
//! with AVX2, `Y4` (one AVX register, the lanes of the copy compiled for AVX2 and AVX-512).

use dustsim_core::geometry::sphere_sphere::{BodyAtContact, sphere_sphere, sphere_sphere4};
use dustsim_core::lanes::{F4, Quad};
use dustsim_core::material::{InteractionProperties, PairCoefficients};
use dustsim_core::math::DVec3;
use dustsim_core::model::law::{ContactLaw, ForceLaw};
use dustsim_core::model::normal::{Hertz, LinearSpringDashpot};
use dustsim_core::model::rolling::{
    ElasticPlasticSpringDashpot, NoRollingResistance, OwnSpinConstantTorque,
    RelativeConstantTorque, RelativeRollingConstantTorque,
};
use dustsim_core::model::tangential::{LinearTangential, Mindlin};
use dustsim_core::random::SplitMix64;
use dustsim_testers::scene::POLYETHYLENE;

const DT: f64 = 1e-5;

fn unit(rng: &mut SplitMix64) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

/// The bits of a vector's components (so that -0 and +0 differ).
fn bits(v: DVec3) -> [u64; 3] {
    v.to_array().map(f64::to_bits)
}

/// A random pair of touching spheres of about 2 mm (overlaps up to 2 %), moving and spinning.
fn touching_pair(rng: &mut SplitMix64) -> (BodyAtContact, BodyAtContact) {
    let r = [rng.range(1.5e-3, 2.5e-3), rng.range(1.5e-3, 2.5e-3)];
    let mass = |r: f64| 950.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let x = DVec3::new(
        rng.range(0.0, 0.1),
        rng.range(0.0, 0.1),
        rng.range(0.0, 0.1),
    );
    let gap = (r[0] + r[1]) * (1.0 - rng.range(1e-5, 2e-2));
    let y = x - gap * unit(rng);
    let mut body = |position: DVec3, radius: f64| BodyAtContact {
        position,
        velocity: unit(rng) * rng.range(0.0, 0.5),
        // Some bodies do not spin (the rolling models' zero test).
        angular_velocity: if rng.uniform() < 0.2 {
            DVec3::ZERO
        } else {
            unit(rng) * rng.range(0.0, 50.0)
        },
        radius,
        mass: mass(radius),
    };
    (body(x, r[0]), body(y, r[1]))
}

/// Pair coefficients of the seed polyethylene on itself with the given friction.
fn coefficients(friction: f64, rolling_friction: f64) -> PairCoefficients {
    let interaction = InteractionProperties {
        restitution: 0.5,
        friction,
        rolling_friction,
    };
    PairCoefficients::new(&POLYETHYLENE, &POLYETHYLENE, &interaction)
}

/// Checks `law` over `rounds` batches of four random contacts with [`F4`] lanes and, where
/// this CPU has AVX2, with `Y4` lanes.
fn lanes_match_scalar<L: ForceLaw>(law: L, rounds: usize) {
    lanes_of_match_scalar::<L, F4>(law, rounds);
    #[cfg(target_arch = "x86_64")]
    if dustsim_core::isa::InstructionSet::Avx2.is_available() {
        lanes_of_match_scalar::<L, dustsim_core::lanes::avx::Y4>(law, rounds);
    }
}

/// Checks `law` over `rounds` batches of four random contacts in lanes of `Q`, each lane with
/// its own material pair (low friction, so that many contacts slide, or high) and its own
/// history (a third new, the others carried over from earlier steps of the same contact).
fn lanes_of_match_scalar<L: ForceLaw, Q: Quad>(law: L, rounds: usize) {
    let lanes_of = |v: Q::Vec3| Q::each_array(Q::scatter_vec(v));
    let mut rng = SplitMix64::new(11);
    let params = [
        law.params(&coefficients(0.05, 0.1)),
        law.params(&coefficients(0.8, 0.02)),
    ];
    for round in 0..rounds {
        let pairs: [(BodyAtContact, BodyAtContact); 4] =
            std::array::from_fn(|_| touching_pair(&mut rng));
        let choice: [usize; 4] = std::array::from_fn(|_| (rng.uniform() * 2.0) as usize);
        let mut scalar_history = [L::History::default(); 4];
        // Age three of four histories by a few scalar steps of the same contact.
        for l in 0..4 {
            if (round + l) % 3 != 0 {
                let (k, _, _) = sphere_sphere(&pairs[l].0, &pairs[l].1).unwrap();
                for _ in 0..(1 + round % 4) {
                    law.evaluate(&params[choice[l]], &k, &mut scalar_history[l], DT);
                }
            }
        }
        let mut lane_history = scalar_history;
        let bodies_i = BodyAtContact::<Q>::gather(&std::array::from_fn(|l| pairs[l].0));
        let bodies_j = BodyAtContact::<Q>::gather(&std::array::from_fn(|l| pairs[l].1));
        let (k4, arm_i4, arm_j4) = sphere_sphere4(&bodies_i, &bodies_j);
        let lane_params: [&L::Params; 4] = std::array::from_fn(|l| &params[choice[l]]);
        let lanes = law.evaluate4(lane_params, &k4, &mut lane_history, DT);
        let (force, torque) = (lanes_of(lanes.force), lanes_of(lanes.rolling_torque));
        let torque_j = lanes_of(lanes.rolling_torque_j);
        let (arm_i, arm_j) = (lanes_of(arm_i4), lanes_of(arm_j4));
        for l in 0..4 {
            let (k, a_i, a_j) = sphere_sphere(&pairs[l].0, &pairs[l].1).unwrap();
            assert_eq!(k4.lane(l), k, "kinematics, round {round}, lane {l}");
            assert_eq!(
                (arm_i[l], arm_j[l]),
                (a_i, a_j),
                "lever arms, round {round}, lane {l}"
            );
            let cf = law.evaluate(&params[choice[l]], &k, &mut scalar_history[l], DT);
            assert_eq!(force[l], cf.force, "force, round {round}, lane {l}");
            assert_eq!(
                bits(torque[l]),
                bits(cf.rolling_torque),
                "rolling torque on i, round {round}, lane {l}"
            );
            assert_eq!(
                bits(torque_j[l]),
                bits(cf.rolling_torque_j),
                "rolling torque on j, round {round}, lane {l}"
            );
            assert_eq!(
                lane_history[l], scalar_history[l],
                "history, round {round}, lane {l}"
            );
        }
    }
}

#[test]
fn hertz_mindlin_lanes_match_the_scalar_law() {
    let normal = Hertz {
        clip_attractive: false,
    };
    lanes_match_scalar(
        ContactLaw {
            normal,
            tangential: Mindlin,
            rolling: OwnSpinConstantTorque,
        },
        3000,
    );
    lanes_match_scalar(
        ContactLaw {
            normal,
            tangential: Mindlin,
            rolling: RelativeRollingConstantTorque,
        },
        1000,
    );
    lanes_match_scalar(
        ContactLaw {
            normal,
            tangential: Mindlin,
            rolling: RelativeConstantTorque,
        },
        1000,
    );
    lanes_match_scalar(
        ContactLaw {
            normal,
            tangential: Mindlin,
            rolling: NoRollingResistance,
        },
        500,
    );
    lanes_match_scalar(
        ContactLaw {
            normal,
            tangential: Mindlin,
            rolling: ElasticPlasticSpringDashpot,
        },
        500,
    );
    let clipped = Hertz {
        clip_attractive: true,
    };
    lanes_match_scalar(
        ContactLaw {
            normal: clipped,
            tangential: Mindlin,
            rolling: OwnSpinConstantTorque,
        },
        1000,
    );
}

#[test]
fn linear_lanes_match_the_scalar_law() {
    let normal = LinearSpringDashpot {
        normal_stiffness: 2e3,
        clip_attractive: false,
    };
    let tangential = LinearTangential {
        stiffness_ratio: 2.0 / 7.0,
    };
    lanes_match_scalar(
        ContactLaw {
            normal,
            tangential,
            rolling: OwnSpinConstantTorque,
        },
        500,
    );
    lanes_match_scalar(
        ContactLaw {
            normal,
            tangential,
            rolling: RelativeRollingConstantTorque,
        },
        500,
    );
    lanes_match_scalar(
        ContactLaw {
            normal,
            tangential,
            rolling: ElasticPlasticSpringDashpot,
        },
        500,
    );
    lanes_match_scalar(
        ContactLaw {
            normal,
            tangential,
            rolling: RelativeConstantTorque,
        },
        500,
    );
    lanes_match_scalar(
        ContactLaw {
            normal,
            tangential,
            rolling: NoRollingResistance,
        },
        500,
    );
    let clipped = LinearSpringDashpot {
        clip_attractive: true,
        ..normal
    };
    lanes_match_scalar(
        ContactLaw {
            normal: clipped,
            tangential,
            rolling: OwnSpinConstantTorque,
        },
        500,
    );
}

#[test]
fn some_contacts_slide_and_some_stick() {
    // The checks above must see both outcomes of the Coulomb limit: count them with the scalar
    // law on the same random contacts.
    let law = ContactLaw {
        normal: Hertz {
            clip_attractive: false,
        },
        tangential: Mindlin,
        rolling: OwnSpinConstantTorque,
    };
    let mut rng = SplitMix64::new(11);
    let params = [
        law.params(&coefficients(0.05, 0.1)),
        law.params(&coefficients(0.8, 0.02)),
    ];
    let (mut sliding, mut sticking) = (0, 0);
    for _ in 0..2000 {
        let (i, j) = touching_pair(&mut rng);
        let (k, _, _) = sphere_sphere(&i, &j).unwrap();
        for p in &params {
            let mut h = Default::default();
            let cf = law.evaluate(p, &k, &mut h, DT);
            let tangential = cf.force - cf.force.dot(k.normal) * k.normal;
            let normal = cf.force.dot(k.normal).max(0.0);
            if (tangential.length() - p.tangential.friction * normal).abs() < 1e-9 * normal {
                sliding += 1;
            } else {
                sticking += 1;
            }
        }
    }
    assert!(
        sliding > 200 && sticking > 200,
        "{sliding} sliding, {sticking} sticking"
    );
}
