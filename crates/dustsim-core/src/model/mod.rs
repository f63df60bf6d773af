//! Contact models: normal, tangential and rolling sub-models, composed into a [`law::ContactLaw`].
//!
//! Each sub-model is a trait with an associated `Params` type (built once per material pair at
//! setup) and, where it remembers anything, a `History` type (per contact, `Copy + Default`).
//! The tangential and rolling models receive the normal model's output ([`NormalForce`]) as an
//! argument. The force loop is generic over the composed law, so every combination is
//! monomorphised; [`select::ContactModelChoice::visit`] turns a run-time choice into that generic
//! call once per run.

pub mod law;
pub mod normal;
pub mod rolling;
pub mod select;
pub mod tangential;

use std::fmt::Debug;

use crate::contact::history::HistoryWords;
use crate::geometry::ContactKinematics;
use crate::material::PairCoefficients;
use crate::math::DVec3;

/// Output of a normal model for one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalForce {
    /// Normal force on body i along the normal n, N: positive pushes the bodies apart. Includes
    /// damping, and so may be slightly negative (attractive) at the end of a damped contact
    /// unless the model clips it.
    pub total: f64,
    /// Elastic part of the normal force, N (never negative).
    pub elastic: f64,
    /// Secant stiffness elastic / overlap, N/m.
    pub secant_stiffness: f64,
    /// Radius of the Hertz contact area sqrt(R* delta), m.
    pub contact_radius: f64,
}

/// A normal contact model.
pub trait NormalModel: Copy + Send + Sync + Debug + 'static {
    /// Per-material-pair parameters.
    type Params: Copy + Send + Sync + Debug;
    /// Builds the parameters of one material pair.
    fn params(&self, pair: &PairCoefficients) -> Self::Params;
    /// The normal force of a contact with the given kinematics.
    fn force(&self, params: &Self::Params, kinematics: &ContactKinematics) -> NormalForce;
}

/// A tangential contact model.
pub trait TangentialModel: Copy + Send + Sync + Debug + 'static {
    /// Per-material-pair parameters.
    type Params: Copy + Send + Sync + Debug;
    /// Per-contact memory (e.g. the tangential spring displacement).
    type History: HistoryWords + Send + Sync + Debug;
    /// Builds the parameters of one material pair.
    fn params(&self, pair: &PairCoefficients) -> Self::Params;
    /// The tangential force on body i, N; updates the history over the time step `dt` (s).
    fn force(
        &self,
        params: &Self::Params,
        kinematics: &ContactKinematics,
        normal: &NormalForce,
        history: &mut Self::History,
        dt: f64,
    ) -> DVec3;
}

/// A rolling resistance model.
pub trait RollingModel: Copy + Send + Sync + Debug + 'static {
    /// Per-material-pair parameters.
    type Params: Copy + Send + Sync + Debug;
    /// Per-contact memory (e.g. the rolling spring torque).
    type History: HistoryWords + Send + Sync + Debug;
    /// Builds the parameters of one material pair.
    fn params(&self, pair: &PairCoefficients) -> Self::Params;
    /// The rolling resistance torque on body i, N m (body j receives its negative); updates the
    /// history over the time step `dt` (s).
    fn torque(
        &self,
        params: &Self::Params,
        kinematics: &ContactKinematics,
        normal: &NormalForce,
        history: &mut Self::History,
        dt: f64,
    ) -> DVec3;
}
