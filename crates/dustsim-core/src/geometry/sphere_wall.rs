//! Sphere against the analytic wall shapes: the nearest point of an infinite plane, of the inner
//! surface of a cylinder and of its two end discs, with the unit normal there pointing to the
//! particle side. [`WallShape::nearest`](crate::wall::WallShape::nearest) picks the function for
//! a wall; the contact kinematics at that point (overlap, lever arm, relative velocity) are the
//! rigid-surface kinematics shared with the meshes, [`sphere_surface`].
//!
//! Convention: each function returns a point of the surface and the normal such that the gap
//! from the surface to the centre `x` is `(x - point) . normal`, or `None` when `x` is not in
//! front of the surface or the gap is `reach` or more (so distant surfaces cost a comparison).

use crate::geometry::sphere_sphere::{BodyAtContact, ContactKinematics};
use crate::math::DVec3;

/// Kinematics of a sphere against a rigid surface whose nearest point is `surface_point` with
/// outward unit `normal` (pointing into the sphere's side) and which moves there at
/// `surface_velocity` with angular velocity `surface_angular_velocity`. `None` when the sphere
/// does not reach the surface. The lever arm is a_i = -(r_i - delta) n (the wall is rigid, so the
/// contact lies on its surface). Returns the kinematics and the lever arm.
#[inline(always)]
pub fn sphere_surface(
    i: &BodyAtContact,
    surface_point: DVec3,
    normal: DVec3,
    surface_velocity: DVec3,
    surface_angular_velocity: DVec3,
) -> Option<(ContactKinematics, DVec3)> {
    let gap = (i.position - surface_point).dot(normal);
    let overlap = i.radius - gap;
    if overlap <= 0.0 {
        return None;
    }
    let arm_i = -gap * normal;
    let v_ij = i.velocity + i.angular_velocity.cross(arm_i) - surface_velocity;
    let normal_velocity = v_ij.dot(normal);
    Some((
        ContactKinematics {
            normal,
            overlap,
            normal_velocity,
            tangential_velocity: v_ij - normal_velocity * normal,
            relative_angular_velocity: i.angular_velocity - surface_angular_velocity,
            angular_velocity_i: i.angular_velocity,
            angular_velocity_j: surface_angular_velocity,
            arm_length_i: gap.abs(),
            arm_length_j: 0.0,
            effective_radius: i.radius,
            effective_mass: i.mass,
        },
        arm_i,
    ))
}

/// The infinite plane through `point` (m) with unit `normal` (towards the particles): the foot
/// of `x` (m) on the plane and the normal, when `x` is in front and closer than `reach` (m).
#[inline(always)]
pub fn sphere_plane(point: DVec3, normal: DVec3, x: DVec3, reach: f64) -> Option<(DVec3, DVec3)> {
    let gap = (x - point).dot(normal);
    (gap > 0.0 && gap < reach).then(|| (x - gap * normal, normal))
}

/// The cylinder from `base` (m) along unit `axis` for `length` (m) with inner `radius` (m),
/// seen from inside: surface 0 is the curved side (the point straight out from the axis, normal
/// inwards), 1 the disc at `base` (normal `axis`), 2 the disc at the far end (normal `-axis`).
/// `None` when `x` (m) is beyond the side's ends, outside the discs, on the axis (for the side),
/// or `reach` (m) or more from the surface.
#[inline(always)]
pub fn sphere_cylinder(
    base: DVec3,
    axis: DVec3,
    radius: f64,
    length: f64,
    surface: usize,
    x: DVec3,
    reach: f64,
) -> Option<(DVec3, DVec3)> {
    let rel = x - base;
    let s = rel.dot(axis);
    let radial = rel - s * axis;
    let rho_sq = radial.length_squared();
    match surface {
        0 => {
            let inner = (radius - reach).max(0.0);
            if !(0.0..=length).contains(&s)
                || rho_sq == 0.0
                || rho_sq >= radius * radius
                || rho_sq <= inner * inner
            {
                return None;
            }
            let outward = radial * (1.0 / rho_sq.sqrt());
            Some((base + s * axis + radius * outward, -outward))
        }
        1 => (s > 0.0 && s < reach && rho_sq <= radius * radius).then(|| (x - s * axis, axis)),
        _ => (s < length && length - s < reach && rho_sq <= radius * radius)
            .then(|| (x + (length - s) * axis, -axis)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylinder_surfaces() {
        let (base, axis, radius, length) = (DVec3::ZERO, DVec3::X, 0.15, 0.23);
        let at = |surface, x, reach| sphere_cylinder(base, axis, radius, length, surface, x, reach);
        let x = DVec3::new(0.01, 0.0, -0.14);
        let (p, n) = at(0, x, f64::INFINITY).unwrap();
        assert!((p - DVec3::new(0.01, 0.0, -0.15)).length() < 1e-15);
        assert_eq!(n, DVec3::Z);
        assert!(((x - p).dot(n) - 0.01).abs() < 1e-15);
        let (p, n) = at(1, x, f64::INFINITY).unwrap();
        assert!(((x - p).dot(n) - 0.01).abs() < 1e-15 && n == DVec3::X);
        let (p, n) = at(2, x, f64::INFINITY).unwrap();
        assert!(((x - p).dot(n) - 0.22).abs() < 1e-15 && n == -DVec3::X);
        assert!(at(0, DVec3::new(-0.01, 0.0, 0.1), f64::INFINITY).is_none());
        assert!(at(0, x, 0.009).is_none() && at(0, x, 0.011).is_some());
        assert!(at(2, x, 0.2).is_none());
        // On the axis the side has no direction.
        assert!(at(0, DVec3::new(0.1, 0.0, 0.0), f64::INFINITY).is_none());
    }

    #[test]
    fn plane_is_one_sided() {
        let at = |x: DVec3, reach| sphere_plane(DVec3::ZERO, DVec3::Z, x, reach);
        let (p, n) = at(DVec3::new(1.0, 2.0, 0.5), 1.0).unwrap();
        assert_eq!((p, n), (DVec3::new(1.0, 2.0, 0.0), DVec3::Z));
        assert!(at(DVec3::new(1.0, 2.0, -0.5), 1.0).is_none());
        assert!(at(DVec3::new(1.0, 2.0, 0.5), 0.5).is_none());
    }
}
