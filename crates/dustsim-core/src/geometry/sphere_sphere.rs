//! Sphere-sphere contact kinematics, and the kinematics types every contact shares (a sphere
//! against a rigid surface: `geometry::sphere_wall::sphere_surface`).
//!
//! Conventions: the unit normal `n` points from body j (or the wall) to body i; the overlap is
//! `delta = r_i + r_j - |x_i - x_j|` (positive in contact); the relative velocity is that of i's
//! surface relative to j's at the contact point, `v_ij = (v_i + w_i x a_i) - (v_j + w_j x a_j)`
//! with lever arms a_i = -(r_i - delta/2) n and a_j = (r_j - delta/2) n; its normal part
//! `v_n = v_ij . n` is negative while the bodies approach.

use crate::lanes::{Lane, Quad, Vec3Lane};
use crate::math::DVec3;

/// Everything a contact model needs to know about one contact (`S = f64`, the default) or
/// about four (`S = F4` or `Y4`, lane l being contact l).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactKinematics<S: Lane = f64> {
    /// Unit normal from j to i.
    pub normal: S::Vec3,
    /// Overlap, m (positive in contact).
    pub overlap: S,
    /// Normal relative velocity v_ij . n, m/s (negative when approaching).
    pub normal_velocity: S,
    /// Tangential relative velocity at the contact point, m/s.
    pub tangential_velocity: S::Vec3,
    /// Relative angular velocity w_i - w_j, rad/s.
    pub relative_angular_velocity: S::Vec3,
    /// Angular velocity of body i, w_i, rad/s.
    pub angular_velocity_i: S::Vec3,
    /// Angular velocity of body j, w_j (the wall's for a wall), rad/s.
    pub angular_velocity_j: S::Vec3,
    /// Length of i's lever arm |a_i|, from i's centre to the contact point, m.
    pub arm_length_i: S,
    /// Length of j's lever arm |a_j|, from j's centre to the contact point (0 for a wall), m.
    pub arm_length_j: S,
    /// Effective radius R* = r_i r_j / (r_i + r_j) (r_i for a wall), m.
    pub effective_radius: S,
    /// Effective mass m* = m_i m_j / (m_i + m_j) (m_i for a wall), kg.
    pub effective_mass: S,
}

/// State of one body at a contact (`S = f64`, the default) or of four (`S = F4` or `Y4`,
/// lane l being body l): centre, velocity, angular velocity, radius, mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyAtContact<S: Lane = f64> {
    /// Centre, m.
    pub position: S::Vec3,
    /// Velocity, m/s.
    pub velocity: S::Vec3,
    /// Angular velocity, rad/s.
    pub angular_velocity: S::Vec3,
    /// Radius, m.
    pub radius: S,
    /// Mass, kg.
    pub mass: S,
}

/// Kinematics of two spheres, or `None` when they do not overlap. Also returns the lever arms
/// a_i and a_j from each centre to the contact point.
#[inline(always)]
pub fn sphere_sphere(
    i: &BodyAtContact,
    j: &BodyAtContact,
) -> Option<(ContactKinematics, DVec3, DVec3)> {
    let dist_sq = (i.position - j.position).length_squared();
    let sum_r = i.radius + j.radius;
    if dist_sq >= sum_r * sum_r || dist_sq == 0.0 {
        return None;
    }
    Some(touching_spheres(i, j))
}

/// Kinematics of two spheres (`S = f64`) or of four pairs (`S = F4`) that overlap: the distance
/// of the centres is below the sum of the radii and above zero (not checked). Returns the
/// kinematics and the lever arms a_i and a_j from each centre to the contact point.
#[inline(always)]
pub fn touching_spheres<S: Lane>(
    i: &BodyAtContact<S>,
    j: &BodyAtContact<S>,
) -> (ContactKinematics<S>, S::Vec3, S::Vec3) {
    let d = i.position - j.position;
    let dist_sq = d.length_squared();
    let sum_r = i.radius + j.radius;
    let dist = dist_sq.sqrt();
    let normal = d.scale(S::splat(1.0) / dist);
    let overlap = sum_r - dist;
    let half = S::splat(0.5);
    let arm_length_i = i.radius - half * overlap;
    let arm_length_j = j.radius - half * overlap;
    let arm_i = normal.scale(-arm_length_i);
    let arm_j = normal.scale(arm_length_j);
    let v_ij = (i.velocity + i.angular_velocity.cross(arm_i))
        - (j.velocity + j.angular_velocity.cross(arm_j));
    let normal_velocity = v_ij.dot(normal);
    (
        ContactKinematics {
            normal,
            overlap,
            normal_velocity,
            tangential_velocity: v_ij - normal.scale(normal_velocity),
            relative_angular_velocity: i.angular_velocity - j.angular_velocity,
            angular_velocity_i: i.angular_velocity,
            angular_velocity_j: j.angular_velocity,
            arm_length_i,
            arm_length_j,
            effective_radius: i.radius * j.radius / sum_r,
            effective_mass: i.mass * j.mass / (i.mass + j.mass),
        },
        arm_i,
        arm_j,
    )
}

