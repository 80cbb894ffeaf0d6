//! `CONFIG.json` of `integrate` (docs/filter.md §8.10): every key optional with its documented

use std::format;
use std::vec;
use std::vec::Vec;

use serde::Deserialize;
use sins_model::convention::permute_sigmas;
use sins_model::frames::BodyFrame;
use sins_model::units::{DEG, DEG_PER_H, DEG_PER_SQRT_H, MICRO_G, PPM, ns_to_s, s_to_ns};

use crate::error::{Error, Result};
use sins_nav::Error as NavError;
use sins_nav::filter::{
    ErrorProcess, FilterConfig, GnssTimeOffset, ImuErrorModel, InitialUncertainty, MAX_ACCEL_VRW,
    MAX_GYRO_ARW, MAX_RATE_SIGMA_RAD_S, MAX_TIME_OFFSET_RANDOM_WALK, MAX_TIME_OFFSET_S,
    MAX_VELOCITY_SIGMA_MPS, RecoveryConfig, RobustWeighting, StateBlock, body_sigmas_to_rfu,
    max_sigma,
};
use sins_nav::stationary::StationaryConfig;

/// The `imu` section of the configuration file (units in the key names).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImuSection {
    /// Gyro angle random walk \[°/√h\]. Default 0.003.
    pub arw_deg_per_sqrt_h: f64,
    /// Accelerometer velocity random walk \[m/s/√h\]. Default 0.03.
    pub vrw_mps_per_sqrt_h: f64,
    /// Gyro bias: Gauss-Markov sigma \[°/h\]. Default 0.027.
    pub gyro_bias_sigma_deg_per_h: f64,
    /// Gyro bias correlation time \[s\]; `null`: a random constant. Default 3600.
    pub gyro_bias_tau_s: Option<f64>,
    /// Accelerometer bias: Gauss-Markov sigma \[µg\]. Default 15.
    pub accel_bias_sigma_ug: f64,
    /// Accelerometer bias correlation time \[s\]; `null`: a random constant. Default 3600.
    pub accel_bias_tau_s: Option<f64>,
    /// Gyro scale factor: sigma \[ppm\] (the prior of a random constant, or the Gauss-Markov
    /// sigma with a correlation time). Default 300.
    pub gyro_scale_sigma_ppm: f64,
    /// Gyro scale-factor correlation time \[s\]. Default absent (random constant).
    pub gyro_scale_tau_s: Option<f64>,
    /// Accelerometer scale factor sigma \[ppm\]. Default 300.
    pub accel_scale_sigma_ppm: f64,
    /// Accelerometer scale-factor correlation time \[s\]. Default absent.
    pub accel_scale_tau_s: Option<f64>,
}

impl Default for ImuSection {
    /// The library's [`ImuErrorModel::default`] in the file's units; the sigma of a random
    /// constant is its prior, [`InitialUncertainty::default`]'s.
    fn default() -> Self {
        let model = ImuErrorModel::default();
        let prior = InitialUncertainty::default();
        let (gyro_bias, gyro_bias_tau_s) = sigma_and_tau(model.gyro_bias, prior.gyro_bias_rfu[0]);
        let (accel_bias, accel_bias_tau_s) =
            sigma_and_tau(model.accel_bias, prior.accel_bias_rfu[0]);
        let (gyro_scale, gyro_scale_tau_s) =
            sigma_and_tau(model.gyro_scale, prior.gyro_scale_rfu[0]);
        let (accel_scale, accel_scale_tau_s) =
            sigma_and_tau(model.accel_scale, prior.accel_scale_rfu[0]);
        Self {
            arw_deg_per_sqrt_h: model.gyro_arw / DEG_PER_SQRT_H,
            vrw_mps_per_sqrt_h: model.accel_vrw * 60.0,
            gyro_bias_sigma_deg_per_h: gyro_bias / DEG_PER_H,
            gyro_bias_tau_s,
            accel_bias_sigma_ug: accel_bias / MICRO_G,
            accel_bias_tau_s,
            gyro_scale_sigma_ppm: gyro_scale / PPM,
            gyro_scale_tau_s,
            accel_scale_sigma_ppm: accel_scale / PPM,
            accel_scale_tau_s,
        }
    }
}

