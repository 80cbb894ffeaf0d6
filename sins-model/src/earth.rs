//! WGS-84 constants, principal radii of curvature and normal gravity (docs/navigation.md §4.2).
//!
//! These live in `sins-model` because calibration (the turntable site) and navigation both need
//! them; `sins-nav` builds its Earth model (rates, transport rate) on top.
//!
//! ```
//! use sins_model::earth::{normal_gravity, GravityModel};
//! let g = normal_gravity(GravityModel::Somigliana, 40f64.to_radians(), 0.0);
//! assert!((g - 9.8016968628).abs() < 1e-10); // docs/calibration.md §2.10 / §4.2
//! ```

use serde::{Deserialize, Serialize};

use crate::math;

/// WGS-84 semi-major axis a \[m\].
pub const WGS84_A: f64 = 6_378_137.0;
/// WGS-84 flattening f.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// WGS-84 first eccentricity squared e² = f(2 - f).
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);
/// WGS-84 semi-minor axis b = a(1 - f) \[m\].
pub const WGS84_B: f64 = WGS84_A * (1.0 - WGS84_F);
/// WGS-84 Earth rotation rate ω_ie [rad/s].
pub const EARTH_RATE: f64 = 7.292_115_146_7e-5;
/// WGS-84 geocentric gravitational constant GM [m³/s²].
pub const WGS84_GM: f64 = 3.986_004_418e14;
/// Normal gravity at the equator γ_e [m/s²] (Somigliana, WGS-84).
pub const GAMMA_EQUATOR: f64 = 9.780_325_335_9;
/// Normal gravity at the pole γ_p [m/s²] (Somigliana, WGS-84).
pub const GAMMA_POLE: f64 = 9.832_184_937_8;

/// Somigliana's `k = bγ_p/(aγ_e) − 1`.
pub const SOMIGLIANA_K: f64 = WGS84_B * GAMMA_POLE / (WGS84_A * GAMMA_EQUATOR) - 1.0;
/// `m = ω²a²b/GM` of the height terms.
pub const SOMIGLIANA_M: f64 = EARTH_RATE * EARTH_RATE * WGS84_A * WGS84_A * WGS84_B / WGS84_GM;

/// The normal-gravity formula.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GravityModel {
    /// Somigliana's closed form with the second-order height terms (default):
    /// `γ = γ0 [1 - 2/a (1 + f + m - 2f sin²L) h + 3 h²/a²]`,
    /// `γ0 = γ_e (1 + k sin²L) / sqrt(1 - e² sin²L)`, `k = bγ_p/(aγ_e) - 1`, `m = ω²a²b/GM`.
    #[default]
    Somigliana,
    /// The GRS80 series `9.7803267715 (1 + 0.0052790414 s² + 0.0000232718 s⁴) - 3.086e-6 h`,
    /// `s = sin L`; within 1.5e-6 m/s² of Somigliana near the surface.
    Grs80Series,
}

/// Normal gravity magnitude γ(L, h) [m/s²] at geodetic latitude `lat_rad` and ellipsoidal height
/// `height_m`.
pub fn normal_gravity(model: GravityModel, lat_rad: f64, height_m: f64) -> f64 {
    let s = math::sin(lat_rad);
    normal_gravity_from_sin2(model, s * s, math::sqrt(1.0 - WGS84_E2 * s * s), height_m)
}

/// [`normal_gravity`] from `sin²L` and `√(1 − e² sin²L)` already at hand (the navigator shares
/// them with the radii of curvature).
#[inline]
pub fn normal_gravity_from_sin2(model: GravityModel, s2: f64, w: f64, height_m: f64) -> f64 {
    match model {
        GravityModel::Somigliana => {
            let gamma0 = GAMMA_EQUATOR * (1.0 + SOMIGLIANA_K * s2) / w;
            gamma0
                * (1.0
                    - 2.0 / WGS84_A
                        * (1.0 + WGS84_F + SOMIGLIANA_M - 2.0 * WGS84_F * s2)
                        * height_m
                    + 3.0 / (WGS84_A * WGS84_A) * height_m * height_m)
        }
        GravityModel::Grs80Series => {
            9.780_326_771_5 * (1.0 + 0.005_279_041_4 * s2 + 0.000_023_271_8 * s2 * s2)
                - 3.086e-6 * height_m
        }
    }
}

/// Prime-vertical radius of curvature R_N = a / sqrt(1 - e² sin²L) \[m\] (east-west).
#[inline]
pub fn prime_vertical_radius(lat_rad: f64) -> f64 {
    let s = math::sin(lat_rad);
    WGS84_A / math::sqrt(1.0 - WGS84_E2 * s * s)
}

/// Meridian radius of curvature R_M = R_N (1 - e²) / (1 - e² sin²L) \[m\] (north-south).
#[inline]
pub fn meridian_radius(lat_rad: f64) -> f64 {
    let s = math::sin(lat_rad);
    let d = 1.0 - WGS84_E2 * s * s;
    WGS84_A * (1.0 - WGS84_E2) / (d * math::sqrt(d))
}
