//! Properties of the contact laws, for random contacts (proptest):
//! - no force without overlap;
//! - F_ij = -F_ji: swapping the bodies gives the opposite force and rolling torque;
//! - forces are invariant under a rigid rotation of the pair (they rotate with it, to 1e-9
//!   relative);
//! - the Coulomb limit |F_t| <= mu F_n holds over many steps of a sliding contact.

use dustsim_core::geometry::sphere_sphere::{BodyAtContact, sphere_sphere};
use dustsim_core::material::{InteractionProperties, PairCoefficients};
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::model::law::{ContactLaw, ForceLaw};
use dustsim_core::model::normal::{Hertz, LinearSpringDashpot};
use dustsim_core::model::rolling::{ElasticPlasticSpringDashpot, RelativeConstantTorque};
use dustsim_core::model::tangential::{LinearTangential, Mindlin};
use dustsim_core::model::{NormalModel, TangentialModel};
use dustsim_testers::scene::POLYETHYLENE;
use proptest::prelude::*;

fn coefficients(friction: f64) -> PairCoefficients {
    PairCoefficients::new(
        &POLYETHYLENE,
        &POLYETHYLENE,
        &InteractionProperties {
            restitution: 0.5,
            friction,
            rolling_friction: 0.1,
        },
    )
}

fn vec3() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn body(position: DVec3, velocity: DVec3, angular_velocity: DVec3, radius: f64) -> BodyAtContact {
    BodyAtContact {
        position,
        velocity,
        angular_velocity,
        radius,
        mass: 950.0 * 4.19 * radius.powi(3),
    }
}

fn evaluate<L: ForceLaw>(law: L, i: &BodyAtContact, j: &BodyAtContact) -> Option<(DVec3, DVec3)> {
    let params = law.params(&coefficients(0.3));
    let (k, _, _) = sphere_sphere(i, j)?;
    let mut h = L::History::default();
    let c = law.evaluate(&params, &k, &mut h, 1e-6);
    Some((c.force, c.rolling_torque))
}

proptest! {
    #[test]
    fn newtons_third_law_and_no_force_without_overlap(
        dir in vec3(), gap in -0.3f64..0.3, vi in vec3(), vj in vec3(), wi in vec3(), wj in vec3(),
        ri in 1e-3f64..3e-3, rj in 1e-3f64..3e-3,
    ) {
        prop_assume!(dir.length() > 0.1);
        let xj = DVec3::new(0.01, -0.02, 0.03);
        let xi = xj + dir.normalize() * (ri + rj) * (1.0 - 0.01 * gap);
        let i = body(xi, vi, wi * 100.0, ri);
        let j = body(xj, vj, wj * 100.0, rj);
        let law: ContactLaw<Hertz, Mindlin, RelativeConstantTorque> = ContactLaw::default();
        let ij = evaluate(law, &i, &j);
        let ji = evaluate(law, &j, &i);
        prop_assert_eq!(ij.is_some(), gap > 0.0);
        if let (Some((fi, ti)), Some((fj, tj))) = (ij, ji) {
            prop_assert!((fi + fj).length() <= 1e-12 * fi.length().max(1e-30));
            prop_assert!((ti + tj).length() <= 1e-12 * ti.length().max(1e-30));
        }
    }

    #[test]
    fn forces_rotate_with_the_pair(
        dir in vec3(), vi in vec3(), vj in vec3(), wi in vec3(), axis in vec3(), angle in 0.0f64..std::f64::consts::TAU,
    ) {
        prop_assume!(dir.length() > 0.1 && axis.length() > 0.1);
        let q = DQuat::from_axis_angle(axis.normalize(), angle);
        let (ri, rj) = (2e-3, 1.5e-3);
        let xj = DVec3::new(0.01, 0.0, 0.0);
        let xi = xj + dir.normalize() * (ri + rj) * 0.995;
        let law: ContactLaw<LinearSpringDashpot, LinearTangential, ElasticPlasticSpringDashpot> = ContactLaw {
            normal: LinearSpringDashpot { normal_stiffness: 1e4, clip_attractive: false },
            tangential: LinearTangential::default(),
            rolling: ElasticPlasticSpringDashpot,
        };
        let (f, t) = evaluate(law, &body(xi, vi, wi * 50.0, ri), &body(xj, vj, DVec3::ZERO, rj)).unwrap();
        let (fr, tr) = evaluate(
            law,
            &body(q * xi, q * vi, q * (wi * 50.0), ri),
            &body(q * xj, q * vj, DVec3::ZERO, rj),
        ).unwrap();
        // Round-off is relative to the terms, not to their sum: the damping can all but cancel
        // the spring (net force 1e-6 of k delta), so the scale is the spring force k delta.
        let spring = 1e4 * 0.005 * (ri + rj);
        prop_assert!((q * f - fr).length() <= 1e-9 * (f.length() + spring));
        prop_assert!((q * t - tr).length() <= 1e-9 * (t.length() + spring * ri));
    }

    #[test]
    fn tangential_force_never_exceeds_the_coulomb_limit(
        vt in vec3(), friction in 0.0f64..1.0, steps in 1usize..200,
    ) {
        let c = coefficients(friction);
        let normal = Hertz::default();
        let tangential = Mindlin;
        let (np, tp) = (normal.params(&c), tangential.params(&c));
        let i = body(DVec3::new(0.0, 0.0, 3.99e-3), vt, DVec3::ZERO, 2e-3);
        let j = body(DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, 2e-3);
        let (k, _, _) = sphere_sphere(&i, &j).unwrap();
        let mut xi = DVec3::ZERO;
        for _ in 0..steps {
            let n = normal.force(&np, &k);
            let ft = tangential.force(&tp, &k, &n, &mut xi, 1e-5);
            prop_assert!(ft.length() <= friction * n.total.max(0.0) * (1.0 + 1e-12) + 1e-300);
        }
    }
}
