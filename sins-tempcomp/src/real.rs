//! The floating-point types the models and the batch path run in: `f64` and `f32`.

use core::fmt::Debug;
use core::ops::{Add, BitOr, Div, Mul, Neg, Sub};

/// A floating-point scalar (`f64` or `f32`). Models are fitted in `f64` and can be cast to `f32`
/// for the batch path.
pub trait Real:
    Copy
    + Default
    + Debug
    + PartialEq
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Send
    + Sync
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// A quiet NaN.
    const NAN: Self;
    /// +∞.
    const INFINITY: Self;
    /// Rounds an `f64` to this type.
    fn from_f64(x: f64) -> Self;
    /// Widens to `f64`.
    fn to_f64(self) -> f64;
    /// `e^x`.
    fn exp(self) -> Self;
    /// `self · a + b` with one rounding (fused multiply-add).
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// True unless NaN or infinite.
    fn is_finite(self) -> bool;
    /// True for NaN.
    fn is_nan(self) -> bool;
    /// The least number greater than `self` (`f64::next_up`).
    fn next_up(self) -> Self;
    /// An unsigned integer as wide as this type, for counts the compiler keeps in the lanes of
    /// this type's vectors (a count of `u32` over `f64` lanes costs a narrowing per vector).
    type Count: Copy + Default + PartialEq + Add<Output = Self::Count> + BitOr<Output = Self::Count>;
    /// 1 for `true`, 0 for `false`.
    fn count(b: bool) -> Self::Count;
    /// `n` as a count (slices here are far shorter than `u32::MAX`).
    fn count_of(n: usize) -> Self::Count;
    /// The bits of `self − self`: zero when `self` is finite (`x − x = +0`), a NaN's bits (not
    /// zero) when it is NaN or infinite. OR-ed over a loop, a test of finiteness that costs two
    /// vector operations per vector of samples.
    fn non_finite_bits(self) -> Self::Count;
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const NAN: Self = f64::NAN;
    const INFINITY: Self = f64::INFINITY;
    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn exp(self) -> Self {
        sins_model::math::exp(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        #[cfg(feature = "std")]
        {
            f64::mul_add(self, a, b)
        }
        #[cfg(not(feature = "std"))]
        {
            libm::fma(self, a, b)
        }
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }

    #[inline(always)]
    fn next_up(self) -> Self {
        f64::next_up(self)
    }
    type Count = u64;
    #[inline(always)]
    fn count(b: bool) -> u64 {
        b as u64
    }
    #[inline(always)]
    fn count_of(n: usize) -> u64 {
        n as u64
    }
    #[inline(always)]
    #[allow(clippy::eq_op)] // `x − x` is the test: 0 for finite `x`, NaN otherwise
    fn non_finite_bits(self) -> u64 {
        (self - self).to_bits()
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const NAN: Self = f32::NAN;
    const INFINITY: Self = f32::INFINITY;
    #[inline]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline]
    fn exp(self) -> Self {
        #[cfg(feature = "std")]
        {
            f32::exp(self)
        }
        #[cfg(not(feature = "std"))]
        {
            libm::expf(self)
        }
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        #[cfg(feature = "std")]
        {
            f32::mul_add(self, a, b)
        }
        #[cfg(not(feature = "std"))]
        {
            libm::fmaf(self, a, b)
        }
    }
    #[inline]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    #[inline]
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }

    #[inline(always)]
    fn next_up(self) -> Self {
        f32::next_up(self)
    }
    type Count = u32;
    #[inline(always)]
    fn count(b: bool) -> u32 {
        b as u32
    }
    #[inline(always)]
    fn count_of(n: usize) -> u32 {
        n as u32
    }
    #[inline(always)]
    #[allow(clippy::eq_op)] // `x − x` is the test: 0 for finite `x`, NaN otherwise
    fn non_finite_bits(self) -> u32 {
        (self - self).to_bits()
    }
}
