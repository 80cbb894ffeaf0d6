//! Settings of the integration filter: the sensor-error model, the initial uncertainty, the
//! lever arm, the estimated states and the filter's cadence (docs/filter.md §8.2, §8.7).
//!
//! Units are SI throughout (rad, m, s); body-axis quantities are in the mechanization's RFU axes
//! (convert with [`body_to_rfu`] and [`body_sigmas_to_rfu`]), navigation-axis sigmas are given
//! north/east/down as a GNSS receiver reports them. The defaults are those of the `integrate`
//! example's configuration file (a tactical-grade IMU).

use nalgebra::Vector3;
use sins_model::frames::{BodyFrame, Vector};
use sins_model::units::{DEG, DEG_PER_H, DEG_PER_SQRT_H, MICRO_G, PPM};

use super::measurement::{MAX_POSITION_SIGMA_M, MAX_VELOCITY_SIGMA_MPS};
use super::recovery::RecoveryConfig;
use super::robust::RobustWeighting;
use super::states::{ActiveStates, StateBlock};
use crate::error::{Error, Result};

/// The largest initial sigma or Gauss-Markov sigma accepted per quantity (SI units): a larger
/// one says nothing more and its square would approach overflow in the covariance products.
pub const MAX_SIGMA: [(StateBlock, f64); 9] = [
    (StateBlock::Position, MAX_POSITION_SIGMA_M),
    (StateBlock::Velocity, MAX_VELOCITY_SIGMA_MPS),
    (StateBlock::Attitude, core::f64::consts::PI),
    (StateBlock::GyroBias, 1.0),
    (StateBlock::AccelBias, 100.0),
    (StateBlock::GyroScale, 1.0),
    (StateBlock::AccelScale, 1.0),
    (StateBlock::LeverArm, 1000.0),
    (StateBlock::TimeOffset, MAX_TIME_OFFSET_S),
];

/// The longest history accepted \[s\] ([`FilterConfig::history_s`]; at 1 kHz one-sample
/// updates, 60 000 states and their sigma records, 10 MB).
pub const MAX_HISTORY_S: f64 = 60.0;

/// The largest GNSS time offset accepted, and the largest sigma of its estimate \[s\].
pub const MAX_TIME_OFFSET_S: f64 = 10.0;
/// The largest random walk of the time offset accepted \[s/√s\].
pub const MAX_TIME_OFFSET_RANDOM_WALK: f64 = 1.0;

/// The GNSS time tags against the IMU's time base (docs/filter.md §8.21).
///
/// A fix tagged `t` is valid at IMU time `t + offset_s`: the filter applies it there. With
/// [`StateBlock::TimeOffset`] estimated, `offset_s` is the initial estimate (its sigma
/// [`InitialUncertainty::time_offset_s`]) and the filter refines it from the fixes in motion;
/// otherwise it is a fixed correction of every fix's time. A negative offset moves fixes back
/// (more latency: [`FilterConfig::history_s`] must cover it), a positive one forward (the fix is
/// held until the filter reaches it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GnssTimeOffset {
    /// The offset \[s\], within ±[`MAX_TIME_OFFSET_S`].
    pub offset_s: f64,
    /// The random walk of the true offset \[s/√s\] (0: a constant), when estimated.
    pub random_walk_s_per_sqrt_s: f64,
}

impl GnssTimeOffset {
    /// The spectral density of the offset's random walk \[s²/s\].
    pub fn psd(&self) -> f64 {
        self.random_walk_s_per_sqrt_s * self.random_walk_s_per_sqrt_s
    }
}

/// An offset in seconds (validated: finite, within ±[`MAX_TIME_OFFSET_S`]) in whole
/// nanoseconds, rounded to nearest.
pub(crate) fn offset_ns(offset_s: f64) -> i64 {
    sins_model::math::round(offset_s * 1e9) as i64
}

/// The largest gyro angle random walk accepted \[rad/√s\].
pub const MAX_GYRO_ARW: f64 = 1.0;
/// The largest accelerometer velocity random walk accepted \[m/s/√s\].
pub const MAX_ACCEL_VRW: f64 = 100.0;

