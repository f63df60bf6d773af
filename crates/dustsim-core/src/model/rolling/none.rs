//! No rolling resistance: the torque is always zero (on both bodies; j's as -0, so that adding
//! it changes nothing).

use crate::geometry::ContactKinematics;
use crate::lanes::Lane;
use crate::material::PairCoefficients;
use crate::model::{NormalForce, RollingModel, RollingTorque};

/// No rolling resistance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoRollingResistance;

impl RollingModel for NoRollingResistance {
    type Params = ();
    type History = ();

    fn params(&self, _pair: &PairCoefficients) {}

    #[inline(always)]
    fn rolling_kernel<S: Lane>(
        &self,
        _: S::Each<&()>,
        _: &ContactKinematics<S>,
        _: &NormalForce<S>,
        _: &mut S::Each<()>,
        _: f64,
    ) -> RollingTorque<S> {
        RollingTorque::none()
    }
}
