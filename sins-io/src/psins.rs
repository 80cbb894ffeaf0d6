//! The PSINS text IMU log (as in the PSINS toolbox's `lasergyro.imu`).

use std::io::BufRead;
use std::path::Path;
use std::string::ToString;
use std::vec::Vec;

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::text::{open, parse_error};
use sins_model::EulerAngles;
use sins_model::units::{ARCSEC, DEG, s_to_ns};
use sins_model::{IncrementSample, SensorTemperature};

/// The three header rows of a PSINS log, in SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PsinsHeader {
    /// Initial attitude (heading = -PSINS yaw); the file marks it as possibly inaccurate.
    pub initial_attitude: EulerAngles,
    /// Initial velocity, ENU [m/s].
    pub initial_velocity_enu_mps: [f64; 3],
    /// Latitude \[rad\].
    pub lat_rad: f64,
    /// Longitude \[rad\].
    pub lon_rad: f64,
    /// Height \[m\].
    pub height_m: f64,
    /// Start time t0 \[ns\].
    pub t0_ns: i64,
    /// Sampling interval \[ns\].
    pub interval_ns: i64,
    /// The gravity used by the accelerometer pulse weight [m/s²].
    pub gravity_mps2: f64,
    /// Gyro pulse weights [arcsec/count].
    pub gyro_weight_arcsec: [f64; 3],
    /// Accelerometer pulse weights [µg·s/count].
    pub accel_weight_ug_s: [f64; 3],
}

impl PsinsHeader {
    /// Gyro pulse weights [rad/count].
    pub fn gyro_weight_rad(&self) -> Vector3<f64> {
        Vector3::from(self.gyro_weight_arcsec) * ARCSEC
    }
    /// Accelerometer pulse weights [(m/s)/count].
    pub fn accel_weight_mps(&self) -> Vector3<f64> {
        Vector3::from(self.accel_weight_ug_s) * (1e-6 * self.gravity_mps2)
    }
}

/// A decoded PSINS log: header, raw counts and increments.
///
/// The PSINS text IMU log (as in the PSINS toolbox's `lasergyro.imu`).
///
/// Format:
/// * lines starting with `%` are comments (blank lines are ignored too);
/// * three header rows of six numbers:
///   1. `pitch0 roll0 yaw0` \[deg\] and `VE0 VN0 VU0` [m/s] (PSINS yaw = -heading),
///   2. `lat0 lon0` \[deg\], `h0` \[m\], `t0` \[s\], sampling interval \[ms\], `g` [m/s²],
///   3. pulse weights: gyro [arcsec/count] x, y, z, accelerometer [µg·s/count] x, y, z;
/// * one row per sample: six integers `gx gy gz ax ay az`, the pulse counts over the interval.
///
/// Angle increment \[rad\] = count × gyro weight × π/648000; velocity increment [m/s] = count ×
/// accelerometer weight × 1e-6 × `g` (the header's `g`, as PSINS does). Sample `k = 1, 2, …` ends
/// at `t0 + k·interval`, computed in integer nanoseconds. Body axes are right-forward-up (RFU), and
/// the header's navigation frame is ENU.
#[derive(Clone, Debug, PartialEq)]
pub struct PsinsLog {
    /// The header.
    pub header: PsinsHeader,
    /// The raw pulse counts per sample: gyro x, y, z, accelerometer x, y, z.
    pub counts: Vec<[i64; 6]>,
    /// The increments, RFU body axes, temperature unknown.
    pub samples: Vec<IncrementSample>,
}

impl PsinsLog {
    /// The sampling interval in seconds.
    pub fn interval_s(&self) -> f64 {
        sins_model::units::ns_to_s(self.header.interval_ns)
    }
}

/// Reads a PSINS text IMU log from a file.
pub fn read_psins_imu(path: impl AsRef<Path>) -> Result<PsinsLog> {
    let path = path.as_ref();
    parse_psins_imu(open(path)?, &path.display().to_string())
}

/// Parses a PSINS text IMU log; `source_name` labels errors.
pub fn parse_psins_imu(reader: impl BufRead, source_name: &str) -> Result<PsinsLog> {
    let mut header_rows: Vec<[f64; 6]> = Vec::with_capacity(3);
    let mut header: Option<PsinsHeader> = None;
    let mut counts = Vec::new();
    let mut samples = Vec::new();
    for (index, line) in reader.lines().enumerate() {
        let line_no = index + 1;
        let line = line.map_err(|source| Error::Io {
            path: source_name.to_string(),
            source,
        })?;
        let text = line.trim();
        if text.is_empty() || text.starts_with('%') {
            continue;
        }
        let Some(h) = header else {
            header_rows.push(parse_header_row(text, source_name, line_no)?);
            if header_rows.len() == 3 {
                header = Some(build_header(&header_rows, source_name, line_no)?);
            }
            continue;
        };
        let row = parse_count_row(text, source_name, line_no)?;
        let k = counts.len() as i64 + 1;
        let time_ns = k
            .checked_mul(h.interval_ns)
            .and_then(|t| t.checked_add(h.t0_ns))
            .ok_or_else(|| {
                parse_error(source_name, line_no, "time stamp overflows i64 nanoseconds")
            })?;
        let gw = h.gyro_weight_rad();
        let aw = h.accel_weight_mps();
        let dtheta = Vector3::new(
            row[0] as f64 * gw.x,
            row[1] as f64 * gw.y,
            row[2] as f64 * gw.z,
        );
        let dv = Vector3::new(
            row[3] as f64 * aw.x,
            row[4] as f64 * aw.y,
            row[5] as f64 * aw.z,
        );
        samples.push(IncrementSample::new(
            time_ns,
            h.interval_ns,
            dtheta,
            dv,
            SensorTemperature::Unknown,
        ));
        counts.push(row);
    }
    let header = header.ok_or(Error::TooShort {
        what: "PSINS header rows",
        needed: 3,
        found: header_rows.len(),
    })?;
    if samples.is_empty() {
        return Err(Error::TooShort {
            what: "PSINS samples",
            needed: 1,
            found: 0,
        });
    }
    Ok(PsinsLog {
        header,
        counts,
        samples,
    })
}

