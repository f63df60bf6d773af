//! Four contacts at once: lanes of four f64 ([`F4`], `wide::f64x4`; and [`avx::Y4`], one AVX
//! register, for the copies of the contact loops compiled for AVX2 and AVX-512: [`crate::isa`])
//! and three-vectors of them ([`V4`]), and the [`Lane`] trait that lets a contact model be
//! written once for one contact and for four.
//!
//! The pair stage evaluates touching contacts four at a time, lane l holding contact l. Each
//! lane operation here performs the same IEEE operations, in the same order, as the scalar
//! `DVec3` operation it mirrors (glam's dot product is (x x' + y y') + z z', its cross product
//! y z' - y' z and so on), so a lane's result is bitwise that of the scalar code. What the
//! lanes buy is latency hiding: four square-root and division chains run side by side.
//!
//! A model kernel is a generic function over `S: Lane`: `S = f64` (with [`DVec3`]) is one
//! contact, `S = F4` or `S = Y4` (with [`V4`]) four ([`Quad`]: the lane types of four). Its parameters and history come as [`Lane::Each`] (the
//! value itself, or an array of four), gathered into lanes with [`Lane::gather`] and
//! [`Lane::gather_vec`]. A choice is written as [`Lane::branch`]: one contact takes only the
//! branch it needs (as an `if`), four compute both and pick lane by lane (the discarded one may
//! be infinite or NaN). Write `-x` for a negation (a sign flip, as the scalar `-x`; `0 - x`
//! differs at zero) and no fused multiply-adds: the scalar code has none. Mark each closure
//! given to [`Lane::branch`] `#[inline(always)]`: one left out of line in the AVX copies would
//! be compiled without AVX and call each lane operation as a function.

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::math::DVec3;
pub use wide::f64x4 as F4;

#[cfg(target_arch = "x86_64")]
pub mod avx;

/// A value chosen lane by lane under a mask `M` (`bool` for one contact, an [`F4`] of all-ones or
/// all-zeros lanes for four).
pub trait Blend<M>: Copy {
    /// `a` where `mask` is set, else `b`, lane by lane.
    fn blend(mask: M, a: Self, b: Self) -> Self;
}

impl Blend<bool> for f64 {
    #[inline(always)]
    fn blend(mask: bool, a: f64, b: f64) -> f64 {
        if mask { a } else { b }
    }
}

impl Blend<bool> for DVec3 {
    #[inline(always)]
    fn blend(mask: bool, a: DVec3, b: DVec3) -> DVec3 {
        if mask { a } else { b }
    }
}

impl<M: Copy, A: Blend<M>, B: Blend<M>> Blend<M> for (A, B) {
    #[inline(always)]
    fn blend(mask: M, a: (A, B), b: (A, B)) -> (A, B) {
        (A::blend(mask, a.0, b.0), B::blend(mask, a.1, b.1))
    }
}

/// The scalar of a contact kernel: `f64` for one contact, [`F4`] for four (lane l is contact l).
/// Every operation is, lane by lane, the IEEE operation of `f64`.
pub trait Lane:
    Copy
    + Debug
    + PartialEq
    + Default
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Blend<Self::Mask>
{
    /// The outcome of a comparison: `bool`, or a lane mask.
    type Mask: Copy;
    /// Three-vectors of this scalar: `DVec3` or [`V4`].
    type Vec3: Vec3Lane<Self> + Blend<Self::Mask>;
    /// One value per contact: `T` itself for one contact, `[T; 4]` for four.
    type Each<T: Copy>: Copy;
    /// Zero in every lane.
    const ZERO: Self;
    /// The zero vector in every lane.
    const ZERO_VEC: Self::Vec3;
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// Square root (correctly rounded, as `f64::sqrt`).
    fn sqrt(self) -> Self;
    /// Maximum, as `f64::max` (the other value where one is NaN).
    fn max(self, other: Self) -> Self;
    /// Where `self > other`.
    fn greater(self, other: Self) -> Self::Mask;
    /// Where `self < other`.
    fn less(self, other: Self) -> Self::Mask;
    /// Where `self == other`.
    fn equal(self, other: Self) -> Self::Mask;
    /// `if mask { a() } else { b() }`: one contact calls only the closure it needs; four call
    /// both and [`Blend`] the results lane by lane.
    fn branch<T: Blend<Self::Mask>>(
        mask: Self::Mask,
        a: impl FnOnce() -> T,
        b: impl FnOnce() -> T,
    ) -> T;
    /// The lanes `f(each)` (for four contacts, `f` of each of the four in its lane).
    fn gather<T: Copy>(each: Self::Each<T>, f: impl Fn(T) -> f64) -> Self;
    /// The vector lanes `f(each)`.
    fn gather_vec<T: Copy>(each: Self::Each<T>, f: impl Fn(T) -> DVec3) -> Self::Vec3;
    /// The vector of each contact.
    fn scatter_vec(v: Self::Vec3) -> Self::Each<DVec3>;
    /// `f` of each contact's value (for four contacts, in lane order).
    fn map_each<T: Copy, U: Copy>(each: Self::Each<T>, f: impl FnMut(T) -> U) -> Self::Each<U>;
    /// `f` of each contact's pair of values (for four contacts, in lane order).
    fn zip_each<T: Copy, U: Copy, V: Copy>(
        a: Self::Each<T>,
        b: Self::Each<U>,
        f: impl FnMut(T, U) -> V,
    ) -> Self::Each<V>;
}

