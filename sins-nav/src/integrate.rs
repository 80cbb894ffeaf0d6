//! GNSS/INS integration of recorded logs: the engine and file formats of the `integrate`
//! example (docs/filter.md §8.10).
//!
//! * IMU: the increments CSV and `INIT.json` exactly as for [`crate::replay`] (body axes and
//!   velocity axes of the chosen convention; the first row is not integrated).
//! * GNSS ([`read_gnss_csv`]): `time,lat_deg,lon_deg,h_m,sigma_n_m,sigma_e_m,sigma_d_m`,
//!   optionally followed by `vn_mps,ve_mps,vd_mps,sigma_vn_mps,sigma_ve_mps,sigma_vd_mps`;
//!   sigmas always north/east/down; rows in strictly increasing time; a gap in the rows is an
//!   outage. Every malformed value is an error naming the file, the line and the column.
//! * Configuration ([`ConfigFile`]): every key optional with the documented default, an
//!   unknown key an error naming it.
//! * Output: the trajectory (`navigate`'s columns, then
//!   `sigma_p1_m,sigma_p2_m,sigma_p3_m,sigma_v1_mps,sigma_v2_mps,sigma_v3_mps,sigma_roll_deg,
//!   sigma_pitch_deg,sigma_heading_deg`, axes of the convention) one row per navigation update,
//!   forward or smoothed; and the sensor-error states ([`STATES_COLUMNS`]) one row per GNSS
//!   epoch. Every float in its shortest round-trip form.

use std::io::Write;
use std::string::{String, ToString};
use std::vec::Vec;

use serde::Deserialize;
use sins_model::frames::BodyFrame;
use sins_model::io::csv::{parse_seconds_to_ns, push_f64, push_ns_as_seconds};
use sins_model::io::csv_stream::{BackgroundRows, IncrementCsvStream};
use sins_model::io::excerpt;
use sins_model::units::{DEG, DEG_PER_H, DEG_PER_SQRT_H, MICRO_G, PPM, s_to_ns};
use sins_model::{BodySample, EnuRfu, IncrementSample, LocalLevel, NedFrd};

use crate::config::Config;
use crate::earth::Earth;
use crate::error::{Error, Result};
use crate::filter::{
    ErrorProcess, FilterConfig, GnssEpoch, GnssIns, GnssVelocity, ImuErrorModel,
    InitialUncertainty, NavSigmas, SensorErrors, StateBlock, body_sigmas_to_rfu,
};
use crate::navigator::Navigator;
use crate::replay::{Frame, InitialConditions, push_trajectory_row};
use crate::state::MAX_LATITUDE_RAD;

/// The required GNSS columns, in order.
pub const GNSS_COLUMNS: [&str; 7] = [
    "time",
    "lat_deg",
    "lon_deg",
    "h_m",
    "sigma_n_m",
    "sigma_e_m",
    "sigma_d_m",
];
/// The optional velocity columns, after the required ones.
pub const GNSS_VELOCITY_COLUMNS: [&str; 6] = [
    "vn_mps",
    "ve_mps",
    "vd_mps",
    "sigma_vn_mps",
    "sigma_ve_mps",
    "sigma_vd_mps",
];
/// The sigma columns appended to the trajectory.
pub const SIGMA_COLUMNS: &str = "sigma_p1_m,sigma_p2_m,sigma_p3_m,sigma_v1_mps,sigma_v2_mps,sigma_v3_mps,sigma_roll_deg,sigma_pitch_deg,sigma_heading_deg";
/// The sensor-error states file header.
pub const STATES_COLUMNS: &str = "time,bg1_deg_per_h,bg2_deg_per_h,bg3_deg_per_h,ba1_ug,ba2_ug,ba3_ug,sg1_ppm,sg2_ppm,sg3_ppm,sa1_ppm,sa2_ppm,sa3_ppm,sigma_bg1_deg_per_h,sigma_bg2_deg_per_h,sigma_bg3_deg_per_h,sigma_ba1_ug,sigma_ba2_ug,sigma_ba3_ug,sigma_sg1_ppm,sigma_sg2_ppm,sigma_sg3_ppm,sigma_sa1_ppm,sigma_sa2_ppm,sigma_sa3_ppm";

