//! A plain CSV of increments.
//!
//! ```text
//! time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z
//! 0.01,1.7e-6,-2.0e-7,7.3e-7,1.2e-5,3.0e-6,0.0980
//! ```
//!
//! * `time` \[s\]: the **end** of the row's interval; each row is the increment over the interval
//!   ending at its time. Times are read as exact decimals into integer nanoseconds and must
//!   strictly increase.
//! * `dtheta_*` \[rad\] and `dv_*` [m/s]: angle and velocity increments in the body axes of the
//!   caller's convention.
//! * Optional extra column `temperature_c` [°C]: one IMU temperature per row. Other extra columns
//!   are an error (a typo must not be ignored).
//! * The first row's interval is not in the file. The reader gives it the second row's interval
//!   and reports that through [`IncrementCsv::first_interval_assumed`]; navigators start at the
//!   first row and do not integrate its increment.
//!
//! Malformed rows are errors that name their line.

use std::io::{BufRead, Write};
use std::path::Path;
use std::string::{String, ToString};
use std::vec::Vec;

use nalgebra::Vector3;

use super::{open, parse_error};
use crate::Celsius;
use crate::error::{Error, Result};
use crate::sample::{IncrementSample, SensorTemperature};
use crate::units::{NANOS_PER_SECOND, s_to_ns};

/// The required columns, in order.
pub const CSV_COLUMNS: [&str; 7] = [
    "time", "dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z",
];
/// The optional temperature column.
pub const CSV_TEMPERATURE_COLUMN: &str = "temperature_c";

/// The samples of an increments CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct IncrementCsv {
    /// One sample per row, in file order.
    pub samples: Vec<IncrementSample>,
    /// True: the first sample's interval was not in the file and was set to the second's.
    pub first_interval_assumed: bool,
}

/// Reads an increments CSV from a file.
pub fn read_increments_csv(path: impl AsRef<Path>) -> Result<IncrementCsv> {
    let path = path.as_ref();
    parse_increments_csv(open(path)?, &path.display().to_string())
}

/// Parses an increments CSV; `source_name` labels errors. At least two rows are needed.
pub fn parse_increments_csv(reader: impl BufRead, source_name: &str) -> Result<IncrementCsv> {
    let mut lines = reader.lines().enumerate();
    let mut has_temperature = false;
    let mut header_seen = false;
    let mut samples: Vec<IncrementSample> = Vec::new();
    let mut previous_ns: Option<i64> = None;
    for (index, line) in &mut lines {
        let line_no = index + 1;
        let line = line.map_err(|source| Error::Io {
            path: source_name.to_string(),
            source,
        })?;
        let text = line.trim();
        if text.is_empty() {
            continue;
        }
        if !header_seen {
            has_temperature = parse_header(text, source_name, line_no)?;
            header_seen = true;
            continue;
        }
        let expected = 7 + has_temperature as usize;
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        if fields.len() != expected {
            return Err(parse_error(
                source_name,
                line_no,
                format!(
                    "expected {expected} comma-separated fields, found {}",
                    fields.len()
                ),
            ));
        }
        let time_ns = parse_seconds_to_ns(fields[0]).ok_or_else(|| {
            parse_error(
                source_name,
                line_no,
                format!("time {:?} is not a finite number", fields[0]),
            )
        })?;
        let mut v = [0.0; 7];
        for (k, slot) in v.iter_mut().enumerate().take(expected - 1) {
            let field = fields[k + 1];
            *slot = field
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    parse_error(
                        source_name,
                        line_no,
                        format!("{} = {field:?} is not a finite number", column_name(k + 1)),
                    )
                })?;
        }
        let interval_ns = match previous_ns {
            Some(prev) if time_ns <= prev => {
                return Err(Error::NonIncreasingTime {
                    source_name: source_name.to_string(),
                    line: line_no,
                    previous_ns: prev,
                    time_ns,
                });
            }
            Some(prev) => time_ns - prev,
            None => 0,
        };
        previous_ns = Some(time_ns);
        let temperature = if has_temperature {
            SensorTemperature::Imu(Celsius(v[6]))
        } else {
            SensorTemperature::Unknown
        };
        samples.push(IncrementSample::new(
            time_ns,
            interval_ns,
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
            temperature,
        ));
    }
    if !header_seen {
        return Err(Error::TooShort {
            what: "increments CSV header",
            needed: 1,
            found: 0,
        });
    }
    if samples.len() < 2 {
        return Err(Error::TooShort {
            what: "increments CSV rows",
            needed: 2,
            found: samples.len(),
        });
    }
    samples[0].interval_ns = samples[1].interval_ns;
    Ok(IncrementCsv {
        samples,
        first_interval_assumed: true,
    })
}

