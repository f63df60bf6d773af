//! Linear spring-dashpot normal force (the source paper's eqs. 3, 5, 6; Cundall and Strack 1979).
//!
//! F_n = k_n delta - C_n v_n with C_n = 2 beta sqrt(m* k_n), beta = -ln e / sqrt(ln^2 e + pi^2).
//! For a contact that ends when the overlap returns to zero this restores the input restitution
//! e exactly (the damped harmonic oscillator). Units: k_n in N/m, m* in kg, v_n in m/s, F_n in N.

use crate::geometry::ContactKinematics;
use crate::lanes::Lane;
use crate::material::PairCoefficients;
use crate::model::{NormalForce, NormalModel};

/// The linear spring-dashpot normal model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSpringDashpot {
    /// Normal stiffness k_n, N/m, the same for every material pair.
    pub normal_stiffness: f64,
    /// Clip the damped normal force at zero (no attraction at the end of a contact).
    pub clip_attractive: bool,
}

/// Per-pair parameters of [`LinearSpringDashpot`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearParams {
    /// Normal stiffness k_n, N/m.
    pub normal_stiffness: f64,
    /// Damping ratio beta, dimensionless.
    pub damping_ratio: f64,
}

impl NormalModel for LinearSpringDashpot {
    type Params = LinearParams;

    fn params(&self, pair: &PairCoefficients) -> LinearParams {
        LinearParams {
            normal_stiffness: self.normal_stiffness,
            damping_ratio: pair.damping_ratio,
        }
    }

    #[inline(always)]
    fn normal_kernel<S: Lane>(
        &self,
        p: S::Each<&LinearParams>,
        k: &ContactKinematics<S>,
    ) -> NormalForce<S> {
        let normal_stiffness = S::gather(p, |p| p.normal_stiffness);
        let damping_ratio = S::gather(p, |p| p.damping_ratio);
        let elastic = normal_stiffness * k.overlap;
        let c_n = S::splat(2.0) * damping_ratio * (k.effective_mass * normal_stiffness).sqrt();
        let mut total = elastic - c_n * k.normal_velocity;
        if self.clip_attractive {
            total = S::branch(
                total.less(S::ZERO),
                #[inline(always)]
                || S::ZERO,
                #[inline(always)]
                || total,
            );
        }
        NormalForce {
            total,
            elastic,
            secant_stiffness: normal_stiffness,
            contact_radius: (k.effective_radius * k.overlap).sqrt(),
        }
    }
}