/// The GNSS fixes of a file, with the line of each.
#[derive(Clone, Debug, PartialEq)]
pub struct GnssFile {
    /// The file name (for errors).
    pub source_name: String,
    /// The fixes, in time order.
    pub epochs: Vec<GnssEpoch>,
    /// The 1-based line of each fix.
    pub lines: Vec<usize>,
}

fn parse_error(source_name: &str, line: usize, message: String) -> Error {
    Error::Model(sins_model::Error::Parse {
        source_name: source_name.to_string(),
        line,
        message,
    })
}

/// Reads a GNSS CSV file (see the module docs).
pub fn read_gnss_csv(path: impl AsRef<std::path::Path>) -> Result<GnssFile> {
    let path = path.as_ref();
    let text = std::fs::read(path).map_err(|source| {
        Error::Model(sins_model::Error::Io {
            path: path.display().to_string(),
            source,
        })
    })?;
    parse_gnss_csv(&text, &path.display().to_string())
}

/// Parses GNSS CSV text; errors name `source_name`, the line and the column.
pub fn parse_gnss_csv(bytes: &[u8], source_name: &str) -> Result<GnssFile> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        parse_error(source_name, line, "not UTF-8 text".into())
    })?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((header_line, header)) = lines.next() else {
        return Err(parse_error(source_name, 1, "empty file: no header".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let with_velocity = names.len() > GNSS_COLUMNS.len();
    let expected: Vec<&str> = if with_velocity {
        GNSS_COLUMNS
            .iter()
            .chain(GNSS_VELOCITY_COLUMNS.iter())
            .copied()
            .collect()
    } else {
        GNSS_COLUMNS.to_vec()
    };
    for (k, want) in expected.iter().enumerate() {
        match names.get(k) {
            Some(got) if got == want => {}
            Some(got) => {
                return Err(parse_error(
                    source_name,
                    header_line,
                    format!("column {} is {}, expected `{want}`", k + 1, excerpt(got)),
                ));
            }
            None => {
                return Err(parse_error(
                    source_name,
                    header_line,
                    format!("missing column `{want}`"),
                ));
            }
        }
    }
    if names.len() > expected.len() {
        return Err(parse_error(
            source_name,
            header_line,
            format!(
                "unexpected column {} ({}): the columns are the seven required ones, optionally followed by the six velocity ones",
                expected.len() + 1,
                excerpt(names[expected.len()])
            ),
        ));
    }
    let mut out = GnssFile {
        source_name: source_name.to_string(),
        epochs: Vec::new(),
        lines: Vec::new(),
    };
    let mut previous: Option<i64> = None;
    for (line, row) in lines {
        let count = row.split(',').count();
        if count != expected.len() {
            let what = if count < expected.len() {
                format!("missing field `{}`", expected[count])
            } else {
                "extra fields".to_string()
            };
            return Err(parse_error(
                source_name,
                line,
                format!("{count} fields, expected {} ({what})", expected.len()),
            ));
        }
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        let time_ns = parse_seconds_to_ns(fields[0]).ok_or_else(|| {
            parse_error(
                source_name,
                line,
                format!(
                    "field `time`: not a time in seconds: {}",
                    excerpt(fields[0])
                ),
            )
        })?;
        let mut values = [0.0; 13];
        for k in 1..expected.len() {
            let v: f64 = fields[k].parse().map_err(|_| {
                parse_error(
                    source_name,
                    line,
                    format!(
                        "field `{}`: not a number: {}",
                        expected[k],
                        excerpt(fields[k])
                    ),
                )
            })?;
            if !v.is_finite() {
                return Err(parse_error(
                    source_name,
                    line,
                    format!("field `{}`: not finite ({v})", expected[k]),
                ));
            }
            let is_sigma = expected[k].starts_with("sigma_");
            if is_sigma && !(v > 0.0) {
                return Err(parse_error(
                    source_name,
                    line,
                    format!("field `{}`: a sigma must be > 0, got {v}", expected[k]),
                ));
            }
            values[k] = v;
        }
        if values[1].abs() > MAX_LATITUDE_RAD / DEG {
            return Err(parse_error(
                source_name,
                line,
                format!("field `lat_deg`: {} is beyond ±89.5°", values[1]),
            ));
        }
        if let Some(p) = previous
            && time_ns <= p
        {
            return Err(Error::Model(sins_model::Error::NonIncreasingTime {
                source_name: source_name.to_string(),
                line,
                previous_ns: p,
                time_ns,
            }));
        }
        previous = Some(time_ns);
        out.epochs.push(GnssEpoch {
            time_ns,
            lat_rad: values[1] * DEG,
            lon_rad: values[2] * DEG,
            height_m: values[3],
            sigma_ned_m: [values[4], values[5], values[6]],
            velocity: with_velocity.then(|| GnssVelocity {
                ned_mps: [values[7], values[8], values[9]],
                sigma_ned_mps: [values[10], values[11], values[12]],
            }),
        });
        out.lines.push(line);
    }
    if out.epochs.is_empty() {
        return Err(parse_error(
            source_name,
            header_line,
            "no GNSS rows after the header".into(),
        ));
    }
    Ok(out)
}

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
    fn default() -> Self {
        Self {
            arw_deg_per_sqrt_h: 0.003,
            vrw_mps_per_sqrt_h: 0.03,
            gyro_bias_sigma_deg_per_h: 0.027,
            gyro_bias_tau_s: Some(3600.0),
            accel_bias_sigma_ug: 15.0,
            accel_bias_tau_s: Some(3600.0),
            gyro_scale_sigma_ppm: 300.0,
            gyro_scale_tau_s: None,
            accel_scale_sigma_ppm: 300.0,
            accel_scale_tau_s: None,
        }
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
}

impl Default for InitialSigmaSection {
    fn default() -> Self {
        Self {
            position_m: [1.0, 1.0, 2.0],
            velocity_mps: [0.1; 3],
            attitude_deg: [0.1, 0.1, 1.0],
            gyro_bias_deg_per_h: [1.0; 3],
            accel_bias_ug: [300.0; 3],
            gyro_scale_ppm: None,
            accel_scale_ppm: None,
            lever_arm_m: [0.1; 3],
        }
    }
}

/// The optional non-holonomic constraint of a land vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct NonHolonomicSection {
    /// Lateral velocity noise \[m/s\].
    pub sigma_lateral_mps: f64,
    /// Vertical velocity noise \[m/s\].
    pub sigma_vertical_mps: f64,
    /// Time between applications \[s\].
    pub interval_s: f64,
}

/// The integration configuration file (`CONFIG.json`; see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, serde::Serialize)]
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
}

