//! NMEA 0183 GNSS logs: `GGA` fixes with `RMC`/`ZDA` dates, `GST` sigmas and, when asked,
//! `RMC`/`VTG` velocities (docs/filter.md §8.27).
//!
//! Every line is a sentence `$ttSSS,…*hh` (any two-letter talker: `GP`, `GN`, `GL`, …); its
//! checksum (the XOR of the characters between `$` and `*`) must be present and right, or the
//! line is refused. One epoch per `GGA`: its UTC time of day on the date of the last `RMC` or
//! `ZDA` (a time of day more than 12 h before the previous one moves to the next day), converted
//! to GPS time with the leap seconds and then to the IMU's time base like RTKLIB's times
//! (§8.23). The position is the `GGA` latitude and longitude and the ellipsoidal height
//! `altitude + geoid separation` (a `GGA` without the separation is refused: its height would be
//! above the geoid). The sigmas are those of a `GST` at the same time (latitude, longitude and
//! altitude error), or else the documented default of the fix quality ([`default_sigmas_m`]).
//! The fix quality goes through the same [`QualityPolicy`] as RTKLIB's `Q`: 4 (RTK fixed) is a
//! fixed solution, 5 (RTK float) a float one with its sigmas scaled, 1, 2, 3 (GPS, DGPS, PPS)
//! the others; 0 (invalid), 6 (dead reckoning), 7 (manual) and 8 (simulation) are never used.
//! Everything left out is counted ([`NmeaLog`]). Sentences of other types are read past and
//! counted. Refused, with the line and the field: a line that is not a sentence, a checksum
//! error or its absence, a malformed field, a `GGA` before any date, times that do not increase.

use std::string::{String, ToString};
use std::vec::Vec;

use crate::error::{Error, Result};
use crate::gnss_time::{TimeSystem, calendar_to_gps_ns, gps_week, to_time_base};
use crate::integrate::GnssFile;
use crate::rtklib_pos::{QualityPolicy, RtklibOptions};
use crate::text::{excerpt, field_error, parse_error};
use sins_model::units::DEG;
use sins_nav::filter::{GnssEpoch, GnssVelocity};
use sins_nav::{MAX_LATITUDE_RAD, wrap_longitude};

/// Knots in metres per second.
const KNOT_MPS: f64 = 1852.0 / 3600.0;

/// The default one-sigma north/east and up errors \[m\] of a fix without a `GST` sentence, by
/// `GGA` fix quality: GPS (1) and PPS (3) 3 m and 6 m, DGPS (2) 1 m and 2 m, RTK fixed (4)
/// 0.02 m and 0.04 m, RTK float (5) 0.5 m and 1 m (then scaled as a float solution). Typical
/// figures of receivers' specifications, chosen on the cautious side: a receiver that reports
/// `GST` is better served by its own.
pub fn default_sigmas_m(quality: u8) -> Option<(f64, f64)> {
    match quality {
        1 | 3 => Some((3.0, 6.0)),
        2 => Some((1.0, 2.0)),
        4 => Some((0.02, 0.04)),
        5 => Some((0.5, 1.0)),
        _ => None,
    }
}

/// How an NMEA log is read: the RTKLIB reader's policy and time base, and the velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NmeaOptions {
    /// The quality policy, sigma scales and time base (as for RTKLIB files).
    pub common: RtklibOptions,
    /// Use the `RMC`/`VTG` speed and course as a horizontal velocity (sigma
    /// [`NMEA_SPEED_SIGMA_MPS`] scaled as the position's; no vertical information). Off by
    /// default: the sentences carry no sigma, and the course is noise at walking speed.
    pub velocity: bool,
}

/// The horizontal velocity sigma of an NMEA speed and course \[m/s\] (before the quality scale).
pub const NMEA_SPEED_SIGMA_MPS: f64 = 0.2;
/// The vertical velocity sigma of an NMEA velocity \[m/s\]: no information.
const NO_VERTICAL_MPS: f64 = 100.0;

