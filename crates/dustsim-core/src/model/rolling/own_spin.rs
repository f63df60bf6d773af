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

use crate::geometry::ContactKinematics;
use crate::lanes::{Lane, Vec3Lane};
use crate::material::PairCoefficients;
use crate::model::{NormalForce, RollingModel, RollingTorque};

/// Constant torque against each body's own rotation (the source paper's eq. 2, EDEM).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OwnSpinConstantTorque;

/// -mu_r |a| F_n w / |w| (zero when w is zero), N m, from the angular velocity `w` (rad/s),
/// mu_r F_n (N) and |a| (m).
#[inline(always)]
fn against<S: Lane>(w: S::Vec3, mu_r_f_n: S, arm_length: S) -> S::Vec3 {
    let w_len = w.length_squared().sqrt();
    S::branch(
        w_len.equal(S::ZERO),
        #[inline(always)]
        || S::ZERO_VEC,
        #[inline(always)]
        || w.scale(-mu_r_f_n * arm_length / w_len),
    )
}

impl RollingModel for OwnSpinConstantTorque {
    type Params = f64;
    type History = ();

    fn params(&self, pair: &PairCoefficients) -> f64 {
        pair.rolling_friction
    }

    #[inline(always)]
    fn rolling_kernel<S: Lane>(
        &self,
        rolling_friction: S::Each<&f64>,
        k: &ContactKinematics<S>,
        normal: &NormalForce<S>,
        _: &mut S::Each<()>,
        _: f64,
    ) -> RollingTorque<S> {
        let mu_r_f_n = S::gather(rolling_friction, |mu_r| *mu_r) * normal.elastic;
        RollingTorque {
            on_i: against::<S>(k.angular_velocity_i, mu_r_f_n, k.arm_length_i),
            on_j: against::<S>(k.angular_velocity_j, mu_r_f_n, k.arm_length_j),
        }
    }
}
