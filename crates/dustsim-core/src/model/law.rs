//! A contact law: a normal, a tangential and a rolling model composed.

use crate::contact::history::HistoryWords;
use crate::geometry::{ContactKinematics, ContactKinematics4};
use crate::lanes::{V4, each};
use crate::material::PairCoefficients;
use crate::math::DVec3;
use crate::model::{NormalModel, RollingModel, TangentialModel};

/// Force and rolling torques of one contact. The force acts on body i (body j receives the
/// opposite force); the rolling torques are i's and j's own (opposite for the relative rolling
/// models, each body's own for the own-spin model; j's is unused against a wall).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForce {
    /// Normal plus tangential force on body i, N.
    pub force: DVec3,
    /// Rolling resistance torque on body i, N m.
    pub rolling_torque: DVec3,
    /// Rolling resistance torque on body j, N m.
    pub rolling_torque_j: DVec3,
}

/// [`ContactForce`] of four contacts, lane l being contact l.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce4 {
    /// Forces on bodies i, N.
    pub force: V4,
    /// Rolling resistance torques on bodies i, N m.
    pub rolling_torque: V4,
    /// Rolling resistance torques on bodies j, N m.
    pub rolling_torque_j: V4,
}

/// What the force loop needs from a contact law; implemented by [`ContactLaw`].
pub trait ForceLaw: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// Per-material-pair parameters.
    type Params: Copy + Send + Sync + std::fmt::Debug;
    /// Per-contact history.
    type History: HistoryWords + Send + Sync + std::fmt::Debug;
    /// Builds the parameters of one material pair.
    fn params(&self, pair: &PairCoefficients) -> Self::Params;
    /// Evaluates the contact and advances its history by `dt` (s).
    fn evaluate(
        &self,
        params: &Self::Params,
        kinematics: &ContactKinematics,
        history: &mut Self::History,
        dt: f64,
    ) -> ContactForce;
    /// [`ForceLaw::evaluate`] of four contacts (lane l is contact l), bitwise equal to it lane
    /// by lane; by default contact by contact.
    #[inline(always)]
    fn evaluate4(
        &self,
        params: [&Self::Params; 4],
        kinematics: &ContactKinematics4,
        history: &mut [Self::History; 4],
        dt: f64,
    ) -> ContactForce4 {
        let mut evaluate =
            |l: usize| self.evaluate(params[l], &kinematics.lane(l), &mut history[l], dt);
        let out = [evaluate(0), evaluate(1), evaluate(2), evaluate(3)];
        ContactForce4 {
            force: V4::gather(|l| out[l].force),
            rolling_torque: V4::gather(|l| out[l].rolling_torque),
            rolling_torque_j: V4::gather(|l| out[l].rolling_torque_j),
        }
    }
}

/// A normal model `N`, tangential model `T` and rolling model `R`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactLaw<N, T, R> {
    /// Normal model.
    pub normal: N,
    /// Tangential model.
    pub tangential: T,
    /// Rolling resistance model.
    pub rolling: R,
}

/// Per-pair parameters of a [`ContactLaw`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawParams<N, T, R> {
    /// Normal model parameters.
    pub normal: N,
    /// Tangential model parameters.
    pub tangential: T,
    /// Rolling model parameters.
    pub rolling: R,
}

/// Per-contact history of a [`ContactLaw`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LawHistory<T, R> {
    /// Tangential model history.
    pub tangential: T,
    /// Rolling model history.
    pub rolling: R,
}

impl<N: NormalModel, T: TangentialModel, R: RollingModel> ForceLaw for ContactLaw<N, T, R> {
    type Params = LawParams<N::Params, T::Params, R::Params>;
    type History = LawHistory<T::History, R::History>;

    fn params(&self, pair: &PairCoefficients) -> Self::Params {
        LawParams {
            normal: self.normal.params(pair),
            tangential: self.tangential.params(pair),
            rolling: self.rolling.params(pair),
        }
    }

    #[inline(always)]
    fn evaluate(
        &self,
        p: &Self::Params,
        k: &ContactKinematics,
        h: &mut Self::History,
        dt: f64,
    ) -> ContactForce {
        let normal = self.normal.force(&p.normal, k);
        let tangential = self
            .tangential
            .force(&p.tangential, k, &normal, &mut h.tangential, dt);
        let rolling = self
            .rolling
            .torque(&p.rolling, k, &normal, &mut h.rolling, dt);
        ContactForce {
            force: normal.total * k.normal + tangential,
            rolling_torque: rolling.on_i,
            rolling_torque_j: rolling.on_j,
        }
    }

    #[inline(always)]
    fn evaluate4(
        &self,
        p: [&Self::Params; 4],
        k: &ContactKinematics4,
        h: &mut [Self::History; 4],
        dt: f64,
    ) -> ContactForce4 {
        let normal = self.normal.force4(each(|l| &p[l].normal), k);
        let mut tangential_history = each(|l| h[l].tangential);
        let mut rolling_history = each(|l| h[l].rolling);
        let tangential = self.tangential.force4(
            each(|l| &p[l].tangential),
            k,
            &normal,
            &mut tangential_history,
            dt,
        );
        let rolling = self.rolling.torque4(
            each(|l| &p[l].rolling),
            k,
            &normal,
            &mut rolling_history,
            dt,
        );
        for l in 0..4 {
            h[l] = LawHistory {
                tangential: tangential_history[l],
                rolling: rolling_history[l],
            };
        }
        ContactForce4 {
            force: k.normal.scale(normal.total) + tangential,
            rolling_torque: rolling.on_i,
            rolling_torque_j: rolling.on_j,
        }
    }
}

impl<T: HistoryWords, R: HistoryWords> HistoryWords for LawHistory<T, R> {
    const WORDS: usize = T::WORDS + R::WORDS;
    fn write_words(&self, out: &mut [f64]) {
        self.tangential.write_words(&mut out[..T::WORDS]);
        self.rolling.write_words(&mut out[T::WORDS..]);
    }
    fn read_words(words: &[f64]) -> Self {
        Self {
            tangential: T::read_words(&words[..T::WORDS]),
            rolling: R::read_words(&words[T::WORDS..]),
        }
    }
}