/// A three-vector of lane scalars `S`: `DVec3` for `f64`, [`V4`] for [`F4`]. Each operation is,
/// lane by lane, glam's `DVec3` operation.
pub trait Vec3Lane<S>:
    Copy
    + Debug
    + PartialEq
    + Default
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
{
    /// The zero vector.
    const ZERO: Self;
    /// Dot product, (x x' + y y') + z z'.
    fn dot(self, other: Self) -> S;
    /// Cross product, as `DVec3::cross`.
    fn cross(self, other: Self) -> Self;
    /// Squared length, `self.dot(self)`.
    fn length_squared(self) -> S;
    /// Each component times `s`, as `DVec3 * f64`.
    fn scale(self, s: S) -> Self;
    /// Each component over `s`, as `DVec3 / f64`.
    fn over(self, s: S) -> Self;
}

impl Lane for f64 {
    type Mask = bool;
    type Vec3 = DVec3;
    type Each<T: Copy> = T;
    const ZERO: f64 = 0.0;
    const ZERO_VEC: DVec3 = DVec3::ZERO;
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max(self, other: f64) -> f64 {
        f64::max(self, other)
    }
    #[inline(always)]
    fn greater(self, other: f64) -> bool {
        self > other
    }
    #[inline(always)]
    fn less(self, other: f64) -> bool {
        self < other
    }
    #[inline(always)]
    fn equal(self, other: f64) -> bool {
        self == other
    }
    #[inline(always)]
    fn branch<T: Blend<bool>>(mask: bool, a: impl FnOnce() -> T, b: impl FnOnce() -> T) -> T {
        if mask { a() } else { b() }
    }
    #[inline(always)]
    fn gather<T: Copy>(each: T, f: impl Fn(T) -> f64) -> f64 {
        f(each)
    }
    #[inline(always)]
    fn gather_vec<T: Copy>(each: T, f: impl Fn(T) -> DVec3) -> DVec3 {
        f(each)
    }
    #[inline(always)]
    fn scatter_vec(v: DVec3) -> DVec3 {
        v
    }
    #[inline(always)]
    fn map_each<T: Copy, U: Copy>(each: T, mut f: impl FnMut(T) -> U) -> U {
        f(each)
    }
    #[inline(always)]
    fn zip_each<T: Copy, U: Copy, V: Copy>(a: T, b: U, mut f: impl FnMut(T, U) -> V) -> V {
        f(a, b)
    }
}

impl Vec3Lane<f64> for DVec3 {
    const ZERO: DVec3 = DVec3::ZERO;
    #[inline(always)]
    fn dot(self, other: DVec3) -> f64 {
        DVec3::dot(self, other)
    }
    #[inline(always)]
    fn cross(self, other: DVec3) -> DVec3 {
        DVec3::cross(self, other)
    }
    #[inline(always)]
    fn length_squared(self) -> f64 {
        DVec3::length_squared(self)
    }
    #[inline(always)]
    fn scale(self, s: f64) -> DVec3 {
        self * s
    }
    #[inline(always)]
    fn over(self, s: f64) -> DVec3 {
        self / s
    }
}

