//! Prescribed wall motions: rotation about an axis (with start time and linear speed ramp),
//! translation (with start and stop times), and slow tilting (rotation up to a final angle).

use crate::math::{DQuat, DVec3};

/// A prescribed rigid motion of a wall, as a function of simulated time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// The wall does not move.
    Fixed,
    /// Rotation about the axis through `pivot` along unit `axis` (right-handed), at
    /// `angular_speed` rad/s from time `start` s, reached by a linear ramp lasting `ramp` s.
    Rotate {
        /// A point on the rotation axis, m.
        pivot: DVec3,
        /// Unit direction of the rotation axis.
        axis: DVec3,
        /// Final angular speed, rad/s.
        angular_speed: f64,
        /// Time at which the rotation starts, s.
        start: f64,
        /// Duration of the linear speed ramp, s (0 for an instant start).
        ramp: f64,
    },
    /// Translation at `velocity` m/s between `start` and `stop` s.
    Translate {
        /// Velocity, m/s.
        velocity: DVec3,
        /// Start time, s.
        start: f64,
        /// Stop time, s (infinity for no stop).
        stop: f64,
    },
    /// Tilting: rotation about the axis through `pivot` at `angular_speed` rad/s from `start` s
    /// until the angle reaches `final_angle` rad.
    Tilt {
        /// A point on the tilt axis, m.
        pivot: DVec3,
        /// Unit direction of the tilt axis.
        axis: DVec3,
        /// Tilt rate, rad/s.
        angular_speed: f64,
        /// Start time, s.
        start: f64,
        /// Final tilt angle, rad.
        final_angle: f64,
    },
}

/// The pose of a wall at one instant: x_now = pivot + rotation (x_ref - pivot) + translation,
/// with the rigid velocity field v(x) = velocity + angular_velocity x (x - pivot - translation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation from the reference pose.
    pub rotation: DQuat,
    /// Centre of the rotation in the reference pose, m.
    pub pivot: DVec3,
    /// Translation from the reference pose, m.
    pub translation: DVec3,
    /// Translational velocity, m/s.
    pub velocity: DVec3,
    /// Angular velocity vector, rad/s.
    pub angular_velocity: DVec3,
}

impl Pose {
    /// The reference pose, at rest.
    pub const IDENTITY: Pose = Pose {
        rotation: DQuat::IDENTITY,
        pivot: DVec3::ZERO,
        translation: DVec3::ZERO,
        velocity: DVec3::ZERO,
        angular_velocity: DVec3::ZERO,
    };

    /// Where reference point `x` is now, m.
    #[inline]
    pub fn point(&self, x: DVec3) -> DVec3 {
        self.pivot + self.rotation * (x - self.pivot) + self.translation
    }

    /// Where reference direction `d` points now.
    #[inline]
    pub fn direction(&self, d: DVec3) -> DVec3 {
        self.rotation * d
    }

    /// Velocity of the wall's material at current point `x`, m/s.
    #[inline]
    pub fn velocity_at(&self, x: DVec3) -> DVec3 {
        self.velocity
            + self
                .angular_velocity
                .cross(x - self.pivot - self.translation)
    }

    /// The current centre of rotation, m.
    #[inline]
    pub fn current_pivot(&self) -> DVec3 {
        self.pivot + self.translation
    }
}

/// Angle (rad) and rate (rad/s) at time t of a rotation at speed `w` from `start`, with a linear
/// ramp of `ramp` s, held once the angle reaches `final_angle`.
fn rotation_profile(t: f64, w: f64, start: f64, ramp: f64, final_angle: f64) -> (f64, f64) {
    let tau = t - start;
    if tau <= 0.0 {
        return (0.0, 0.0);
    }
    let (angle, rate) = if ramp > 0.0 && tau < ramp {
        (0.5 * w * tau * tau / ramp, w * tau / ramp)
    } else {
        (0.5 * w * ramp.max(0.0) + w * (tau - ramp.max(0.0)), w)
    };
    if angle.abs() >= final_angle.abs() {
        (final_angle.abs() * angle.signum(), 0.0)
    } else {
        (angle, rate)
    }
}

