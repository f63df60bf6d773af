//! Contact models: normal, tangential and rolling sub-models, composed into a [`law::ContactLaw`].
//!
//! Each sub-model is a trait with an associated `Params` type (built once per material pair at
//! setup) and, where it remembers anything, a `History` type (per contact, `Copy + Default`).
//! The tangential and rolling models receive the normal model's output ([`NormalForce`]) as an
//! argument. The force loop is generic over the composed law, so every combination is
//! monomorphised; [`select::ContactModelChoice::visit`] turns a run-time choice into that generic
//! call once per run.
//!
//! Every model also evaluates four contacts at once (`force4`, `torque4`: lane l is contact l,
//! see [`crate::lanes`]). The default does it contact by contact with the scalar method; a model
//! that overrides it must give bitwise the scalar results, lane by lane.

pub mod law;
pub mod normal;
pub mod rolling;
pub mod select;
pub mod tangential;

use std::fmt::Debug;

use crate::contact::history::HistoryWords;
use crate::geometry::{ContactKinematics, ContactKinematics4};
use crate::lanes::{F4, V4};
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

/// [`NormalForce`] of four contacts, lane l being contact l.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalForce4 {
    /// Normal forces, N.
    pub total: F4,
    /// Elastic parts, N.
    pub elastic: F4,
    /// Secant stiffnesses, N/m.
    pub secant_stiffness: F4,
    /// Contact radii, m.
    pub contact_radius: F4,
}

impl NormalForce4 {
    /// The four forces as lanes.
    #[inline(always)]
    pub fn from_lanes(f: [NormalForce; 4]) -> Self {
        Self {
            total: crate::lanes::gather(|l| f[l].total),
            elastic: crate::lanes::gather(|l| f[l].elastic),
            secant_stiffness: crate::lanes::gather(|l| f[l].secant_stiffness),
            contact_radius: crate::lanes::gather(|l| f[l].contact_radius),
        }
    }

    /// Contact `l` (0 to 3).
    #[inline(always)]
    pub fn lane(&self, l: usize) -> NormalForce {
        NormalForce {
            total: self.total.to_array()[l],
            elastic: self.elastic.to_array()[l],
            secant_stiffness: self.secant_stiffness.to_array()[l],
            contact_radius: self.contact_radius.to_array()[l],
        }
    }
}

/// A normal contact model.
pub trait NormalModel: Copy + Send + Sync + Debug + 'static {
    /// Per-material-pair parameters.
    type Params: Copy + Send + Sync + Debug;
    /// Builds the parameters of one material pair.
    fn params(&self, pair: &PairCoefficients) -> Self::Params;
    /// The normal force of a contact with the given kinematics.
    fn force(&self, params: &Self::Params, kinematics: &ContactKinematics) -> NormalForce;
    /// [`NormalModel::force`] of four contacts.
    #[inline(always)]
    fn force4(&self, params: [&Self::Params; 4], kinematics: &ContactKinematics4) -> NormalForce4 {
        NormalForce4::from_lanes(crate::lanes::each(|l| {
            self.force(params[l], &kinematics.lane(l))
        }))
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
    /// The tangential force on body i, N; updates the history over the time step `dt` (s).
    fn force(
        &self,
        params: &Self::Params,
        kinematics: &ContactKinematics,
        normal: &NormalForce,
        history: &mut Self::History,
        dt: f64,
    ) -> DVec3;
    /// [`TangentialModel::force`] of four contacts.
    #[inline(always)]
    fn force4(
        &self,
        params: [&Self::Params; 4],
        kinematics: &ContactKinematics4,
        normal: &NormalForce4,
        history: &mut [Self::History; 4],
        dt: f64,
    ) -> V4 {
        V4::per_lane(|l| {
            self.force(
                params[l],
                &kinematics.lane(l),
                &normal.lane(l),
                &mut history[l],
                dt,
            )
        })
    }
}

/// The rolling resistance torques of one contact: on body i and on body j, N m.
///
/// The relative forms give j the negative of i's torque; the own-spin form (the source paper's
/// eq. 2) gives each body its own, from its own spin and lever arm. For a wall contact `on_j` is
/// not used (the wall's load takes the negative of `on_i`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RollingTorque {
    /// Torque on body i, N m.
    pub on_i: DVec3,
    /// Torque on body j, N m.
    pub on_j: DVec3,
}

impl RollingTorque {
    /// `on_i` on body i and its negative on body j (equal and opposite). The pair stage adds
    /// `on_j` to j's share, so a zero torque of a model without torque on j is best given as
    /// `opposite(DVec3::ZERO)`: adding -0 leaves every value as it is, a -0 included.
    #[inline(always)]
    pub fn opposite(on_i: DVec3) -> Self {
        Self { on_i, on_j: -on_i }
    }
}

/// [`RollingTorque`] of four contacts, lane l being contact l.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollingTorque4 {
    /// Torques on bodies i, N m.
    pub on_i: V4,
    /// Torques on bodies j, N m.
    pub on_j: V4,
}

impl RollingTorque4 {
    /// `on_i` on bodies i and its negative on bodies j.
    #[inline(always)]
    pub fn opposite(on_i: V4) -> Self {
        Self { on_i, on_j: -on_i }
    }

    /// The four torques as lanes.
    #[inline(always)]
    pub fn from_lanes(t: [RollingTorque; 4]) -> Self {
        Self {
            on_i: V4::gather(|l| t[l].on_i),
            on_j: V4::gather(|l| t[l].on_j),
        }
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
    /// The rolling resistance torques on body i and on body j, N m; updates the history over
    /// the time step `dt` (s).
    fn torque(
        &self,
        params: &Self::Params,
        kinematics: &ContactKinematics,
        normal: &NormalForce,
        history: &mut Self::History,
        dt: f64,
    ) -> RollingTorque;
    /// [`RollingModel::torque`] of four contacts.
    #[inline(always)]
    fn torque4(
        &self,
        params: [&Self::Params; 4],
        kinematics: &ContactKinematics4,
        normal: &NormalForce4,
        history: &mut [Self::History; 4],
        dt: f64,
    ) -> RollingTorque4 {
        let mut torque = |l: usize| {
            self.torque(
                params[l],
                &kinematics.lane(l),
                &normal.lane(l),
                &mut history[l],
                dt,
            )
        };
        let out = [torque(0), torque(1), torque(2), torque(3)];
        RollingTorque4::from_lanes(out)
    }
}