/// An NMEA log read: the epochs used and what was left out.
#[derive(Clone, Debug, PartialEq)]
pub struct NmeaLog {
    /// The epochs kept, in the time base asked for, with the line of each `GGA`.
    pub file: GnssFile,
    /// `GGA` sentences per fix quality 0 … 8.
    pub quality_counts: [usize; 9],
    /// Epochs used.
    pub used: usize,
    /// Epochs whose sigmas came from a `GST` (the others have the defaults).
    pub with_gst: usize,
    /// Sentences of other types read past.
    pub other_sentences: usize,
}

impl NmeaLog {
    /// One line saying what was read and used, for a tool's stderr.
    pub fn summary(&self) -> String {
        let total: usize = self.quality_counts.iter().sum();
        format!(
            "{}: {} GGA fixes (by quality 0..8: {:?}), {} used ({} with GST sigmas, {} with the defaults), {} left out; {} other sentences read past",
            self.file.source_name,
            total,
            self.quality_counts,
            self.used,
            self.with_gst,
            self.used - self.with_gst,
            total - self.used,
            self.other_sentences
        )
    }
}

/// Reads an NMEA log (see the module docs).
pub fn read_nmea(path: impl AsRef<std::path::Path>, options: &NmeaOptions) -> Result<NmeaLog> {
    let path = path.as_ref();
    let bytes = crate::text::read_bytes(path)?;
    parse_nmea(&bytes, &path.display().to_string(), options)
}

/// A `GGA` waiting for the sentences of its epoch.
struct Pending {
    line: usize,
    /// UTC as calendar nanoseconds.
    utc_ns: i64,
    time_of_day: String,
    lat_deg: f64,
    lon_deg: f64,
    height_m: f64,
    quality: u8,
    gst: Option<[f64; 3]>,
    /// Speed \[m/s\] and course \[rad\] over ground.
    course: Option<(f64, f64)>,
}

