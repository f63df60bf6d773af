//! Rolling resistance models.

pub mod cdt;
pub mod epsd;
pub mod none;

pub use cdt::ConstantDirectionalTorque;
pub use epsd::ElasticPlasticSpringDashpot;
pub use none::NoRollingResistance;
