//! Analytic wall shapes: the infinite plane and the inner surface of a finite cylinder with its
//! two end discs. Each shape has one or more surfaces; a sphere can touch each surface once.
//! The nearest-point geometry of each shape is in [`crate::geometry::sphere_wall`].

use crate::geometry::sphere_wall::{sphere_cylinder, sphere_plane};
use crate::math::DVec3;
use crate::wall::motion::Pose;

/// The geometry of an analytic wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallShape {
    /// Infinite plane through `point`; particles live on the side unit `normal` points to.
    Plane {
        /// A point on the plane, m.
        point: DVec3,
        /// Unit normal, pointing towards the particles.
        normal: DVec3,
    },
    /// Inner surface of a cylinder from `base` along unit `axis` for `length`, of `radius`;
    /// with `capped`, closed by flat discs at both ends. Particles live inside.
    Cylinder {
        /// Centre of the first end, m.
        base: DVec3,
        /// Unit axis direction.
        axis: DVec3,
        /// Inner radius, m.
        radius: f64,
        /// Length along the axis, m.
        length: f64,
        /// Whether the two end discs are walls too.
        capped: bool,
    },
}

impl WallShape {
    /// Whether `x` (m) is on the particle side of the wall: in front of the plane or on it;
    /// within the cylinder's radius (with a relative tolerance of 1e-12, so that points computed
    /// on the surface count as inside) and, when capped, between its ends.
    pub fn contains(&self, x: DVec3) -> bool {
        match *self {
            WallShape::Plane { point, normal } => (x - point).dot(normal) >= 0.0,
            WallShape::Cylinder {
                base,
                axis,
                radius,
                length,
                capped,
            } => {
                let rel = x - base;
                let s = rel.dot(axis);
                let rho = (rel - s * axis).length();
                rho <= radius * (1.0 + 1e-12) && (!capped || (s >= 0.0 && s <= length))
            }
        }
    }
}

impl WallShape {
    /// Number of surfaces a sphere can touch separately: 1 for a plane, 1 or 3 for a cylinder.
    pub fn surface_count(&self) -> usize {
        match self {
            WallShape::Plane { .. } => 1,
            WallShape::Cylinder { capped, .. } => {
                if *capped {
                    3
                } else {
                    1
                }
            }
        }
    }

    /// The shape moved to `pose`.
    pub fn transformed(&self, pose: &Pose) -> WallShape {
        match *self {
            WallShape::Plane { point, normal } => WallShape::Plane {
                point: pose.point(point),
                normal: pose.direction(normal),
            },
            WallShape::Cylinder {
                base,
                axis,
                radius,
                length,
                capped,
            } => WallShape::Cylinder {
                base: pose.point(base),
                axis: pose.direction(axis),
                radius,
                length,
                capped,
            },
        }
    }

    /// For surface `surface` and a sphere centred at `x`: a point of the surface and the unit
    /// normal there pointing to the particle side, such that the gap from the surface to the
    /// centre is `(x - point) . normal`. `None` when `x` is not in front of that surface (beyond
    /// the cylinder's ends, outside its discs, behind a plane) or when the gap is `reach` (m) or
    /// more, so that distant surfaces cost one comparison.
    #[inline(always)]
    pub fn nearest(&self, surface: usize, x: DVec3, reach: f64) -> Option<(DVec3, DVec3)> {
        match *self {
            WallShape::Plane { point, normal } => sphere_plane(point, normal, x, reach),
            WallShape::Cylinder {
                base,
                axis,
                radius,
                length,
                ..
            } => sphere_cylinder(base, axis, radius, length, surface, x, reach),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each surface of each shape reaches its function in `geometry::sphere_wall` (tested there).
    #[test]
    fn surfaces_dispatch_to_the_shape_geometry() {
        let c = WallShape::Cylinder {
            base: DVec3::ZERO,
            axis: DVec3::X,
            radius: 0.15,
            length: 0.23,
            capped: true,
        };
        let x = DVec3::new(0.01, 0.0, -0.14);
        assert_eq!(c.surface_count(), 3);
        for surface in 0..3 {
            assert_eq!(
                c.nearest(surface, x, 0.3),
                sphere_cylinder(DVec3::ZERO, DVec3::X, 0.15, 0.23, surface, x, 0.3)
            );
        }
        let p = WallShape::Plane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        };
        assert_eq!(p.surface_count(), 1);
        assert_eq!(
            p.nearest(0, x, 1.0),
            sphere_plane(DVec3::ZERO, DVec3::Z, x, 1.0)
        );
    }
}