/// Parses NMEA text; errors name `source_name`, the line and the field.
pub fn parse_nmea(bytes: &[u8], source_name: &str, options: &NmeaOptions) -> Result<NmeaLog> {
    // The options' ranges are the RTKLIB reader's.
    crate::rtklib_pos::check_options(&options.common)?;
    let text = crate::text::utf8_text(bytes, source_name)?;
    let mut out = NmeaLog {
        file: GnssFile {
            source_name: source_name.to_string(),
            epochs: Vec::new(),
            lines: Vec::new(),
        },
        quality_counts: [0; 9],
        used: 0,
        with_gst: 0,
        other_sentences: 0,
    };
    // The date of the first RMC or ZDA applies from the start (a GGA usually comes first).
    let mut date_days: Option<i64> = text.lines().enumerate().find_map(|(k, raw)| {
        let fields = sentence(source_name, k + 1, raw.trim_end_matches('\r').trim()).ok()?;
        match &fields[0][2..] {
            "RMC" => rmc_date(fields.get(9).copied().unwrap_or("")),
            "ZDA" => zda_date(&fields),
            _ => None,
        }
    });
    let mut pending: Option<Pending> = None;
    let mut last_rmc: Option<(String, (f64, f64))> = None;
    let mut previous_gps: Option<i64> = None;
    let mut week: Option<i64> = None;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let row = raw.trim_end_matches('\r').trim();
        if row.is_empty() {
            continue;
        }
        let fields = sentence(source_name, line, row)?;
        let kind = &fields[0][2..];
        let f = |i: usize| fields.get(i).copied().unwrap_or("");
        match kind {
            "GGA" => {
                if let Some(p) = pending.take() {
                    finish(
                        &mut out,
                        p,
                        options,
                        &mut previous_gps,
                        &mut week,
                        source_name,
                    )?;
                }
                let Some(days) = date_days else {
                    return Err(parse_error(
                        source_name,
                        line,
                        "no date in the log: a GGA needs an RMC or ZDA sentence somewhere in the file",
                    ));
                };
                let tod = time_of_day(source_name, line, 1, f(1))?;
                let quality: u8 = f(6).parse().ok().filter(|&q| q <= 8).ok_or_else(|| {
                    field_error(
                        source_name,
                        line,
                        6,
                        "quality",
                        format!("not a fix quality 0 to 8: {}", excerpt(f(6))),
                    )
                })?;
                out.quality_counts[quality as usize] += 1;
                if quality == 0 {
                    // No fix: no position to read.
                    continue;
                }
                let lat = angle(
                    source_name,
                    line,
                    2,
                    "latitude",
                    f(2),
                    f(3),
                    ('N', 'S'),
                    MAX_LATITUDE_RAD / DEG,
                )?;
                let lon = angle(
                    source_name,
                    line,
                    4,
                    "longitude",
                    f(4),
                    f(5),
                    ('E', 'W'),
                    180.0,
                )?;
                let number = |i: usize, name: &str| -> Result<f64> {
                    f(i).parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| {
                            field_error(
                                source_name,
                                line,
                                i,
                                name,
                                format!("not a number: {}", excerpt(f(i))),
                            )
                        })
                };
                let altitude = number(9, "altitude")?;
                let separation = number(11, "geoid separation")?;
                let mut day = days;
                if let Some(p) = previous_gps {
                    // A time of day far before the previous epoch's: the next day.
                    let candidate = day * 86_400_000_000_000 + tod;
                    let previous_utc = p + crate::gnss_time::GPS_EPOCH_UNIX_S * 1_000_000_000;
                    if candidate < previous_utc - 43_200_000_000_000 {
                        day += 1;
                        date_days = Some(day);
                    }
                }
                pending = Some(Pending {
                    line,
                    utc_ns: day * 86_400_000_000_000 + tod,
                    time_of_day: f(1).to_string(),
                    lat_deg: lat,
                    lon_deg: lon,
                    height_m: altitude + separation,
                    quality,
                    gst: None,
                    course: last_rmc.take().filter(|(t, _)| t == f(1)).map(|(_, c)| c),
                });
            }
            "RMC" => {
                let Some(days) = rmc_date(f(9)) else {
                    return Err(field_error(
                        source_name,
                        line,
                        9,
                        "date",
                        format!("not a date ddmmyy: {}", excerpt(f(9))),
                    ));
                };
                date_days = Some(days);
                if f(2) == "A"
                    && let (Ok(speed), Ok(course)) = (f(7).parse::<f64>(), f(8).parse::<f64>())
                {
                    let c = (speed * KNOT_MPS, course * DEG);
                    match pending.as_mut() {
                        Some(p) if p.time_of_day == f(1) => p.course = Some(c),
                        // Before its GGA: kept for the GGA of the same time.
                        _ => last_rmc = Some((f(1).to_string(), c)),
                    }
                }
            }
            "ZDA" => {
                let Some(days) = zda_date(&fields) else {
                    return Err(field_error(
                        source_name,
                        line,
                        2,
                        "date",
                        format!(
                            "not a day, month, year: {},{},{}",
                            excerpt(f(2)),
                            excerpt(f(3)),
                            excerpt(f(4))
                        ),
                    ));
                };
                date_days = Some(days);
            }
            "VTG" => {
                if let Some(p) = pending.as_mut()
                    && let (Ok(course), Ok(kmh)) = (f(1).parse::<f64>(), f(7).parse::<f64>())
                {
                    p.course = Some((kmh / 3.6, course * DEG));
                }
            }
            "GST" => {
                if let Some(p) = pending.as_mut()
                    && p.time_of_day == f(1)
                {
                    let sigma = |i: usize, name: &str| -> Result<f64> {
                        f(i).parse::<f64>()
                            .ok()
                            .filter(|v| *v > 0.0 && v.is_finite())
                            .ok_or_else(|| {
                                field_error(
                                    source_name,
                                    line,
                                    i,
                                    name,
                                    format!("not a sigma > 0: {}", excerpt(f(i))),
                                )
                            })
                    };
                    p.gst = Some([
                        sigma(6, "latitude sigma")?,
                        sigma(7, "longitude sigma")?,
                        sigma(8, "altitude sigma")?,
                    ]);
                }
            }
            _ => out.other_sentences += 1,
        }
    }
    if let Some(p) = pending.take() {
        finish(
            &mut out,
            p,
            options,
            &mut previous_gps,
            &mut week,
            source_name,
        )?;
    }
    let total: usize = out.quality_counts.iter().sum();
    if total == 0 {
        return Err(parse_error(source_name, 1, "no GGA sentence"));
    }
    if out.used == 0 {
        return Err(parse_error(
            source_name,
            1,
            format!(
                "none of the {total} GGA fixes passes the quality policy {:?} (by quality 0..8: {:?})",
                options.common.quality, out.quality_counts
            ),
        ));
    }
    Ok(out)
}

