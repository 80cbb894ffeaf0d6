//! Two more IMU logs (docs/navigation.md §4.11): the KF-GINS text format, and rates in degrees
//! per second and g, both turned into increments in memory (and by `sins convert` into the
//! increments CSV, whose time-step policy `sins navigate` and `sins integrate` then apply).
//!
//! * **KF-GINS** (the open GNSS/INS datasets of the i2Nav group ship in it): whitespace-separated
//!   rows `time  dθx dθy dθz  dvx dvy dvz`, time in seconds (GPS seconds of the week), angle
//!   increments \[rad\] and velocity increments \[m/s\] over the interval ending at the row, in the
//!   forward-right-down body axes. Lines starting with `#` or `%` are comments.
//! * **Rates** (`rates-dps-g`): a CSV with the header
//!   `time,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_g,accel_y_g,accel_z_g`, angular rate in °/s
//!   and specific force in g (9.806 65 m/s²) sampled at the row's time, in the body axes of the
//!   run's convention. Each row's increment is the trapezoid over its own step,
//!   `Δθ_k = (ω_{k−1} + ω_k)/2 · (t_k − t_{k−1})` (and the same for the velocity), exact for rates
//!   linear in time; after an accepted gap the row's increment covers the last nominal interval
//!   before it (the rates interpolated to its start), as a row of the increments CSV does, and the
//!   navigator bridges the rest; the first row has no increment before it and is the start row
//!   (its increment is not integrated: the streaming contract of `sins_model::ImuSample`).
//!
//! Times are read exactly into nanoseconds and must increase; every value must be a finite
//! number; the time steps go through the increments CSV's policy (gaps and irregular steps
//! refused unless accepted, [`CsvGaps`]); every error names the file, the line and the field.

use std::string::ToString;
use std::vec::Vec;

use nalgebra::Vector3;
use sins_model::units::{DEG, STANDARD_GRAVITY};
use sins_model::{IncrementSample, SensorTemperature};

use crate::error::{Error, Result};
use crate::increments_csv::{IncrementCsv, apply_time_step_policy};
use crate::numbers::parse_seconds_to_ns;
use crate::text::{excerpt, field_error, parse_error};
use crate::time_steps::CsvGaps;

/// The rates CSV's columns.
pub const RATES_COLUMNS: [&str; 7] = [
    "time",
    "gyro_x_dps",
    "gyro_y_dps",
    "gyro_z_dps",
    "accel_x_g",
    "accel_y_g",
    "accel_z_g",
];

/// The KF-GINS columns (for errors).
const KF_GINS_COLUMNS: [&str; 7] = [
    "time", "dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z",
];

/// One row's time and six values, each checked.
fn row_values(
    source_name: &str,
    line: usize,
    fields: &[&str],
    names: &[&str; 7],
) -> Result<(i64, [f64; 6])> {
    if fields.len() != 7 {
        return Err(parse_error(
            source_name,
            line,
            format!("{} fields, expected 7", fields.len()),
        ));
    }
    let time_ns = parse_seconds_to_ns(fields[0]).ok_or_else(|| {
        field_error(
            source_name,
            line,
            0,
            names[0],
            format!("not a time in seconds: {}", excerpt(fields[0])),
        )
    })?;
    let mut values = [0.0; 6];
    for k in 0..6 {
        let v: f64 = fields[k + 1].parse().map_err(|_| {
            field_error(
                source_name,
                line,
                k + 1,
                names[k + 1],
                format!("not a number: {}", excerpt(fields[k + 1])),
            )
        })?;
        if !v.is_finite() {
            return Err(field_error(
                source_name,
                line,
                k + 1,
                names[k + 1],
                format!("not finite ({v})"),
            ));
        }
        values[k] = v;
    }
    Ok((time_ns, values))
}

/// The time after `previous`, or the error naming the line.
fn increasing(source_name: &str, line: usize, previous: Option<i64>, time_ns: i64) -> Result<()> {
    match previous {
        Some(p) if time_ns <= p => Err(Error::NonIncreasingTime {
            source_name: source_name.to_string(),
            line,
            previous_ns: p,
            time_ns,
        }),
        _ => Ok(()),
    }
}

/// Reads a KF-GINS IMU text file (see the module docs): increments in FRD body axes, through the
/// increments CSV's time-step policy (`gaps`), errors at the file's own lines.
pub fn read_kf_gins_imu(path: impl AsRef<std::path::Path>, gaps: CsvGaps) -> Result<IncrementCsv> {
    let path = path.as_ref();
    let bytes = crate::text::read_bytes(path)?;
    parse_kf_gins_imu(&bytes, &path.display().to_string(), gaps)
}

