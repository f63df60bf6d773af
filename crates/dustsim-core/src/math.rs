//! f64 vectors and quaternions (glam's `DVec3`, `DQuat`) and the few helpers the engine adds
//! (the history rotation into the tangent plane is `lanes::rotate_into_tangent_plane`, written
//! once for one contact and four).

pub use glam::{DMat3, DQuat, DVec3};

/// True when every component is finite.
#[inline(always)]
pub fn is_finite(v: DVec3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

/// The transcendental functions the engine and the scenes it is given use (sine, cosine,
/// tangent, logarithm, power, arc tangent), from the `libm` crate: portable Rust code with no
/// choice made at run time, so that the same binary gives the same bits on every CPU. (The
/// system's C library picks an implementation by the CPU's instruction set, FMA or not, at
/// load time, and those can differ in the last bit; a drum mesh's vertices, a damping
/// coefficient or a random orientation one bit apart make a run diverge.) Square roots and
/// the four operations are IEEE 754 exact everywhere and need no such care.
pub mod portable {
    use super::{DQuat, DVec3};

    /// sin x (x in rad).
    #[inline]
    pub fn sin(x: f64) -> f64 {
        libm::sin(x)
    }

    /// cos x (x in rad).
    #[inline]
    pub fn cos(x: f64) -> f64 {
        libm::cos(x)
    }

    /// (sin x, cos x) (x in rad).
    #[inline]
    pub fn sin_cos(x: f64) -> (f64, f64) {
        libm::sincos(x)
    }

    /// tan x (x in rad).
    #[inline]
    pub fn tan(x: f64) -> f64 {
        libm::tan(x)
    }

    /// The natural logarithm of x.
    #[inline]
    pub fn ln(x: f64) -> f64 {
        libm::log(x)
    }

    /// x to the power y.
    #[inline]
    pub fn powf(x: f64, y: f64) -> f64 {
        libm::pow(x, y)
    }

    /// The angle whose cosine is x, rad, in [0, pi].
    #[inline]
    pub fn acos(x: f64) -> f64 {
        libm::acos(x)
    }

    /// The angle of the rotation that takes `a` to `b` (unit quaternions), rad, in [0, pi]
    /// (glam's `DQuat::angle_between`, portable).
    #[inline]
    pub fn angle_between(a: DQuat, b: DQuat) -> f64 {
        2.0 * acos(a.dot(b).abs().min(1.0))
    }

    /// The angle of the point (x, y) from the x axis, rad, in (-pi, pi].
    #[inline]
    pub fn atan2(y: f64, x: f64) -> f64 {
        libm::atan2(y, x)
    }

    /// The rotation by `angle` (rad) about the unit vector `axis` (glam's
    /// `DQuat::from_axis_angle`, with the portable sine and cosine).
    #[inline]
    pub fn quat_from_axis_angle(axis: DVec3, angle: f64) -> DQuat {
        let (s, c) = sin_cos(0.5 * angle);
        let v = axis * s;
        DQuat::from_xyzw(v.x, v.y, v.z, c)
    }
}

#[cfg(test)]
mod tests {
    use super::portable;
    use super::{DQuat, DVec3};

    #[test]
    fn the_portable_functions_agree_with_the_system_library_to_an_ulp() {
        let close = |a: f64, b: f64| (a - b).abs() <= 2.0 * f64::EPSILON * b.abs().max(1.0);
        for k in -500..=500 {
            let x = k as f64 * 0.0137;
            assert!(close(portable::sin(x), x.sin()), "sin {x}");
            assert!(close(portable::cos(x), x.cos()), "cos {x}");
            let (s, c) = portable::sin_cos(x);
            assert!(close(s, x.sin()) && close(c, x.cos()), "sin_cos {x}");
            assert!(close(portable::atan2(x, 0.7), x.atan2(0.7)), "atan2 {x}");
            let y = (x + 7.0) * 0.25 + 1e-3;
            assert!(close(portable::ln(y), y.ln()), "ln {y}");
            assert!(close(portable::powf(y, 0.4), y.powf(0.4)), "pow {y}");
        }
        assert!(close(portable::tan(0.3), 0.3f64.tan()));
        assert!(close(portable::acos(0.3), 0.3f64.acos()));
    }

    #[test]
    fn the_portable_rotations_are_glam_s() {
        let axis = DVec3::new(1.0, -2.0, 0.5).normalize();
        for angle in [0.0, 1e-9, 0.3, -1.7, 3.0] {
            let q = portable::quat_from_axis_angle(axis, angle);
            let g = DQuat::from_axis_angle(axis, angle);
            assert!((q - g).length() < 1e-15, "{angle}: {q} vs {g}");
            let turned = DQuat::from_axis_angle(axis, 0.25) * q;
            let between = portable::angle_between(q, turned);
            assert!((between - 0.25).abs() < 1e-7, "{angle}: {between}");
        }
    }
}
