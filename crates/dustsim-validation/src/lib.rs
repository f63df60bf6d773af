//! dustsim-validation: the analytic and published validation cases of the engine, small
//! simulations with known answers (Hertz impact, restitution, inclines, rolling friction, energy,
//! oblique impacts, poured beds and pellets). Each case returns a
//! [`CaseReport`] of measured-against-expected [`Check`]s; the tests assert them and
//! `dustsim validate` writes them to docs/validation.md.

pub mod energy;
pub mod impact;
pub mod incline;
pub mod oblique;
pub mod poured_bed;
pub mod poured_pellets;
pub mod rolling;

use dustsim_core::material::{InteractionProperties, Material, MaterialId, MaterialTable};
use dustsim_core::model::law::ContactLaw;
use dustsim_core::model::normal::{Hertz, LinearSpringDashpot};
use dustsim_core::model::rolling::NoRollingResistance;
use dustsim_core::model::tangential::{LinearTangential, Mindlin};

/// What a measured figure is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reference {
    /// Within a relative tolerance of an expected value.
    Within {
        /// Expected value.
        expected: f64,
        /// Largest allowed relative error.
        tolerance: f64,
    },
    /// Within a closed range.
    Between {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Strictly below a bound.
    Below {
        /// The bound.
        limit: f64,
    },
}

/// One measured figure and what it must match.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What was measured, with its unit.
    pub quantity: String,
    /// The measured value.
    pub measured: f64,
    /// What it is compared with.
    pub reference: Reference,
}

impl Check {
    /// A check against an expected value with a relative tolerance.
    pub fn within(
        quantity: impl Into<String>,
        measured: f64,
        expected: f64,
        tolerance: f64,
    ) -> Self {
        Self {
            quantity: quantity.into(),
            measured,
            reference: Reference::Within {
                expected,
                tolerance,
            },
        }
    }

    /// A check against a range.
    pub fn between(quantity: impl Into<String>, measured: f64, low: f64, high: f64) -> Self {
        Self {
            quantity: quantity.into(),
            measured,
            reference: Reference::Between { low, high },
        }
    }

    /// A check against an upper bound.
    pub fn below(quantity: impl Into<String>, measured: f64, limit: f64) -> Self {
        Self {
            quantity: quantity.into(),
            measured,
            reference: Reference::Below { limit },
        }
    }

    /// Relative error against the expected value (for `Within` only).
    pub fn relative_error(&self) -> Option<f64> {
        match self.reference {
            Reference::Within { expected, .. } => {
                Some((self.measured - expected).abs() / expected.abs())
            }
            _ => None,
        }
    }

    /// Whether the measured value meets the reference.
    pub fn passes(&self) -> bool {
        match self.reference {
            Reference::Within { tolerance, .. } => {
                self.relative_error().is_some_and(|e| e <= tolerance)
            }
            Reference::Between { low, high } => self.measured >= low && self.measured <= high,
            Reference::Below { limit } => self.measured < limit,
        }
    }
}

/// The result of one validation case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseReport {
    /// Short title.
    pub title: String,
    /// Setup, formula and source, in words.
    pub description: String,
    /// The checks.
    pub checks: Vec<Check>,
}

impl CaseReport {
    /// Whether every check passes.
    pub fn passes(&self) -> bool {
        self.checks.iter().all(Check::passes)
    }

    /// The checks that fail, for assertion messages.
    pub fn failures(&self) -> Vec<&Check> {
        self.checks.iter().filter(|c| !c.passes()).collect()
    }
}

/// Hertz-Mindlin without rolling resistance.
pub type HertzMindlin = ContactLaw<Hertz, Mindlin, NoRollingResistance>;
/// Linear spring-dashpot without rolling resistance.
pub type Linear = ContactLaw<LinearSpringDashpot, LinearTangential, NoRollingResistance>;

/// Hertz-Mindlin without rolling resistance, optionally clipping the normal force at zero.
pub fn hertz_mindlin(clip_attractive: bool) -> HertzMindlin {
    ContactLaw {
        normal: Hertz { clip_attractive },
        tangential: Mindlin,
        rolling: NoRollingResistance,
    }
}

/// Linear spring-dashpot of normal stiffness `k_n` (N/m), k_t = 2/7 k_n.
pub fn linear(normal_stiffness: f64, clip_attractive: bool) -> Linear {
    ContactLaw {
        normal: LinearSpringDashpot {
            normal_stiffness,
            clip_attractive,
        },
        tangential: LinearTangential::default(),
        rolling: NoRollingResistance,
    }
}

/// A material from Young's modulus (Pa), Poisson ratio and density (kg/m^3).
pub fn material_from_youngs(youngs_modulus: f64, poisson_ratio: f64, density: f64) -> Material {
    Material {
        density,
        poisson_ratio,
        shear_modulus: youngs_modulus / (2.0 * (1.0 + poisson_ratio)),
    }
}

/// A table of a particle material (index 0) and a wall material (index 1) with one set of
/// interaction properties for every pair.
pub fn two_materials(
    particle: Material,
    wall: Material,
    interaction: InteractionProperties,
) -> MaterialTable {
    MaterialTable::new(
        vec![particle, wall],
        &[
            (MaterialId(0), MaterialId(0), interaction),
            (MaterialId(0), MaterialId(1), interaction),
            (MaterialId(1), MaterialId(1), interaction),
        ],
    )
    .expect("validation materials are valid")
}

/// A fixed plane wall of material 1 through the origin with unit `normal`.
pub fn floor(normal: dustsim_core::math::DVec3) -> dustsim_core::wall::Wall {
    use dustsim_core::wall::{Motion, Wall, WallShape};
    Wall::new(
        WallShape::Plane {
            point: dustsim_core::math::DVec3::ZERO,
            normal,
        },
        MaterialId(1),
        Motion::Fixed,
    )
}

/// Every validation case with its default parameters, in report order.
pub fn all_cases() -> Vec<CaseReport> {
    let mut out = vec![impact::hertz_impact(false), impact::hertz_impact(true)];
    out.push(impact::restitution_table());
    out.push(oblique::chung_ooi_oblique());
    out.push(incline::sphere_on_incline());
    out.push(rolling::rolling_friction_stop());
    out.push(rolling::rolling_forms_on_a_pair());
    out.push(energy::elastic_gas());
    out.push(poured_bed::poured_bed(2000, 1));
    out.push(poured_pellets::poured_pellets(2000, 1));
    out
}