/// The sigma and correlation time of a process (`None`: a random constant, whose sigma is
/// `prior`).
fn sigma_and_tau(process: ErrorProcess, prior: f64) -> (f64, Option<f64>) {
    match process {
        ErrorProcess::GaussMarkov {
            sigma,
            correlation_time_s,
        } => (sigma, Some(correlation_time_s)),
        ErrorProcess::RandomConstant => (prior, None),
    }
}

/// The `initial_sigma` section (navigation sigmas north/east/down and roll/pitch/heading,
/// sensor sigmas in the body axes of the convention).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialSigmaSection {
    /// Position \[m\], north, east, down. Default [1, 1, 2].
    pub position_m: [f64; 3],
    /// Velocity \[m/s\], north, east, down. Default [0.1, 0.1, 0.1].
    pub velocity_mps: [f64; 3],
    /// Roll, pitch, heading \[°\]. Default [0.1, 0.1, 1.0].
    pub attitude_deg: [f64; 3],
    /// Gyro bias \[°/h\]. Default [1, 1, 1].
    pub gyro_bias_deg_per_h: [f64; 3],
    /// Accelerometer bias \[µg\]. Default [300, 300, 300].
    pub accel_bias_ug: [f64; 3],
    /// Gyro scale factor \[ppm\]; default: the `imu` section's sigma.
    pub gyro_scale_ppm: Option<[f64; 3]>,
    /// Accelerometer scale factor \[ppm\]; default: the `imu` section's sigma.
    pub accel_scale_ppm: Option<[f64; 3]>,
    /// Lever arm \[m\] (when estimated). Default [0.1, 0.1, 0.1].
    pub lever_arm_m: [f64; 3],
    /// GNSS time offset \[s\] (when estimated). Default: the library's (0.1).
    pub time_offset_s: f64,
}

impl Default for InitialSigmaSection {
    /// The library's [`InitialUncertainty::default`] in the file's units and axes (its body-axis
    /// sigmas are the same on every axis, so the convention does not matter).
    fn default() -> Self {
        let u = InitialUncertainty::default();
        let scaled = |v: [f64; 3], unit: f64| v.map(|x| x / unit);
        Self {
            position_m: permute_sigmas(&u.position_enu_m),
            velocity_mps: permute_sigmas(&u.velocity_enu_mps),
            attitude_deg: scaled(u.attitude_rad, DEG),
            gyro_bias_deg_per_h: scaled(u.gyro_bias_rfu, DEG_PER_H),
            accel_bias_ug: scaled(u.accel_bias_rfu, MICRO_G),
            gyro_scale_ppm: None,
            accel_scale_ppm: None,
            lever_arm_m: u.lever_arm_rfu_m,
            time_offset_s: u.time_offset_s,
        }
    }
}

/// The optional non-holonomic constraint of a land vehicle (docs/filter.md §8.4.4).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct NonHolonomicSection {
    /// Lateral velocity noise \[m/s\].
    pub sigma_lateral_mps: f64,
    /// Vertical velocity noise \[m/s\].
    pub sigma_vertical_mps: f64,
    /// Time between applications \[s\].
    pub interval_s: f64,
    /// The IMU's roll, pitch and yaw in the vehicle's axes \[°\]; absent: estimated once from
    /// straight driving before the constraint is applied.
    #[serde(default)]
    pub mounting_rpy_deg: Option<[f64; 3]>,
    /// Applied only above this speed \[m/s\]. Default 2.
    #[serde(default = "default_nhc_min_speed")]
    pub min_speed_mps: f64,
    /// ... and below this yaw rate (a turn moves the IMU sideways about the rear axle) \[°/s\].
    /// Default 10.
    #[serde(default = "default_nhc_max_yaw_rate")]
    pub max_yaw_rate_deg_s: f64,
    /// Straight driving needed for the mounting estimate \[s\]. Default 20.
    #[serde(default = "default_nhc_estimate_s")]
    pub mounting_estimate_s: f64,
}

fn default_nhc_min_speed() -> f64 {
    2.0
}
fn default_nhc_max_yaw_rate() -> f64 {
    10.0
}
fn default_nhc_estimate_s() -> f64 {
    20.0
}

