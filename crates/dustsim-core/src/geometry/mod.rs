//! Contact geometry: where two bodies touch, along which normal, how deep, and how fast the
//! surfaces move relative to each other there: sphere-sphere (and the rigid-surface kinematics
//! every wall contact uses), sphere against the analytic walls (`sphere_wall`: plane, cylinder),
//! sphere against a triangle (`sphere_triangle`) and against a mesh (`sphere_mesh`: the contact
//! rule, the contact memory and the counts of what its limits drop).

pub mod sphere_mesh;
pub mod sphere_sphere;
pub mod sphere_triangle;
pub mod sphere_wall;

pub use sphere_sphere::ContactKinematics;
