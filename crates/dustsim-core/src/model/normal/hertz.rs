//! Hertz normal force with restitution-based damping, as EDEM and LIGGGHTS define it.
//!
//! F_n = (4/3) E* sqrt(R*) delta^(3/2) - 2 sqrt(5/6) beta sqrt(S_n m*) v_n, with
//! S_n = 2 E* sqrt(R* delta) and beta = -ln e / sqrt(ln^2 e + pi^2) (Hertz 1882; Johnson 1985;
//! Tsuji, Tanaka and Ishida 1992 for the delta^(1/4) damping; DEM Solutions 2011 / LIGGGHTS for
//! the coefficient). Units: E* in Pa, R* in m, delta in m, m* in kg, v_n in m/s, F_n in N.
//! The damped force turns slightly attractive at the end of a contact; `clip_attractive`
//! clips it at zero instead (which raises the recovered restitution, see docs/validation.md).

use crate::geometry::ContactKinematics;
use crate::lanes::Lane;
use crate::material::PairCoefficients;
use crate::model::{NormalForce, NormalModel};

/// sqrt(5/6), the factor of the Hertz damping coefficient.
const SQRT_5_6: f64 = 0.912_870_929_175_276_8;

/// The Hertz normal model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Hertz {
    /// Clip the damped normal force at zero (no attraction at the end of a contact).
    pub clip_attractive: bool,
}

/// Per-pair parameters of [`Hertz`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzParams {
    /// Effective Young's modulus E*, Pa.
    pub effective_youngs_modulus: f64,
    /// Damping ratio beta, dimensionless.
    pub damping_ratio: f64,
}

impl NormalModel for Hertz {
    type Params = HertzParams;

    fn params(&self, pair: &PairCoefficients) -> HertzParams {
        HertzParams {
            effective_youngs_modulus: pair.effective_youngs_modulus,
            damping_ratio: pair.damping_ratio,
        }
    }

    #[inline(always)]
    fn normal_kernel<S: Lane>(
        &self,
        p: S::Each<&HertzParams>,
        k: &ContactKinematics<S>,
    ) -> NormalForce<S> {
        let modulus = S::gather(p, |p| p.effective_youngs_modulus);
        let damping_ratio = S::gather(p, |p| p.damping_ratio);
        let contact_radius = (k.effective_radius * k.overlap).sqrt();
        let secant_stiffness = S::splat(4.0 / 3.0) * modulus * contact_radius;
        let elastic = secant_stiffness * k.overlap;
        let s_n = S::splat(2.0) * modulus * contact_radius;
        let gamma_n = S::splat(2.0 * SQRT_5_6) * damping_ratio * (s_n * k.effective_mass).sqrt();
        let mut total = elastic - gamma_n * k.normal_velocity;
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
            secant_stiffness,
            contact_radius,
        }
    }
}