/// The largest sigma accepted for the quantity of `block` (see [`MAX_SIGMA`]).
pub fn max_sigma(block: StateBlock) -> f64 {
    MAX_SIGMA
        .iter()
        .find(|(b, _)| *b == block)
        .map_or(f64::INFINITY, |(_, m)| *m)
}

/// How a sensor error evolves: a random constant or a first-order Gauss-Markov process.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ErrorProcess {
    /// Constant over the run, unknown: `ẋ = 0`, no process noise.
    RandomConstant,
    /// `ẋ = −x/τ + w`, `E[w w] = 2σ²/τ`: stationary standard deviation `sigma` (in the unit of
    /// the quantity) and correlation time `correlation_time_s`.
    GaussMarkov {
        /// Stationary standard deviation.
        sigma: f64,
        /// Correlation time τ \[s\].
        correlation_time_s: f64,
    },
}

impl ErrorProcess {
    /// `1/τ` (0 for a random constant) \[1/s\].
    #[inline]
    pub fn decay_rate(&self) -> f64 {
        match *self {
            ErrorProcess::RandomConstant => 0.0,
            ErrorProcess::GaussMarkov {
                correlation_time_s, ..
            } => 1.0 / correlation_time_s,
        }
    }

    /// The power spectral density of the driving noise, `2σ²/τ` (0 for a random constant).
    #[inline]
    pub fn driving_psd(&self) -> f64 {
        match *self {
            ErrorProcess::RandomConstant => 0.0,
            ErrorProcess::GaussMarkov {
                sigma,
                correlation_time_s,
            } => 2.0 * sigma * sigma / correlation_time_s,
        }
    }

    fn validate(&self, what: &'static str, max: f64) -> Result<()> {
        if let ErrorProcess::GaussMarkov {
            sigma,
            correlation_time_s,
        } = *self
        {
            if !(sigma.is_finite() && sigma >= 0.0 && sigma <= max) {
                return Err(Error::InvalidParameter {
                    what,
                    value: sigma,
                    reason: "Gauss-Markov sigma must be finite, >= 0 and within the largest sigma accepted",
                });
            }
            if !(correlation_time_s.is_finite() && correlation_time_s > 0.0) {
                return Err(Error::InvalidParameter {
                    what,
                    value: correlation_time_s,
                    reason: "Gauss-Markov correlation time must be finite and > 0",
                });
            }
        }
        Ok(())
    }
}

/// The stochastic model of the (compensated) IMU's residual errors.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ImuErrorModel {
    /// Gyro angle random walk \[rad/√s\].
    pub gyro_arw: f64,
    /// Accelerometer velocity random walk \[(m/s)/√s\].
    pub accel_vrw: f64,
    /// Gyro bias \[rad/s\].
    pub gyro_bias: ErrorProcess,
    /// Accelerometer bias \[m/s²\].
    pub accel_bias: ErrorProcess,
    /// Gyro scale-factor error \[1\].
    pub gyro_scale: ErrorProcess,
    /// Accelerometer scale-factor error \[1\].
    pub accel_scale: ErrorProcess,
}

impl Default for ImuErrorModel {
    /// ARW 0.003 °/√h, VRW 0.03 m/s/√h, biases Gauss-Markov 0.027 °/h and 15 µg with τ = 3600 s,
    /// scale factors random constants.
    fn default() -> Self {
        Self {
            gyro_arw: 0.003 * DEG_PER_SQRT_H,
            accel_vrw: 0.03 / 60.0,
            gyro_bias: ErrorProcess::GaussMarkov {
                sigma: 0.027 * DEG_PER_H,
                correlation_time_s: 3600.0,
            },
            accel_bias: ErrorProcess::GaussMarkov {
                sigma: 15.0 * MICRO_G,
                correlation_time_s: 3600.0,
            },
            gyro_scale: ErrorProcess::RandomConstant,
            accel_scale: ErrorProcess::RandomConstant,
        }
    }
}

