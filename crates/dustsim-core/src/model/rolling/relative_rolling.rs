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

use super::relative::against_relative_rotation;
use crate::geometry::ContactKinematics;
use crate::lanes::{Lane, Vec3Lane};
use crate::material::PairCoefficients;
use crate::model::{NormalForce, RollingModel, RollingTorque};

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
    fn rolling_kernel<S: Lane>(
        &self,
        rolling_friction: S::Each<&f64>,
        k: &ContactKinematics<S>,
        normal: &NormalForce<S>,
        _: &mut S::Each<()>,
        _: f64,
    ) -> RollingTorque<S> {
        // With no relative rotation M is zero, and so is its tangential part.
        let m = against_relative_rotation(rolling_friction, k, normal);
        RollingTorque::opposite(m - k.normal.scale(m.dot(k.normal)))
    }
}
