//! Mechanization settings: algorithm, vertical channel, and the policy for gaps and bad samples.
//!
//! | setting | default | purpose | range |
//! |---|---|---|---|
//! | `earth` | WGS-84, Somigliana | Earth model (the generator must use the same) | |
//! | `algorithm` | two-sample | coning/sculling algorithm | |
//! | `vertical` | free | vertical channel (docs/navigation.md §4.5) | |
//! | `nominal_interval_ns` | 1e9 / rate | the IMU's sample interval | > 0 |
//! | `interval_tolerance` | 0.5 | a sample whose interval field is more than this fraction of the nominal interval away from the time since the previous sample is judged by the time stamps | ≥ 0 |
//! | `gaps.max_bridge_ns` | 2 s | longest gap bridged with held rates | ≥ 0 |
//! | `limits.max_rate_rad_s` | 50 rad/s (2865 °/s) | angular rate beyond which an increment is absurd | > 0 |
//! | `limits.max_specific_force_mps2` | 1000 m/s² (102 g) | specific force beyond which an increment is absurd | > 0 |
//! | `midpoint_extrapolation` | on | Earth quantities at mid-interval | |

use crate::earth::Earth;
use crate::error::{Error, Result};

/// The update algorithm.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Algorithm {
    /// Two samples per update, coning and sculling from the pair (docs/navigation.md §4.4). The default.
    #[default]
    TwoSample,
    /// One sample per update, coning and sculling from the previous sample.
    OneSample,
}

/// The vertical channel (docs/navigation.md §4.5).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum VerticalChannel {
    /// Free inertial height (diverges with a time constant of about 570 s).
    #[default]
    Free,
    /// Height held at a reference and vertical velocity zeroed after every update.
    Hold {
        /// The reference height \[m\].
        height_m: f64,
    },
    /// Second-order damping towards an external height (baro, reference) given with
    /// [`crate::Strapdown::set_external_height`]: critically damped with time constant
    /// `time_constant_s`, the Schuler-like instability `2g/R` cancelled.
    Damped {
        /// The loop's time constant \[s\].
        time_constant_s: f64,
    },
}

/// The most nominal intervals one bridged gap may span (it integrates one piece per interval).
pub const MAX_BRIDGED_PIECES: i64 = 1_000_000;

/// What the navigator does with missing time (dropped samples).
///
/// A gap is the part of the time since the previous sample that the sample's own interval does
/// not cover. It is **bridged**: integrated as if the last good angular rate and specific force
/// had held (zero-order hold), in pieces of at most the nominal interval, so that a dropped
/// sample costs the error of one interpolated sample instead of stopping the navigator. A gap
/// longer than `max_bridge_ns` is not bridged: the time base restarts at the next sample and the
/// step carries [`sins_model::NavFlags::GAP_TOO_LONG`] (the state was not propagated across it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GapPolicy {
    /// The longest gap bridged with held rates \[ns\].
    pub max_bridge_ns: i64,
}

impl Default for GapPolicy {
    /// Bridge up to 2 s.
    fn default() -> Self {
        Self {
            max_bridge_ns: 2_000_000_000,
        }
    }
}

/// Magnitudes beyond which an increment is not a measurement (a corrupted word, a unit error).
///
/// Such a sample, and a non-finite one, is **replaced** by the last good rates held over its
/// interval ([`sins_model::NavFlags::SAMPLE_REPLACED`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SampleLimits {
    /// Largest plausible angular rate \[rad/s\].
    pub max_rate_rad_s: f64,
    /// Largest plausible specific force \[m/s²\].
    pub max_specific_force_mps2: f64,
}

impl Default for SampleLimits {
    /// 50 rad/s (2865 °/s) and 1000 m/s² (102 g): beyond any navigation or tactical IMU's range.
    fn default() -> Self {
        Self {
            max_rate_rad_s: 50.0,
            max_specific_force_mps2: 1000.0,
        }
    }
}

/// Mechanization settings (see the module docs for the table).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Config {
    /// The Earth model (the generator must use the same).
    pub earth: Earth,
    /// Two-sample or one-sample updates.
    pub algorithm: Algorithm,
    /// The vertical channel.
    pub vertical: VerticalChannel,
    /// The nominal sample interval \[ns\].
    pub nominal_interval_ns: i64,
    /// Tolerance on a sample's interval field, as a fraction of the nominal interval.
    pub interval_tolerance: f64,
    /// Extrapolate velocity, latitude and height to mid-interval for the Earth quantities (on
    /// by default); off uses the values at the start of the update.
    pub midpoint_extrapolation: bool,
    /// Gap handling.
    pub gaps: GapPolicy,
    /// Plausibility limits of an increment.
    pub limits: SampleLimits,
}

impl Config {
    /// Defaults for an IMU at `rate_hz` (see the module docs). A rate that does not give a
    /// positive whole number of nanoseconds is refused later by [`Config::validate`].
    pub fn at_rate(rate_hz: f64) -> Self {
        let interval = 1e9 / rate_hz;
        Self {
            earth: Earth::wgs84(),
            algorithm: Algorithm::TwoSample,
            vertical: VerticalChannel::Free,
            nominal_interval_ns: if (1.0..9e18).contains(&interval) {
                sins_model::math::round(interval) as i64
            } else {
                0
            },
            interval_tolerance: 0.5,
            midpoint_extrapolation: true,
            gaps: GapPolicy::default(),
            limits: SampleLimits::default(),
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<()> {
        let bad = |what, value: f64, reason| {
            Err(Error::InvalidParameter {
                what,
                value,
                reason,
            })
        };
        if self.nominal_interval_ns <= 0 {
            return bad(
                "nominal interval",
                self.nominal_interval_ns as f64,
                "must be a positive number of nanoseconds",
            );
        }
        if !(self.interval_tolerance.is_finite() && self.interval_tolerance >= 0.0) {
            return bad(
                "interval tolerance",
                self.interval_tolerance,
                "must be finite and >= 0",
            );
        }
        if self.gaps.max_bridge_ns < 0
            || self.gaps.max_bridge_ns / self.nominal_interval_ns > MAX_BRIDGED_PIECES
        {
            return bad(
                "longest bridged gap",
                self.gaps.max_bridge_ns as f64,
                "must be >= 0 and at most 1e6 nominal intervals (a bridge integrates one piece per interval)",
            );
        }
        for (what, value) in [
            ("angular-rate limit", self.limits.max_rate_rad_s),
            ("specific-force limit", self.limits.max_specific_force_mps2),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return bad(what, value, "must be finite and > 0");
            }
        }
        if !(self.earth.rotation_rad_s.is_finite() && self.earth.rotation_rad_s >= 0.0) {
            return bad(
                "Earth rotation rate",
                self.earth.rotation_rad_s,
                "must be finite and >= 0",
            );
        }
        match self.vertical {
            VerticalChannel::Damped { time_constant_s }
                if !(time_constant_s.is_finite() && time_constant_s > 0.0) =>
            {
                bad(
                    "vertical time constant",
                    time_constant_s,
                    "must be finite and > 0",
                )
            }
            VerticalChannel::Hold { height_m } if !height_m.is_finite() => {
                bad("held height", height_m, "must be finite")
            }
            _ => Ok(()),
        }
    }
}
