//! Rolling resistance models: one file per form, each opening with its equation, source and
//! units (docs/models.md sets them side by side).
//!
//! - [`OwnSpinConstantTorque`]: the source paper's eq. 2 and EDEM's: each body against its own
//!   spin, with its own lever arm, twisting included (the default of scenarios).
//! - [`RelativeRollingConstantTorque`]: LIGGGHTS' `cdt`: against the relative rotation, R*,
//!   twisting removed; equal and opposite.
//! - [`RelativeConstantTorque`]: against the relative rotation, R*, twisting included (Lethe's
//!   `constant_resistance`); equal and opposite.
//! - [`ElasticPlasticSpringDashpot`]: Ai et al. 2011 type C without the dashpot (LIGGGHTS'
//!   `epsd2`), twisting not resisted.
//! - [`NoRollingResistance`].

pub mod epsd;
pub mod none;
pub mod own_spin;
pub mod relative;
pub mod relative_rolling;

pub use epsd::ElasticPlasticSpringDashpot;
pub use none::NoRollingResistance;
pub use own_spin::OwnSpinConstantTorque;
pub use relative::RelativeConstantTorque;
pub use relative_rolling::RelativeRollingConstantTorque;
