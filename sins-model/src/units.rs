//! Unit constants and conversions.
//!
//! Everything inside the workspace is SI: rad, rad/s, m/s, m/s^2, s. The constants below convert
//! at the API edge and in reports: multiply to go *to* SI, divide to come *from* SI.
//!
//! ```
//! use sins_model::units::{DEG_PER_H, MICRO_G};
//! let drift_rad_s = 0.01 * DEG_PER_H;
//! assert!((drift_rad_s / DEG_PER_H - 0.01).abs() < 1e-15);
//! let bias_mps2 = 50.0 * MICRO_G; // 1 micro-g = 9.80665e-6 m/s^2 (standard gravity)
//! assert_eq!(bias_mps2, 50.0 * 9.80665e-6);
//! ```

use core::f64::consts::PI;

/// One degree in radians.
pub const DEG: f64 = PI / 180.0;
/// One arc minute in radians.
pub const ARCMIN: f64 = PI / 10_800.0;
/// One arc second in radians (pi/648000).
pub const ARCSEC: f64 = PI / 648_000.0;
/// One degree per hour in rad/s.
pub const DEG_PER_H: f64 = PI / 180.0 / 3600.0;
/// One degree per second in rad/s.
pub const DEG_PER_S: f64 = PI / 180.0;
/// Angle random walk: one deg/sqrt(h) in rad/sqrt(s) (= pi/180/60).
pub const DEG_PER_SQRT_H: f64 = PI / 180.0 / 60.0;
/// Standard gravity g0 = 9.80665 m/s^2 (the conventional value, not local gravity).
pub const STANDARD_GRAVITY: f64 = 9.80665;
/// One micro-g in m/s^2, defined with standard gravity: 9.80665e-6 m/s^2.
pub const MICRO_G: f64 = 9.80665e-6;
/// Velocity random walk: one micro-g/sqrt(Hz) in (m/s^2)/sqrt(Hz) = (m/s)/sqrt(s).
pub const MICRO_G_PER_SQRT_HZ: f64 = MICRO_G;
/// One part per million.
pub const PPM: f64 = 1e-6;
/// One nautical mile in metres (1852 m exactly; not the 1853 m of PSINS).
pub const NAUTICAL_MILE: f64 = 1852.0;
/// Nanoseconds per second.
pub const NANOS_PER_SECOND: i64 = 1_000_000_000;

/// Converts a time difference in integer nanoseconds to seconds.
#[inline]
pub fn ns_to_s(ns: i64) -> f64 {
    ns as f64 * 1e-9
}

/// Converts seconds to the nearest integer nanosecond, or `None` when the value is not finite or
/// does not fit in an `i64` (about +-292 years).
#[inline]
pub fn s_to_ns(s: f64) -> Option<i64> {
    let ns = crate::math::round(s * 1e9);
    if ns.is_finite() && ns.abs() < 9.2e18 {
        Some(ns as i64)
    } else {
        None
    }
}