/// Zero-velocity and zero-angular-rate updates (docs/filter.md §8.16): detected from the IMU,
/// and/or at given times.
#[derive(Clone, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ZeroVelocitySection {
    /// Detect rest from the IMU ([`stationary`](sins_nav::stationary)). Default true.
    pub detect: bool,
    /// The detector's window \[s\]. Default 0.5.
    pub window_s: f64,
    /// Largest variation of the specific force at rest \[m/s²\]. Default 0.1.
    pub accel_std_mps2: f64,
    /// Largest variation of the angular rate at rest \[°/s\]. Default 0.3.
    pub gyro_std_deg_s: f64,
    /// Largest mean angular rate at rest \[°/s\]. Default 2.
    pub max_mean_rate_deg_s: f64,
    /// Largest difference of the mean specific force from gravity \[m/s²\]. Default 0.5.
    pub max_gravity_error_mps2: f64,
    /// Applied only while the filter's own speed is below this \[m/s\] (an IMU alone cannot
    /// tell rest from smooth cruising). Default 0.5.
    pub max_speed_mps: f64,
    /// Zero-velocity noise \[m/s\]. Default 0.02.
    pub sigma_mps: f64,
    /// Zero-angular-rate noise of the window's mean rate \[°/s\]. Default 0.05.
    pub rate_sigma_deg_s: f64,
    /// Time between updates while at rest \[s\]. Default 0.5.
    pub interval_s: f64,
    /// Times known to be at rest, `[start, end]` \[s\] (applied whatever the detector says).
    pub intervals: Vec<[f64; 2]>,
}

impl Default for ZeroVelocitySection {
    fn default() -> Self {
        let d = StationaryConfig::default();
        Self {
            detect: true,
            window_s: d.window_s,
            accel_std_mps2: d.accel_std_mps2,
            gyro_std_deg_s: d.gyro_std_rad_s / DEG,
            max_mean_rate_deg_s: d.max_mean_rate_rad_s / DEG,
            max_gravity_error_mps2: d.max_gravity_error_mps2,
            max_speed_mps: 0.5,
            sigma_mps: 0.02,
            rate_sigma_deg_s: 0.05,
            interval_s: 0.5,
            intervals: Vec::new(),
        }
    }
}

impl ZeroVelocitySection {
    /// The detector's thresholds.
    pub fn detector(&self) -> StationaryConfig {
        StationaryConfig {
            window_s: self.window_s,
            accel_std_mps2: self.accel_std_mps2,
            gyro_std_rad_s: self.gyro_std_deg_s * DEG,
            max_mean_rate_rad_s: self.max_mean_rate_deg_s * DEG,
            max_gravity_error_mps2: self.max_gravity_error_mps2,
        }
    }
}

/// The recovery settings (docs/filter.md §8.12), in the units of their names; defaults are the
/// library's [`RecoveryConfig::default`].
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecoverySection {
    /// Reset after fixes are rejected this long \[s\]; `null`: never.
    pub reset_after_s: Option<f64>,
    /// ... and this many in a row.
    pub reset_after_epochs: u32,
    /// The heading is aligned in motion once the GNSS track fixes it to
    /// `alignment_sigma_deg`, or above this GNSS speed \[m/s\].
    pub alignment_speed_mps: f64,
    /// \[°\].
    pub alignment_sigma_deg: f64,
    /// A heading sigma above this is treated as unknown \[°\].
    pub max_linear_heading_sigma_deg: f64,
    /// A bridged gap's unseen motion: jerk \[m/s³\].
    pub gap_jerk_mps3: f64,
    /// ... and angular acceleration \[°/s²\].
    pub gap_angular_acceleration_deg_s2: f64,
}

impl Default for RecoverySection {
    fn default() -> Self {
        let r = RecoveryConfig::default();
        Self {
            reset_after_s: r.reset_after_s,
            reset_after_epochs: r.reset_after_epochs,
            alignment_speed_mps: r.alignment_speed_mps,
            alignment_sigma_deg: r.alignment_sigma_rad / DEG,
            max_linear_heading_sigma_deg: r.max_linear_heading_sigma_rad / DEG,
            gap_jerk_mps3: r.gap_jerk_mps3,
            gap_angular_acceleration_deg_s2: r.gap_angular_acceleration_rad_s2 / DEG,
        }
    }
}

impl RecoverySection {
    /// The library's settings.
    pub fn config(&self) -> RecoveryConfig {
        RecoveryConfig {
            reset_after_s: self.reset_after_s,
            reset_after_epochs: self.reset_after_epochs,
            alignment_speed_mps: self.alignment_speed_mps,
            alignment_sigma_rad: self.alignment_sigma_deg * DEG,
            max_linear_heading_sigma_rad: self.max_linear_heading_sigma_deg * DEG,
            gap_jerk_mps3: self.gap_jerk_mps3,
            gap_angular_acceleration_rad_s2: self.gap_angular_acceleration_deg_s2 * DEG,
        }
    }
}

