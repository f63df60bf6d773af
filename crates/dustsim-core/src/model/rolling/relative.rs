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

use crate::geometry::ContactKinematics;
use crate::lanes::{Lane, Vec3Lane};
use crate::material::PairCoefficients;
use crate::model::{NormalForce, RollingModel, RollingTorque};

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
    fn rolling_kernel<S: Lane>(
        &self,
        rolling_friction: S::Each<&f64>,
        k: &ContactKinematics<S>,
        normal: &NormalForce<S>,
        _: &mut S::Each<()>,
        _: f64,
    ) -> RollingTorque<S> {
        RollingTorque::opposite(against_relative_rotation(rolling_friction, k, normal))
    }
}

/// M = -mu_r R* F_n w_hat, the constant torque on i against the relative rotation
/// w_i - w_j (zero when there is none), N m; shared with the LIGGGHTS form, which then removes
/// its normal part.
#[inline(always)]
pub(super) fn against_relative_rotation<S: Lane>(
    rolling_friction: S::Each<&f64>,
    k: &ContactKinematics<S>,
    normal: &NormalForce<S>,
) -> S::Vec3 {
    let w = k.relative_angular_velocity;
    let w_len = w.length_squared().sqrt();
    let mu_r = S::gather(rolling_friction, |mu_r| *mu_r);
    S::branch(
        w_len.equal(S::ZERO),
        #[inline(always)]
        || S::ZERO_VEC,
        #[inline(always)]
        || w.scale(-mu_r * k.effective_radius * normal.elastic / w_len),
    )
}
