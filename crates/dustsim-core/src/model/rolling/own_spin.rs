//! Constant torque against each body's own rotation, with its own lever arm (the source paper's
//! eq. 2; EDEM's rolling friction, "type A" of Ai et al. 2011; Zhou et al. 1999).
//!
//! M_i = -mu_r |a_i| F_n w_i / |w_i|, M_j = -mu_r |a_j| F_n w_j / |w_j|.
//!
//! a_i is the vector from i's centre to the contact point (|a_i| = r_i - delta/2 against a
//! sphere, r_i - delta against a wall; for a clump member, from the member sphere's centre, as
//! all contact geometry is per sphere), w_i i's own angular velocity (a clump member's is its
//! clump's), F_n the elastic normal force. Each body of a pair gets its own torque, from its
//! own spin and lever arm: the two are not equal and opposite, and the twisting part of the spin
//! is resisted. Against a wall only i is a body: its torque uses its own w_i, not w_i - w_wall
//! (as EDEM does), and the wall's load takes -M_i. For two equal spheres rolling on each other
//! (w_j = -w_i) each gets twice the torque of the relative forms (|a_i| against R* = r/2); a
//! sphere rolling on a plane at rest decelerates at (5/7) mu_r g, as under the other forms.
//! Units: mu_r dimensionless, |a| in m, F_n in N, M in N m.

use crate::geometry::{ContactKinematics, ContactKinematics4};
use crate::lanes::{F4, V4, equal, gather, zero_where};
use crate::material::PairCoefficients;
use crate::math::DVec3;
use crate::model::{NormalForce, NormalForce4, RollingModel, RollingTorque, RollingTorque4};

/// Constant torque against each body's own rotation (the source paper's eq. 2, EDEM).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OwnSpinConstantTorque;

/// -mu_r |a| F_n w / |w| (zero when w is zero), N m.
#[inline(always)]
fn against(w: DVec3, mu_r_f_n: f64, arm_length: f64) -> DVec3 {
    let w_len = w.length();
    if w_len == 0.0 {
        return DVec3::ZERO;
    }
    w * (-mu_r_f_n * arm_length / w_len)
}

/// [`against`] of four contacts, operation for operation.
#[inline(always)]
fn against4(w: V4, mu_r_f_n: F4, arm_length: F4) -> V4 {
    let w_len = w.length_squared().sqrt();
    zero_where(
        equal(w_len, F4::ZERO),
        w.scale(-mu_r_f_n * arm_length / w_len),
    )
}

impl RollingModel for OwnSpinConstantTorque {
    type Params = f64;
    type History = ();

    fn params(&self, pair: &PairCoefficients) -> f64 {
        pair.rolling_friction
    }

    #[inline(always)]
    fn torque(
        &self,
        rolling_friction: &f64,
        k: &ContactKinematics,
        normal: &NormalForce,
        _: &mut (),
        _: f64,
    ) -> RollingTorque {
        let mu_r_f_n = rolling_friction * normal.elastic;
        RollingTorque {
            on_i: against(k.angular_velocity_i, mu_r_f_n, k.arm_length_i),
            on_j: against(k.angular_velocity_j, mu_r_f_n, k.arm_length_j),
        }
    }

    #[inline(always)]
    fn torque4(
        &self,
        rolling_friction: [&f64; 4],
        k: &ContactKinematics4,
        normal: &NormalForce4,
        _: &mut [(); 4],
        _: f64,
    ) -> RollingTorque4 {
        // The scalar `torque`, operation for operation.
        let mu_r_f_n = gather(|l| *rolling_friction[l]) * normal.elastic;
        RollingTorque4 {
            on_i: against4(k.angular_velocity_i, mu_r_f_n, k.arm_length_i),
            on_j: against4(k.angular_velocity_j, mu_r_f_n, k.arm_length_j),
        }
    }
}