impl Default for ConfigFile {
    fn default() -> Self {
        Self {
            imu: ImuSection::default(),
            initial_sigma: InitialSigmaSection::default(),
            lever_arm_m: [0.0; 3],
            estimate_scale_factors: true,
            estimate_lever_arm: false,
            gating_sigma: Some(5.0),
            covariance_interval_s: 0.1,
            smoother_interval_s: 1.0,
            non_holonomic: None,
        }
    }
}

impl ConfigFile {
    /// Parses `CONFIG.json` text; errors name `source_name`, the line and the key.
    pub fn from_json(text: &str, source_name: &str) -> Result<Self> {
        Ok(sins_model::io::parse_json(text, source_name)?)
    }

    /// Reads a `CONFIG.json` file.
    pub fn read(path: impl AsRef<std::path::Path>) -> Result<Self> {
        Ok(sins_model::io::read_json(path.as_ref())?)
    }

    /// The filter configuration, body-axis values read in the axes of body frame `B`.
    pub fn filter_config<B: BodyFrame>(&self) -> Result<FilterConfig> {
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
        let states = crate::filter::ActiveStates::core()
            .with(StateBlock::GyroScale, self.estimate_scale_factors)
            .with(StateBlock::AccelScale, self.estimate_scale_factors)
            .with(StateBlock::LeverArm, self.estimate_lever_arm);
        let interval = |what: &'static str, seconds: f64| -> Result<i64> {
            s_to_ns(seconds)
                .filter(|&ns| ns > 0)
                .ok_or(Error::InvalidParameter {
                    what,
                    value: seconds,
                    reason: "must be a positive time in seconds",
                })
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
                position_ned_m: s.position_m,
                velocity_ned_mps: s.velocity_mps,
                attitude_rad: scaled(s.attitude_deg, DEG),
                gyro_bias_rfu: body(s.gyro_bias_deg_per_h, DEG_PER_H),
                accel_bias_rfu: body(s.accel_bias_ug, MICRO_G),
                gyro_scale_rfu: body(s.gyro_scale_ppm.unwrap_or([i.gyro_scale_sigma_ppm; 3]), PPM),
                accel_scale_rfu: body(
                    s.accel_scale_ppm.unwrap_or([i.accel_scale_sigma_ppm; 3]),
                    PPM,
                ),
                lever_arm_rfu_m: body(s.lever_arm_m, 1.0),
            },
            lever_arm_rfu_m: B::to_rfu(&self.lever_arm_m.into()),
            states,
            gating_sigma: self.gating_sigma,
            covariance_interval_ns: interval("covariance interval", self.covariance_interval_s)?,
            smoother_interval_ns: interval("smoother interval", self.smoother_interval_s)?,
        };
        config.validate()?;
        if let Some(n) = &self.non_holonomic {
            for (what, v) in [
                ("non-holonomic lateral sigma", n.sigma_lateral_mps),
                ("non-holonomic vertical sigma", n.sigma_vertical_mps),
                ("non-holonomic interval", n.interval_s),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(Error::InvalidParameter {
                        what,
                        value: v,
                        reason: "must be finite and > 0",
                    });
                }
            }
        }
        Ok(config)
    }
}

