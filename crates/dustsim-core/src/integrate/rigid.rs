//! Rotation of a rigid body with diagonal body-frame inertia, by symmetric splitting (by the
//! exact flow when two or three principal moments are equal: [`free_rotation_with_rates`]).
//!
//! State: the orientation q, a unit quaternion taking body-frame vectors to the world frame
//! (v_w = q v_b q^-1, rotation matrix Q), and the angular momentum in the body frame
//! pi = Q^T L (kg m^2/s). Principal moments I = (I1, I2, I3) (kg m^2), body angular velocity
//! w_b = pi / I (componentwise), world angular velocity w = Q w_b, kinetic energy
//! T = sum_k pi_k^2 / (2 I_k). Equations of motion (Euler), with the torque tau (world, N m):
//!
//! ```text
//! dQ/dt = Q S(w_b),   dpi/dt = pi x w_b + Q^T tau   (equivalently dL/dt = tau),
//! ```
//!
//! with S(a) b = a x b.
//!
//! Free rotation is split into H = sum_k H_k, H_k = pi_k^2 / (2 I_k). The flow of H_k over h is
//! exact: a rotation about body axis e_k by phi = h pi_k / I_k, Q <- Q R_k(phi),
//! pi <- R_k(-phi) pi, which keeps L = Q pi and |pi| unchanged. The symmetric composition
//!
//! ```text
//! R_1(h/2) R_2(h/2) R_3(h) R_2(h/2) R_1(h/2)
//! ```
//!
//! (Dullweber, Leimkuhler and McLachlan, J. Chem. Phys. 107 (1997) 5840; the NO_SQUISH scheme
//! of Miller, Eleftheriou, Pattnaik, Ndirango, Newns and Martyna, J. Chem. Phys. 116 (2002)
//! 8649, is the same splitting up to the order of the axes, written for the quaternion and its
//! conjugate momentum instead of Q and pi) is
//! second order, symplectic and time reversible; it conserves L of a torque-free body to
//! round-off and keeps the energy error bounded, O(h^2), with no drift.
//!
//! With torques, velocity Verlet becomes (per step dt, torques about the centre of mass):
//!
//! 1. [`half_kick`] with tau(t): pi += dt/2 Q(t)^T tau(t);
//! 2. [`free_rotation`] over dt (together with the drift of the centre of mass, x += dt v);
//! 3. forces and torques at t + dt, using the new orientation for the member positions;
//! 4. [`half_kick`] with tau(t + dt) and Q(t + dt).
//!
//! [`rotate_step`] does 1, 2 and 4 for a torque that is the same at t and t + dt.

use crate::math::{DQuat, DVec3};

/// Angular momentum update over half a step: pi += (dt/2) Q^T tau, with the orientation
/// `orientation` (body -> world), the body-frame angular momentum `angular_momentum_body`
/// (kg m^2/s), the world-frame torque `torque_world` (N m) and the full step `dt` (s).
#[inline]
pub fn half_kick(
    orientation: DQuat,
    angular_momentum_body: &mut DVec3,
    torque_world: DVec3,
    dt: f64,
) {
    *angular_momentum_body += 0.5 * dt * (orientation.inverse() * torque_world);
}

/// Torque-free rotation over `dt` (s) by the symmetric splitting
/// R_1(dt/2) R_2(dt/2) R_3(dt) R_2(dt/2) R_1(dt/2) (a symmetric top by its exact flow):
/// updates the unit `orientation` (body -> world, renormalised) and the body angular momentum
/// (kg m^2/s) for the principal moments `inertia` (kg m^2, all > 0).
#[inline]
pub fn free_rotation(
    orientation: &mut DQuat,
    angular_momentum_body: &mut DVec3,
    inertia: DVec3,
    dt: f64,
) {
    free_rotation_with_rates(orientation, angular_momentum_body, inertia.recip(), dt);
}