/// The lane, vector and choice traits of a four-lane type `$q` that has `wide::f64x4`'s
/// methods (`splat`, `sqrt`, `max`, `simd_gt`, `simd_lt`, `simd_eq`, `select`, `from`,
/// `to_array`, `ZERO`) and operators: [`F4`], and on x86-64 [`avx::Y4`].
macro_rules! four_lanes {
    ($q:ty) => {
        impl Blend<$q> for $q {
            #[inline(always)]
            fn blend(mask: $q, a: $q, b: $q) -> $q {
                mask.select(a, b)
            }
        }

        impl Blend<$q> for V4<$q> {
            #[inline(always)]
            fn blend(mask: $q, a: V4<$q>, b: V4<$q>) -> V4<$q> {
                <V4<$q>>::select(mask, a, b)
            }
        }

        impl Quad for $q {
            #[inline(always)]
            fn each_from<T: Copy>(a: [T; 4]) -> [T; 4] {
                a
            }
            #[inline(always)]
            fn each_array<T: Copy>(e: [T; 4]) -> [T; 4] {
                e
            }
            #[inline(always)]
            fn array(self) -> [f64; 4] {
                self.to_array()
            }
        }

        impl Lane for $q {
            type Mask = $q;
            type Vec3 = V4<$q>;
            type Each<T: Copy> = [T; 4];
            const ZERO: $q = <$q>::ZERO;
            const ZERO_VEC: V4<$q> = <V4<$q>>::ZERO;
            #[inline(always)]
            fn splat(x: f64) -> $q {
                <$q>::splat(x)
            }
            #[inline(always)]
            fn sqrt(self) -> $q {
                <$q>::sqrt(self)
            }
            #[inline(always)]
            fn max(self, other: $q) -> $q {
                <$q>::max(self, other)
            }
            #[inline(always)]
            fn greater(self, other: $q) -> $q {
                self.simd_gt(other)
            }
            #[inline(always)]
            fn less(self, other: $q) -> $q {
                self.simd_lt(other)
            }
            #[inline(always)]
            fn equal(self, other: $q) -> $q {
                self.simd_eq(other)
            }
            #[inline(always)]
            fn branch<T: Blend<$q>>(mask: $q, a: impl FnOnce() -> T, b: impl FnOnce() -> T) -> T {
                T::blend(mask, a(), b())
            }
            #[inline(always)]
            fn gather<T: Copy>(each: [T; 4], f: impl Fn(T) -> f64) -> $q {
                <$q>::from([f(each[0]), f(each[1]), f(each[2]), f(each[3])])
            }
            #[inline(always)]
            fn gather_vec<T: Copy>(each: [T; 4], f: impl Fn(T) -> DVec3) -> V4<$q> {
                <V4<$q>>::gather(|l| f(each[l]))
            }
            #[inline(always)]
            fn scatter_vec(v: V4<$q>) -> [DVec3; 4] {
                v.lanes()
            }
            #[inline(always)]
            fn map_each<T: Copy, U: Copy>(each: [T; 4], mut f: impl FnMut(T) -> U) -> [U; 4] {
                [f(each[0]), f(each[1]), f(each[2]), f(each[3])]
            }
            #[inline(always)]
            fn zip_each<T: Copy, U: Copy, V: Copy>(
                a: [T; 4],
                b: [U; 4],
                mut f: impl FnMut(T, U) -> V,
            ) -> [V; 4] {
                [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]
            }
        }

        impl Vec3Lane<$q> for V4<$q> {
            const ZERO: V4<$q> = <V4<$q>>::ZERO;
            #[inline(always)]
            fn dot(self, other: V4<$q>) -> $q {
                <V4<$q>>::dot(self, other)
            }
            #[inline(always)]
            fn cross(self, other: V4<$q>) -> V4<$q> {
                <V4<$q>>::cross(self, other)
            }
            #[inline(always)]
            fn length_squared(self) -> $q {
                <V4<$q>>::length_squared(self)
            }
            #[inline(always)]
            fn scale(self, s: $q) -> V4<$q> {
                <V4<$q>>::scale(self, s)
            }
            #[inline(always)]
            fn over(self, s: $q) -> V4<$q> {
                <V4<$q>>::over(self, s)
            }
        }

        impl V4<$q> {
            /// All lanes zero.
            pub const ZERO: V4<$q> = V4 {
                x: <$q>::ZERO,
                y: <$q>::ZERO,
                z: <$q>::ZERO,
            };

            /// Lane l is `f(l)`.
            #[inline(always)]
            pub fn gather(f: impl Fn(usize) -> DVec3) -> V4<$q> {
                let v = [f(0), f(1), f(2), f(3)];
                V4 {
                    x: <$q>::from([v[0].x, v[1].x, v[2].x, v[3].x]),
                    y: <$q>::from([v[0].y, v[1].y, v[2].y, v[3].y]),
                    z: <$q>::from([v[0].z, v[1].z, v[2].z, v[3].z]),
                }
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
            pub fn dot(self, o: V4<$q>) -> $q {
                (self.x * o.x) + (self.y * o.y) + (self.z * o.z)
            }

            /// Squared length, as `DVec3::length_squared`.
            #[inline(always)]
            pub fn length_squared(self) -> $q {
                self.dot(self)
            }

            /// Cross product, as `DVec3::cross`.
            #[inline(always)]
            pub fn cross(self, o: V4<$q>) -> V4<$q> {
                V4 {
                    x: self.y * o.z - o.y * self.z,
                    y: self.z * o.x - o.z * self.x,
                    z: self.x * o.y - o.x * self.y,
                }
            }

            /// Each lane's vector times that lane's scalar, as `DVec3 * f64`.
            #[inline(always)]
            pub fn scale(self, s: $q) -> V4<$q> {
                V4 {
                    x: self.x * s,
                    y: self.y * s,
                    z: self.z * s,
                }
            }

            /// Each lane's vector over that lane's scalar, as `DVec3 / f64`.
            #[inline(always)]
            pub fn over(self, s: $q) -> V4<$q> {
                V4 {
                    x: self.x / s,
                    y: self.y / s,
                    z: self.z / s,
                }
            }

            /// Lane-wise `if mask { a } else { b }`.
            #[inline(always)]
            pub fn select(mask: $q, a: V4<$q>, b: V4<$q>) -> V4<$q> {
                V4 {
                    x: mask.select(a.x, b.x),
                    y: mask.select(a.y, b.y),
                    z: mask.select(a.z, b.z),
                }
            }
        }

        impl std::ops::Add for V4<$q> {
            type Output = V4<$q>;
            /// Lane-wise sum, as `DVec3 + DVec3`.
            #[inline(always)]
            fn add(self, o: V4<$q>) -> V4<$q> {
                V4 {
                    x: self.x + o.x,
                    y: self.y + o.y,
                    z: self.z + o.z,
                }
            }
        }

        impl std::ops::Sub for V4<$q> {
            type Output = V4<$q>;
            /// Lane-wise difference, as `DVec3 - DVec3`.
            #[inline(always)]
            fn sub(self, o: V4<$q>) -> V4<$q> {
                V4 {
                    x: self.x - o.x,
                    y: self.y - o.y,
                    z: self.z - o.z,
                }
            }
        }

        impl std::ops::Neg for V4<$q> {
            type Output = V4<$q>;
            /// Lane-wise negation, as `-DVec3`.
            #[inline(always)]
            fn neg(self) -> V4<$q> {
                V4 {
                    x: -self.x,
                    y: -self.y,
                    z: -self.z,
                }
            }
        }
    };
}

#[cfg(target_arch = "x86_64")]
pub(crate) use four_lanes;

four_lanes!(F4);

/// Four three-vectors, one per lane (lanes of `Q`: [`F4`], or [`avx::Y4`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct V4<Q = F4> {
    /// x components.
    pub x: Q,
    /// y components.
    pub y: Q,
    /// z components.
    pub z: Q,
}