/// Options of an integration run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegrateOptions {
    /// The convention of the files.
    pub frame: Frame,
    /// Smoothed output instead of the forward filter's.
    pub smooth: bool,
}

/// What a run did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IntegrationSummary {
    /// Trajectory rows written.
    pub rows: usize,
    /// GNSS epochs applied.
    pub applied: u64,
    /// GNSS epochs rejected by the innovation gate.
    pub rejected: u64,
    /// Samples after a bridged gap.
    pub bridged_gaps: usize,
    /// Samples replaced with held rates.
    pub replaced_samples: usize,
    /// Mean NIS of the applied GNSS epochs.
    pub mean_nis: f64,
}

/// Appends the nine sigma columns (with a leading comma) in convention `C`.
fn push_sigmas<C: LocalLevel>(out: &mut Vec<u8>, s: &NavSigmas, buffer: &mut zmij::Buffer) {
    let p = s.position::<C>();
    let v = s.velocity::<C>();
    for x in p
        .iter()
        .chain(v.iter())
        .copied()
        .chain(s.attitude_rad.iter().map(|a| a / DEG))
    {
        out.push(b',');
        push_f64(out, x, buffer);
    }
}

/// Appends one states row (without the newline) in the body axes of `B`.
fn push_states_row<B: BodyFrame>(
    out: &mut Vec<u8>,
    time_ns: i64,
    estimate: &SensorErrors,
    sigma: &SensorErrors,
    buffer: &mut zmij::Buffer,
) {
    push_ns_as_seconds(out, time_ns);
    let units = [DEG_PER_H, MICRO_G, PPM, PPM];
    for values in [estimate.in_body::<B>(false), sigma.in_body::<B>(true)] {
        for (v, unit) in values.iter().zip(units) {
            for x in v {
                out.push(b',');
                push_f64(out, x / unit, buffer);
            }
        }
    }
}

/// The IMU data of an integration: its rows, as often as a pass needs them (the smoother reads
/// them twice), with their span and nominal interval known beforehand. Implemented for samples
/// in memory and for [`IncrementCsvStream`] (a file read in passes: memory does not grow with the
/// log).
pub trait ImuSource {
    /// One pass over the rows.
    type Rows<'a>: Iterator<Item = sins_model::Result<IncrementSample>>
    where
        Self: 'a;
    /// A new pass over the rows, the first (start) row included.
    fn rows(&self) -> Result<Self::Rows<'_>>;
    /// Number of rows.
    fn row_count(&self) -> usize;
    /// The first and the last row's times \[ns\].
    fn span_ns(&self) -> (i64, i64);
    /// The nominal sample interval \[ns\].
    fn nominal_interval_ns(&self) -> i64;
}

impl ImuSource for [IncrementSample] {
    type Rows<'a> = core::iter::Map<
        core::iter::Copied<core::slice::Iter<'a, IncrementSample>>,
        fn(IncrementSample) -> sins_model::Result<IncrementSample>,
    >;
    fn rows(&self) -> Result<Self::Rows<'_>> {
        Ok(self.iter().copied().map(Ok as fn(_) -> _))
    }
    fn row_count(&self) -> usize {
        self.len()
    }
    fn span_ns(&self) -> (i64, i64) {
        match (self.first(), self.last()) {
            (Some(a), Some(b)) => (a.time_ns, b.time_ns),
            _ => (0, 0),
        }
    }
    fn nominal_interval_ns(&self) -> i64 {
        self.get(1).map_or(0, |s| s.interval_ns)
    }
}