/// [`free_rotation`] given the reciprocal principal moments `rate` = 1 / I (1/(kg m^2)), for a
/// caller that needs them again (the angular velocity w_b = pi * rate).
///
/// A body with two equal moments (a symmetric top: a collinear clump, such as the source
/// paper's pellets, or a disc) or three (a sphere) turns by its exact torque-free flow instead
/// of the splitting: with I_i = I_j = I_s and the third axis k, H = |pi|^2 / (2 I_s) +
/// pi_k^2 (1/I_k - 1/I_s) / 2, and the two terms commute (|pi|^2 is unchanged by any rotation
/// of pi), so their exact flows compose to the exact flow of H: a turn of the body by
/// h |pi| / I_s about pi (which leaves pi as it is), then by h pi_k (1/I_k - 1/I_s) about e_k
/// (pi turning back by the same angle). Two rotations instead of five, and no splitting error.
///
/// Always inlined: called, it takes the clump's state through memory, and the drift reads
/// back in other widths what it has just stored (a stall of the store-to-load forwarding).
#[inline(always)]
pub fn free_rotation_with_rates(
    orientation: &mut DQuat,
    angular_momentum_body: &mut DVec3,
    rate: DVec3,
    dt: f64,
) {
    let half = 0.5 * dt;
    let mut q = *orientation;
    let pi = angular_momentum_body;
    if rate.y == rate.z {
        // I_2 = I_3: e_1 is the axis of symmetry; a sphere (I_1 = I_2 too) has no second turn.
        rotate_about_momentum(&mut q, *pi, dt * rate.y);
        if rate.x != rate.y {
            rotate_about_body_axis::<0>(&mut q, pi, dt * pi.x * (rate.x - rate.y));
        }
    } else if rate.x == rate.y {
        rotate_about_momentum(&mut q, *pi, dt * rate.x);
        rotate_about_body_axis::<2>(&mut q, pi, dt * pi.z * (rate.z - rate.x));
    } else if rate.x == rate.z {
        rotate_about_momentum(&mut q, *pi, dt * rate.x);
        rotate_about_body_axis::<1>(&mut q, pi, dt * pi.y * (rate.y - rate.x));
    } else {
        // NOTE: unrolled with the axis as a constant, so that each sub-rotation touches only the
        // components it changes (a loop over a run-time axis costs twice as much).
        rotate_about_body_axis::<0>(&mut q, pi, half * pi.x * rate.x);
        rotate_about_body_axis::<1>(&mut q, pi, half * pi.y * rate.y);
        rotate_about_body_axis::<2>(&mut q, pi, dt * pi.z * rate.z);
        rotate_about_body_axis::<1>(&mut q, pi, half * pi.y * rate.y);
        rotate_about_body_axis::<0>(&mut q, pi, half * pi.x * rate.x);
    }
    // Renormalised by one Newton step for 1/|q| about 1 (|q|^2 = 1 + e: the norm's error
    // becomes 3 e^2 / 8, below round-off for the e ~ 1e-16 of a step), without the square root
    // and division of `normalize` in the chain of every clump's step; exactly when further off.
    let norm_sq = q.length_squared();
    *orientation = if (norm_sq - 1.0).abs() < 1e-10 {
        q * (1.5 - 0.5 * norm_sq)
    } else {
        q.normalize()
    };
}

/// The exact flow of |pi|^2 / (2 I_s) over a step: turn the body by `scale` |pi| (rad, with
/// `scale` = dt / I_s) about the body-frame direction of `pi`, which that turn leaves as it is.
/// Nothing turns when pi is zero.
#[inline(always)]
fn rotate_about_momentum(q: &mut DQuat, pi: DVec3, scale: f64) {
    let length_sq = pi.length_squared();
    if length_sq == 0.0 {
        return;
    }
    // The half angle x = scale |pi| / 2. Below 2e-3 rad (every step of a DEM clump, see
    // `sin_cos`) sin(x) / |pi| = (scale / 2) sin(x) / x and cos x are series in x^2, which
    // needs neither |pi| nor a division (a square root and a division less in the chain of
    // each clump's step); the same series as `sin_cos`'s, so the same accuracy.
    let x2 = 0.25 * scale * scale * length_sq;
    let (sh_per_length, ch) = if x2 < 4e-6 {
        (
            0.5 * scale * (1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0))),
            1.0 - x2 * 0.5 * (1.0 - x2 * (1.0 / 12.0)),
        )
    } else {
        let length = length_sq.sqrt();
        let (sh, ch) = sin_cos(0.5 * scale * length);
        (sh / length, ch)
    };
    // q <- q (cos(angle/2), sin(angle/2) pi / |pi|).
    let axis = pi * sh_per_length;
    *q *= DQuat::from_xyzw(axis.x, axis.y, axis.z, ch);
}

/// The exact flow of H_k = pi_k^2 / (2 I_k): turn the body by `angle` (rad) about its own axis
/// `AXIS` (0, 1, 2), so that the body-frame angular momentum turns by -angle.
#[inline(always)]
fn rotate_about_body_axis<const AXIS: usize>(q: &mut DQuat, pi: &mut DVec3, angle: f64) {
    let (sh, ch) = sin_cos(0.5 * angle);
    // Full-angle cosine and sine from the half angle, so that q and pi turn by the same angle.
    let (c, s) = (ch * ch - sh * sh, 2.0 * sh * ch);
    let [x, y, z, w] = q.to_array();
    // pi turns by -angle about the axis; q <- q (cos(angle/2), sin(angle/2) e_AXIS).
    match AXIS {
        0 => {
            let (a, b) = (pi.y, pi.z);
            pi.y = c * a + s * b;
            pi.z = -s * a + c * b;
            *q = DQuat::from_xyzw(
                w * sh + x * ch,
                y * ch + z * sh,
                z * ch - y * sh,
                w * ch - x * sh,
            );
        }
        1 => {
            let (a, b) = (pi.z, pi.x);
            pi.z = c * a + s * b;
            pi.x = -s * a + c * b;
            *q = DQuat::from_xyzw(
                x * ch - z * sh,
                w * sh + y * ch,
                z * ch + x * sh,
                w * ch - y * sh,
            );
        }
        _ => {
            let (a, b) = (pi.x, pi.y);
            pi.x = c * a + s * b;
            pi.y = -s * a + c * b;
            *q = DQuat::from_xyzw(
                x * ch + y * sh,
                y * ch - x * sh,
                w * sh + z * ch,
                w * ch - z * sh,
            );
        }
    }
}

