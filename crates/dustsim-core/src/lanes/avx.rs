//! Four f64 lanes in one AVX register: [`Y4`], the lane type of the pair stage's copy compiled
//! for AVX2 ([`crate::isa`]).
//!
//! `wide::f64x4` ([`super::F4`]) chooses its instructions when the program is compiled: in
//! the portable build it is two SSE2 halves, even inside a function compiled for AVX2. `Y4`
//! is the same four lanes as one `__m256d`, each operation the AVX instruction that
//! `wide::f64x4` itself uses when built for AVX (so a lane's result is bitwise the scalar
//! one, as for [`super::F4`]: correctly rounded `+ - * / sqrt`, the sign flip for a negation,
//! ordered comparisons, the blend for a choice, and `max` as `f64::max` where a lane is NaN).
//!
//! Every method is `#[inline(always)]` and executes AVX instructions, so a `Y4` may only be
//! made and used in code that runs on a CPU with AVX2: the kernels instantiated at `Y4` are
//! called only from functions compiled with `#[target_feature(enable = "avx2")]`, and those
//! only after [`crate::isa::InstructionSet::is_available`] said yes. (Inlined there, the
//! intrinsics become single instructions.)
#![allow(unsafe_code)] // AVX intrinsics; sound on a CPU with AVX (see above)

use std::arch::x86_64::{
    __m256d, _CMP_EQ_OQ, _CMP_GT_OQ, _CMP_LT_OQ, _CMP_UNORD_Q, _mm256_add_pd, _mm256_blendv_pd,
    _mm256_cmp_pd, _mm256_div_pd, _mm256_loadu_pd, _mm256_max_pd, _mm256_mul_pd, _mm256_set1_pd,
    _mm256_sqrt_pd, _mm256_storeu_pd, _mm256_sub_pd, _mm256_xor_pd,
};
use std::ops::{Add, Div, Mul, Neg, Sub};

use super::{Blend, Lane, Quad, V4, Vec3Lane};
use crate::math::DVec3;

/// Four f64 lanes in one AVX register (lane l is contact l); see the module documentation for
/// where it may be used.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct Y4(__m256d);

impl Y4 {
    /// Zero in every lane.
    // SAFETY: `__m256d` is four f64 (the same size and bits as the array).
    pub const ZERO: Y4 = Y4(unsafe { std::mem::transmute::<[f64; 4], __m256d>([0.0; 4]) });
    /// One in every lane.
    // SAFETY: as for `ZERO`.
    pub const ONE: Y4 = Y4(unsafe { std::mem::transmute::<[f64; 4], __m256d>([1.0; 4]) });

    /// `x` in every lane.
    #[inline(always)]
    pub fn splat(x: f64) -> Y4 {
        // SAFETY: AVX is available where a `Y4` is used (module documentation).
        Y4(unsafe { _mm256_set1_pd(x) })
    }

    /// The four lanes.
    #[inline(always)]
    pub fn to_array(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        // SAFETY: as for `splat`; `out` holds four f64.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }

    /// Correctly rounded square root of each lane.
    #[inline(always)]
    pub fn sqrt(self) -> Y4 {
        // SAFETY: as for `splat`.
        Y4(unsafe { _mm256_sqrt_pd(self.0) })
    }

    /// Lane-wise maximum, `self` where `rhs` is NaN (as `wide::f64x4::max`).
    #[inline(always)]
    pub fn max(self, rhs: Y4) -> Y4 {
        // SAFETY: as for `splat`.
        let (nan, max) = unsafe {
            (
                _mm256_cmp_pd::<_CMP_UNORD_Q>(rhs.0, rhs.0),
                _mm256_max_pd(self.0, rhs.0),
            )
        };
        Y4(nan).select(self, Y4(max))
    }

    /// All-ones lanes where `self > rhs` (ordered: false where either is NaN), else zero.
    #[inline(always)]
    pub fn simd_gt(self, rhs: Y4) -> Y4 {
        // SAFETY: as for `splat`.
        Y4(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, rhs.0) })
    }

    /// All-ones lanes where `self < rhs` (ordered), else zero.
    #[inline(always)]
    pub fn simd_lt(self, rhs: Y4) -> Y4 {
        // SAFETY: as for `splat`.
        Y4(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, rhs.0) })
    }

    /// All-ones lanes where `self == rhs` (ordered), else zero.
    #[inline(always)]
    pub fn simd_eq(self, rhs: Y4) -> Y4 {
        // SAFETY: as for `splat`.
        Y4(unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, rhs.0) })
    }

    /// With `self` a mask (all-ones or zero lanes): `if_true` where set, else `if_false`.
    #[inline(always)]
    pub fn select(self, if_true: Y4, if_false: Y4) -> Y4 {
        // SAFETY: as for `splat`.
        Y4(unsafe { _mm256_blendv_pd(if_false.0, if_true.0, self.0) })
    }
}

impl From<[f64; 4]> for Y4 {
    #[inline(always)]
    fn from(lanes: [f64; 4]) -> Y4 {
        // SAFETY: as for `Y4::splat`; `lanes` holds four f64.
        Y4(unsafe { _mm256_loadu_pd(lanes.as_ptr()) })
    }
}

impl Default for Y4 {
    #[inline(always)]
    fn default() -> Y4 {
        Y4::ZERO
    }
}

impl PartialEq for Y4 {
    /// Lane by lane, as `[f64; 4]`.
    #[inline(always)]
    fn eq(&self, other: &Y4) -> bool {
        self.to_array() == other.to_array()
    }
}

