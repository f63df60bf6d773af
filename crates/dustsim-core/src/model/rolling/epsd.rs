//! Elastic-plastic spring-dashpot rolling resistance without the viscous part (Ai, Chen, Rotter
//! and Ooi 2011, their model type C; LIGGGHTS' `epsd2`).
//!
//! The rolling spring torque M grows by -k_r w_r dt each step, where w_r is the rolling part of
//! the relative angular velocity (its component along the normal, the twist, removed) and
//! k_r = 2.25 k_n mu_r^2 R*^2 with k_n the normal secant stiffness; |M| is limited to
//! mu_r R* F_n (F_n elastic) and the stored torque is rotated into the current tangent plane
//! each step. Body i gets M, body j gets -M. A static heap comes to rest without the rocking the
//! constant torque models show.
//!
//! Twisting: not resisted. Ai et al. define the model for the relative rolling rotation only
//! (their rolling resistance acts in the tangent plane; twisting is outside it), and LIGGGHTS'
//! `epsd2` removes the normal part of w_i - w_j by default (`torsionTorque off`; `on` is an
//! option, not the model). The references agree, so there is no variant with twisting.
//! Units: mu_r dimensionless, R* in m, k_n in N/m, k_r in N m/rad, w in rad/s, M in N m.

use crate::geometry::{ContactKinematics, ContactKinematics4};
use crate::lanes::{F4, V4, gather, greater, rotate_into_tangent_plane4};
use crate::material::PairCoefficients;
use crate::math::{DVec3, rotate_into_tangent_plane};
use crate::model::{NormalForce, NormalForce4, RollingModel, RollingTorque, RollingTorque4};

/// Elastic-plastic spring rolling resistance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ElasticPlasticSpringDashpot;

impl RollingModel for ElasticPlasticSpringDashpot {
    type Params = f64;
    type History = DVec3;

    fn params(&self, pair: &PairCoefficients) -> f64 {
        pair.rolling_friction
    }

    #[inline(always)]
    fn torque(
        &self,
        rolling_friction: &f64,
        k: &ContactKinematics,
        normal: &NormalForce,
        history: &mut DVec3,
        dt: f64,
    ) -> RollingTorque {
        let mu_r_r = rolling_friction * k.effective_radius;
        let k_r = 2.25 * normal.secant_stiffness * mu_r_r * mu_r_r;
        let w = k.relative_angular_velocity;
        let w_roll = w - w.dot(k.normal) * k.normal;
        let mut m = rotate_into_tangent_plane(*history, k.normal) - k_r * dt * w_roll;
        let limit = mu_r_r * normal.elastic;
        let m_sq = m.length_squared();
        if m_sq > limit * limit {
            m *= limit / m_sq.sqrt();
        }
        *history = m;
        RollingTorque::opposite(m)
    }

    #[inline(always)]
    fn torque4(
        &self,
        rolling_friction: [&f64; 4],
        k: &ContactKinematics4,
        normal: &NormalForce4,
        history: &mut [DVec3; 4],
        dt: f64,
    ) -> RollingTorque4 {
        // The scalar `torque`, operation for operation.
        let mu_r_r = gather(|l| *rolling_friction[l]) * k.effective_radius;
        let k_r = F4::splat(2.25) * normal.secant_stiffness * mu_r_r * mu_r_r;
        let w = k.relative_angular_velocity;
        let w_roll = w - k.normal.scale(w.dot(k.normal));
        let m = rotate_into_tangent_plane4(V4::gather(|l| history[l]), k.normal)
            - w_roll.scale(k_r * F4::splat(dt));
        let limit = mu_r_r * normal.elastic;
        let m_sq = m.length_squared();
        let m = V4::select(
            greater(m_sq, limit * limit),
            m.scale(limit / m_sq.sqrt()),
            m,
        );
        *history = m.lanes();
        RollingTorque4::opposite(m)
    }
}
