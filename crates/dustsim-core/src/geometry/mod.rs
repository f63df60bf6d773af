//! Contact geometry: where two bodies touch, along which normal, how deep, and how fast the
//! surfaces move relative to each other there.

pub mod sphere_sphere;
pub mod sphere_triangle;

pub use sphere_sphere::{ContactKinematics, ContactKinematics4};
