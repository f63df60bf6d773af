//! Mindlin no-slip tangential spring with Coulomb limit (Mindlin 1949; Mindlin and Deresiewicz
//! 1953; as EDEM's and LIGGGHTS' Hertz-Mindlin no-slip model).
//!
//! S_t = 8 G* sqrt(R* delta); F_t = -S_t xi - 2 sqrt(5/6) beta sqrt(S_t m*) v_t, limited to
//! |F_t| <= mu F_n, where xi is the accumulated tangential displacement (the contact history),
//! rotated into the current tangent plane each step and truncated while sliding. Units: G* in Pa,
//! xi in m, v_t in m/s, F_t in N.

use super::coulomb_limited_spring;
use crate::geometry::ContactKinematics;
use crate::lanes::Lane;
use crate::material::PairCoefficients;
use crate::math::DVec3;
use crate::model::{NormalForce, TangentialModel};

const SQRT_5_6: f64 = 0.912_870_929_175_276_8;

/// The Mindlin no-slip tangential model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Mindlin;

/// Per-pair parameters of [`Mindlin`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MindlinParams {
    /// Effective shear modulus G*, Pa.
    pub effective_shear_modulus: f64,
    /// Damping ratio beta.
    pub damping_ratio: f64,
    /// Coefficient of static friction.
    pub friction: f64,
}

impl TangentialModel for Mindlin {
    type Params = MindlinParams;
    type History = DVec3;

    fn params(&self, pair: &PairCoefficients) -> MindlinParams {
        MindlinParams {
            effective_shear_modulus: pair.effective_shear_modulus,
            damping_ratio: pair.damping_ratio,
            friction: pair.friction,
        }
    }

    #[inline(always)]
    fn tangential_kernel<S: Lane>(
        &self,
        p: S::Each<&MindlinParams>,
        k: &ContactKinematics<S>,
        normal: &NormalForce<S>,
        history: &mut S::Each<DVec3>,
        dt: f64,
    ) -> S::Vec3 {
        let shear_modulus = S::gather(p, |p| p.effective_shear_modulus);
        let damping_ratio = S::gather(p, |p| p.damping_ratio);
        let friction = S::gather(p, |p| p.friction);
        let s_t = S::splat(8.0) * shear_modulus * normal.contact_radius;
        let gamma_t = S::splat(2.0 * SQRT_5_6) * damping_ratio * (s_t * k.effective_mass).sqrt();
        let limit = friction * normal.total.max(S::ZERO);
        let mut displacement = S::gather_vec(*history, |xi| xi);
        let force = coulomb_limited_spring::<S>(
            &mut displacement,
            k.normal,
            k.tangential_velocity,
            s_t,
            gamma_t,
            limit,
            dt,
        );
        *history = S::scatter_vec(displacement);
        force
    }
}
