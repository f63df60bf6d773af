//! No rolling resistance: the torque is always zero.

use crate::geometry::ContactKinematics;
use crate::material::PairCoefficients;
use crate::math::DVec3;
use crate::model::{NormalForce, RollingModel};

/// No rolling resistance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoRollingResistance;

impl RollingModel for NoRollingResistance {
    type Params = ();
    type History = ();

    fn params(&self, _pair: &PairCoefficients) {}

    #[inline(always)]
    fn torque(&self, _: &(), _: &ContactKinematics, _: &NormalForce, _: &mut (), _: f64) -> DVec3 {
        DVec3::ZERO
    }

    #[inline(always)]
    fn torque4(
        &self,
        _: [&(); 4],
        _: &crate::geometry::ContactKinematics4,
        _: &crate::model::NormalForce4,
        _: &mut [(); 4],
        _: f64,
    ) -> crate::lanes::V4 {
        crate::lanes::V4::ZERO
    }
}
