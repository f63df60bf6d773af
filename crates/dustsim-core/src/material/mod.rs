//! Materials, the interaction properties of material pairs, and the flat symmetric table of
//! effective pair properties computed once at setup.
//!
//! Young's modulus follows from the shear modulus and Poisson ratio, E = 2 G (1 + v). The
//! effective (Hertz) moduli of a pair are
//! 1/E* = (1 - v1^2)/E1 + (1 - v2^2)/E2 and 1/G* = 2 (2 - v1)(1 + v1)/E1 + 2 (2 - v2)(1 + v2)/E2
//! (Johnson 1985; as EDEM and LIGGGHTS define them). The damping ratio from restitution is
//! beta = -ln e / sqrt(ln^2 e + pi^2), so that beta = 0 for e = 1.

use crate::error::DemError;
use std::fmt;

/// Index of a material in a [`MaterialTable`]: its place in the table's list of materials (a
/// scenario's materials in the order they are written). Its own type, so that a material index
/// is never taken for another integer; [`MaterialId::index`] gives it for indexing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
#[repr(transparent)]
pub struct MaterialId(pub u32);

impl MaterialId {
    /// The index as a `usize`, for indexing the material arrays.
    #[inline(always)]
    pub const fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Display for MaterialId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

/// Bulk properties of one solid material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Solid density, kg/m^3.
    pub density: f64,
    /// Poisson ratio, dimensionless, in [0, 0.5).
    pub poisson_ratio: f64,
    /// Shear modulus, Pa.
    pub shear_modulus: f64,
}

impl Material {
    /// Young's modulus E = 2 G (1 + v), Pa.
    pub fn youngs_modulus(&self) -> f64 {
        2.0 * self.shear_modulus * (1.0 + self.poisson_ratio)
    }

    /// Checks the ranges: density and shear modulus positive and finite, Poisson ratio in [0, 0.5).
    pub fn validate(&self, name: &str) -> Result<(), DemError> {
        positive(&format!("{name}.density"), self.density)?;
        positive(&format!("{name}.shear_modulus"), self.shear_modulus)?;
        if !(self.poisson_ratio >= 0.0 && self.poisson_ratio < 0.5) {
            return Err(DemError::InvalidParameter {
                name: format!("{name}.poisson_ratio"),
                value: self.poisson_ratio,
                allowed: "[0, 0.5)".into(),
            });
        }
        Ok(())
    }
}

/// Interaction properties of a pair of materials (particle-particle or particle-wall).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InteractionProperties {
    /// Coefficient of restitution of a normal impact, in (0, 1].
    pub restitution: f64,
    /// Coefficient of static (Coulomb) friction, >= 0.
    pub friction: f64,
    /// Coefficient of rolling friction, dimensionless, >= 0.
    pub rolling_friction: f64,
}

impl InteractionProperties {
    /// Checks the ranges: restitution in (0, 1], friction and rolling friction >= 0.
    pub fn validate(&self, name: &str) -> Result<(), DemError> {
        if !(self.restitution > 0.0 && self.restitution <= 1.0) {
            return Err(DemError::InvalidParameter {
                name: format!("{name}.restitution"),
                value: self.restitution,
                allowed: "(0, 1]".into(),
            });
        }
        non_negative(&format!("{name}.friction"), self.friction)?;
        non_negative(&format!("{name}.rolling_friction"), self.rolling_friction)?;
        Ok(())
    }
}

/// Effective properties of one material pair, computed once at setup.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairCoefficients {
    /// Effective Young's modulus E*, Pa.
    pub effective_youngs_modulus: f64,
    /// Effective shear modulus G*, Pa.
    pub effective_shear_modulus: f64,
    /// Coefficient of restitution, in (0, 1].
    pub restitution: f64,
    /// Damping ratio beta = -ln e / sqrt(ln^2 e + pi^2), >= 0.
    pub damping_ratio: f64,
    /// Coefficient of static friction.
    pub friction: f64,
    /// Coefficient of rolling friction.
    pub rolling_friction: f64,
}

/// Damping ratio beta = -ln e / sqrt(ln^2 e + pi^2) of a coefficient of restitution e.
pub fn damping_ratio(restitution: f64) -> f64 {
    let ln_e = crate::math::portable::ln(restitution);
    -ln_e / (ln_e * ln_e + std::f64::consts::PI * std::f64::consts::PI).sqrt()
}

impl PairCoefficients {
    /// Effective properties of materials `a` and `b` with the given interaction properties.
    pub fn new(a: &Material, b: &Material, interaction: &InteractionProperties) -> Self {
        let (ea, eb) = (a.youngs_modulus(), b.youngs_modulus());
        let (va, vb) = (a.poisson_ratio, b.poisson_ratio);
        let inv_e = (1.0 - va * va) / ea + (1.0 - vb * vb) / eb;
        let inv_g = 2.0 * (2.0 - va) * (1.0 + va) / ea + 2.0 * (2.0 - vb) * (1.0 + vb) / eb;
        Self {
            effective_youngs_modulus: 1.0 / inv_e,
            effective_shear_modulus: 1.0 / inv_g,
            restitution: interaction.restitution,
            damping_ratio: damping_ratio(interaction.restitution),
            friction: interaction.friction,
            rolling_friction: interaction.rolling_friction,
        }
    }
}

