//! Hertz normal force with restitution-based damping, as EDEM and LIGGGHTS define it.
//!
//! F_n = (4/3) E* sqrt(R*) delta^(3/2) - 2 sqrt(5/6) beta sqrt(S_n m*) v_n, with
//! S_n = 2 E* sqrt(R* delta) and beta = -ln e / sqrt(ln^2 e + pi^2) (Hertz 1882; Johnson 1985;
//! Tsuji, Tanaka and Ishida 1992 for the delta^(1/4) damping; DEM Solutions 2011 / LIGGGHTS for
//! the coefficient). Units: E* in Pa, R* in m, delta in m, m* in kg, v_n in m/s, F_n in N.
//! The damped force turns slightly attractive at the end of a contact; `clip_attractive`
//! clips it at zero instead (which raises the recovered restitution, see docs/validation.md).

use crate::geometry::ContactKinematics;
use crate::geometry::ContactKinematics4;
use crate::lanes::{F4, gather, less, select};
use crate::material::PairCoefficients;
use crate::model::{NormalForce, NormalForce4, NormalModel};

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
    fn force(&self, p: &HertzParams, k: &ContactKinematics) -> NormalForce {
        let contact_radius = (k.effective_radius * k.overlap).sqrt();
        let secant_stiffness = 4.0 / 3.0 * p.effective_youngs_modulus * contact_radius;
        let elastic = secant_stiffness * k.overlap;
        let s_n = 2.0 * p.effective_youngs_modulus * contact_radius;
        let gamma_n = 2.0 * SQRT_5_6 * p.damping_ratio * (s_n * k.effective_mass).sqrt();
        let mut total = elastic - gamma_n * k.normal_velocity;
        if self.clip_attractive && total < 0.0 {
            total = 0.0;
        }
        NormalForce {
            total,
            elastic,
            secant_stiffness,
            contact_radius,
        }
    }

    #[inline(always)]
    fn force4(&self, p: [&HertzParams; 4], k: &ContactKinematics4) -> NormalForce4 {
        // The scalar `force`, operation for operation.
        let modulus = gather(|l| p[l].effective_youngs_modulus);
        let damping_ratio = gather(|l| p[l].damping_ratio);
        let contact_radius = (k.effective_radius * k.overlap).sqrt();
        let secant_stiffness = F4::splat(4.0 / 3.0) * modulus * contact_radius;
        let elastic = secant_stiffness * k.overlap;
        let s_n = F4::splat(2.0) * modulus * contact_radius;
        let gamma_n = F4::splat(2.0 * SQRT_5_6) * damping_ratio * (s_n * k.effective_mass).sqrt();
        let mut total = elastic - gamma_n * k.normal_velocity;
        if self.clip_attractive {
            total = select(less(total, F4::ZERO), F4::ZERO, total);
        }
        NormalForce4 {
            total,
            elastic,
            secant_stiffness,
            contact_radius,
        }
    }
}