/// Days since 1970 of an `RMC` date `ddmmyy` (years 80–99 are 19xx).
fn rmc_date(d: &str) -> Option<i64> {
    if d.len() != 6 || !d.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let n = |a: usize| d[a..a + 2].parse::<i64>().unwrap_or(0);
    let (day, month, yy) = (n(0), n(2), n(4));
    let year = if yy < 80 { 2000 + yy } else { 1900 + yy };
    valid_date(year, month, day)
}

/// Days since 1970 of a `ZDA`'s day, month, year (fields 2, 3, 4).
fn zda_date(fields: &[&str]) -> Option<i64> {
    let n = |i: usize| fields.get(i)?.parse::<i64>().ok();
    valid_date(n(4)?, n(3)?, n(2)?)
}

fn valid_date(year: i64, month: i64, day: i64) -> Option<i64> {
    let text = format!("{year:04}/{month:02}/{day:02}");
    crate::gnss_time::parse_calendar_ns(&text, "00:00:00")
        .map(|ns| ns.div_euclid(86_400_000_000_000))
}

/// The epoch of a `GGA` with what its epoch's other sentences added.
fn finish(
    out: &mut NmeaLog,
    p: Pending,
    options: &NmeaOptions,
    previous_gps: &mut Option<i64>,
    week: &mut Option<i64>,
    source_name: &str,
) -> Result<()> {
    let gps = calendar_to_gps_ns(p.utc_ns, TimeSystem::Utc);
    if let Some(prev) = *previous_gps
        && gps <= prev
    {
        return Err(Error::NonIncreasingTime {
            source_name: source_name.to_string(),
            line: p.line,
            previous_ns: prev,
            time_ns: gps,
        });
    }
    *previous_gps = Some(gps);
    let week = *week.get_or_insert(gps_week(gps));
    let c = &options.common;
    // NMEA qualities as RTKLIB's: 4 fixed, 5 float, 1-3 the others, the rest never.
    let scale = match (c.quality, p.quality) {
        (_, 4) => 1.0,
        (QualityPolicy::FixedFloat | QualityPolicy::All, 5) => c.float_sigma_scale,
        (QualityPolicy::All, 1..=3) => c.other_sigma_scale,
        _ => return Ok(()),
    };
    let (sigma_enu_m, scale) = match p.gst {
        Some([lat, lon, alt]) => {
            out.with_gst += 1;
            ([lon * scale, lat * scale, alt * scale], scale)
        }
        None => {
            let (h, v) = default_sigmas_m(p.quality).expect("used qualities have defaults");
            // The defaults are per quality already; a float fix's are still scaled.
            let s = if p.quality == 5 { scale } else { 1.0 };
            ([h * s, h * s, v * s], s)
        }
    };
    let velocity = match (options.velocity, p.course) {
        (true, Some((speed, course))) => Some(GnssVelocity {
            enu_mps: [speed * course.sin(), speed * course.cos(), 0.0],
            sigma_enu_mps: [
                NMEA_SPEED_SIGMA_MPS * scale,
                NMEA_SPEED_SIGMA_MPS * scale,
                NO_VERTICAL_MPS,
            ],
            cross_covariance_m2ps2: [0.0; 3],
        }),
        _ => None,
    };
    out.file.epochs.push(GnssEpoch {
        time_ns: to_time_base(gps, c.time_base, week),
        lat_rad: p.lat_deg * DEG,
        lon_rad: wrap_longitude(p.lon_deg * DEG),
        height_m: p.height_m,
        sigma_enu_m,
        cross_covariance_m2: [0.0; 3],
        velocity,
    });
    out.file.lines.push(p.line);
    out.used += 1;
    Ok(())
}

