//! Rigid-body rotation of a torque-free asymmetric body: angular momentum conserved to 1e-9 and
//! kinetic energy to 1e-6 (relative) over 100 rotations; a spin about the intermediate axis
//! flips (the tennis-racket effect), about the major and minor axes it does not.

use dustsim_core::{
    body::rigid_body::*,
    integrate::rigid::*,
    math::{DQuat, DVec3},
};
use std::f64::consts::PI;

struct Run {
    l_error: f64,
    energy_error: f64,
    /// min and max of pi_k(t) / pi_k(0) for the axis k of the largest initial component.
    ratio: (f64, f64),
}

/// Torque-free rotation over `rotations` periods 2 pi / |w0| with `steps_per_period`.
fn run(inertia: DVec3, w0_body: DVec3, rotations: usize, steps_per_period: usize) -> Run {
    let mut q = DQuat::from_axis_angle(DVec3::new(1.0, 1.0, 0.3).normalize(), 0.7);
    let mut pi = inertia * w0_body;
    let k = (0..3)
        .max_by(|&i, &j| pi[i].abs().total_cmp(&pi[j].abs()))
        .unwrap();
    let (l0, e0, pk0) = (
        angular_momentum_world(q, pi),
        kinetic_energy(pi, inertia),
        pi[k],
    );
    let dt = 2.0 * PI / w0_body.length() / steps_per_period as f64;
    let mut out = Run {
        l_error: 0.0,
        energy_error: 0.0,
        ratio: (1.0, 1.0),
    };
    for _ in 0..rotations * steps_per_period {
        rotate_step(&mut q, &mut pi, inertia, DVec3::ZERO, dt);
        let l = angular_momentum_world(q, pi);
        out.l_error = out.l_error.max((l - l0).length() / l0.length());
        out.energy_error = out
            .energy_error
            .max((kinetic_energy(pi, inertia) - e0).abs() / e0);
        let r = pi[k] / pk0;
        out.ratio = (out.ratio.0.min(r), out.ratio.1.max(r));
    }
    out
}

#[test]
fn torque_free_asymmetric_body_conserves_momentum_and_energy() {
    let inertia = DVec3::new(1.0, 2.0, 3.0);
    let w0 = DVec3::new(0.4, 1.0, -0.3);
    for steps in [250, 500, 1000, 2000] {
        let r = run(inertia, w0, 100, steps);
        println!(
            "moments (1, 2, 3), 100 rotations, dt = T/{steps}: |dL|/|L| {:.1e}, |dE|/E {:.1e}",
            r.l_error, r.energy_error
        );
        if steps == 1000 {
            assert!(r.l_error < 1e-9, "{}", r.l_error);
            assert!(r.energy_error < 1e-6, "{}", r.energy_error);
        }
    }
}

#[test]
fn intermediate_axis_flips_major_and_minor_do_not() {
    let inertia = DVec3::new(1.0, 2.0, 3.0);
    let eps = 1e-3;
    for (axis, w0) in [
        ("minor (I1)", DVec3::new(1.0, eps, eps)),
        ("intermediate (I2)", DVec3::new(eps, 1.0, eps)),
        ("major (I3)", DVec3::new(eps, eps, 1.0)),
    ] {
        let r = run(inertia, w0, 100, 1000);
        println!(
            "spin about the {axis} axis: pi_k / pi_k(0) in [{:.4}, {:.4}], |dL|/|L| {:.1e}",
            r.ratio.0, r.ratio.1, r.l_error
        );
        if axis.starts_with("intermediate") {
            assert!(r.ratio.0 < -0.9, "no flip");
        } else {
            assert!(r.ratio.0 > 0.97 && r.ratio.1 < 1.03);
        }
        assert!(r.l_error < 1e-9);
    }
}

/// The exact torque-free motion of a symmetric top (I_i = I_j = I_s, axis k): the body turns
/// about L (world) at |L| / I_s and about its own axis e_k at pi_k (1/I_k - 1/I_s):
/// Q(t) = R_L(|L| t / I_s) Q(0) R_k(pi_k (1/I_k - 1/I_s) t) (Landau and Lifshitz, Mechanics,
/// sec. 33), and pi(t) = R_k(-pi_k (1/I_k - 1/I_s) t) pi(0).
fn symmetric_top(q0: DQuat, pi0: DVec3, inertia: DVec3, k: usize, t: f64) -> (DQuat, DVec3) {
    let s = if k == 0 { inertia.y } else { inertia.x };
    let l = q0 * pi0;
    let axis = [DVec3::X, DVec3::Y, DVec3::Z][k];
    let spin = pi0[k] * (1.0 / inertia[k] - 1.0 / s) * t;
    let q = DQuat::from_axis_angle(l.normalize(), l.length() / s * t)
        * q0
        * DQuat::from_axis_angle(axis, spin);
    (q, DQuat::from_axis_angle(axis, -spin) * pi0)
}

