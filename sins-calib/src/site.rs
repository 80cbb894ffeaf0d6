//! The laboratory site: latitude, height and local gravity.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use sins_model::earth::{EARTH_RATE, GravityModel, normal_gravity};
use sins_model::units::DEG;

use crate::error::{Error, Result};

/// Where the turntable stands. Gravity defaults to WGS-84 normal gravity (Somigliana) at the
/// latitude and height; a measured local value is better (1 µg of error in `g` is 1 ppm of
/// accelerometer scale factor, docs/calibration.md §2.4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Site {
    /// Geodetic latitude L \[rad\].
    pub lat_rad: f64,
    /// Ellipsoidal height \[m\].
    pub height_m: f64,
    /// Local gravity magnitude g \[m/s²\].
    pub gravity_mps2: f64,
}

impl Site {
    /// A site with normal gravity at `lat_rad` and `height_m`.
    pub fn new(lat_rad: f64, height_m: f64) -> Result<Self> {
        Self::with_gravity(
            lat_rad,
            height_m,
            normal_gravity(GravityModel::Somigliana, lat_rad, height_m),
        )
    }

    /// A site from degrees, with normal gravity.
    pub fn from_degrees(lat_deg: f64, height_m: f64) -> Result<Self> {
        Self::new(lat_deg * DEG, height_m)
    }

    /// A site with a measured gravity magnitude.
    pub fn with_gravity(lat_rad: f64, height_m: f64, gravity_mps2: f64) -> Result<Self> {
        if !(lat_rad.is_finite() && lat_rad.abs() <= 90.0 * DEG) {
            return Err(Error::InvalidSite {
                what: "latitude",
                value: lat_rad,
                reason: "must be within ±90°",
            });
        }
        if !(height_m.is_finite() && height_m.abs() < 1e5) {
            return Err(Error::InvalidSite {
                what: "height",
                value: height_m,
                reason: "must be finite, |h| < 100 km",
            });
        }
        if !(gravity_mps2.is_finite() && gravity_mps2 > 9.7 && gravity_mps2 < 9.9) {
            return Err(Error::InvalidSite {
                what: "gravity",
                value: gravity_mps2,
                reason: "must be within 9.7…9.9 m/s²",
            });
        }
        Ok(Self {
            lat_rad,
            height_m,
            gravity_mps2,
        })
    }

    /// North component of the Earth rate, Ω_N = ω_ie cos L \[rad/s\].
    pub fn earth_rate_north(&self) -> f64 {
        EARTH_RATE * self.lat_rad.cos()
    }

    /// Up component of the Earth rate, Ω_U = ω_ie sin L \[rad/s\].
    pub fn earth_rate_up(&self) -> f64 {
        EARTH_RATE * self.lat_rad.sin()
    }

    /// Earth rate in ENU, `[0, Ω_N, Ω_U]` \[rad/s\].
    pub fn earth_rate_enu(&self) -> Vector3<f64> {
        Vector3::new(0.0, self.earth_rate_north(), self.earth_rate_up())
    }

    /// Specific force at rest in ENU, `[0, 0, g]` \[m/s²\] (upward).
    pub fn specific_force_enu(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.gravity_mps2)
    }
}