/// The integration configuration file (`CONFIG.json`; see the module docs).
///
/// `CONFIG.json` of `integrate` (docs/filter.md §8.10): every key optional with its documented
/// default, an unknown key an error naming it, every value checked against its range with the
/// key named.
#[derive(Clone, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConfigFile {
    /// The sensor-error model.
    pub imu: ImuSection,
    /// The initial sigmas.
    pub initial_sigma: InitialSigmaSection,
    /// Antenna position from the IMU \[m\], body axes of the convention. Default [0, 0, 0].
    pub lever_arm_m: [f64; 3],
    /// Estimate the six scale-factor states. Default true.
    pub estimate_scale_factors: bool,
    /// Estimate the lever arm. Default false.
    pub estimate_lever_arm: bool,
    /// The innovation gate in sigmas; `null`: none. Default 5.
    pub gating_sigma: Option<f64>,
    /// Time between covariance propagations \[s\]. Default 0.1.
    pub covariance_interval_s: f64,
    /// Longest time between smoother epochs \[s\]. Default 1.
    pub smoother_interval_s: f64,
    /// The non-holonomic constraint; absent: not applied.
    pub non_holonomic: Option<NonHolonomicSection>,
    /// Zero-velocity and zero-angular-rate updates; `null`: none. Default: detected.
    pub zero_velocity: Option<ZeroVelocitySection>,
    /// The robust weighting of GNSS components: `"none"`, `{"huber": {"k": K}}` or
    /// `{"igg3": {"k0": K0, "k1": K1}}` (in sigmas). Default IGG-III (3, 6).
    pub robust: RobustWeighting,
    /// Resets, the unknown heading and gaps.
    pub recovery: RecoverySection,
    /// Scale the GNSS variances when their NIS shows them optimistic. Default true.
    pub adaptive_gnss_noise: bool,
    /// How far back a fix may refer (its latency) \[s\]. Default 2.
    pub history_s: f64,
    /// The GNSS time tags' offset: a fix tagged `t` is valid at IMU time `t +` this \[s\].
    /// Default 0.
    pub gnss_time_offset_s: f64,
    /// Estimate the time offset as a state (docs/filter.md §8.21). Default false.
    pub estimate_time_offset: bool,
    /// The random walk of the time offset when estimated \[s/√s\]. Default 0 (a constant).
    pub time_offset_random_walk_s_per_sqrt_s: f64,
}

impl Default for ConfigFile {
    /// The library's [`FilterConfig::default`] in the file's units (nothing repeated here), the
    /// zero-velocity updates on, the non-holonomic constraint off.
    fn default() -> Self {
        let f = FilterConfig::default();
        Self {
            imu: ImuSection::default(),
            initial_sigma: InitialSigmaSection::default(),
            lever_arm_m: f.lever_arm_rfu_m.into(),
            estimate_scale_factors: f.states.contains(StateBlock::GyroScale),
            estimate_lever_arm: f.states.contains(StateBlock::LeverArm),
            gating_sigma: f.gating_sigma,
            covariance_interval_s: ns_to_s(f.covariance_interval_ns),
            smoother_interval_s: ns_to_s(f.smoother_interval_ns),
            non_holonomic: None,
            zero_velocity: Some(ZeroVelocitySection::default()),
            robust: f.robust,
            recovery: RecoverySection::default(),
            adaptive_gnss_noise: f.adaptive_noise,
            history_s: f.history_s,
            gnss_time_offset_s: f.gnss_time.offset_s,
            estimate_time_offset: f.states.contains(StateBlock::TimeOffset),
            time_offset_random_walk_s_per_sqrt_s: f.gnss_time.random_walk_s_per_sqrt_s,
        }
    }
}

impl ConfigFile {
    /// Parses `CONFIG.json` text; errors name `source_name`, the line and the key.
    pub fn from_json(text: &str, source_name: &str) -> Result<Self> {
        crate::text::parse_json(text, source_name)
    }

    /// Reads a `CONFIG.json` file.
    pub fn read(path: impl AsRef<std::path::Path>) -> Result<Self> {
        crate::text::read_json(path.as_ref())
    }

