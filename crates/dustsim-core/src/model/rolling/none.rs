//! No rolling resistance: the torque is always zero (on both bodies; j's as -0, so that adding
//! it changes nothing).

use crate::geometry::{ContactKinematics, ContactKinematics4};
use crate::lanes::V4;
use crate::material::PairCoefficients;
use crate::math::DVec3;
use crate::model::{NormalForce, NormalForce4, RollingModel, RollingTorque, RollingTorque4};

/// No rolling resistance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoRollingResistance;

impl RollingModel for NoRollingResistance {
    type Params = ();
    type History = ();

    fn params(&self, _pair: &PairCoefficients) {}

    #[inline(always)]
    fn torque(
        &self,
        _: &(),
        _: &ContactKinematics,
        _: &NormalForce,
        _: &mut (),
        _: f64,
    ) -> RollingTorque {
        RollingTorque::opposite(DVec3::ZERO)
    }

    #[inline(always)]
    fn torque4(
        &self,
        _: [&(); 4],
        _: &ContactKinematics4,
        _: &NormalForce4,
        _: &mut [(); 4],
        _: f64,
    ) -> RollingTorque4 {
        RollingTorque4::opposite(V4::ZERO)
    }
}
