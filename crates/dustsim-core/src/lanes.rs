//! Four contacts at once: lanes of four f64 (`wide::f64x4`) and three-vectors of them.
//!
//! The pair stage evaluates touching contacts four at a time, lane l holding contact l. Each
//! lane operation here performs the same IEEE operations, in the same order, as the scalar
//! `DVec3` operation it mirrors (glam's dot product is (x x' + y y') + z z', its cross product
//! y z' - y' z and so on), so a lane's result is bitwise that of the scalar code. What the
//! lanes buy is latency hiding: four square-root and division chains run side by side.

use crate::math::DVec3;
pub use wide::f64x4 as F4;

/// Four three-vectors, one per lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V4 {
    /// x components.
    pub x: F4,
    /// y components.
    pub y: F4,
    /// z components.
    pub z: F4,
}

/// Four lanes of `f` (each a scalar).
#[inline(always)]
pub fn gather(f: impl Fn(usize) -> f64) -> F4 {
    F4::from([f(0), f(1), f(2), f(3)])
}

/// `[f(0), f(1), f(2), f(3)]`, written out (an array `map` compiles to a loop).
#[inline(always)]
pub fn each<T>(f: impl Fn(usize) -> T) -> [T; 4] {
    [f(0), f(1), f(2), f(3)]
}

/// A mask of the lanes where `a > b`.
#[inline(always)]
pub fn greater(a: F4, b: F4) -> F4 {
    a.simd_gt(b)
}

/// A mask of the lanes where `a < b`.
#[inline(always)]
pub fn less(a: F4, b: F4) -> F4 {
    a.simd_lt(b)
}

/// A mask of the lanes where `a == b`.
#[inline(always)]
pub fn equal(a: F4, b: F4) -> F4 {
    a.simd_eq(b)
}

/// Lane-wise `if mask { a } else { b }`.
#[inline(always)]
pub fn select(mask: F4, a: F4, b: F4) -> F4 {
    mask.select(a, b)
}

impl V4 {
    /// All lanes zero.
    pub const ZERO: V4 = V4 {
        x: F4::ZERO,
        y: F4::ZERO,
        z: F4::ZERO,
    };

    /// Lane l is `f(l)`.
    #[inline(always)]
    pub fn gather(f: impl Fn(usize) -> DVec3) -> V4 {
        let v = [f(0), f(1), f(2), f(3)];
        V4 {
            x: F4::from([v[0].x, v[1].x, v[2].x, v[3].x]),
            y: F4::from([v[0].y, v[1].y, v[2].y, v[3].y]),
            z: F4::from([v[0].z, v[1].z, v[2].z, v[3].z]),
        }
    }

    /// Lane l is `f(l)`, called for l = 0, 1, 2, 3 in turn (for scalar fallbacks that update
    /// per-lane state).
    #[inline(always)]
    pub fn per_lane(mut f: impl FnMut(usize) -> DVec3) -> V4 {
        let v = [f(0), f(1), f(2), f(3)];
        V4::gather(|l| v[l])
    }

    /// The four vectors.
    #[inline(always)]
    pub fn lanes(self) -> [DVec3; 4] {
        // (Written out: an array `map` here compiles to a loop.)
        let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
        [
            DVec3::new(x[0], y[0], z[0]),
            DVec3::new(x[1], y[1], z[1]),
            DVec3::new(x[2], y[2], z[2]),
            DVec3::new(x[3], y[3], z[3]),
        ]
    }

    /// Dot product, as `DVec3::dot`.
    #[inline(always)]
    pub fn dot(self, o: V4) -> F4 {
        (self.x * o.x) + (self.y * o.y) + (self.z * o.z)
    }

    /// Squared length, as `DVec3::length_squared`.
    #[inline(always)]
    pub fn length_squared(self) -> F4 {
        self.dot(self)
    }

    /// Cross product, as `DVec3::cross`.
    #[inline(always)]
    pub fn cross(self, o: V4) -> V4 {
        V4 {
            x: self.y * o.z - o.y * self.z,
            y: self.z * o.x - o.z * self.x,
            z: self.x * o.y - o.x * self.y,
        }
    }