/// Each pass is parsed on a second thread ([`IncrementCsvStream::samples_in_background`]), so
/// that reading overlaps the filter.
impl ImuSource for IncrementCsvStream {
    type Rows<'a> = BackgroundRows;
    fn rows(&self) -> Result<BackgroundRows> {
        Ok(self.samples_in_background()?)
    }
    fn row_count(&self) -> usize {
        self.len()
    }
    fn span_ns(&self) -> (i64, i64) {
        IncrementCsvStream::span_ns(self)
    }
    fn nominal_interval_ns(&self) -> i64 {
        IncrementCsvStream::nominal_interval_ns(self)
    }
}

/// Integrates the IMU rows (body axes of `options.frame`) with `gnss` from `init`, writing the
/// trajectory to `traj` and, when given, the states to `states` (headers included). An error
/// leaves the writers half-filled: write into [`sins_model::io::output::AtomicFile`]s and
/// commit only on success.
pub fn integrate<S: ImuSource + ?Sized>(
    imu: &S,
    gnss: &GnssFile,
    init: &InitialConditions,
    config: &ConfigFile,
    options: &IntegrateOptions,
    traj: &mut dyn Write,
    states: Option<&mut dyn Write>,
) -> Result<IntegrationSummary> {
    match options.frame {
        Frame::Ned => integrate_in::<NedFrd, S>(imu, gnss, init, config, options, traj, states),
        Frame::Enu => integrate_in::<EnuRfu, S>(imu, gnss, init, config, options, traj, states),
    }
}

fn io_error(what: &'static str) -> impl Fn(std::io::Error) -> Error {
    move |source| Error::Output { what, source }
}

