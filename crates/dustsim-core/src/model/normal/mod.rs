//! Normal contact models.

pub mod hertz;
pub mod linear;

pub use hertz::Hertz;
pub use linear::LinearSpringDashpot;
