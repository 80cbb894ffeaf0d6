//! Elementary functions that work with and without `std`.
//!
//! With `std` these call the platform's `f64` methods; without it they call `libm`. `sqrt` is
//! correctly rounded in both; the transcendental functions are within an ulp or so. Crates that
//! build as `no_std` (this one, `sins-tempcomp`) call these instead of the `f64` methods.

macro_rules! unary {
    ($($(#[$doc:meta])* $name:ident => $libm:ident;)*) => {$(
        $(#[$doc])*
        #[inline]
        pub fn $name(x: f64) -> f64 {
            #[cfg(feature = "std")]
            {
                x.$name()
            }
            #[cfg(not(feature = "std"))]
            {
                libm::$libm(x)
            }
        }
    )*};
}

unary! {
    /// Square root.
    sqrt => sqrt;
    /// Sine of an angle in radians.
    sin => sin;
    /// Cosine of an angle in radians.
    cos => cos;
    /// Tangent of an angle in radians.
    tan => tan;
    /// Arc sine, in `[-π/2, π/2]`.
    asin => asin;
    /// Exponential `e^x`.
    exp => exp;
    /// `e^x − 1`, accurate near zero.
    exp_m1 => expm1;
    /// Natural logarithm.
    ln => log;
    /// Nearest integer, halfway cases away from zero.
    round => round;
    /// Largest integer not greater than `x`.
    floor => floor;
    /// Absolute value.
    abs => fabs;
}

/// Sine and cosine of an angle in radians.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    #[cfg(feature = "std")]
    {
        x.sin_cos()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sincos(x)
    }
}

/// `√(x² + y²)` without undue overflow or underflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.hypot(y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::hypot(x, y)
    }
}

/// Four-quadrant arc tangent of `y/x`, in `(-π, π]`.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        y.atan2(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan2(y, x)
    }
}
