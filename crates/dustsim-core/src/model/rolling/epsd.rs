//! Elastic-plastic spring-dashpot rolling resistance without the viscous part (Ai, Chen, Rotter
//! and Ooi 2011, their model type C; LIGGGHTS' `epsd2`).
//!
//! The rolling spring torque M grows by -k_r w_r dt each step, where w_r is the rolling part of
//! the relative angular velocity (its component along the normal, the twist, removed) and
//! k_r = 2.25 k_n mu_r^2 R*^2 with k_n the normal secant stiffness; |M| is limited to
//! mu_r R* F_n (F_n elastic) and the stored torque is rotated into the current tangent plane
//! each step. Body i gets M, body j gets -M. A static heap comes to rest without the chatter of
//! the constant torque models; but without the viscous part nothing damps a rolling oscillation
//! inside the spring's elastic range (rolling without slip leaves the normal and tangential
//! dashpots idle): a pellet left rocking by the settling of a heap keeps rocking (about 45 Hz and
//! 1e-3 rad for a leaning pellet-4s, docs/performance.md, "The resting heap's rocking").
//!
//! Twisting: not resisted. Ai et al. define the model for the relative rolling rotation only
//! (their rolling resistance acts in the tangent plane; twisting is outside it), and LIGGGHTS'
//! `epsd2` removes the normal part of w_i - w_j by default (`torsionTorque off`; `on` is an
//! option, not the model). The references agree, so there is no variant with twisting.
//! Units: mu_r dimensionless, R* in m, k_n in N/m, k_r in N m/rad, w in rad/s, M in N m.

use crate::geometry::ContactKinematics;
use crate::lanes::{Lane, Vec3Lane, rotate_into_tangent_plane};
use crate::material::PairCoefficients;
use crate::math::DVec3;
use crate::model::{NormalForce, RollingModel, RollingTorque};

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
    fn rolling_kernel<S: Lane>(
        &self,
        rolling_friction: S::Each<&f64>,
        k: &ContactKinematics<S>,
        normal: &NormalForce<S>,
        history: &mut S::Each<DVec3>,
        dt: f64,
    ) -> RollingTorque<S> {
        let mu_r_r = S::gather(rolling_friction, |mu_r| *mu_r) * k.effective_radius;
        let k_r = S::splat(2.25) * normal.secant_stiffness * mu_r_r * mu_r_r;
        let w = k.relative_angular_velocity;
        let w_roll = w - k.normal.scale(w.dot(k.normal));
        let m = rotate_into_tangent_plane::<S>(S::gather_vec(*history, |m| m), k.normal)
            - w_roll.scale(k_r * S::splat(dt));
        let limit = mu_r_r * normal.elastic;
        let m_sq = m.length_squared();
        let m = S::branch(
            m_sq.greater(limit * limit),
            #[inline(always)]
            || m.scale(limit / m_sq.sqrt()),
            #[inline(always)]
            || m,
        );
        *history = S::scatter_vec(m);
        RollingTorque::opposite(m)
    }
}
