//! Linear tangential spring-dashpot with Coulomb limit (the source paper's eq. 4; Cundall and
//! Strack 1979).
//!
//! k_t = ratio k_n (the normal model's stiffness); C_t = 2 beta sqrt(m* k_t);
//! F_t = -k_t xi - C_t v_t limited to |F_t| <= mu F_n. Units: k in N/m, C in N s/m, F in N.

use super::coulomb_limited_spring;
use crate::geometry::ContactKinematics;
use crate::lanes::Lane;
use crate::material::PairCoefficients;
use crate::math::DVec3;
use crate::model::{NormalForce, TangentialModel};

/// The linear tangential spring-dashpot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTangential {
    /// k_t / k_n, dimensionless (2/7 makes tangential and normal periods equal for solid spheres).
    pub stiffness_ratio: f64,
}

impl Default for LinearTangential {
    fn default() -> Self {
        Self {
            stiffness_ratio: 2.0 / 7.0,
        }
    }
}

/// Per-pair parameters of [`LinearTangential`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTangentialParams {
    /// k_t / k_n.
    pub stiffness_ratio: f64,
    /// Damping ratio beta.
    pub damping_ratio: f64,
    /// Coefficient of static friction.
    pub friction: f64,
}

impl TangentialModel for LinearTangential {
    type Params = LinearTangentialParams;
    type History = DVec3;

    fn params(&self, pair: &PairCoefficients) -> LinearTangentialParams {
        LinearTangentialParams {
            stiffness_ratio: self.stiffness_ratio,
            damping_ratio: pair.damping_ratio,
            friction: pair.friction,
        }
    }

    #[inline(always)]
    fn tangential_kernel<S: Lane>(
        &self,
        p: S::Each<&LinearTangentialParams>,
        k: &ContactKinematics<S>,
        normal: &NormalForce<S>,
        history: &mut S::Each<DVec3>,
        dt: f64,
    ) -> S::Vec3 {
        let stiffness_ratio = S::gather(p, |p| p.stiffness_ratio);
        let damping_ratio = S::gather(p, |p| p.damping_ratio);
        let friction = S::gather(p, |p| p.friction);
        let k_t = stiffness_ratio * normal.secant_stiffness;
        let c_t = S::splat(2.0) * damping_ratio * (k.effective_mass * k_t).sqrt();
        let limit = friction * normal.total.max(S::ZERO);
        let mut displacement = S::gather_vec(*history, |xi| xi);
        let force = coulomb_limited_spring::<S>(
            &mut displacement,
            k.normal,
            k.tangential_velocity,
            k_t,
            c_t,
            limit,
            dt,
        );
        *history = S::scatter_vec(displacement);
        force
    }
}