fn integrate_in<C: LocalLevel, S: ImuSource + ?Sized>(
    imu: &S,
    gnss: &GnssFile,
    init: &InitialConditions,
    config_file: &ConfigFile,
    options: &IntegrateOptions,
    traj: &mut dyn Write,
    mut states: Option<&mut dyn Write>,
) -> Result<IntegrationSummary> {
    if imu.row_count() < 3 {
        return Err(Error::TooFewSamples {
            what: "an integration",
            needed: 3,
            found: imu.row_count(),
        });
    }
    let (first, last) = imu.span_ns();
    init.check_time(first)?;
    for (e, &line) in gnss.epochs.iter().zip(&gnss.lines) {
        if e.time_ns < first || e.time_ns > last {
            return Err(parse_error(
                &gnss.source_name,
                line,
                format!(
                    "field `time`: {} s is outside the IMU data ({} s to {} s)",
                    e.time_ns as f64 * 1e-9,
                    first as f64 * 1e-9,
                    last as f64 * 1e-9
                ),
            ));
        }
    }
    let filter_config = config_file.filter_config::<C::Body>()?;
    let start = init.state::<C>(first)?;
    let nav_config = Config {
        earth: Earth::wgs84(),
        nominal_interval_ns: imu.nominal_interval_ns(),
        ..Config::at_rate(1.0)
    };
    let mut filter = GnssIns::new(nav_config, start, filter_config)?;
    if options.smooth {
        let span_s = (last - first) as f64 * 1e-9;
        let per_s = 1e9 / filter_config.smoother_interval_ns as f64;
        filter.enable_smoothing((span_s * per_s) as usize + gnss.epochs.len() + 16);
    }
    let mut nav: Navigator<C, GnssIns> = Navigator::new(filter);
    let mut buffer = zmij::Buffer::new();
    let mut line: Vec<u8> = Vec::with_capacity(512);
    let mut summary = IntegrationSummary::default();
    traj.write_all(crate::replay::TRAJECTORY_COLUMNS.as_bytes())
        .and_then(|()| traj.write_all(b","))
        .and_then(|()| traj.write_all(SIGMA_COLUMNS.as_bytes()))
        .and_then(|()| traj.write_all(b"\n"))
        .map_err(io_error("the trajectory"))?;
    if let Some(w) = states.as_deref_mut() {
        w.write_all(STATES_COLUMNS.as_bytes())
            .and_then(|()| w.write_all(b"\n"))
            .map_err(io_error("the states"))?;
    }
    let nhc = config_file.non_holonomic;
    let nhc_interval_ns = nhc.map_or(i64::MAX, |n| s_to_ns(n.interval_s).unwrap_or(i64::MAX));
    let mut next_nhc_ns = first.saturating_add(nhc_interval_ns);
    let mut next_fix = 0;
    let mut nis_sum = 0.0;
    let body = |s: &IncrementSample| BodySample::<C::Body>::new(*s);
    // The first row precedes the start: not integrated (but an error in it is one).
    let mut navigation = crate::replay::ReplaySummary::default();
    let mut rows = imu.rows()?;
    rows.next().transpose()?;
    for s in rows {
        let s = &s?;
        let step = nav.push(&body(s));
        navigation.record(&step, s.time_ns)?;
        let now = nav.state().time_ns;
        while next_fix < gnss.epochs.len() && gnss.epochs[next_fix].time_ns <= now {
            let report = nav
                .inner_mut()
                .push_gnss(&gnss.epochs[next_fix])
                .map_err(|e| {
                    parse_error(
                        &gnss.source_name,
                        gnss.lines[next_fix],
                        format!("the fix could not be applied: {e}"),
                    )
                })?;
            if report.accepted {
                nis_sum += report.nis;
            }
            if !options.smooth
                && let Some(w) = states.as_deref_mut()
            {
                let f = nav.inner();
                line.clear();
                push_states_row::<C::Body>(
                    &mut line,
                    report.time_ns,
                    f.sensor_errors(),
                    &f.sensor_sigmas(),
                    &mut buffer,
                );
                line.push(b'\n');
                w.write_all(&line).map_err(io_error("the states"))?;
            }
            next_fix += 1;
        }
        if let Some(n) = &nhc
            && step.advanced
            && now >= next_nhc_ns
        {
            nav.inner_mut()
                .push_non_holonomic(n.sigma_lateral_mps, n.sigma_vertical_mps)?;
            next_nhc_ns = now.saturating_add(nhc_interval_ns);
        }
        if step.advanced && !options.smooth {
            line.clear();
            push_trajectory_row(&mut line, now, nav.state(), options.frame, &mut buffer);
            push_sigmas::<C>(&mut line, &nav.inner().sigmas(), &mut buffer);
            line.push(b'\n');
            traj.write_all(&line).map_err(io_error("the trajectory"))?;
            summary.rows += 1;
        }
    }
    summary.bridged_gaps = navigation.bridged_gaps;
    summary.replaced_samples = navigation.replaced_samples;
    let filter = nav.inner_mut();
    let stats = *filter.statistics();
    summary.applied = stats.applied;
    summary.rejected = stats.rejected;
    summary.mean_nis = if stats.applied > 0 {
        nis_sum / stats.applied as f64
    } else {
        f64::NAN
    };
    if options.smooth {
        let log = filter.take_smoother_log().ok_or(Error::Smoother {
            reason: "smoothing was not recorded",
        })?;
        let run = log.smooth()?;
        let mut failure: Option<std::io::Error> = None;
        let mut read_failure: Option<sins_model::Error> = None;
        let mut rows = imu.rows()?;
        rows.next().transpose()?;
        let samples = rows.map_while(|r| match r {
            Ok(s) => Some(body(&s)),
            Err(e) => {
                read_failure = Some(e);
                None
            }
        });
        let rows = run.replay(samples, |row| {
            if failure.is_some() {
                return;
            }
            line.clear();
            push_trajectory_row(
                &mut line,
                row.state.time_ns,
                &row.state,
                options.frame,
                &mut buffer,
            );
            push_sigmas::<C>(&mut line, &row.sigmas, &mut buffer);
            line.push(b'\n');
            if let Err(e) = traj.write_all(&line) {
                failure = Some(e);
            }
        })?;
        if let Some(e) = read_failure {
            return Err(e.into());
        }
        if let Some(e) = failure {
            return Err(io_error("the trajectory")(e));
        }
        summary.rows = rows;
        if let Some(w) = states {
            for e in run.epochs().iter().filter(|e| e.gnss) {
                line.clear();
                push_states_row::<C::Body>(
                    &mut line,
                    e.time_ns,
                    &e.sensor,
                    &e.sensor_sigma,
                    &mut buffer,
                );
                line.push(b'\n');
                w.write_all(&line).map_err(io_error("the states"))?;
            }
        }
    }
    Ok(summary)
}