fn parse_header_row(text: &str, source_name: &str, line: usize) -> Result<[f64; 6]> {
    let mut row = [0.0; 6];
    let mut n = 0;
    for field in text.split_whitespace() {
        if n == 6 {
            return Err(parse_error(
                source_name,
                line,
                "header row needs 6 numbers, found more",
            ));
        }
        row[n] = field
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                parse_error(
                    source_name,
                    line,
                    format!(
                        "header value {} is not a finite number",
                        super::excerpt(field)
                    ),
                )
            })?;
        n += 1;
    }
    if n != 6 {
        return Err(parse_error(
            source_name,
            line,
            format!("header row needs 6 numbers, found {n}"),
        ));
    }
    Ok(row)
}

fn build_header(rows: &[[f64; 6]], source_name: &str, line: usize) -> Result<PsinsHeader> {
    let [r1, r2, r3] = [rows[0], rows[1], rows[2]];
    let interval_ns = s_to_ns(r2[4] * 1e-3).filter(|&ns| ns > 0).ok_or_else(|| {
        parse_error(
            source_name,
            line,
            format!("sampling interval {} ms must be positive", r2[4]),
        )
    })?;
    let t0_ns = s_to_ns(r2[3]).ok_or_else(|| parse_error(source_name, line, "t0 out of range"))?;
    if !(9.7..=9.9).contains(&r2[5]) {
        return Err(parse_error(
            source_name,
            line,
            format!(
                "header gravity {} m/s² is not local gravity (expected 9.7 to 9.9)",
                r2[5]
            ),
        ));
    }
    if !(-90.0..=90.0).contains(&r2[0]) || !(-360.0..=360.0).contains(&r2[1]) {
        return Err(parse_error(
            source_name,
            line,
            format!(
                "header position ({}°, {}°) is not a latitude in [-90, 90] and a longitude in [-360, 360]",
                r2[0], r2[1]
            ),
        ));
    }
    if let Some((k, w)) = r3
        .iter()
        .enumerate()
        .find(|(_, w)| !(**w > 0.0 && **w < 1e6))
    {
        let (sensor, axis) = (
            if k < 3 { "gyro" } else { "accelerometer" },
            ["x", "y", "z"][k % 3],
        );
        return Err(parse_error(
            source_name,
            line,
            format!("{sensor} {axis} pulse weight {w} must be positive (and below 1e6)"),
        ));
    }
    if !(r1[..3].iter().all(|a| a.abs() <= 360.0) && r1[3..].iter().all(|v| v.abs() <= 1e4)) {
        return Err(parse_error(
            source_name,
            line,
            "header attitude must be within ±360° and velocity within ±1e4 m/s",
        ));
    }
    Ok(PsinsHeader {
        initial_attitude: EulerAngles::from_psins_deg(r1[0], r1[1], r1[2]),
        initial_velocity_enu_mps: [r1[3], r1[4], r1[5]],
        lat_rad: r2[0] * DEG,
        lon_rad: r2[1] * DEG,
        height_m: r2[2],
        t0_ns,
        interval_ns,
        gravity_mps2: r2[5],
        gyro_weight_arcsec: [r3[0], r3[1], r3[2]],
        accel_weight_ug_s: [r3[3], r3[4], r3[5]],
    })
}

fn parse_count_row(text: &str, source_name: &str, line: usize) -> Result<[i64; 6]> {
    let mut row = [0i64; 6];
    let mut n = 0;
    for field in text.split_whitespace() {
        if n == 6 {
            return Err(parse_error(
                source_name,
                line,
                "sample row has more than 6 counts",
            ));
        }
        row[n] = field.parse::<i64>().map_err(|_| {
            parse_error(
                source_name,
                line,
                format!("count {} is not an integer", super::excerpt(field)),
            )
        })?;
        n += 1;
    }
    if n != 6 {
        return Err(parse_error(
            source_name,
            line,
            format!("sample row needs 6 counts, found {n}"),
        ));
    }
    Ok(row)
}