impl<Q: Quad> ContactKinematics<Q> {
    /// Contact `l` (0 to 3).
    #[inline(always)]
    pub fn lane(&self, l: usize) -> ContactKinematics {
        let at = |v: Q::Vec3| Q::each_array(Q::scatter_vec(v))[l];
        ContactKinematics {
            normal: at(self.normal),
            overlap: self.overlap.array()[l],
            normal_velocity: self.normal_velocity.array()[l],
            tangential_velocity: at(self.tangential_velocity),
            relative_angular_velocity: at(self.relative_angular_velocity),
            angular_velocity_i: at(self.angular_velocity_i),
            angular_velocity_j: at(self.angular_velocity_j),
            arm_length_i: self.arm_length_i.array()[l],
            arm_length_j: self.arm_length_j.array()[l],
            effective_radius: self.effective_radius.array()[l],
            effective_mass: self.effective_mass.array()[l],
        }
    }
}

impl<Q: Quad> BodyAtContact<Q> {
    /// `bodies[l]` in lane l.
    #[inline(always)]
    pub fn gather(bodies: &[BodyAtContact; 4]) -> Self {
        let each = Q::each_from(*bodies);
        Self {
            position: Q::gather_vec(each, |b| b.position),
            velocity: Q::gather_vec(each, |b| b.velocity),
            angular_velocity: Q::gather_vec(each, |b| b.angular_velocity),
            radius: Q::gather(each, |b| b.radius),
            mass: Q::gather(each, |b| b.mass),
        }
    }
}

/// [`sphere_sphere`] for four pairs at once (lanes of `Q`: [`F4`](crate::lanes::F4), or on x86-64 with AVX2
/// `lanes::avx::Y4`), every one of which must overlap (distance below the sum of the radii
/// and above zero); lane l is bitwise the scalar result for pair l (both are
/// [`touching_spheres`]). Returns the kinematics and the lever arms a_i and a_j.
#[inline(always)]
pub fn sphere_sphere4<Q: Quad>(
    i: &BodyAtContact<Q>,
    j: &BodyAtContact<Q>,
) -> (ContactKinematics<Q>, Q::Vec3, Q::Vec3) {
    touching_spheres(i, j)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(x: DVec3, v: DVec3, w: DVec3) -> BodyAtContact {
        BodyAtContact {
            position: x,
            velocity: v,
            angular_velocity: w,
            radius: 1.0,
            mass: 2.0,
        }
    }

    #[test]
    fn head_on_pair() {
        let i = body(
            DVec3::new(1.9, 0.0, 0.0),
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::ZERO,
        );
        let j = body(DVec3::ZERO, DVec3::new(1.0, 0.0, 0.0), DVec3::ZERO);
        let (k, ai, aj) = sphere_sphere(&i, &j).unwrap();
        assert!((k.normal - DVec3::X).length() < 1e-15);
        assert!((k.overlap - 0.1).abs() < 1e-12);
        assert!((k.normal_velocity + 2.0).abs() < 1e-12);
        assert!(k.tangential_velocity.length() < 1e-15);
        assert!((k.effective_radius - 0.5).abs() < 1e-12);
        assert!((k.effective_mass - 1.0).abs() < 1e-12);
        assert!((ai.x + 0.95).abs() < 1e-12 && (aj.x - 0.95).abs() < 1e-12);
    }

    #[test]
    fn spinning_spheres_have_surface_velocity() {
        // i spins about z: its surface at the contact (-x side) moves in -y... w x a = z x (-0.95 x) = -0.95 y
        let i = body(DVec3::new(1.9, 0.0, 0.0), DVec3::ZERO, DVec3::Z);
        let j = body(DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
        let (k, _, _) = sphere_sphere(&i, &j).unwrap();
        assert!((k.tangential_velocity - DVec3::new(0.0, -0.95, 0.0)).length() < 1e-12);
    }

    #[test]
    fn separated_spheres_do_not_touch() {
        let i = body(DVec3::new(2.0, 0.0, 0.0), DVec3::ZERO, DVec3::ZERO);
        let j = body(DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
        assert!(sphere_sphere(&i, &j).is_none());
    }
}