impl Motion {
    /// The pose at time `t`, s.
    pub fn pose_at(&self, t: f64) -> Pose {
        match *self {
            Motion::Fixed => Pose::IDENTITY,
            Motion::Rotate {
                pivot,
                axis,
                angular_speed,
                start,
                ramp,
            } => rotation_pose(
                pivot,
                axis,
                rotation_profile(t, angular_speed, start, ramp, f64::INFINITY),
            ),
            Motion::Tilt {
                pivot,
                axis,
                angular_speed,
                start,
                final_angle,
            } => rotation_pose(
                pivot,
                axis,
                rotation_profile(t, angular_speed, start, 0.0, final_angle),
            ),
            Motion::Translate {
                velocity,
                start,
                stop,
            } => {
                let moving = (t - start).clamp(0.0, (stop - start).max(0.0));
                let active = t > start && t < stop;
                Pose {
                    translation: velocity * moving,
                    velocity: if active { velocity } else { DVec3::ZERO },
                    ..Pose::IDENTITY
                }
            }
        }
    }
}

fn rotation_pose(pivot: DVec3, axis: DVec3, (angle, rate): (f64, f64)) -> Pose {
    Pose {
        rotation: crate::math::portable::quat_from_axis_angle(axis, angle),
        pivot,
        translation: DVec3::ZERO,
        velocity: DVec3::ZERO,
        angular_velocity: axis * rate,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramped_rotation_angle_is_the_integral_of_its_rate() {
        let m = Motion::Rotate {
            pivot: DVec3::ZERO,
            axis: DVec3::X,
            angular_speed: 2.0,
            start: 1.0,
            ramp: 0.5,
        };
        let mut angle = 0.0;
        let dt = 1e-5;
        let mut t = 0.0;
        while t < 3.0 {
            let mid = m.pose_at(t + 0.5 * dt).angular_velocity.x;
            angle += mid * dt;
            t += dt;
        }
        let pose = m.pose_at(t);
        let (axis, a) = pose.rotation.to_axis_angle();
        assert!((axis.x * a - angle).abs() < 1e-6, "{a} vs {angle}");
        assert!((angle - (0.5 * 2.0 * 0.5 + 2.0 * 1.5)).abs() < 1e-4);
    }

    #[test]
    fn tilt_stops_at_final_angle_and_translation_stops() {
        let m = Motion::Tilt {
            pivot: DVec3::ZERO,
            axis: DVec3::Y,
            angular_speed: 0.1,
            start: 0.0,
            final_angle: 0.3,
        };
        let p = m.pose_at(10.0);
        assert!((p.rotation.to_axis_angle().1 - 0.3).abs() < 1e-12);
        assert_eq!(p.angular_velocity, DVec3::ZERO);
        let t = Motion::Translate {
            velocity: DVec3::Z * 0.007,
            start: 1.0,
            stop: 2.0,
        };
        assert!((t.pose_at(5.0).translation.z - 0.007).abs() < 1e-15);
        assert_eq!(t.pose_at(5.0).velocity, DVec3::ZERO);
        assert_eq!(t.pose_at(1.5).velocity, DVec3::Z * 0.007);
    }

    #[test]
    fn surface_velocity_of_a_rotating_wall() {
        let m = Motion::Rotate {
            pivot: DVec3::ZERO,
            axis: DVec3::X,
            angular_speed: 1.0,
            start: 0.0,
            ramp: 0.0,
        };
        let p = m.pose_at(1.0);
        let v = p.velocity_at(DVec3::new(0.0, 0.0, -0.15));
        assert!((v - DVec3::new(0.0, 0.15, 0.0)).length() < 1e-15);
    }
}
