//! The Earth model of the navigator (docs/navigation.md §4.2): WGS-84 radii, Earth rate, transport rate and

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use sins_model::earth::GravityModel;
use sins_model::earth::{EARTH_RATE, WGS84_A, WGS84_E2, normal_gravity, normal_gravity_from_sin2};
use sins_model::math;

/// The Earth model: gravity formula and rotation.
///
/// The Earth model of the navigator (docs/navigation.md §4.2): WGS-84 radii, Earth rate, transport rate and
/// normal gravity, in ENU.
///
/// * `R_N = a/√(1 − e² sin²L)` (prime vertical, east), `R_M = R_N (1 − e²)/(1 − e² sin²L)`;
/// * `ω_ie^n = [0, ω cos L, ω sin L]`;
/// * `ω_en^n = [−v_N/(R_M + h), v_E/(R_N + h), v_E tan L/(R_N + h)]`;
/// * `g^n = [0, 0, −γ(L, h)]`, Somigliana with height terms (default) or the GRS80 series.
///
/// A non-rotating switch sets ω = 0 (for the single-channel oracles of docs/navigation.md §4.9); the generator
/// and the navigator must use the same model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Earth {
    /// The normal-gravity formula.
    pub gravity: GravityModel,
    /// The rotation rate \[rad/s\]: WGS-84 ω_ie, or 0 for a non-rotating test Earth.
    pub rotation_rad_s: f64,
}

impl Default for Earth {
    fn default() -> Self {
        Self::wgs84()
    }
}

/// The Earth quantities at one position and velocity (ENU).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EarthQuantities {
    /// Meridian radius R_M \[m\].
    pub r_m: f64,
    /// Prime-vertical radius R_N \[m\].
    pub r_n: f64,
    /// `ω_ie^n` \[rad/s\].
    pub w_ie: Vector3<f64>,
    /// `ω_en^n` \[rad/s\].
    pub w_en: Vector3<f64>,
    /// `g^n = [0, 0, −γ]` \[m/s²\].
    pub g: Vector3<f64>,
}

impl EarthQuantities {
    /// `ω_in^n = ω_ie^n + ω_en^n`.
    #[inline]
    pub fn w_in(&self) -> Vector3<f64> {
        self.w_ie + self.w_en
    }
}

impl Earth {
    /// WGS-84, Somigliana gravity, rotating.
    pub fn wgs84() -> Self {
        Self {
            gravity: GravityModel::Somigliana,
            rotation_rad_s: EARTH_RATE,
        }
    }

    /// The same Earth without rotation (test oracles).
    pub fn non_rotating(self) -> Self {
        Self {
            rotation_rad_s: 0.0,
            ..self
        }
    }

    /// The same Earth with another gravity formula.
    pub fn with_gravity(self, gravity: GravityModel) -> Self {
        Self { gravity, ..self }
    }

    /// Normal gravity magnitude γ(L, h) \[m/s²\].
    #[inline]
    pub fn gravity_magnitude(&self, lat_rad: f64, height_m: f64) -> f64 {
        normal_gravity(self.gravity, lat_rad, height_m)
    }

    /// `ω_ie^n` in ENU.
    #[inline]
    pub fn earth_rate_enu(&self, lat_rad: f64) -> Vector3<f64> {
        let (s, c) = math::sin_cos(lat_rad);
        Vector3::new(0.0, self.rotation_rad_s * c, self.rotation_rad_s * s)
    }

    /// Every Earth quantity at latitude, height and ENU velocity. One `sin_cos` and one square
    /// root serve the radii and gravity.
    #[inline]
    pub fn quantities(
        &self,
        lat_rad: f64,
        height_m: f64,
        vel_enu: &Vector3<f64>,
    ) -> EarthQuantities {
        let (s, c) = math::sin_cos(lat_rad);
        let d = 1.0 - WGS84_E2 * s * s;
        let w = math::sqrt(d);
        let r_n = WGS84_A / w;
        let r_m = WGS84_A * (1.0 - WGS84_E2) / (d * w);
        let (rmh, rnh) = (r_m + height_m, r_n + height_m);
        EarthQuantities {
            r_m,
            r_n,
            w_ie: Vector3::new(0.0, self.rotation_rad_s * c, self.rotation_rad_s * s),
            w_en: Vector3::new(-vel_enu.y / rmh, vel_enu.x / rnh, vel_enu.x * s / (c * rnh)),
            g: Vector3::new(
                0.0,
                0.0,
                -normal_gravity_from_sin2(self.gravity, s * s, w, height_m),
            ),
        }
    }
}
