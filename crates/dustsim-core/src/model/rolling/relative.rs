//! Constant torque against the relative rotation, twisting included (Zhou et al. 1999 as Lethe's
//! `constant_resistance` writes it; LIGGGHTS' `cdt` with `torsionTorque on`; what dustsim's
//! `cdt` meant before the forms were told apart).
//!
//! M_i = -mu_r R* F_n w_hat, w_hat = (w_i - w_j) / |w_i - w_j|; M_j = -M_i.
//!
//! R* = r_i r_j / (r_i + r_j) the effective radius (r_i for a wall), F_n the elastic normal force,
//! w_i and w_j the angular velocities (w_j the wall's for a wall). The whole relative rotation is
//! resisted, its component along the contact normal (twisting) too. A sphere rolling on a plane
//! decelerates at (5/7) mu_r g. Units: mu_r dimensionless, R* in m, F_n in N, M in N m.

use crate::geometry::{ContactKinematics, ContactKinematics4};
use crate::lanes::{F4, equal, gather, zero_where};
use crate::material::PairCoefficients;
use crate::math::DVec3;
use crate::model::{NormalForce, NormalForce4, RollingModel, RollingTorque, RollingTorque4};

/// Constant torque against the relative rotation, twisting included.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RelativeConstantTorque;

impl RollingModel for RelativeConstantTorque {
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
        let w = k.relative_angular_velocity;
        let w_len = w.length();
        if w_len == 0.0 {
            return RollingTorque::opposite(DVec3::ZERO);
        }
        RollingTorque::opposite(
            w * (-rolling_friction * k.effective_radius * normal.elastic / w_len),
        )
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
        let w = k.relative_angular_velocity;
        let w_len = w.length_squared().sqrt();
        let mu_r = gather(|l| *rolling_friction[l]);
        let scale = -mu_r * k.effective_radius * normal.elastic / w_len;
        RollingTorque4::opposite(zero_where(equal(w_len, F4::ZERO), w.scale(scale)))
    }
}