/// All materials of a simulation and the flat symmetric table of their pair coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialTable {
    materials: Vec<Material>,
    pairs: Vec<PairCoefficients>,
}

impl MaterialTable {
    /// Builds the table. `interactions` lists (a, b, properties); every unordered pair of
    /// materials must appear once (the order within a pair does not matter; a later entry for
    /// the same pair replaces an earlier one).
    pub fn new(
        materials: Vec<Material>,
        interactions: &[(MaterialId, MaterialId, InteractionProperties)],
    ) -> Result<Self, DemError> {
        let n = materials.len();
        for (k, m) in materials.iter().enumerate() {
            m.validate(&format!("materials[{k}]"))?;
        }
        let mut slots: Vec<Option<PairCoefficients>> = vec![None; n * n];
        for (k, &(a, b, props)) in interactions.iter().enumerate() {
            let (a, b) = (a.index(), b.index());
            for idx in [a, b] {
                if idx >= n {
                    return Err(DemError::UnknownMaterial {
                        index: idx,
                        count: n,
                    });
                }
            }
            props.validate(&format!("interactions[{k}]"))?;
            let c = PairCoefficients::new(&materials[a], &materials[b], &props);
            slots[a * n + b] = Some(c);
            slots[b * n + a] = Some(c);
        }
        let mut pairs = Vec::with_capacity(n * n);
        for a in 0..n {
            for b in 0..n {
                pairs.push(slots[a * n + b].ok_or(DemError::MissingInteraction { a, b })?);
            }
        }
        Ok(Self { materials, pairs })
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// True when there are no materials.
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// The material with index `id`.
    pub fn material(&self, id: MaterialId) -> &Material {
        &self.materials[id.index()]
    }

    /// All materials.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The effective coefficients of the pair (a, b).
    pub fn pair(&self, a: MaterialId, b: MaterialId) -> &PairCoefficients {
        &self.pairs[a.index() * self.materials.len() + b.index()]
    }

    /// The flat n x n table, row-major.
    pub fn pairs(&self) -> &[PairCoefficients] {
        &self.pairs
    }
}

fn positive(name: &str, value: f64) -> Result<(), DemError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(DemError::InvalidParameter {
            name: name.into(),
            value,
            allowed: "(0, inf)".into(),
        })
    }
}

fn non_negative(name: &str, value: f64) -> Result<(), DemError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(DemError::InvalidParameter {
            name: name.into(),
            value,
            allowed: "[0, inf)".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn effective_moduli_of_identical_materials() {
        let m = Material {
            density: 950.0,
            poisson_ratio: 0.4,
            shear_modulus: 1e7,
        };
        let p = InteractionProperties {
            restitution: 0.5,
            friction: 0.2,
            rolling_friction: 0.1,
        };
        let c = PairCoefficients::new(&m, &m, &p);
        let e = m.youngs_modulus();
        assert!((e - 2.8e7).abs() < 1e-6);
        assert!((c.effective_youngs_modulus - e / (2.0 * (1.0 - 0.16))).abs() < 1e-6);
        assert!((c.effective_shear_modulus - e / (4.0 * 1.6 * 1.4)).abs() < 1e-6);
        assert!((c.damping_ratio - 0.2154).abs() < 1e-4);
    }

    #[test]
    fn restitution_one_gives_no_damping() {
        assert_eq!(damping_ratio(1.0), 0.0);
    }

    #[test]
    fn table_rejects_missing_pair_and_bad_values() {
        let m = Material {
            density: 950.0,
            poisson_ratio: 0.4,
            shear_modulus: 1e7,
        };
        let p = InteractionProperties {
            restitution: 0.5,
            friction: 0.2,
            rolling_friction: 0.1,
        };
        assert!(matches!(
            MaterialTable::new(
                vec![m, m],
                &[
                    (MaterialId(0), MaterialId(0), p),
                    (MaterialId(1), MaterialId(1), p)
                ]
            ),
            Err(DemError::MissingInteraction { a: 0, b: 1 })
        ));
        let bad = Material {
            poisson_ratio: 0.5,
            ..m
        };
        assert!(MaterialTable::new(vec![bad], &[(MaterialId(0), MaterialId(0), p)]).is_err());
        let bad_e = InteractionProperties {
            restitution: 0.0,
            ..p
        };
        assert!(MaterialTable::new(vec![m], &[(MaterialId(0), MaterialId(0), bad_e)]).is_err());
        assert!(
            MaterialTable::new(
                vec![m, m],
                &[
                    (MaterialId(0), MaterialId(0), p),
                    (MaterialId(0), MaterialId(1), p),
                    (MaterialId(1), MaterialId(1), p)
                ]
            )
            .is_ok()
        );
    }
}
