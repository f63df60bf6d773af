//! A contact law: a normal, a tangential and a rolling model composed.

use crate::contact::history::HistoryWords;
use crate::geometry::ContactKinematics;
use crate::lanes::{Lane, Quad, Vec3Lane};
use crate::material::PairCoefficients;
use crate::model::{NormalModel, RollingModel, TangentialModel};

/// Force and rolling torques of one contact (`S = f64`, the default) or of four (`S = F4` or
/// `Y4`, lane l being contact l). The force acts on body i (body j receives the opposite force); the
/// rolling torques are i's and j's own (opposite for the relative rolling models, each body's
/// own for the own-spin model; j's is unused against a wall).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForce<S: Lane = f64> {
    /// Normal plus tangential force on body i, N.
    pub force: S::Vec3,
    /// Rolling resistance torque on body i, N m.
    pub rolling_torque: S::Vec3,
    /// Rolling resistance torque on body j, N m.
    pub rolling_torque_j: S::Vec3,
}

/// What the force loop needs from a contact law; implemented by [`ContactLaw`].
pub trait ForceLaw: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// Per-material-pair parameters.
    type Params: Copy + Send + Sync + std::fmt::Debug;
    /// Per-contact history.
    type History: HistoryWords + Send + Sync + std::fmt::Debug;
    /// Builds the parameters of one material pair.
    fn params(&self, pair: &PairCoefficients) -> Self::Params;
    /// Evaluates one contact (`S = f64`) or four (`S = F4`, lane l is contact l, bitwise the
    /// one-contact result) and advances each history by `dt` (s).
    fn evaluate_lanes<S: Lane>(
        &self,
        params: S::Each<&Self::Params>,
        kinematics: &ContactKinematics<S>,
        history: &mut S::Each<Self::History>,
        dt: f64,
    ) -> ContactForce<S>;
    /// Evaluates the contact and advances its history by `dt` (s).
    #[inline(always)]
    fn evaluate(
        &self,
        params: &Self::Params,
        kinematics: &ContactKinematics,
        history: &mut Self::History,
        dt: f64,
    ) -> ContactForce {
        self.evaluate_lanes::<f64>(params, kinematics, history, dt)
    }
    /// [`ForceLaw::evaluate`] of four contacts (lane l is contact l; lanes of `Q`: [`F4`](crate::lanes::F4), or
    /// on x86-64 with AVX2 `lanes::avx::Y4`), bitwise equal to it lane by lane.
    #[inline(always)]
    fn evaluate4<Q: Quad>(
        &self,
        params: [&Self::Params; 4],
        kinematics: &ContactKinematics<Q>,
        history: &mut [Self::History; 4],
        dt: f64,
    ) -> ContactForce<Q> {
        let mut lanes = Q::each_from(*history);
        let force = self.evaluate_lanes::<Q>(Q::each_from(params), kinematics, &mut lanes, dt);
        *history = Q::each_array(lanes);
        force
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
    fn evaluate_lanes<S: Lane>(
        &self,
        p: S::Each<&Self::Params>,
        k: &ContactKinematics<S>,
        h: &mut S::Each<Self::History>,
        dt: f64,
    ) -> ContactForce<S> {
        let normal = self
            .normal
            .normal_kernel::<S>(S::map_each(p, |p| &p.normal), k);
        let mut tangential_history = S::map_each(*h, |h| h.tangential);
        let mut rolling_history = S::map_each(*h, |h| h.rolling);
        let tangential = self.tangential.tangential_kernel::<S>(
            S::map_each(p, |p| &p.tangential),
            k,
            &normal,
            &mut tangential_history,
            dt,
        );
        let rolling = self.rolling.rolling_kernel::<S>(
            S::map_each(p, |p| &p.rolling),
            k,
            &normal,
            &mut rolling_history,
            dt,
        );
        *h = S::zip_each(
            tangential_history,
            rolling_history,
            |tangential, rolling| LawHistory {
                tangential,
                rolling,
            },
        );
        ContactForce {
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
    fn swapped(&self) -> Self {
        Self {
            tangential: self.tangential.swapped(),
            rolling: self.rolling.swapped(),
        }
    }
}