/// One standard deviation of every state at the start.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct InitialUncertainty {
    /// Position \[m\], east, north, up (the navigation axes of the filter's outputs).
    pub position_enu_m: [f64; 3],
    /// Velocity \[m/s\], east, north, up.
    pub velocity_enu_mps: [f64; 3],
    /// Attitude \[rad\]: roll, pitch, heading (mapped onto φ at the initial attitude).
    pub attitude_rad: [f64; 3],
    /// Gyro bias \[rad/s\], RFU body axes.
    pub gyro_bias_rfu: [f64; 3],
    /// Accelerometer bias \[m/s²\], RFU.
    pub accel_bias_rfu: [f64; 3],
    /// Gyro scale factor \[1\], RFU.
    pub gyro_scale_rfu: [f64; 3],
    /// Accelerometer scale factor \[1\], RFU.
    pub accel_scale_rfu: [f64; 3],
    /// Lever arm \[m\], RFU (used when the lever arm is estimated).
    pub lever_arm_rfu_m: [f64; 3],
    /// GNSS time offset \[s\] (used when it is estimated, docs/filter.md §8.21).
    pub time_offset_s: f64,
}

impl Default for InitialUncertainty {
    /// Position 1, 1, 2 m; velocity 0.1 m/s; roll and pitch 0.1°, heading 1°; gyro bias 1 °/h;
    /// accelerometer bias 300 µg; scale factors 300 ppm; lever arm 0.1 m; time offset 0.1 s.
    fn default() -> Self {
        Self {
            position_enu_m: [1.0, 1.0, 2.0],
            velocity_enu_mps: [0.1; 3],
            attitude_rad: [0.1 * DEG, 0.1 * DEG, 1.0 * DEG],
            gyro_bias_rfu: [1.0 * DEG_PER_H; 3],
            accel_bias_rfu: [300.0 * MICRO_G; 3],
            gyro_scale_rfu: [300.0 * PPM; 3],
            accel_scale_rfu: [300.0 * PPM; 3],
            lever_arm_rfu_m: [0.1; 3],
            time_offset_s: 0.1,
        }
    }
}

/// Settings of [`super::GnssIns`] (see the module docs for units).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FilterConfig {
    /// The sensor-error model.
    pub imu: ImuErrorModel,
    /// The initial standard deviations.
    pub initial: InitialUncertainty,
    /// The GNSS antenna's position from the IMU \[m\], RFU body axes.
    pub lever_arm_rfu_m: Vector3<f64>,
    /// The estimated state blocks.
    pub states: ActiveStates,
    /// Innovation gate: an epoch whose normalised innovation squared exceeds the chi-square
    /// quantile with the tail probability of a `gating_sigma`-sigma normal deviate is rejected
    /// and counted. `None`: no gate.
    pub gating_sigma: Option<f64>,
    /// Time between covariance propagations \[ns\] (the transition matrix is accumulated over
    /// the samples in between). Measurements propagate to their own time in any case.
    pub covariance_interval_ns: i64,
    /// With smoothing, the longest time between two smoother epochs \[ns\] (outages are recorded
    /// at this interval; every measurement is an epoch as well). At least
    /// [`MIN_SMOOTHER_INTERVAL_NS`].
    pub smoother_interval_ns: i64,
    /// The robust weighting of GNSS components (docs/filter.md §8.11).
    pub robust: RobustWeighting,
    /// Recovery from a wrong state: resets, the unknown heading, gaps (docs/filter.md §8.12).
    pub recovery: RecoveryConfig,
    /// Scale the GNSS variances when their NIS shows them optimistic (docs/filter.md §8.11.1).
    pub adaptive_noise: bool,
    /// How far back measurements may refer and [`super::GnssIns::state_at`] may look \[s\]: the
    /// filter keeps the navigation states of this span (the latency a measurement may have
    /// when it reaches the filter). At most [`MAX_HISTORY_S`].
    pub history_s: f64,
    /// The GNSS time tags' offset from the IMU time base, fixed or estimated.
    pub gnss_time: GnssTimeOffset,
}

/// The shortest smoother interval accepted \[ns\] (1 ms: an epoch is about 16 KB, so shorter
/// intervals ask for gigabytes per hour without improving the smoothed solution).
pub const MIN_SMOOTHER_INTERVAL_NS: i64 = 1_000_000;