/// A lane scalar of four contacts ([`F4`], or [`avx::Y4`]): what code that batches contacts in
/// fours needs beyond [`Lane`].
pub trait Quad: Lane {
    /// The four values as the lane type's [`Lane::Each`].
    fn each_from<T: Copy>(a: [T; 4]) -> Self::Each<T>;
    /// The four values of a [`Lane::Each`].
    fn each_array<T: Copy>(e: Self::Each<T>) -> [T; 4];
    /// The four lanes.
    fn array(self) -> [f64; 4];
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

/// Rotates a history vector (a tangential displacement or a rolling torque) into the plane
/// perpendicular to the unit `normal`, keeping its length: the component along the normal is
/// removed and the remainder rescaled; a zero history stays as it is, and one along the normal
/// becomes zero. At `F4` each lane is bitwise the `f64` result (tested against the plain scalar
/// code).
#[inline(always)]
pub fn rotate_into_tangent_plane<S: Lane>(history: S::Vec3, normal: S::Vec3) -> S::Vec3 {
    let length_sq = history.length_squared();
    S::branch(
        length_sq.equal(S::ZERO),
        #[inline(always)]
        || history,
        #[inline(always)]
        || {
            let projected = history - normal.scale(history.dot(normal));
            let projected_sq = projected.length_squared();
            S::branch(
                projected_sq.equal(S::ZERO),
                #[inline(always)]
                || S::ZERO_VEC,
                #[inline(always)]
                || projected.scale((length_sq / projected_sq).sqrt()),
            )
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    /// The scalar history rotation as first written (the oracle): rotates a history vector (a tangential displacement or a rolling torque) into the plane
    /// perpendicular to the unit `normal`, keeping its length: the component along the normal is
    /// removed and the remainder rescaled, so that a contact that turns does not lose or gain
    /// stored elastic energy.
    fn reference_rotation(history: DVec3, normal: DVec3) -> DVec3 {
        let length_sq = history.length_squared();
        if length_sq == 0.0 {
            return history;
        }
        let projected = history - history.dot(normal) * normal;
        let projected_sq = projected.length_squared();
        if projected_sq == 0.0 {
            return DVec3::ZERO;
        }
        projected * (length_sq / projected_sq).sqrt()
    }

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
            let (va, vb) = (V4::<F4>::gather(|l| a[l]), V4::<F4>::gather(|l| b[l]));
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

    /// The one `rotate_into_tangent_plane` is, at `f64`, bitwise the scalar one of `math`, and
    /// at `F4` that lane by lane: for random histories, zero ones and ones along the normal.
    #[test]
    fn history_rotation_is_one_for_one_contact_and_four() {
        let mut rng = SplitMix64::new(2);
        let mut v = || {
            DVec3::new(
                rng.range(-2.0, 2.0),
                rng.range(-2.0, 2.0),
                rng.range(-2.0, 2.0),
            )
        };
        for round in 0..1000 {
            let normal: [DVec3; 4] = std::array::from_fn(|_| v().normalize());
            let history: [DVec3; 4] = std::array::from_fn(|l| match (round + l) % 5 {
                0 => DVec3::ZERO,
                1 => normal[l] * 1.5,
                _ => v(),
            });
            let lanes = rotate_into_tangent_plane::<F4>(
                V4::<F4>::gather(|l| history[l]),
                V4::<F4>::gather(|l| normal[l]),
            )
            .lanes();
            for l in 0..4 {
                let scalar = reference_rotation(history[l], normal[l]);
                let one = rotate_into_tangent_plane::<f64>(history[l], normal[l]);
                let bits = |v: DVec3| v.to_array().map(f64::to_bits);
                assert_eq!(bits(one), bits(scalar), "round {round}, lane {l}");
                assert_eq!(bits(lanes[l]), bits(scalar), "round {round}, lane {l}");
            }
        }
    }

    /// `Lane::branch` of one contact takes only the branch it needs; of four, both, chosen
    /// lane by lane.
    #[test]
    fn branch_is_an_if_for_one_contact_and_a_select_for_four() {
        let one = <f64 as Lane>::branch(
            1.0_f64.greater(0.0),
            || 2.0,
            || unreachable!("the other branch"),
        );
        assert_eq!(one, 2.0);
        let mask = F4::from([1.0, -1.0, 0.0, 3.0]).greater(F4::ZERO);
        let four = <F4 as Lane>::branch(
            mask,
            || (F4::ONE, V4::<F4>::ZERO),
            || (F4::ZERO, V4::<F4>::ZERO),
        );
        assert_eq!(four.0.to_array(), [1.0, 0.0, 0.0, 1.0]);
    }
}