/// Parses KF-GINS IMU text; errors name `source_name`, the line and the field. The first row's
/// interval is the first stretch's (its increment is not integrated).
pub fn parse_kf_gins_imu(bytes: &[u8], source_name: &str, gaps: CsvGaps) -> Result<IncrementCsv> {
    let text = crate::text::utf8_text(bytes, source_name)?;
    let mut rows: Vec<(i64, [f64; 6])> = Vec::new();
    let mut lines: Vec<usize> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let row = raw.trim();
        if row.is_empty() || row.starts_with('#') || row.starts_with('%') {
            continue;
        }
        let fields: Vec<&str> = row.split_whitespace().collect();
        let (t, v) = row_values(source_name, line, &fields, &KF_GINS_COLUMNS)?;
        increasing(source_name, line, rows.last().map(|r| r.0), t)?;
        rows.push((t, v));
        lines.push(line);
    }
    if rows.len() < 2 {
        return Err(Error::TooShort {
            what: "KF-GINS IMU rows",
            needed: 2,
            found: rows.len(),
        });
    }
    let mut samples = Vec::with_capacity(rows.len());
    for (k, &(t, v)) in rows.iter().enumerate() {
        let interval_ns = if k == 0 {
            rows[1].0 - t
        } else {
            t - rows[k - 1].0
        };
        samples.push(IncrementSample::new(
            t,
            interval_ns,
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
            SensorTemperature::Unknown,
        ));
    }
    apply_time_step_policy(samples, |k| lines[k], source_name, gaps)
}

/// Reads a rates CSV (see the module docs) into increments by the trapezoid of each step,
/// through the increments CSV's time-step policy (`gaps`).
pub fn read_rates_dps_g(path: impl AsRef<std::path::Path>, gaps: CsvGaps) -> Result<IncrementCsv> {
    let path = path.as_ref();
    let bytes = crate::text::read_bytes(path)?;
    parse_rates_dps_g(&bytes, &path.display().to_string(), gaps)
}

/// Parses a rates CSV; errors name `source_name`, the line and the field.
pub fn parse_rates_dps_g(bytes: &[u8], source_name: &str, gaps: CsvGaps) -> Result<IncrementCsv> {
    let text = crate::text::utf8_text(bytes, source_name)?;
    let mut lines = crate::text::numbered_lines(text);
    let (header_line, header) = crate::text::csv_header(&mut lines, source_name)?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if names != RATES_COLUMNS {
        return Err(parse_error(
            source_name,
            header_line,
            format!(
                "the header is {}, expected `{}`",
                excerpt(header),
                RATES_COLUMNS.join(",")
            ),
        ));
    }
    let mut rows: Vec<(i64, [f64; 6])> = Vec::new();
    let mut row_lines: Vec<usize> = Vec::new();
    for (line, row) in lines {
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        let (t, v) = row_values(source_name, line, &fields, &RATES_COLUMNS)?;
        increasing(source_name, line, rows.last().map(|r| r.0), t)?;
        rows.push((t, v));
        row_lines.push(line);
    }
    if rows.len() < 2 {
        return Err(Error::TooShort {
            what: "rate rows",
            needed: 2,
            found: rows.len(),
        });
    }
    let to_si = |v: &[f64; 6]| {
        (
            Vector3::new(v[0], v[1], v[2]) * DEG,
            Vector3::new(v[3], v[4], v[5]) * STANDARD_GRAVITY,
        )
    };
    // The intervals first (the time-step policy), then each row's increment over its own
    // interval: the whole step when regular or irregular, the last nominal interval before the
    // row after an accepted gap (the navigator bridges the rest, as for an increments CSV).
    let times: Vec<IncrementSample> = rows
        .iter()
        .map(|&(t, _)| {
            IncrementSample::new(
                t,
                0,
                Vector3::zeros(),
                Vector3::zeros(),
                SensorTemperature::Unknown,
            )
        })
        .collect();
    let mut log = apply_time_step_policy(times, |k| row_lines[k], source_name, gaps)?;
    for k in 0..rows.len() {
        let (t, v) = rows[k];
        let (w, f) = to_si(&v);
        let interval_ns = log.samples[k].interval_ns;
        let dt = interval_ns as f64 * 1e-9;
        let (gyro, accel) = if k == 0 {
            // The start row: no step before it; its increment is not integrated.
            (w * dt, f * dt)
        } else {
            // The rates at the interval's start, on the line between the two rows.
            let (w0, f0) = to_si(&rows[k - 1].1);
            let step_ns = t - rows[k - 1].0;
            let back = if interval_ns == step_ns {
                1.0
            } else {
                interval_ns as f64 / step_ns as f64
            };
            let (ws, fs) = (w + (w0 - w) * back, f + (f0 - f) * back);
            ((ws + w) * (0.5 * dt), (fs + f) * (0.5 * dt))
        };
        log.samples[k] = log.samples[k].with_values(gyro, accel);
    }
    Ok(log)
}