    /// Each lane's vector times that lane's scalar, as `DVec3 * f64`.
    #[inline(always)]
    pub fn scale(self, s: F4) -> V4 {
        V4 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    /// Each lane's vector over that lane's scalar, as `DVec3 / f64`.
    #[inline(always)]
    pub fn over(self, s: F4) -> V4 {
        V4 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }

    /// Lane-wise `if mask { a } else { b }`.
    #[inline(always)]
    pub fn select(mask: F4, a: V4, b: V4) -> V4 {
        V4 {
            x: mask.select(a.x, b.x),
            y: mask.select(a.y, b.y),
            z: mask.select(a.z, b.z),
        }
    }
}

impl std::ops::Add for V4 {
    type Output = V4;
    /// Lane-wise sum, as `DVec3 + DVec3`.
    #[inline(always)]
    fn add(self, o: V4) -> V4 {
        V4 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl std::ops::Sub for V4 {
    type Output = V4;
    /// Lane-wise difference, as `DVec3 - DVec3`.
    #[inline(always)]
    fn sub(self, o: V4) -> V4 {
        V4 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl std::ops::Neg for V4 {
    type Output = V4;
    /// Lane-wise negation, as `-DVec3`.
    #[inline(always)]
    fn neg(self) -> V4 {
        V4 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

/// `DVec3::ZERO` lanes where `mask`, else `v`.
#[inline(always)]
pub fn zero_where(mask: F4, v: V4) -> V4 {
    V4::select(mask, V4::ZERO, v)
}

/// [`rotate_into_tangent_plane`](crate::math::rotate_into_tangent_plane) for four histories and normals, bitwise equal to it lane by
/// lane.
#[inline(always)]
pub fn rotate_into_tangent_plane4(history: V4, normal: V4) -> V4 {
    let length_sq = history.length_squared();
    let projected = history - normal.scale(history.dot(normal));
    let projected_sq = projected.length_squared();
    let rotated = zero_where(
        equal(projected_sq, F4::ZERO),
        projected.scale((length_sq / projected_sq).sqrt()),
    );
    V4::select(equal(length_sq, F4::ZERO), history, rotated)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    /// Every lane operation gives bitwise the scalar operation's result.
    #[test]
    fn lane_operations_are_the_scalar_operations() {
        let mut rng = SplitMix64::new(1);
        let mut v = || {
            DVec3::new(
                rng.range(-2.0, 2.0),
                rng.range(-2.0, 2.0),
                rng.range(-2.0, 2.0),
            )
        };
        for _ in 0..1000 {
            let a = [v(), v(), v(), v()];
            let b = [v(), v(), v(), v()];
            let s = F4::from([a[0].x, a[1].y, a[2].z, b[3].x]);
            let (va, vb) = (V4::gather(|l| a[l]), V4::gather(|l| b[l]));
            let dot = va.dot(vb).to_array();
            let cross = va.cross(vb).lanes();
            let scaled = va.scale(s).lanes();
            let over = va.over(s).lanes();
            for l in 0..4 {
                let sl = s.to_array()[l];
                assert_eq!(dot[l].to_bits(), a[l].dot(b[l]).to_bits());
                assert_eq!(cross[l], a[l].cross(b[l]));
                assert_eq!(scaled[l], a[l] * sl);
                assert_eq!(over[l], a[l] / sl);
            }
        }
        let mask = greater(F4::from([1.0, 0.0, 2.0, -1.0]), F4::ZERO);
        assert_eq!(
            select(mask, F4::ONE, F4::ZERO).to_array(),
            [1.0, 0.0, 1.0, 0.0]
        );
        assert_eq!(
            equal(F4::from([0.0, 1.0, 0.0, 3.0]), F4::ZERO).to_array()[0].to_bits(),
            u64::MAX
        );
        assert_eq!(
            less(F4::from([-1.0, 1.0, 0.0, 3.0]), F4::ZERO).to_array()[1].to_bits(),
            0
        );
    }
}