fn column_name(k: usize) -> &'static str {
    CSV_COLUMNS
        .get(k)
        .copied()
        .unwrap_or(CSV_TEMPERATURE_COLUMN)
}

/// Checks the header; returns whether the temperature column is present.
fn parse_header(text: &str, source_name: &str, line: usize) -> Result<bool> {
    let names: Vec<&str> = text.split(',').map(str::trim).collect();
    let required_ok = names.len() >= 7 && names[..7] == CSV_COLUMNS;
    let extra = &names[7.min(names.len())..];
    if !required_ok
        || extra.len() > 1
        || extra.first().is_some_and(|c| *c != CSV_TEMPERATURE_COLUMN)
    {
        return Err(parse_error(
            source_name,
            line,
            format!(
                "header must be {} with an optional {CSV_TEMPERATURE_COLUMN}, found {text:?}",
                CSV_COLUMNS.join(",")
            ),
        ));
    }
    Ok(extra.len() == 1)
}

/// Parses seconds written as a decimal into exact integer nanoseconds (`"0.01"` is exactly
/// 10 000 000 ns). Digits beyond the ninth decimal are rounded half away from zero; exponent
/// notation falls back to `f64` and rounds to the nearest nanosecond.
pub fn parse_seconds_to_ns(text: &str) -> Option<i64> {
    let (negative, body) = match text.as_bytes().first()? {
        b'-' => (true, &text[1..]),
        b'+' => (false, &text[1..]),
        _ => (false, text),
    };
    let (int_part, frac_part) = body.split_once('.').unwrap_or((body, ""));
    let all_digits = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
    if body.is_empty()
        || !all_digits(int_part)
        || !all_digits(frac_part)
        || (int_part.is_empty() && frac_part.is_empty())
    {
        return text.parse::<f64>().ok().and_then(s_to_ns);
    }
    let seconds: i64 = if int_part.is_empty() {
        0
    } else {
        int_part.parse().ok()?
    };
    let mut nanos: i64 = 0;
    let frac = frac_part.as_bytes();
    for k in 0..9 {
        nanos = nanos * 10 + frac.get(k).map_or(0, |b| (b - b'0') as i64);
    }
    if frac.get(9).is_some_and(|&b| b >= b'5') {
        nanos += 1;
    }
    let total = seconds.checked_mul(NANOS_PER_SECOND)?.checked_add(nanos)?;
    Some(if negative { -total } else { total })
}

/// Formats integer nanoseconds as exact decimal seconds, for example `12.340000000`.
pub fn format_ns_as_seconds(ns: i64) -> String {
    let sign = if ns < 0 { "-" } else { "" };
    let abs = ns.unsigned_abs();
    let per = NANOS_PER_SECOND as u64;
    format!("{sign}{}.{:09}", abs / per, abs % per)
}

/// Writes samples as an increments CSV, with the `temperature_c` column when `with_temperature`
/// (the mean sensor temperature; a sample without one is written as `NaN`, which the reader
/// refuses, so pass `false` for logs without temperatures). Floats use the shortest
/// representation that reads back to the same bits, and times are exact.
pub fn write_increments_csv<W: Write>(
    mut w: W,
    samples: &[IncrementSample],
    with_temperature: bool,
) -> std::io::Result<()> {
    write!(w, "{}", CSV_COLUMNS.join(","))?;
    if with_temperature {
        write!(w, ",{CSV_TEMPERATURE_COLUMN}")?;
    }
    writeln!(w)?;
    for s in samples {
        write!(
            w,
            "{},{:?},{:?},{:?},{:?},{:?},{:?}",
            format_ns_as_seconds(s.time_ns),
            s.gyro.x,
            s.gyro.y,
            s.gyro.z,
            s.accel.x,
            s.accel.y,
            s.accel.z
        )?;
        if with_temperature {
            write!(w, ",{:?}", s.temperature.mean().map_or(f64::NAN, |t| t.0))?;
        }
        writeln!(w)?;
    }
    Ok(())
}
