//! Contact models: normal, tangential and rolling sub-models, composed into a [`law::ContactLaw`].
//!
//! Each sub-model is a trait with an associated `Params` type (built once per material pair at
//! setup) and, where it remembers anything, a `History` type (per contact, `Copy + Default`).
//! The tangential and rolling models receive the normal model's output ([`NormalForce`]) as an
//! argument. The force loop is generic over the composed law, so every combination is
//! monomorphised; [`select::ContactModelChoice::visit`] turns a run-time choice into that generic
//! call once per run.
//!
//! Each model is written once, as a kernel generic over the lane scalar ([`crate::lanes::Lane`]):
//! `S = f64` evaluates one contact, `S = F4` four at once (lane l is contact l), with bitwise
//! the same results lane by lane (`tests/contact_lanes.rs`). Parameters and histories come as
//! `S::Each<_>` (the value of the one contact, or an array of four). The scalar `force` and
//! `torque` methods are that kernel at `S = f64`.

pub mod law;
pub mod normal;
pub mod rolling;
pub mod select;
pub mod tangential;

use std::fmt::Debug;

use crate::contact::history::HistoryWords;
use crate::geometry::ContactKinematics;
use crate::lanes::Lane;
use crate::material::PairCoefficients;
use crate::math::DVec3;

/// Output of a normal model for one contact (`S = f64`, the default) or for four (`S = F4` or
/// `Y4`, lane l being contact l).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalForce<S: Lane = f64> {
    /// Normal force on body i along the normal n, N: positive pushes the bodies apart. Includes
    /// damping, and so may be slightly negative (attractive) at the end of a damped contact
    /// unless the model clips it.
    pub total: S,
    /// Elastic part of the normal force, N (never negative).
    pub elastic: S,
    /// Secant stiffness elastic / overlap, N/m.
    pub secant_stiffness: S,
    /// Radius of the Hertz contact area sqrt(R* delta), m.
    pub contact_radius: S,
}

/// A normal contact model.
pub trait NormalModel: Copy + Send + Sync + Debug + 'static {
    /// Per-material-pair parameters.
    type Params: Copy + Send + Sync + Debug;
    /// Builds the parameters of one material pair.
    fn params(&self, pair: &PairCoefficients) -> Self::Params;
    /// The model's kernel: the normal force of one contact (`S = f64`) or of four (`S = F4`),
    /// each with its own parameters.
    fn normal_kernel<S: Lane>(
        &self,
        params: S::Each<&Self::Params>,
        kinematics: &ContactKinematics<S>,
    ) -> NormalForce<S>;
    /// The normal force of a contact with the given kinematics.
    #[inline(always)]
    fn force(&self, params: &Self::Params, kinematics: &ContactKinematics) -> NormalForce {
        self.normal_kernel::<f64>(params, kinematics)
    }
}

/// A tangential contact model.
pub trait TangentialModel: Copy + Send + Sync + Debug + 'static {
    /// Per-material-pair parameters.
    type Params: Copy + Send + Sync + Debug;
    /// Per-contact memory (e.g. the tangential spring displacement).
    type History: HistoryWords + Send + Sync + Debug;
    /// Builds the parameters of one material pair.
    fn params(&self, pair: &PairCoefficients) -> Self::Params;
    /// The model's kernel: the tangential force on body i, N, of one contact (`S = f64`) or of
    /// four (`S = F4`); updates each contact's history over the time step `dt` (s).
    fn tangential_kernel<S: Lane>(
        &self,
        params: S::Each<&Self::Params>,
        kinematics: &ContactKinematics<S>,
        normal: &NormalForce<S>,
        history: &mut S::Each<Self::History>,
        dt: f64,
    ) -> S::Vec3;
    /// The tangential force on body i, N; updates the history over the time step `dt` (s).
    #[inline(always)]
    fn force(
        &self,
        params: &Self::Params,
        kinematics: &ContactKinematics,
        normal: &NormalForce,
        history: &mut Self::History,
        dt: f64,
    ) -> DVec3 {
        self.tangential_kernel::<f64>(params, kinematics, normal, history, dt)
    }
}

/// The rolling resistance torques of one contact (`S = f64`, the default) or of four (`S = F4` or
/// `Y4`): on body i and on body j, N m.
///
/// The relative forms give j the negative of i's torque; the own-spin form (the source paper's
/// eq. 2) gives each body its own, from its own spin and lever arm. For a wall contact `on_j` is
/// not used (the wall's load takes the negative of `on_i`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RollingTorque<S: Lane = f64> {
    /// Torque on body i, N m.
    pub on_i: S::Vec3,
    /// Torque on body j, N m.
    pub on_j: S::Vec3,
}

impl<S: Lane> RollingTorque<S> {
    /// `on_i` on body i and its negative on body j (equal and opposite). The pair stage adds
    /// `on_j` to j's share, so a zero torque of a model without torque on j is best given as
    /// `opposite(ZERO)`: adding -0 leaves every value as it is, a -0 included.
    #[inline(always)]
    pub fn opposite(on_i: S::Vec3) -> Self {
        Self { on_i, on_j: -on_i }
    }

    /// No torque: zero on i, and -0 on j (see [`RollingTorque::opposite`]).
    #[inline(always)]
    pub fn none() -> Self {
        Self::opposite(S::ZERO_VEC)
    }
}

/// A rolling resistance model.
pub trait RollingModel: Copy + Send + Sync + Debug + 'static {
    /// Per-material-pair parameters.
    type Params: Copy + Send + Sync + Debug;
    /// Per-contact memory (e.g. the rolling spring torque).
    type History: HistoryWords + Send + Sync + Debug;
    /// Builds the parameters of one material pair.
    fn params(&self, pair: &PairCoefficients) -> Self::Params;
    /// The model's kernel: the rolling resistance torques on body i and on body j, N m, of one
    /// contact (`S = f64`) or of four (`S = F4`); updates each contact's history over the time
    /// step `dt` (s).
    fn rolling_kernel<S: Lane>(
        &self,
        params: S::Each<&Self::Params>,
        kinematics: &ContactKinematics<S>,
        normal: &NormalForce<S>,
        history: &mut S::Each<Self::History>,
        dt: f64,
    ) -> RollingTorque<S>;
    /// The rolling resistance torques on body i and on body j, N m; updates the history over
    /// the time step `dt` (s).
    #[inline(always)]
    fn torque(
        &self,
        params: &Self::Params,
        kinematics: &ContactKinematics,
        normal: &NormalForce,
        history: &mut Self::History,
        dt: f64,
    ) -> RollingTorque {
        self.rolling_kernel::<f64>(params, kinematics, normal, history, dt)
    }
}