    /// Refuses any value out of its range, naming its key (`initial_sigma.position_m`, …).
    pub fn validate_keys(&self) -> Result<()> {
        let i = &self.imu;
        let s = &self.initial_sigma;
        // (key, value, smallest, largest, smallest allowed itself)
        let mut checks: Vec<(&'static str, f64, f64, f64, bool)> = vec![
            (
                "history_s",
                self.history_s,
                0.0,
                sins_nav::filter::MAX_HISTORY_S,
                false,
            ),
            (
                "imu.arw_deg_per_sqrt_h",
                i.arw_deg_per_sqrt_h,
                0.0,
                MAX_GYRO_ARW / DEG_PER_SQRT_H,
                true,
            ),
            (
                "imu.vrw_mps_per_sqrt_h",
                i.vrw_mps_per_sqrt_h,
                0.0,
                MAX_ACCEL_VRW * 60.0,
                true,
            ),
            (
                "imu.gyro_bias_sigma_deg_per_h",
                i.gyro_bias_sigma_deg_per_h,
                0.0,
                max_sigma(StateBlock::GyroBias) / DEG_PER_H,
                true,
            ),
            (
                "imu.accel_bias_sigma_ug",
                i.accel_bias_sigma_ug,
                0.0,
                max_sigma(StateBlock::AccelBias) / MICRO_G,
                true,
            ),
            (
                "imu.gyro_scale_sigma_ppm",
                i.gyro_scale_sigma_ppm,
                0.0,
                max_sigma(StateBlock::GyroScale) / PPM,
                true,
            ),
            (
                "imu.accel_scale_sigma_ppm",
                i.accel_scale_sigma_ppm,
                0.0,
                max_sigma(StateBlock::AccelScale) / PPM,
                true,
            ),
            (
                "covariance_interval_s",
                self.covariance_interval_s,
                0.0,
                10.0,
                false,
            ),
            (
                "smoother_interval_s",
                self.smoother_interval_s,
                1e-3,
                1e6,
                true,
            ),
        ];
        for (key, tau) in [
            ("imu.gyro_bias_tau_s", i.gyro_bias_tau_s),
            ("imu.accel_bias_tau_s", i.accel_bias_tau_s),
            ("imu.gyro_scale_tau_s", i.gyro_scale_tau_s),
            ("imu.accel_scale_tau_s", i.accel_scale_tau_s),
        ] {
            if let Some(t) = tau {
                checks.push((key, t, 0.0, 1e12, false));
            }
        }
        let triple = |checks: &mut Vec<_>, key: &'static str, v: [f64; 3], max: f64| {
            for x in v {
                checks.push((key, x, 0.0, max, false));
            }
        };
        triple(
            &mut checks,
            "initial_sigma.position_m",
            s.position_m,
            max_sigma(StateBlock::Position),
        );
        triple(
            &mut checks,
            "initial_sigma.velocity_mps",
            s.velocity_mps,
            max_sigma(StateBlock::Velocity),
        );
        triple(
            &mut checks,
            "initial_sigma.attitude_deg",
            s.attitude_deg,
            max_sigma(StateBlock::Attitude) / DEG,
        );
        triple(
            &mut checks,
            "initial_sigma.gyro_bias_deg_per_h",
            s.gyro_bias_deg_per_h,
            max_sigma(StateBlock::GyroBias) / DEG_PER_H,
        );
        triple(
            &mut checks,
            "initial_sigma.accel_bias_ug",
            s.accel_bias_ug,
            max_sigma(StateBlock::AccelBias) / MICRO_G,
        );
        if let Some(v) = s.gyro_scale_ppm {
            triple(
                &mut checks,
                "initial_sigma.gyro_scale_ppm",
                v,
                max_sigma(StateBlock::GyroScale) / PPM,
            );
        }
        if let Some(v) = s.accel_scale_ppm {
            triple(
                &mut checks,
                "initial_sigma.accel_scale_ppm",
                v,
                max_sigma(StateBlock::AccelScale) / PPM,
            );
        }
        triple(
            &mut checks,
            "initial_sigma.lever_arm_m",
            s.lever_arm_m,
            max_sigma(StateBlock::LeverArm),
        );
        checks.push((
            "gnss_time_offset_s",
            self.gnss_time_offset_s.abs(),
            0.0,
            MAX_TIME_OFFSET_S,
            true,
        ));
        checks.push((
            "time_offset_random_walk_s_per_sqrt_s",
            self.time_offset_random_walk_s_per_sqrt_s,
            0.0,
            MAX_TIME_OFFSET_RANDOM_WALK,
            true,
        ));
        if self.estimate_time_offset {
            checks.push((
                "initial_sigma.time_offset_s",
                s.time_offset_s,
                0.0,
                max_sigma(StateBlock::TimeOffset),
                false,
            ));
        }
        for x in self.lever_arm_m {
            checks.push((
                "lever_arm_m",
                x.abs(),
                0.0,
                max_sigma(StateBlock::LeverArm),
                true,
            ));
        }
        if let Some(g) = self.gating_sigma {
            checks.push(("gating_sigma", g, 0.0, 1000.0, false));
        }
        if let Some(n) = &self.non_holonomic {
            checks.push((
                "non_holonomic.sigma_lateral_mps",
                n.sigma_lateral_mps,
                0.0,
                MAX_VELOCITY_SIGMA_MPS,
                false,
            ));
            checks.push((
                "non_holonomic.sigma_vertical_mps",
                n.sigma_vertical_mps,
                0.0,
                MAX_VELOCITY_SIGMA_MPS,
                false,
            ));
            checks.push(("non_holonomic.interval_s", n.interval_s, 0.0, 1e6, false));
            checks.push((
                "non_holonomic.min_speed_mps",
                n.min_speed_mps,
                0.0,
                1e4,
                true,
            ));
            checks.push((
                "non_holonomic.max_yaw_rate_deg_s",
                n.max_yaw_rate_deg_s,
                0.0,
                1e4,
                false,
            ));
            checks.push((
                "non_holonomic.mounting_estimate_s",
                n.mounting_estimate_s,
                0.0,
                1e6,
                false,
            ));
            if let Some(m) = n.mounting_rpy_deg {
                for x in m {
                    checks.push(("non_holonomic.mounting_rpy_deg", x.abs(), 0.0, 180.0, true));
                }
            }
        }
        if let Some(z) = &self.zero_velocity {
            checks.push(("zero_velocity.window_s", z.window_s, 0.0, 10.0, false));
            checks.push((
                "zero_velocity.accel_std_mps2",
                z.accel_std_mps2,
                0.0,
                100.0,
                false,
            ));
            checks.push((
                "zero_velocity.gyro_std_deg_s",
                z.gyro_std_deg_s,
                0.0,
                1000.0,
                false,
            ));
            checks.push((
                "zero_velocity.max_mean_rate_deg_s",
                z.max_mean_rate_deg_s,
                0.0,
                1000.0,
                false,
            ));
            checks.push((
                "zero_velocity.max_gravity_error_mps2",
                z.max_gravity_error_mps2,
                0.0,
                100.0,
                false,
            ));
            checks.push((
                "zero_velocity.max_speed_mps",
                z.max_speed_mps,
                0.0,
                1e4,
                false,
            ));
            checks.push((
                "zero_velocity.sigma_mps",
                z.sigma_mps,
                0.0,
                MAX_VELOCITY_SIGMA_MPS,
                false,
            ));
            checks.push((
                "zero_velocity.rate_sigma_deg_s",
                z.rate_sigma_deg_s,
                0.0,
                MAX_RATE_SIGMA_RAD_S / DEG,
                false,
            ));
            checks.push(("zero_velocity.interval_s", z.interval_s, 0.0, 1e6, false));
            for iv in &z.intervals {
                for x in iv {
                    checks.push(("zero_velocity.intervals", *x, -1e12, 1e12, true));
                }
                if !(iv[1] >= iv[0]) {
                    return Err(Error::from(NavError::InvalidParameter {
                        what: "CONFIG.json key `zero_velocity.intervals`",
                        value: iv[1],
                        reason: "each interval is [start, end] with end >= start",
                    }));
                }
            }
        }
        let r = &self.recovery;
        if let Some(t) = r.reset_after_s {
            checks.push(("recovery.reset_after_s", t, 0.0, 1e9, true));
        }
        checks.push((
            "recovery.alignment_speed_mps",
            r.alignment_speed_mps,
            0.0,
            1e4,
            false,
        ));
        checks.push((
            "recovery.alignment_sigma_deg",
            r.alignment_sigma_deg,
            0.0,
            180.0,
            false,
        ));
        checks.push((
            "recovery.max_linear_heading_sigma_deg",
            r.max_linear_heading_sigma_deg,
            0.0,
            180.0,
            false,
        ));
        checks.push(("recovery.gap_jerk_mps3", r.gap_jerk_mps3, 0.0, 1e6, true));
        checks.push((
            "recovery.gap_angular_acceleration_deg_s2",
            r.gap_angular_acceleration_deg_s2,
            0.0,
            1e6,
            true,
        ));
        for (key, value, min, max, min_ok) in checks {
            let above = if min_ok { value >= min } else { value > min };
            if !(value.is_finite() && above && value <= max) {
                return Err(Error::InvalidConfig {
                    key,
                    value,
                    range: format!("{}{min}, {max}]", if min_ok { "[" } else { "(" }),
                });
            }
        }
        Ok(())
    }

    /// The filter configuration, body-axis values read in the axes of body frame `B`.
    pub fn filter_config<B: BodyFrame>(&self) -> Result<FilterConfig> {
        self.validate_keys()?;
        let process = |sigma: f64, tau: Option<f64>| match tau {
            Some(t) => ErrorProcess::GaussMarkov {
                sigma,
                correlation_time_s: t,
            },
            None => ErrorProcess::RandomConstant,
        };
        let i = &self.imu;
        let s = &self.initial_sigma;
        let scaled = |v: [f64; 3], unit: f64| [v[0] * unit, v[1] * unit, v[2] * unit];
        let body = |v: [f64; 3], unit: f64| body_sigmas_to_rfu::<B>(scaled(v, unit));
        let states = sins_nav::filter::ActiveStates::core()
            .with(StateBlock::GyroScale, self.estimate_scale_factors)
            .with(StateBlock::AccelScale, self.estimate_scale_factors)
            .with(StateBlock::LeverArm, self.estimate_lever_arm)
            .with(StateBlock::TimeOffset, self.estimate_time_offset);
        let interval = |what: &'static str, seconds: f64| -> Result<i64> {
            s_to_ns(seconds)
                .filter(|&ns| ns > 0)
                .ok_or(Error::from(NavError::InvalidParameter {
                    what,
                    value: seconds,
                    reason: "must be a positive time in seconds",
                }))
        };
        let config = FilterConfig {
            imu: ImuErrorModel {
                gyro_arw: i.arw_deg_per_sqrt_h * DEG_PER_SQRT_H,
                accel_vrw: i.vrw_mps_per_sqrt_h / 60.0,
                gyro_bias: process(i.gyro_bias_sigma_deg_per_h * DEG_PER_H, i.gyro_bias_tau_s),
                accel_bias: process(i.accel_bias_sigma_ug * MICRO_G, i.accel_bias_tau_s),
                gyro_scale: process(i.gyro_scale_sigma_ppm * PPM, i.gyro_scale_tau_s),
                accel_scale: process(i.accel_scale_sigma_ppm * PPM, i.accel_scale_tau_s),
            },
            initial: InitialUncertainty {
                position_enu_m: permute_sigmas(&s.position_m),
                velocity_enu_mps: permute_sigmas(&s.velocity_mps),
                attitude_rad: scaled(s.attitude_deg, DEG),
                gyro_bias_rfu: body(s.gyro_bias_deg_per_h, DEG_PER_H),
                accel_bias_rfu: body(s.accel_bias_ug, MICRO_G),
                gyro_scale_rfu: body(s.gyro_scale_ppm.unwrap_or([i.gyro_scale_sigma_ppm; 3]), PPM),
                accel_scale_rfu: body(
                    s.accel_scale_ppm.unwrap_or([i.accel_scale_sigma_ppm; 3]),
                    PPM,
                ),
                lever_arm_rfu_m: body(s.lever_arm_m, 1.0),
                time_offset_s: s.time_offset_s,
            },
            lever_arm_rfu_m: B::to_rfu(&self.lever_arm_m.into()),
            states,
            gating_sigma: self.gating_sigma,
            covariance_interval_ns: interval("covariance interval", self.covariance_interval_s)?,
            smoother_interval_ns: interval("smoother interval", self.smoother_interval_s)?,
            robust: self.robust,
            recovery: self.recovery.config(),
            adaptive_noise: self.adaptive_gnss_noise,
            history_s: self.history_s,
            gnss_time: GnssTimeOffset {
                offset_s: self.gnss_time_offset_s,
                random_walk_s_per_sqrt_s: self.time_offset_random_walk_s_per_sqrt_s,
            },
        };
        config.validate()?;
        Ok(config)
    }
}
