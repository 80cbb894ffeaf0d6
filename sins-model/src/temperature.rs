//! Absolute temperatures and temperature differences.
//!
//! [`Celsius`] is a temperature reading; [`TemperatureDelta`] is a difference in kelvin (equal to
//! a difference in degrees Celsius). The arithmetic only allows what is meaningful:
//! `Celsius - Celsius = TemperatureDelta`, `Celsius + TemperatureDelta = Celsius`; adding two
//! absolute temperatures does not compile.
//!
//! ```
//! use sins_model::{Celsius, TemperatureDelta};
//! let rise: TemperatureDelta = Celsius(31.8) - Celsius(20.0);
//! assert!((rise.kelvin() - 11.8).abs() < 1e-12);
//! assert_eq!(Celsius(20.0) + TemperatureDelta(12.0), Celsius(32.0));
//! ```
//!
//! ```compile_fail
//! use sins_model::Celsius;
//! let nonsense = Celsius(20.0) + Celsius(30.0); // absolute + absolute is not defined
//! ```

use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};
use serde::{Deserialize, Serialize};

/// An absolute temperature reading in degrees Celsius.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Celsius(pub f64);

/// A temperature difference in kelvin (one kelvin equals one degree Celsius of difference).
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(transparent)]
pub struct TemperatureDelta(pub f64);

impl Celsius {
    /// The reading in degrees Celsius.
    #[inline]
    pub const fn degrees(self) -> f64 {
        self.0
    }
    /// True unless the reading is NaN or infinite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.0.is_finite()
    }
    /// The midpoint of two readings (the only meaningful "sum" of absolute temperatures).
    #[inline]
    pub fn midpoint(self, other: Celsius) -> Celsius {
        Celsius(0.5 * (self.0 + other.0))
    }
}

impl TemperatureDelta {
    /// The difference in kelvin (= degrees Celsius of difference).
    #[inline]
    pub const fn kelvin(self) -> f64 {
        self.0
    }
    /// The absolute value of the difference.
    #[inline]
    pub fn abs(self) -> TemperatureDelta {
        TemperatureDelta(self.0.abs())
    }
}

impl Sub for Celsius {
    type Output = TemperatureDelta;
    #[inline]
    fn sub(self, rhs: Celsius) -> TemperatureDelta {
        TemperatureDelta(self.0 - rhs.0)
    }
}

impl Add<TemperatureDelta> for Celsius {
    type Output = Celsius;
    #[inline]
    fn add(self, rhs: TemperatureDelta) -> Celsius {
        Celsius(self.0 + rhs.0)
    }
}

impl Sub<TemperatureDelta> for Celsius {
    type Output = Celsius;
    #[inline]
    fn sub(self, rhs: TemperatureDelta) -> Celsius {
        Celsius(self.0 - rhs.0)
    }
}

impl AddAssign<TemperatureDelta> for Celsius {
    #[inline]
    fn add_assign(&mut self, rhs: TemperatureDelta) {
        self.0 += rhs.0;
    }
}

impl SubAssign<TemperatureDelta> for Celsius {
    #[inline]
    fn sub_assign(&mut self, rhs: TemperatureDelta) {
        self.0 -= rhs.0;
    }
}

impl Add for TemperatureDelta {
    type Output = TemperatureDelta;
    #[inline]
    fn add(self, rhs: TemperatureDelta) -> TemperatureDelta {
        TemperatureDelta(self.0 + rhs.0)
    }
}

impl Sub for TemperatureDelta {
    type Output = TemperatureDelta;
    #[inline]
    fn sub(self, rhs: TemperatureDelta) -> TemperatureDelta {
        TemperatureDelta(self.0 - rhs.0)
    }
}

impl Neg for TemperatureDelta {
    type Output = TemperatureDelta;
    #[inline]
    fn neg(self) -> TemperatureDelta {
        TemperatureDelta(-self.0)
    }
}

impl Mul<f64> for TemperatureDelta {
    type Output = TemperatureDelta;
    #[inline]
    fn mul(self, rhs: f64) -> TemperatureDelta {
        TemperatureDelta(self.0 * rhs)
    }
}

impl Div<f64> for TemperatureDelta {
    type Output = TemperatureDelta;
    #[inline]
    fn div(self, rhs: f64) -> TemperatureDelta {
        TemperatureDelta(self.0 / rhs)
    }
}

impl Div for TemperatureDelta {
    type Output = f64;
    #[inline]
    fn div(self, rhs: TemperatureDelta) -> f64 {
        self.0 / rhs.0
    }
}

impl core::fmt::Display for Celsius {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} degC", self.0)
    }
}

impl core::fmt::Display for TemperatureDelta {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} K", self.0)
    }
}