/// The fields of a sentence (the first is the talker and type), its checksum verified.
fn sentence<'a>(source_name: &str, line: usize, row: &'a str) -> Result<Vec<&'a str>> {
    let Some(body) = row.strip_prefix('$') else {
        return Err(parse_error(
            source_name,
            line,
            format!("not an NMEA sentence (no leading `$`): {}", excerpt(row)),
        ));
    };
    let Some((data, sum)) = body.rsplit_once('*') else {
        return Err(parse_error(
            source_name,
            line,
            "no checksum (`*hh` at the end)",
        ));
    };
    let computed = data.bytes().fold(0u8, |x, b| x ^ b);
    let given = (sum.len() == 2)
        .then(|| u8::from_str_radix(sum, 16).ok())
        .flatten();
    match given {
        Some(g) if g == computed => {}
        Some(g) => {
            return Err(parse_error(
                source_name,
                line,
                format!(
                    "checksum error: the sentence sums to {computed:02X}, its checksum says {g:02X}"
                ),
            ));
        }
        None => {
            return Err(parse_error(
                source_name,
                line,
                format!("not a checksum: {}", excerpt(sum)),
            ));
        }
    }
    let fields: Vec<&str> = data.split(',').collect();
    if fields[0].len() != 5 || !fields[0].bytes().all(|b| b.is_ascii_uppercase()) {
        return Err(field_error(
            source_name,
            line,
            0,
            "sentence",
            format!("not a talker and sentence type: {}", excerpt(fields[0])),
        ));
    }
    Ok(fields)
}

/// `hhmmss[.ss]` as nanoseconds of the day.
fn time_of_day(source_name: &str, line: usize, index: usize, text: &str) -> Result<i64> {
    let bad = || {
        field_error(
            source_name,
            line,
            index,
            "time",
            format!("not a time hhmmss.ss: {}", excerpt(text)),
        )
    };
    if text.len() < 6 || !text[..6].bytes().all(|b| b.is_ascii_digit()) {
        return Err(bad());
    }
    let n = |a: usize| text[a..a + 2].parse::<i64>().unwrap_or(99);
    let (h, m) = (n(0), n(2));
    let seconds = crate::numbers::parse_seconds_to_ns(&text[4..]).ok_or_else(bad)?;
    if h > 23 || m > 59 || !(0..60_000_000_000).contains(&seconds) {
        return Err(bad());
    }
    Ok((h * 3600 + m * 60) * 1_000_000_000 + seconds)
}

/// `ddmm.mmmm` (or `dddmm.mmmm`) with its hemisphere letter, in degrees.
#[allow(clippy::too_many_arguments)]
fn angle(
    source_name: &str,
    line: usize,
    index: usize,
    name: &str,
    value: &str,
    hemisphere: &str,
    letters: (char, char),
    largest: f64,
) -> Result<f64> {
    let bad = |what: String| field_error(source_name, line, index, name, what);
    // Degrees and minutes read apart (the minutes are the two digits before the point and the
    // decimals), so that each is the nearest double to its own text.
    let not_angle = || bad(format!("not an angle dddmm.mmmm: {}", excerpt(value)));
    let point = value.find('.').unwrap_or(value.len());
    if point < 2 || !value.bytes().all(|b| b.is_ascii_digit() || b == b'.') {
        return Err(not_angle());
    }
    let degrees: f64 = if point == 2 {
        0.0
    } else {
        value[..point - 2].parse().map_err(|_| not_angle())?
    };
    let minutes: f64 = value[point - 2..].parse().map_err(|_| not_angle())?;
    if minutes >= 60.0 {
        return Err(bad(format!("{minutes} minutes in {}", excerpt(value))));
    }
    let deg = degrees + minutes / 60.0;
    if deg > largest {
        return Err(bad(format!("{deg}° is beyond ±{largest}°")));
    }
    match hemisphere.chars().next() {
        Some(c) if c == letters.0 && hemisphere.len() == 1 => Ok(deg),
        Some(c) if c == letters.1 && hemisphere.len() == 1 => Ok(-deg),
        _ => Err(field_error(
            source_name,
            line,
            index + 1,
            "hemisphere",
            format!(
                "expected `{}` or `{}`, got {}",
                letters.0,
                letters.1,
                excerpt(hemisphere)
            ),
        )),
    }
}