impl Default for FilterConfig {
    /// The defaults of the parts, no lever arm, 21 states (core and scale factors), a 5-sigma
    /// gate, covariance every 0.1 s, smoother epochs at least every 1 s, IGG-III weighting
    /// (3σ, 6σ), the default recovery, the adaptive GNSS noise scale on, 2 s of history.
    fn default() -> Self {
        Self {
            imu: ImuErrorModel::default(),
            initial: InitialUncertainty::default(),
            lever_arm_rfu_m: Vector3::zeros(),
            states: ActiveStates::core()
                .with(StateBlock::GyroScale, true)
                .with(StateBlock::AccelScale, true),
            gating_sigma: Some(5.0),
            covariance_interval_ns: 100_000_000,
            smoother_interval_ns: 1_000_000_000,
            robust: RobustWeighting::default(),
            recovery: RecoveryConfig::default(),
            adaptive_noise: true,
            history_s: 2.0,
            gnss_time: GnssTimeOffset::default(),
        }
    }
}

impl FilterConfig {
    /// The same configuration with a lever arm given in body frame `B`'s axes.
    pub fn with_lever_arm<B: BodyFrame>(mut self, lever_arm_m: Vector<B>) -> Self {
        self.lever_arm_rfu_m = body_to_rfu(&lever_arm_m);
        self
    }

    /// Checks every value.
    pub fn validate(&self) -> Result<()> {
        let positive = |what: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(Error::InvalidParameter {
                    what,
                    value,
                    reason: "must be finite and > 0",
                })
            }
        };
        let non_negative = |what: &'static str, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(Error::InvalidParameter {
                    what,
                    value,
                    reason: "must be finite and >= 0",
                })
            }
        };
        if !(self.history_s > 0.0 && self.history_s <= MAX_HISTORY_S) {
            return Err(Error::InvalidParameter {
                what: "history",
                value: self.history_s,
                reason: "must be > 0 s and at most 60 s",
            });
        }
        non_negative("gyro angle random walk", self.imu.gyro_arw)?;
        non_negative("accelerometer velocity random walk", self.imu.accel_vrw)?;
        for (what, v, max) in [
            ("gyro angle random walk", self.imu.gyro_arw, MAX_GYRO_ARW),
            (
                "accelerometer velocity random walk",
                self.imu.accel_vrw,
                MAX_ACCEL_VRW,
            ),
        ] {
            if v > max {
                return Err(Error::InvalidParameter {
                    what,
                    value: v,
                    reason: "beyond the largest noise accepted (1 rad/√s, 100 m/s/√s)",
                });
            }
        }
        self.imu
            .gyro_bias
            .validate("gyro bias process", max_sigma(StateBlock::GyroBias))?;
        self.imu.accel_bias.validate(
            "accelerometer bias process",
            max_sigma(StateBlock::AccelBias),
        )?;
        self.imu.gyro_scale.validate(
            "gyro scale-factor process",
            max_sigma(StateBlock::GyroScale),
        )?;
        self.imu.accel_scale.validate(
            "accelerometer scale-factor process",
            max_sigma(StateBlock::AccelScale),
        )?;
        let i = &self.initial;
        let groups: [(&'static str, &[f64], StateBlock); 9] = [
            (
                "initial position sigma",
                &i.position_enu_m,
                StateBlock::Position,
            ),
            (
                "initial velocity sigma",
                &i.velocity_enu_mps,
                StateBlock::Velocity,
            ),
            (
                "initial attitude sigma",
                &i.attitude_rad,
                StateBlock::Attitude,
            ),
            (
                "initial gyro bias sigma",
                &i.gyro_bias_rfu,
                StateBlock::GyroBias,
            ),
            (
                "initial accelerometer bias sigma",
                &i.accel_bias_rfu,
                StateBlock::AccelBias,
            ),
            (
                "initial gyro scale sigma",
                &i.gyro_scale_rfu,
                StateBlock::GyroScale,
            ),
            (
                "initial accelerometer scale sigma",
                &i.accel_scale_rfu,
                StateBlock::AccelScale,
            ),
            (
                "initial lever-arm sigma",
                &i.lever_arm_rfu_m,
                StateBlock::LeverArm,
            ),
            (
                "initial time-offset sigma",
                core::slice::from_ref(&i.time_offset_s),
                StateBlock::TimeOffset,
            ),
        ];
        for (what, values, block) in groups {
            if self.states.contains(block) {
                for &v in values {
                    positive(what, v)?;
                    if v > max_sigma(block) {
                        return Err(Error::InvalidParameter {
                            what,
                            value: v,
                            reason: "beyond the largest sigma accepted (docs/filter.md §8.15)",
                        });
                    }
                }
            }
        }
        let t = &self.gnss_time;
        if !(t.offset_s.is_finite() && t.offset_s.abs() <= MAX_TIME_OFFSET_S) {
            return Err(Error::InvalidParameter {
                what: "GNSS time offset",
                value: t.offset_s,
                reason: "must be finite and within 10 s",
            });
        }
        non_negative("GNSS time-offset random walk", t.random_walk_s_per_sqrt_s)?;
        if t.random_walk_s_per_sqrt_s > MAX_TIME_OFFSET_RANDOM_WALK {
            return Err(Error::InvalidParameter {
                what: "GNSS time-offset random walk",
                value: t.random_walk_s_per_sqrt_s,
                reason: "must be at most 1 s/√s",
            });
        }
        for (k, &v) in self.lever_arm_rfu_m.iter().enumerate() {
            if !(v.is_finite() && v.abs() <= 1000.0) {
                return Err(Error::InvalidParameter {
                    what: ["lever arm x", "lever arm y", "lever arm z"][k],
                    value: v,
                    reason: "must be finite and within 1000 m",
                });
            }
        }
        if let Some(g) = self.gating_sigma {
            positive("gating sigma", g)?;
        }
        positive("covariance interval", self.covariance_interval_ns as f64)?;
        positive("smoother interval", self.smoother_interval_ns as f64)?;
        if self.smoother_interval_ns < MIN_SMOOTHER_INTERVAL_NS {
            return Err(Error::InvalidParameter {
                what: "smoother interval",
                value: self.smoother_interval_ns as f64 * 1e-9,
                reason: "must be at least 0.001 s (each smoother epoch holds about 16 KB)",
            });
        }
        if let Err((what, value, reason)) = self.robust.validate() {
            return Err(Error::InvalidParameter {
                what,
                value,
                reason,
            });
        }
        if let Err((what, value, reason)) = self.recovery.validate() {
            return Err(Error::InvalidParameter {
                what,
                value,
                reason,
            });
        }
        if self.covariance_interval_ns > 10_000_000_000 {
            return Err(Error::InvalidParameter {
                what: "covariance interval",
                value: self.covariance_interval_ns as f64,
                reason: "must be at most 10 s (the second-order transition matrix)",
            });
        }
        Ok(())
    }
}