/// sin x and cos x: by their Taylor series through x^5 and x^4 when |x| < 2e-3 (the next
/// terms, x^7/5040 and x^6/720, are below 1e-19 relative), through x^9 and x^10 when
/// |x| < 0.1 (the next terms are below 1e-18 relative), so the result is the correctly
/// rounded value up to an ulp; by the library otherwise. A sub-rotation of a DEM clump turns
/// by far less than 2e-3 rad (the spin would be 600 rad/s at dt = 1.3e-5 s).
#[inline]
fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < 2e-3 {
        let x2 = x * x;
        let sin = x * (1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0)));
        let cos = 1.0 - x2 * 0.5 * (1.0 - x2 * (1.0 / 12.0));
        return (sin, cos);
    }
    if x.abs() >= 0.1 {
        return library_sin_cos(x);
    }
    // Horner form with the reciprocals as constants (multiplications, not divisions).
    const S: [f64; 4] = [1.0 / 6.0, 1.0 / 20.0, 1.0 / 42.0, 1.0 / 72.0];
    const C: [f64; 5] = [1.0 / 2.0, 1.0 / 12.0, 1.0 / 30.0, 1.0 / 56.0, 1.0 / 90.0];
    let x2 = x * x;
    let sin = x * (1.0 - x2 * S[0] * (1.0 - x2 * S[1] * (1.0 - x2 * S[2] * (1.0 - x2 * S[3]))));
    let cos = 1.0
        - x2 * C[0] * (1.0 - x2 * C[1] * (1.0 - x2 * C[2] * (1.0 - x2 * C[3] * (1.0 - x2 * C[4]))));
    (sin, cos)
}

/// The library's sin x and cos x, behind a call the optimiser cannot inline: the library's
/// functions have no side effects, so inlined it would compute them for every rotation and
/// keep the series only as the chosen value (it did, and the two calls per sub-rotation were
/// a tenth of a pellet drum's step).
#[cold]
#[inline(never)]
fn library_sin_cos(x: f64) -> (f64, f64) {
    crate::math::portable::sin_cos(x)
}

/// One velocity-Verlet rotation step of `dt` (s) for a world-frame torque `torque_world`
/// (N m) that is the same at both ends of the step: [`half_kick`], [`free_rotation`],
/// [`half_kick`] (the second with the new orientation).
#[inline]
pub fn rotate_step(
    orientation: &mut DQuat,
    angular_momentum_body: &mut DVec3,
    inertia: DVec3,
    torque_world: DVec3,
    dt: f64,
) {
    half_kick(*orientation, angular_momentum_body, torque_world, dt);
    free_rotation(orientation, angular_momentum_body, inertia, dt);
    half_kick(*orientation, angular_momentum_body, torque_world, dt);
}

#[cfg(test)]
mod tests {
    use super::{free_rotation, sin_cos};
    use crate::math::{DQuat, DVec3};

    #[test]
    fn the_orientation_stays_unit_over_many_steps() {
        // A prolate top (the pellets' kind) and an asymmetric body, 200 000 steps of a few
        // milliradians each: the Newton renormalisation keeps |q| at 1 to round-off, and |pi|
        // changes only by round-off (about 1e-16 per step: the sub-rotations' cosine and sine
        // are correctly rounded, not exactly on the unit circle).
        for inertia in [
            DVec3::new(1e-12, 4e-12, 4e-12),
            DVec3::new(1e-12, 2e-12, 3e-12),
        ] {
            let mut q = DQuat::from_xyzw(0.1, -0.3, 0.2, 0.9).normalize();
            let mut pi = DVec3::new(2e-9, -1e-9, 3e-9);
            let length = pi.length();
            for _ in 0..200_000 {
                free_rotation(&mut q, &mut pi, inertia, 1e-6);
            }
            assert!((q.length() - 1.0).abs() < 1e-14, "|q| = {}", q.length());
            let drift = (pi.length() - length).abs() / length;
            assert!(drift < 5e-11, "|pi| drifted by {drift:e}");
        }
    }

    #[test]
    fn small_angle_series_matches_the_library() {
        // Both series (|x| < 2e-3 and < 0.1) and the library beyond.
        let fine = (-2000..=2000).map(|k| k as f64 * 1.3e-6 * std::f64::consts::PI / 3.0);
        let coarse = (-1000..=1000).map(|k| k as f64 * 1e-4 * std::f64::consts::PI / 3.0);
        for x in fine.chain(coarse) {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s - s0).abs() <= 2.0 * f64::EPSILON * s0.abs(),
                "sin {x}: {s} vs {s0}"
            );
            assert!((c - c0).abs() <= 2.0 * f64::EPSILON, "cos {x}: {c} vs {c0}");
        }
    }
}
