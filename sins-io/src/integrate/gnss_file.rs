//! The GNSS CSV of `integrate` (docs/filter.md §8.10).

use std::string::{String, ToString};
use std::vec::Vec;

use crate::numbers::parse_seconds_to_ns;
use crate::text::{excerpt, field_error, parse_error};
use sins_model::convention::permute_sigmas;
use sins_model::units::DEG;

use crate::error::{Error, Result};
use sins_nav::filter::{GnssEpoch, GnssVelocity, MAX_POSITION_SIGMA_M, MAX_VELOCITY_SIGMA_MPS};
use sins_nav::{MAX_LATITUDE_RAD, wrap_longitude};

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
/// The GNSS fixes of a file, with the line of each.
///
/// The GNSS CSV of `integrate` (docs/filter.md §8.10).
///
/// `time,lat_deg,lon_deg,h_m,sigma_n_m,sigma_e_m,sigma_d_m`, optionally followed by
/// `vn_mps,ve_mps,vd_mps,sigma_vn_mps,sigma_ve_mps,sigma_vd_mps`; sigmas always north/east/down;
/// rows in strictly increasing time; a gap in the rows is an outage. Longitudes in
/// `[-180, 360)` (the `lon + 360` form of western longitudes is read modulo 360, stored in
/// `[-180, 180)`); sigmas in `(0, 1e7]` m and `(0, 1e4]` m/s. Every malformed value is an error
/// naming the file, the line and the column.
#[derive(Clone, Debug, PartialEq)]
pub struct GnssFile {
    /// The file name (for errors).
    pub source_name: String,
    /// The fixes, in time order.
    pub epochs: Vec<GnssEpoch>,
    /// The 1-based line of each fix.
    pub lines: Vec<usize>,
}

/// Reads a GNSS CSV file (see the module docs).
pub fn read_gnss_csv(path: impl AsRef<std::path::Path>) -> Result<GnssFile> {
    let path = path.as_ref();
    let text = crate::text::read_bytes(path)?;
    parse_gnss_csv(&text, &path.display().to_string())
}

/// Parses GNSS CSV text; errors name `source_name`, the line and the column.
pub fn parse_gnss_csv(bytes: &[u8], source_name: &str) -> Result<GnssFile> {
    let text = crate::text::utf8_text(bytes, source_name)?;
    let mut lines = crate::text::numbered_lines(text);
    let (header_line, header) = crate::text::csv_header(&mut lines, source_name)?;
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
            field_error(
                source_name,
                line,
                0,
                "time",
                format!("not a time in seconds: {}", excerpt(fields[0])),
            )
        })?;
        let mut values = [0.0; 13];
        for k in 1..expected.len() {
            let v: f64 = fields[k].parse().map_err(|_| {
                field_error(
                    source_name,
                    line,
                    k,
                    expected[k],
                    format!("not a number: {}", excerpt(fields[k])),
                )
            })?;
            if !v.is_finite() {
                return Err(field_error(
                    source_name,
                    line,
                    k,
                    expected[k],
                    format!("not finite ({v})"),
                ));
            }
            let is_sigma = expected[k].starts_with("sigma_");
            if is_sigma && !(v > 0.0) {
                return Err(field_error(
                    source_name,
                    line,
                    k,
                    expected[k],
                    format!("a sigma must be > 0, got {v}"),
                ));
            }
            let largest = if expected[k].ends_with("_mps") {
                MAX_VELOCITY_SIGMA_MPS
            } else {
                MAX_POSITION_SIGMA_M
            };
            if is_sigma && v > largest {
                return Err(field_error(
                    source_name,
                    line,
                    k,
                    expected[k],
                    format!("a sigma of {v:e} is beyond the largest accepted ({largest:e})"),
                ));
            }
            values[k] = v;
        }
        if values[1].abs() > MAX_LATITUDE_RAD / DEG {
            return Err(field_error(
                source_name,
                line,
                1,
                "lat_deg",
                format!("{} is beyond ±89.5°", values[1]),
            ));
        }
        if !(-180.0..360.0).contains(&values[2]) {
            return Err(field_error(
                source_name,
                line,
                2,
                "lon_deg",
                format!(
                    "{} is outside [-180, 360) (longitudes east of Greenwich up to 360 are read modulo 360)",
                    values[2]
                ),
            ));
        }
        if let Some(p) = previous
            && time_ns <= p
        {
            return Err(Error::NonIncreasingTime {
                source_name: source_name.to_string(),
                line,
                previous_ns: p,
                time_ns,
            });
        }
        previous = Some(time_ns);
        out.epochs.push(GnssEpoch {
            time_ns,
            lat_rad: values[1] * DEG,
            lon_rad: wrap_longitude(values[2] * DEG),
            height_m: values[3],
            sigma_enu_m: permute_sigmas(&[values[4], values[5], values[6]]),
            cross_covariance_m2: [0.0; 3],
            velocity: with_velocity.then(|| {
                GnssVelocity::from_ned(
                    [values[7], values[8], values[9]],
                    [values[10], values[11], values[12]],
                )
            }),
        });
        out.lines.push(line);
    }
    if out.epochs.is_empty() {
        return Err(parse_error(
            source_name,
            header_line,
            "no GNSS rows after the header",
        ));
    }
    Ok(out)
}