/// A body-axis vector of frame `B` in RFU axes.
pub fn body_to_rfu<B: BodyFrame>(v: &Vector<B>) -> Vector3<f64> {
    B::to_rfu(v.raw())
}

/// Per-axis quantities that change axes without a sign (standard deviations, scale-factor
/// errors) given in the body axes of frame `B`, in RFU order: `|P| x` for the signed permutation
/// `P` from `B` to RFU.
pub fn body_sigmas_to_rfu<B: BodyFrame>(values: [f64; 3]) -> [f64; 3] {
    unsigned_permutation(B::to_rfu, values)
}

/// Per-axis quantities in RFU order, in the body axes of frame `B` (the inverse of
/// [`body_sigmas_to_rfu`]).
pub fn rfu_sigmas_to_body<B: BodyFrame>(values: [f64; 3]) -> [f64; 3] {
    unsigned_permutation(B::from_rfu, values)
}

/// `|P| x` where `P` is the (signed permutation) matrix of `map`.
fn unsigned_permutation(map: fn(&Vector3<f64>) -> Vector3<f64>, x: [f64; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for i in 0..3 {
        let mut e = Vector3::zeros();
        e[i] = 1.0;
        let column = map(&e);
        for j in 0..3 {
            out[j] += column[j].abs() * x[i];
        }
    }
    out
}
