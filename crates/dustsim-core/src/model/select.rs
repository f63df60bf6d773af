//! The run-time choice of contact law, turned into a monomorphised generic call once per run.

use crate::model::law::{ContactLaw, ForceLaw};
use crate::model::normal::{Hertz, LinearSpringDashpot};
use crate::model::rolling::{
    ElasticPlasticSpringDashpot, NoRollingResistance, OwnSpinConstantTorque,
    RelativeConstantTorque, RelativeRollingConstantTorque,
};
use crate::model::tangential::{LinearTangential, Mindlin};

/// Normal and tangential laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactLawChoice {
    /// Hertz normal force with Mindlin no-slip tangential spring.
    HertzMindlin,
    /// Linear spring-dashpot in both directions.
    LinearSpringDashpot {
        /// Normal stiffness k_n, N/m.
        normal_stiffness: f64,
        /// k_t / k_n.
        tangential_stiffness_ratio: f64,
    },
}

/// Rolling resistance laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RollingChoice {
    /// No rolling resistance.
    None,
    /// Constant torque against each body's own spin, own lever arm, twisting included (the
    /// source paper's eq. 2, EDEM): the default.
    #[default]
    OwnSpin,
    /// Constant torque against the relative rotation, R*, twisting removed (LIGGGHTS' `cdt`).
    RelativeRolling,
    /// Constant torque against the relative rotation, R*, twisting included (Lethe's
    /// `constant_resistance`).
    Relative,
    /// Elastic-plastic spring (Ai et al. 2011, LIGGGHTS epsd2), twisting not resisted.
    ElasticPlasticSpring,
}

impl RollingChoice {
    /// Every rolling model, in the order the scenario documentation lists them.
    pub const ALL: [RollingChoice; 5] = [
        RollingChoice::OwnSpin,
        RollingChoice::RelativeRolling,
        RollingChoice::Relative,
        RollingChoice::ElasticPlasticSpring,
        RollingChoice::None,
    ];

    /// The model's name in scenario files (`contact.rolling`).
    pub fn name(self) -> &'static str {
        match self {
            RollingChoice::None => "none",
            RollingChoice::OwnSpin => "own-spin",
            RollingChoice::RelativeRolling => "relative-rolling",
            RollingChoice::Relative => "relative",
            RollingChoice::ElasticPlasticSpring => "epsd",
        }
    }

    /// The model named `name` in a scenario file, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// A complete choice of contact model for a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModelChoice {
    /// Normal and tangential law.
    pub law: ContactLawChoice,
    /// Rolling resistance law.
    pub rolling: RollingChoice,
    /// Clip the damped normal force at zero.
    pub clip_attractive: bool,
}

/// Something to do with a concrete, monomorphised contact law.
pub trait LawVisitor {
    /// What the visit returns.
    type Output;
    /// Called once with the concrete law.
    fn visit<L: ForceLaw>(self, law: L) -> Self::Output;
}

impl ContactModelChoice {
    /// Calls `visitor.visit` with the concrete law this choice names.
    pub fn visit<V: LawVisitor>(&self, visitor: V) -> V::Output {
        match self.law {
            ContactLawChoice::HertzMindlin => {
                let normal = Hertz {
                    clip_attractive: self.clip_attractive,
                };
                with_rolling(visitor, normal, Mindlin, self.rolling)
            }
            ContactLawChoice::LinearSpringDashpot {
                normal_stiffness,
                tangential_stiffness_ratio,
            } => {
                let normal = LinearSpringDashpot {
                    normal_stiffness,
                    clip_attractive: self.clip_attractive,
                };
                let tangential = LinearTangential {
                    stiffness_ratio: tangential_stiffness_ratio,
                };
                with_rolling(visitor, normal, tangential, self.rolling)
            }
        }
    }
}

fn with_rolling<V, N, T>(visitor: V, normal: N, tangential: T, rolling: RollingChoice) -> V::Output
where
    V: LawVisitor,
    N: crate::model::NormalModel,
    T: crate::model::TangentialModel,
{
    match rolling {
        RollingChoice::None => visitor.visit(ContactLaw {
            normal,
            tangential,
            rolling: NoRollingResistance,
        }),
        RollingChoice::OwnSpin => visitor.visit(ContactLaw {
            normal,
            tangential,
            rolling: OwnSpinConstantTorque,
        }),
        RollingChoice::RelativeRolling => visitor.visit(ContactLaw {
            normal,
            tangential,
            rolling: RelativeRollingConstantTorque,
        }),
        RollingChoice::Relative => visitor.visit(ContactLaw {
            normal,
            tangential,
            rolling: RelativeConstantTorque,
        }),
        RollingChoice::ElasticPlasticSpring => visitor.visit(ContactLaw {
            normal,
            tangential,
            rolling: ElasticPlasticSpringDashpot,
        }),
    }
}
