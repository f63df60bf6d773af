//! Constant torque against the relative rotation, twisting removed (LIGGGHTS 3.8
//! `rolling_friction cdt`, its default `torsionTorque off`; after Ai et al. 2011, model type A).
//!
//! M = -mu_r R* F_n w_hat, w_hat = (w_i - w_j) / |w_i - w_j|; then M_i = M - (M . n) n, the
//! component along the contact normal n removed; M_j = -M_i.
//!
//! R* = r_i r_j / (r_i + r_j) the effective radius (r_i for a wall), F_n the elastic normal force
//! (LIGGGHTS' k_n delta_n). The direction is that of the whole relative rotation and only then
//! is the normal part of the torque removed, so a rotation that is partly twisting gets a rolling
//! torque of mu_r R* F_n |w_roll| / |w| (LIGGGHTS does the same), and a pure twist gets none.
//! Against a wall dustsim uses w_i - w_wall and r_i; LIGGGHTS takes i's own w and the lever
//! r_i - delta/2 there (the same on a wall at rest, up to delta / r). A sphere rolling on a plane
//! decelerates at (5/7) mu_r g. Units: mu_r dimensionless, R* in m, F_n in N, M in N m.

use crate::geometry::{ContactKinematics, ContactKinematics4};
use crate::lanes::{F4, equal, gather, zero_where};
use crate::material::PairCoefficients;
use crate::math::DVec3;
use crate::model::{NormalForce, NormalForce4, RollingModel, RollingTorque, RollingTorque4};

/// Constant torque against the relative rotation, twisting removed (LIGGGHTS' `cdt`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RelativeRollingConstantTorque;

impl RollingModel for RelativeRollingConstantTorque {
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
        let m = w * (-rolling_friction * k.effective_radius * normal.elastic / w_len);
        RollingTorque::opposite(m - k.normal * m.dot(k.normal))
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
        let m = w.scale(-mu_r * k.effective_radius * normal.elastic / w_len);
        let m = m - k.normal.scale(m.dot(k.normal));
        RollingTorque4::opposite(zero_where(equal(w_len, F4::ZERO), m))
    }
}
