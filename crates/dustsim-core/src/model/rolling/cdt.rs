//! Constant directional torque rolling resistance (the source paper's eq. 2; Zhou et al. 1999;
//! EDEM's and LIGGGHTS' `cdt`).
//!
//! M_r = -mu_r R* F_n w_hat, with w_hat = (w_i - w_j) / |w_i - w_j| the direction of the
//! relative rotation and F_n the elastic normal force. Units: R* in m, F_n in N, M_r in N m.
//! A sphere rolling on a plane decelerates at (5/7) mu_r g.

use crate::geometry::{ContactKinematics, ContactKinematics4};
use crate::lanes::{F4, V4, equal, gather, zero_where};
use crate::material::PairCoefficients;
use crate::math::DVec3;
use crate::model::{NormalForce, NormalForce4, RollingModel};

/// Constant directional torque rolling resistance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConstantDirectionalTorque;

impl RollingModel for ConstantDirectionalTorque {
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
    ) -> DVec3 {
        let w = k.relative_angular_velocity;
        let w_len = w.length();
        if w_len == 0.0 {
            return DVec3::ZERO;
        }
        w * (-rolling_friction * k.effective_radius * normal.elastic / w_len)
    }

    #[inline(always)]
    fn torque4(
        &self,
        rolling_friction: [&f64; 4],
        k: &ContactKinematics4,
        normal: &NormalForce4,
        _: &mut [(); 4],
        _: f64,
    ) -> V4 {
        // The scalar `torque`, operation for operation.
        let w = k.relative_angular_velocity;
        let w_len = w.length_squared().sqrt();
        let mu_r = gather(|l| *rolling_friction[l]);
        let scale = -mu_r * k.effective_radius * normal.elastic / w_len;
        zero_where(equal(w_len, F4::ZERO), w.scale(scale))
    }
}