#[test]
fn symmetric_tops_turn_by_their_exact_flow() {
    // Two equal moments, whichever the odd axis (a prolate top like the pellets, an oblate
    // one), and a sphere: after 10 rotations the orientation and the body-frame momentum are
    // the exact solution's to round-off, at a coarse step and a fine one alike (no splitting
    // error, which would fall with the step; round-off grows with the number of steps: about
    // 4e-13 after 1 000 steps, 3e-11 after 20 000).
    let q0 = DQuat::from_axis_angle(DVec3::new(1.0, 1.0, 0.3).normalize(), 0.7);
    let cases = [
        (DVec3::new(1.0, 3.0, 3.0), 0),
        (DVec3::new(2.0, 2.0, 3.0), 2),
        (DVec3::new(2.0, 3.0, 2.0), 1),
        (DVec3::splat(2.0), 0),
    ];
    for (inertia, k) in cases {
        let w0 = DVec3::new(0.5, -0.2, 1.0);
        let t_end = 10.0 * 2.0 * PI / w0.length();
        let (q_exact, pi_exact) = symmetric_top(q0, inertia * w0, inertia, k, t_end);
        for steps in [1_000, 20_000] {
            let (mut q, mut pi) = (q0, inertia * w0);
            let dt = t_end / steps as f64;
            for _ in 0..steps {
                rotate_step(&mut q, &mut pi, inertia, DVec3::ZERO, dt);
            }
            // q and -q are the same rotation.
            let q_err = (q - q_exact).length().min((q + q_exact).length());
            let pi_err = (pi - pi_exact).length() / pi_exact.length();
            println!(
                "moments {inertia}, 10 rotations, dt = T/{}: orientation error {q_err:.1e}, \
                 body momentum error {pi_err:.1e}",
                steps / 10
            );
            assert!(
                q_err < 1e-10 && pi_err < 1e-10,
                "{inertia}: {q_err}, {pi_err}"
            );
            let l = angular_momentum_world(q, pi);
            assert!((l - q0 * (inertia * w0)).length() < 1e-10 * l.length());
            let w = angular_velocity_world(q, pi, inertia);
            assert!((w - q * angular_velocity_body(pi, inertia)).length() < 1e-15);
        }
    }
}

#[test]
fn asymmetric_body_is_second_order() {
    // Three different moments take the symmetric splitting: its error against a run at a
    // sixteenth of the step falls four times when the step halves.
    let inertia = DVec3::new(1.0, 2.0, 3.0);
    let w0 = DVec3::new(0.4, 1.0, -0.3);
    let t_end = 5.0 * 2.0 * PI / w0.length();
    let run = |steps: usize| {
        let (mut q, mut pi) = (DQuat::IDENTITY, inertia * w0);
        let dt = t_end / steps as f64;
        for _ in 0..steps {
            rotate_step(&mut q, &mut pi, inertia, DVec3::ZERO, dt);
        }
        (q, pi)
    };
    let (q_ref, _) = run(32_000);
    let errors: Vec<f64> = [2_000, 4_000]
        .map(|steps| {
            let (q, _) = run(steps);
            (q - q_ref).length().min((q + q_ref).length())
        })
        .to_vec();
    let order = (errors[0] / errors[1]).log2();
    println!(
        "asymmetric body: orientation errors {:.2e} and {:.2e}, observed order {order:.3}",
        errors[0], errors[1]
    );
    assert!(errors[0] < 1e-3);
    assert!((order - 2.0).abs() < 0.1, "second order: {order}");
}

#[test]
fn steps_are_time_reversible() {
    let inertia = DVec3::new(1.0, 2.0, 3.0);
    let q0 = DQuat::from_axis_angle(DVec3::new(0.2, -1.0, 0.5).normalize(), 1.1);
    let w = DVec3::new(0.7, -1.3, 0.4);
    let pi0 = angular_momentum_body_from_world_velocity(q0, w, inertia);
    assert!((angular_velocity_world(q0, pi0, inertia) - w).length() < 1e-15);
    let (mut q, mut pi) = (q0, pi0);
    for dt in [1e-2, -1e-2] {
        for _ in 0..10_000 {
            free_rotation(&mut q, &mut pi, inertia, dt);
        }
    }
    println!(
        "forward and back 10000 steps: |dq| {:.1e}, |dpi| {:.1e}",
        (q - q0).length(),
        (pi - pi0).length()
    );
    assert!((q - q0).length() < 1e-10 && (pi - pi0).length() < 1e-10 * pi0.length());
}

#[test]
fn constant_torque_adds_angular_momentum_in_the_world_frame() {
    let inertia = DVec3::new(1.0, 2.0, 3.0);
    let tau = DVec3::new(0.1, -0.2, 0.05);
    let (mut q, mut pi) = (DQuat::IDENTITY, DVec3::new(0.3, 0.5, -0.2));
    let l0 = angular_momentum_world(q, pi);
    let (dt, steps) = (1e-3, 20_000);
    for _ in 0..steps {
        rotate_step(&mut q, &mut pi, inertia, tau, dt);
    }
    let expected = l0 + tau * dt * steps as f64;
    let err = (angular_momentum_world(q, pi) - expected).length() / expected.length();
    println!("constant torque over {steps} steps: L error {err:.1e}");
    assert!(err < 1e-10);
}