/// A binary operator of `Y4` as its AVX instruction.
macro_rules! binary {
    ($trait:ident, $method:ident, $intrinsic:ident) => {
        impl $trait for Y4 {
            type Output = Y4;
            #[inline(always)]
            fn $method(self, rhs: Y4) -> Y4 {
                // SAFETY: as for `Y4::splat`.
                Y4(unsafe { $intrinsic(self.0, rhs.0) })
            }
        }
    };
}

binary!(Add, add, _mm256_add_pd);
binary!(Sub, sub, _mm256_sub_pd);
binary!(Mul, mul, _mm256_mul_pd);
binary!(Div, div, _mm256_div_pd);

impl Neg for Y4 {
    type Output = Y4;
    /// The sign bit of each lane flipped (as the scalar `-x`).
    #[inline(always)]
    fn neg(self) -> Y4 {
        // SAFETY: as for `Y4::splat`.
        Y4(unsafe { _mm256_xor_pd(self.0, Y4::splat(-0.0).0) })
    }
}

super::four_lanes!(Y4);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::isa::InstructionSet;
    use crate::lanes::F4;
    use crate::random::SplitMix64;

    /// An operation's name and its lanes from `Y4`, from `F4` and from `f64`.
    type Outcomes = (&'static str, [f64; 4], [f64; 4], [f64; 4]);

    /// Every operation of `Y4` gives, lane by lane, the bits of `wide::f64x4`'s and of the
    /// scalar `f64` operation: over random values and the special ones (zeros of both signs,
    /// infinities, NaN, negatives under the square root). Skipped on a CPU without AVX2.
    #[test]
    fn every_operation_is_bitwise_that_of_f4_and_of_f64() {
        if !InstructionSet::Avx2.is_available() {
            eprintln!("no AVX2 on this CPU: Y4 is not used, nothing to check");
            return;
        }
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
            1e-310,
        ];
        let mut rng = SplitMix64::new(7);
        let mut value = |k: usize| {
            if k.is_multiple_of(3) {
                special[(rng.uniform() * special.len() as f64) as usize % special.len()]
            } else {
                rng.range(-3.0, 3.0) * 10f64.powi((rng.uniform() * 20.0) as i32 - 10)
            }
        };
        let bits = |a: [f64; 4]| a.map(f64::to_bits);
        for round in 0..4000 {
            let a: [f64; 4] = std::array::from_fn(|l| value(round + l));
            let b: [f64; 4] = std::array::from_fn(|l| value(round + 2 * l + 1));
            let (ya, yb) = (Y4::from(a), Y4::from(b));
            let (fa, fb) = (F4::from(a), F4::from(b));
            let pairs: [Outcomes; 11] = [
                (
                    "+",
                    (ya + yb).to_array(),
                    (fa + fb).to_array(),
                    std::array::from_fn(|l| a[l] + b[l]),
                ),
                (
                    "-",
                    (ya - yb).to_array(),
                    (fa - fb).to_array(),
                    std::array::from_fn(|l| a[l] - b[l]),
                ),
                (
                    "*",
                    (ya * yb).to_array(),
                    (fa * fb).to_array(),
                    std::array::from_fn(|l| a[l] * b[l]),
                ),
                (
                    "/",
                    (ya / yb).to_array(),
                    (fa / fb).to_array(),
                    std::array::from_fn(|l| a[l] / b[l]),
                ),
                (
                    "neg",
                    (-ya).to_array(),
                    (-fa).to_array(),
                    std::array::from_fn(|l| -a[l]),
                ),
                (
                    "sqrt",
                    ya.sqrt().to_array(),
                    fa.sqrt().to_array(),
                    std::array::from_fn(|l| a[l].sqrt()),
                ),
                (
                    "max",
                    ya.max(yb).to_array(),
                    fa.max(fb).to_array(),
                    fa.max(fb).to_array(),
                ),
                (
                    "gt",
                    ya.simd_gt(yb).to_array(),
                    fa.simd_gt(fb).to_array(),
                    fa.simd_gt(fb).to_array(),
                ),
                (
                    "lt",
                    ya.simd_lt(yb).to_array(),
                    fa.simd_lt(fb).to_array(),
                    fa.simd_lt(fb).to_array(),
                ),
                (
                    "eq",
                    ya.simd_eq(yb).to_array(),
                    fa.simd_eq(fb).to_array(),
                    fa.simd_eq(fb).to_array(),
                ),
                (
                    "select",
                    ya.simd_gt(yb).select(ya, yb).to_array(),
                    fa.simd_gt(fb).select(fa, fb).to_array(),
                    std::array::from_fn(|l| if a[l] > b[l] { a[l] } else { b[l] }),
                ),
            ];
            for (name, y, f, scalar) in pairs {
                assert_eq!(bits(y), bits(f), "{name} of {a:?} and {b:?}: Y4 against F4");
                // (The scalar of NaN results: any NaN; of the masks: F4's, checked above.)
                for l in 0..4 {
                    if !scalar[l].is_nan() {
                        assert_eq!(y[l].to_bits(), scalar[l].to_bits(), "{name}, lane {l}");
                    }
                }
            }
            // The comparisons are the scalar ones (ordered: false where a NaN is involved).
            for l in 0..4 {
                assert_eq!(ya.simd_gt(yb).to_array()[l].to_bits() != 0, a[l] > b[l]);
                assert_eq!(ya.simd_lt(yb).to_array()[l].to_bits() != 0, a[l] < b[l]);
                assert_eq!(ya.simd_eq(yb).to_array()[l].to_bits() != 0, a[l] == b[l]);
            }
        }
        assert_eq!(Y4::ZERO.to_array(), [0.0; 4]);
        assert_eq!(Y4::ONE.to_array(), [1.0; 4]);
        assert_eq!(Y4::splat(2.5).to_array(), [2.5; 4]);
        assert_eq!(Y4::default(), Y4::ZERO);
    }
}
