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
//! * A UTF-8 byte-order mark at the start is accepted; blank lines are skipped.
//!
//! **Intervals.** The IMU samples at a fixed rate: the nominal interval is the median of the time
//! steps (of the current stretch: a lasting change of the rate starts a new stretch, see
//! [`IrregularityKind::RateChange`]). Each row's interval is that nominal interval; a time step
//! that departs from it is either a **gap** (about twice the nominal or more: rows are missing
//! before this one) or **irregular** (any other departure of more than 25%). By default
//! ([`CsvGaps::Refuse`]) both are errors naming the line, so that a dropped row can never silently
//! turn into a sample that claims two intervals' worth of motion. With [`CsvGaps::Accept`] they are
//! reported, one entry per row, in [`IncrementCsv::irregularities`], and the row keeps the nominal
//! interval (a gap) or its own time step (an irregular step); consumers such as the navigator then
//! see the gap as the difference between a row's start and the previous row's end. Time-stamp
//! jitter within 25% is accepted silently, each row taking its own time step.
//!
//! The first row's interval is not in the file; it takes the nominal one, and
//! [`IncrementCsv::first_interval_assumed`] says so: navigators start at the first row and do
//! not integrate its increment.
//!
//! Malformed rows are errors that name their line and column; echoed fields are cut to a few
//! dozen characters. Fields are counted before anything is collected, so a line of millions of
//! commas costs no memory.

use std::io::{BufRead, Write};
use std::path::Path;
use std::string::{String, ToString};
use std::vec::Vec;

use nalgebra::Vector3;

use super::decimal::{eight_digits, parse_f64};
use super::{excerpt, parse_error};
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

/// A time step more than this fraction away from the nominal interval is not jitter.
pub const INTERVAL_TOLERANCE: f64 = 0.25;

/// What the reader does with gaps and irregular time steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CsvGaps {
    /// An error naming the line (the default).
    #[default]
    Refuse,
    /// Accepted, and reported in [`IncrementCsv::irregularities`].
    Accept,
}

/// One row whose time step is not the nominal interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Irregularity {
    /// 1-based line of the row.
    pub line: usize,
    /// The row's time \[ns\].
    pub time_ns: i64,
    /// The time step to the previous row \[ns\].
    pub step_ns: i64,
    /// What it is.
    pub kind: IrregularityKind,
}

/// A gap or an irregular step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IrregularityKind {
    /// About `missing_rows` rows are missing before this row (the row keeps the nominal
    /// interval).
    Gap {
        /// The missing time \[ns\] (step minus the nominal interval).
        missing_ns: i64,
        /// The nearest whole number of missing rows.
        missing_rows: i64,
    },
    /// A step neither nominal nor a gap (the row keeps its own step as interval).
    Irregular,
    /// The IMU's rate changes here and stays changed: this row and the next
    /// [`RATE_CHANGE_STEPS`] − 1 share a new step (within 10%), so each keeps its own step as
    /// interval and later gaps are judged against the new one (never thousands of one-row
    /// "gaps" bridged with held rates).
    RateChange {
        /// The interval before \[ns\].
        from_ns: i64,
        /// The interval from this row on \[ns\].
        to_ns: i64,
    },
}

/// A rate change is this many consecutive steps within 10% of their median and more than the
/// jitter tolerance away from the current interval.
pub const RATE_CHANGE_STEPS: usize = 20;

/// The nominal interval of each stretch of a log between rate changes: `(first step index,
/// interval)`, the first from the median of the first steps (see
/// [`IrregularityKind::RateChange`]).
pub(crate) fn rate_segments(steps: &[i64], median: i64) -> Vec<(usize, i64)> {
    let median_of = |w: &[i64]| {
        let mut v = w.to_vec();
        let mid = v.len() / 2;
        *v.select_nth_unstable(mid).1
    };
    let head = &steps[..steps.len().min(2 * RATE_CHANGE_STEPS)];
    let first = if head.is_empty() {
        median
    } else {
        median_of(head)
    };
    // A file that starts irregularly keeps the global median.
    let first = if head
        .iter()
        .filter(|&&s| classify(s, first).is_none())
        .count()
        * 2
        > head.len()
    {
        first
    } else {
        median
    };
    let mut segments = Vec::from([(0, first)]);
    let mut current = first;
    let mut k = 0;
    while k + RATE_CHANGE_STEPS <= steps.len() {
        if classify(steps[k], current).is_some() {
            let window = &steps[k..k + RATE_CHANGE_STEPS];
            let m = median_of(window);
            let tight = window
                .iter()
                .all(|&s| ((s - m) as f64).abs() <= 0.1 * m as f64);
            if tight && classify(m, current).is_some() {
                current = m;
                segments.push((k, m));
            }
        }
        k += 1;
    }
    segments
}

/// The kind of step `k` (`None`: nominal) and the row's interval, given the rate segments and
/// the index `segment` of the one containing `k`.
pub(crate) fn classify_in(
    step: i64,
    k: usize,
    segments: &[(usize, i64)],
    segment: usize,
) -> (Option<IrregularityKind>, i64) {
    let (start, nominal) = segments[segment];
    if segment > 0 && k == start {
        let from_ns = segments[segment - 1].1;
        return (
            Some(IrregularityKind::RateChange {
                from_ns,
                to_ns: nominal,
            }),
            step,
        );
    }
    match classify(step, nominal) {
        None => (None, step),
        Some(kind @ IrregularityKind::Gap { .. }) => (Some(kind), nominal),
        Some(kind) => (Some(kind), step),
    }
}

/// The samples of an increments CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct IncrementCsv {
    /// One sample per row, in file order.
    pub samples: Vec<IncrementSample>,
    /// True: the first sample's interval was not in the file and was set to the nominal one.
    pub first_interval_assumed: bool,
    /// The nominal interval: the median time step \[ns\].
    pub nominal_interval_ns: i64,
    /// Gaps and irregular steps (empty unless they were accepted).
    pub irregularities: Vec<Irregularity>,
}

/// Reads an increments CSV from a file, refusing gaps and irregular steps.
pub fn read_increments_csv(path: impl AsRef<Path>) -> Result<IncrementCsv> {
    read_increments_csv_with(path, CsvGaps::Refuse)
}

/// Reads an increments CSV from a file with the given gap handling.
pub fn read_increments_csv_with(path: impl AsRef<Path>, gaps: CsvGaps) -> Result<IncrementCsv> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: name.clone(),
        source,
    })?;
    parse_increments_csv_bytes(&bytes, &name, gaps)
}

/// Parses an increments CSV, refusing gaps; `source_name` labels errors. At least two rows are
/// needed.
pub fn parse_increments_csv(mut reader: impl BufRead, source_name: &str) -> Result<IncrementCsv> {
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes).map_err(|source| Error::Io {
        path: source_name.to_string(),
        source,
    })?;
    parse_increments_csv_bytes(&bytes, source_name, CsvGaps::Refuse)
}

/// Parses an increments CSV held in memory (see the module docs). Large inputs are parsed on two
/// threads (each half of the rows), with the same result and the same first error as one pass.
pub fn parse_increments_csv_bytes(
    bytes: &[u8],
    source_name: &str,
    gaps: CsvGaps,
) -> Result<IncrementCsv> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    // Find the header line.
    let mut offset = 0;
    let mut line = 0;
    let mut has_temperature = None;
    while offset < bytes.len() {
        let end = bytes[offset..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |p| offset + p);
        line += 1;
        let text = bytes[offset..end].trim_ascii();
        offset = (end + 1).min(bytes.len());
        if !text.is_empty() {
            has_temperature = Some(parse_header(text, source_name, line)?);
            break;
        }
    }
    let Some(has_temperature) = has_temperature else {
        return Err(Error::TooShort {
            what: "increments CSV header",
            needed: 1,
            found: 0,
        });
    };
    let expected = 7 + has_temperature as usize;
    let body = &bytes[offset..];
    let mut samples = parse_rows(body, line, expected, has_temperature, source_name)?;
    if samples.len() < 2 {
        return Err(Error::TooShort {
            what: "increments CSV rows",
            needed: 2,
            found: samples.len(),
        });
    }
    // The rows' line numbers, needed only to name a line in an error (rare): recomputed then.
    let line_of = |k: usize| data_line(body, line, k);
    let mut steps: Vec<i64> = Vec::with_capacity(samples.len() - 1);
    for k in 1..samples.len() {
        let (prev, t) = (samples[k - 1].time_ns, samples[k].time_ns);
        if t <= prev {
            return Err(Error::NonIncreasingTime {
                source_name: source_name.to_string(),
                line: line_of(k),
                previous_ns: prev,
                time_ns: t,
            });
        }
        steps.push(t.checked_sub(prev).ok_or_else(|| {
            parse_error(
                source_name,
                line_of(k),
                "time step overflows i64 nanoseconds",
            )
        })?);
    }
    let nominal = {
        let mut sorted = steps.clone();
        let mid = sorted.len() / 2;
        *sorted.select_nth_unstable(mid).1
    };
    let segments = rate_segments(&steps, nominal);
    let mut irregularities = Vec::new();
    samples[0].interval_ns = segments[0].1;
    let mut segment = 0;
    for (k, &step) in steps.iter().enumerate() {
        while segment + 1 < segments.len() && segments[segment + 1].0 <= k {
            segment += 1;
        }
        let (kind, interval) = classify_in(step, k, &segments, segment);
        let row = k + 1;
        if let Some(kind) = kind {
            let line = line_of(row);
            if gaps == CsvGaps::Refuse {
                return Err(parse_error(
                    source_name,
                    line,
                    describe(step, segments[segment].1, &kind),
                ));
            }
            irregularities.push(Irregularity {
                line,
                time_ns: samples[row].time_ns,
                step_ns: step,
                kind,
            });
        }
        samples[row].interval_ns = interval;
    }
    Ok(IncrementCsv {
        samples,
        first_interval_assumed: true,
        nominal_interval_ns: nominal,
        irregularities,
    })
}

/// Inputs at least this long are parsed on two threads.
const PARALLEL_BYTES: usize = 1 << 20;

/// Parses the data rows of `body` (whose first line is line `header_line + 1`); intervals are
/// left at zero.
fn parse_rows(
    body: &[u8],
    header_line: usize,
    expected: usize,
    has_temperature: bool,
    source_name: &str,
) -> Result<Vec<IncrementSample>> {
    if body.len() < PARALLEL_BYTES {
        let mut out = Vec::with_capacity(body.len() / 120 + 1);
        parse_chunk(
            body,
            header_line,
            expected,
            has_temperature,
            source_name,
            &mut out,
        )?;
        return Ok(out);
    }
    // Split at the first newline after the middle. A newline byte is never inside a UTF-8
    // sequence: each half is valid text if the whole is.
    let middle = body.len() / 2;
    let split = body[middle..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(body.len(), |p| middle + p + 1);
    let (first, second) = body.split_at(split);
    let (a, b) = std::thread::scope(|scope| {
        // The second half is numbered from 0; only an error needs its true line numbers, which
        // are shifted then by the newlines before it (not counted on the way: a serial pass).
        let worker = scope.spawn(move || {
            let mut out = Vec::with_capacity(second.len() / 120 + 1);
            parse_chunk(second, 0, expected, has_temperature, source_name, &mut out).map(|_| out)
        });
        let mut out = Vec::with_capacity(first.len() / 120 + 1);
        let a = parse_chunk(
            first,
            header_line,
            expected,
            has_temperature,
            source_name,
            &mut out,
        )
        .map(|_| out);
        (a, worker.join())
    });
    // The first error in file order wins.
    let mut out = a?;
    let second_line = || header_line + first.iter().filter(|&&b| b == b'\n').count();
    let b = b
        .map_err(|_| parse_error(source_name, second_line(), "the parser thread failed"))?
        .map_err(|e| match e {
            Error::Parse {
                source_name,
                line,
                message,
            } => Error::Parse {
                source_name,
                line: line + second_line(),
                message,
            },
            other => other,
        })?;
    out.extend_from_slice(&b);
    Ok(out)
}

/// Parses the data rows of one chunk (whose first line is line `first_line + 1`) into `out`;
/// returns the number of the chunk's last line.
pub(crate) fn parse_chunk(
    chunk: &[u8],
    first_line: usize,
    expected: usize,
    has_temperature: bool,
    source_name: &str,
    out: &mut Vec<IncrementSample>,
) -> Result<usize> {
    let chunk = std::str::from_utf8(chunk).map_err(|e| {
        let bad = first_line
            + 1
            + chunk[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
        parse_error(source_name, bad, "the line is not UTF-8 text")
    })?;
    // Well-formed rows in one pass; anything else (blank lines included) line by line.
    let bytes = chunk.as_bytes();
    let mut at = 0;
    let mut line = first_line;
    while at < bytes.len() {
        line += 1;
        let (time_ns, v, next) = match parse_line_fast(chunk, at, expected) {
            Some(row) => row,
            None => {
                let end = bytes[at..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .map_or(bytes.len(), |p| at + p);
                let text = chunk[at..end].trim_ascii();
                if text.is_empty() {
                    at = end + 1;
                    continue;
                }
                let (time_ns, v) = parse_row(text, expected, source_name, line)?;
                (time_ns, v, end + 1)
            }
        };
        at = next;
        let temperature = if has_temperature {
            SensorTemperature::Imu(Celsius(v[6]))
        } else {
            SensorTemperature::Unknown
        };
        out.push(IncrementSample::new(
            time_ns,
            0,
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
            temperature,
        ));
    }
    Ok(line)
}

/// The 1-based line of data row `k` of `body` (non-blank lines after the header).
pub(crate) fn data_line(body: &[u8], header_line: usize, k: usize) -> usize {
    // Blank lines are skipped by the parser, so count only non-blank ones.
    let mut row = 0;
    for (index, raw) in body.split(|&b| b == b'\n').enumerate() {
        if raw.trim_ascii().is_empty() {
            continue;
        }
        if row == k {
            return header_line + index + 1;
        }
        row += 1;
    }
    header_line
}

/// `None` for a nominal step (within the tolerance), else what it is.
pub(crate) fn classify(step: i64, nominal: i64) -> Option<IrregularityKind> {
    let ratio = step as f64 / nominal as f64;
    if (ratio - 1.0).abs() <= INTERVAL_TOLERANCE {
        return None;
    }
    let rows = ratio.round() as i64;
    if ratio >= 2.0 - INTERVAL_TOLERANCE && (ratio - rows as f64).abs() <= INTERVAL_TOLERANCE {
        Some(IrregularityKind::Gap {
            missing_ns: step - nominal,
            missing_rows: rows - 1,
        })
    } else {
        Some(IrregularityKind::Irregular)
    }
}

pub(crate) fn describe(step: i64, nominal: i64, kind: &IrregularityKind) -> String {
    let (s, n) = (format_ns_as_seconds(step), format_ns_as_seconds(nominal));
    match kind {
        IrregularityKind::Gap { missing_rows, .. } => format!(
            "time step {s} s is {:.2} times the nominal {n} s: about {missing_rows} row(s) missing before this line (a gap: refused; `--accept-gaps` reads it and bridges it)",
            step as f64 / nominal as f64
        ),
        IrregularityKind::Irregular => format!(
            "time step {s} s departs from the nominal {n} s by more than {}% (an irregular interval: refused; `--accept-gaps` reads it)",
            INTERVAL_TOLERANCE * 100.0
        ),
        IrregularityKind::RateChange { from_ns, to_ns } => format!(
            "the time step changes from {} s to {} s at this line and stays (a new IMU rate: refused; `--accept-gaps` reads it as one)",
            format_ns_as_seconds(*from_ns),
            format_ns_as_seconds(*to_ns)
        ),
    }
}

fn column_name(k: usize) -> &'static str {
    CSV_COLUMNS
        .get(k)
        .copied()
        .unwrap_or(CSV_TEMPERATURE_COLUMN)
}

/// The index of the first comma or newline in `bytes[from..]`, or `bytes.len()`; eight bytes at
/// a time (a word's delimiter bytes become zero bytes, and the lowest zero byte is found exactly
/// by the borrow trick `(w − 0x01…01) & !w & 0x80…80`).
#[inline]
fn next_delimiter(bytes: &[u8], from: usize) -> usize {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGH_BITS: u64 = 0x8080_8080_8080_8080;
    let zero_bytes = |w: u64| w.wrapping_sub(ONES) & !w & HIGH_BITS;
    let mut i = from;
    while let Some(word) = bytes
        .get(i..i + 8)
        .and_then(|w| <[u8; 8]>::try_from(w).ok())
    {
        let w = u64::from_le_bytes(word);
        let found = zero_bytes(w ^ (ONES * b',' as u64)) | zero_bytes(w ^ (ONES * b'\n' as u64));
        if found != 0 {
            return i + (found.trailing_zeros() / 8) as usize;
        }
        i += 8;
    }
    while i < bytes.len() && bytes[i] != b',' && bytes[i] != b'\n' {
        i += 1;
    }
    i
}

/// A well-formed data row starting at `text[from..]` in one pass: the time, the values, and the
/// index after the row's newline. `None` for anything else (a blank line, a wrong field count, a
/// field that is not a finite number, ...), which [`parse_row`]'s careful path then names. The
/// fields are sliced and parsed exactly as there, so a row accepted here has the same values.
#[inline]
fn parse_line_fast(text: &str, from: usize, expected: usize) -> Option<(i64, [f64; 7], usize)> {
    if !(2..=8).contains(&expected) {
        return None;
    }
    let bytes = text.as_bytes();
    let end = next_delimiter(bytes, from);
    if bytes.get(end) != Some(&b',') {
        return None;
    }
    let time_ns = parse_seconds_to_ns(text.get(from..end)?.trim_ascii())?;
    let mut values = [0.0; 7];
    let mut start = end + 1;
    let fields = expected - 1;
    for (k, value) in values.iter_mut().take(fields).enumerate() {
        let end = next_delimiter(bytes, start);
        // Commas between the fields; after the last one a newline or the end of the text.
        let last = k + 1 == fields;
        match bytes.get(end) {
            Some(b',') if !last => {}
            Some(b'\n') | None if last => {}
            _ => return None,
        }
        let x = parse_f64(text.get(start..end)?.trim_ascii())?;
        if !x.is_finite() {
            return None;
        }
        *value = x;
        start = end + 1;
    }
    Some((time_ns, values, start))
}

/// One data row: the fields are counted as they are read, never collected. Well-formed rows take
/// the one-pass path; the careful path below counts the fields first and names what is wrong.
#[inline]
pub(crate) fn parse_row(
    text: &str,
    expected: usize,
    source_name: &str,
    line: usize,
) -> Result<(i64, [f64; 7])> {
    // A line holds no newline: the one-pass row parser reads it whole or refuses it.
    if let Some((time_ns, values, _)) = parse_line_fast(text, 0, expected) {
        return Ok((time_ns, values));
    }
    // Fields are counted before any is read (a counting pass vectorises; nothing is collected).
    let found = text
        .as_bytes()
        .iter()
        .map(|&b| (b == b',') as usize)
        .sum::<usize>()
        + 1;
    if found != expected {
        return Err(parse_error(
            source_name,
            line,
            format!("expected {expected} comma-separated fields, found {found}"),
        ));
    }
    let mut values = [0.0; 7];
    let mut time_ns = 0;
    let mut n = 0;
    let mut rest = text;
    loop {
        let (field, next) = match rest.as_bytes().iter().position(|&b| b == b',') {
            Some(p) => (&rest[..p], Some(&rest[p + 1..])),
            None => (rest, None),
        };
        let field = field.trim_ascii();
        if n == 0 {
            time_ns = parse_seconds_to_ns(field).ok_or_else(|| {
                parse_error(
                    source_name,
                    line,
                    format!("time {} is not a finite number of seconds", excerpt(field)),
                )
            })?;
        } else {
            values[n - 1] = parse_f64(field).filter(|x| x.is_finite()).ok_or_else(|| {
                parse_error(
                    source_name,
                    line,
                    format!(
                        "{} = {} is not a finite number",
                        column_name(n),
                        excerpt(field)
                    ),
                )
            })?;
        }
        n += 1;
        match next {
            Some(r) => rest = r,
            None => break,
        }
    }
    Ok((time_ns, values))
}

/// Checks the header; returns whether the temperature column is present.
pub(crate) fn parse_header(text: &[u8], source_name: &str, line: usize) -> Result<bool> {
    let text = std::str::from_utf8(text).unwrap_or("");
    let mut names = text.split(',').map(str::trim);
    let required_ok = CSV_COLUMNS.iter().all(|c| names.next() == Some(*c));
    let extra: Vec<&str> = names.by_ref().take(2).collect();
    let ok = required_ok
        && extra.len() <= 1
        && extra.first().is_none_or(|c| *c == CSV_TEMPERATURE_COLUMN);
    if !ok {
        return Err(parse_error(
            source_name,
            line,
            format!(
                "header must be {} with an optional {CSV_TEMPERATURE_COLUMN}, found {}",
                CSV_COLUMNS.join(","),
                excerpt(text)
            ),
        ));
    }
    Ok(extra.len() == 1)
}

/// Parses seconds written as a decimal into exact integer nanoseconds (`"0.01"` is exactly
/// 10 000 000 ns). Digits beyond the ninth decimal are rounded half away from zero; exponent
/// notation falls back to `f64` and rounds to the nearest nanosecond. `None` for anything that is
/// not a finite number of seconds representable in `i64` nanoseconds.
pub fn parse_seconds_to_ns(text: &str) -> Option<i64> {
    let bytes = text.as_bytes();
    if let Some(ns) = nine_decimal_seconds(bytes) {
        return Some(ns);
    }
    let (negative, body) = match bytes.first()? {
        b'-' => (true, &bytes[1..]),
        b'+' => (false, &bytes[1..]),
        _ => (false, bytes),
    };
    let dot = body.iter().position(|&b| b == b'.');
    let (int_part, frac_part) = match dot {
        Some(p) => (&body[..p], &body[p + 1..]),
        None => (body, &body[body.len()..]),
    };
    let all_digits = |s: &[u8]| s.iter().all(|b| b.is_ascii_digit());
    if body.is_empty()
        || !all_digits(int_part)
        || !all_digits(frac_part)
        || (int_part.is_empty() && frac_part.is_empty())
        || int_part.len() > 18
    {
        return text.parse::<f64>().ok().and_then(s_to_ns);
    }
    let seconds = int_part
        .iter()
        .fold(0i64, |acc, &b| acc * 10 + (b - b'0') as i64);
    let mut nanos: i64 = 0;
    for k in 0..9 {
        nanos = nanos * 10 + frac_part.get(k).map_or(0, |b| (b - b'0') as i64);
    }
    if frac_part.get(9).is_some_and(|&b| b >= b'5') {
        nanos += 1;
    }
    let total = seconds.checked_mul(NANOS_PER_SECOND)?.checked_add(nanos)?;
    Some(if negative { -total } else { total })
}

/// The shape the project writes, `digits.ddddddddd` (1 to 18 integer digits, exactly nine
/// decimals, no sign), as nanoseconds; `None` for any other text.
#[inline]
fn nine_decimal_seconds(bytes: &[u8]) -> Option<i64> {
    let n = bytes.len();
    if !(11..=28).contains(&n) || bytes[n - 10] != b'.' {
        return None;
    }
    let mut seconds: i64 = 0;
    for &b in &bytes[..n - 10] {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        seconds = seconds * 10 + d as i64;
    }
    let first_eight = eight_digits(bytes, n - 9)? as i64;
    let ninth = bytes[n - 1].wrapping_sub(b'0');
    if ninth > 9 {
        return None;
    }
    seconds
        .checked_mul(NANOS_PER_SECOND)?
        .checked_add(first_eight * 10 + ninth as i64)
}

/// Formats integer nanoseconds as exact decimal seconds, for example `12.340000000`.
pub fn format_ns_as_seconds(ns: i64) -> String {
    let mut out = Vec::with_capacity(24);
    push_ns_as_seconds(&mut out, ns);
    String::from_utf8(out).unwrap_or_default()
}

/// Appends integer nanoseconds as exact decimal seconds (nine decimals) to `out`.
#[inline]
pub fn push_ns_as_seconds(out: &mut Vec<u8>, ns: i64) {
    if ns < 0 {
        out.push(b'-');
    }
    let abs = ns.unsigned_abs();
    let per = NANOS_PER_SECOND as u64;
    let mut int = itoa::Buffer::new();
    out.extend_from_slice(int.format(abs / per).as_bytes());
    out.push(b'.');
    let mut frac = abs % per;
    let mut digits = [b'0'; 9];
    for d in digits.iter_mut().rev() {
        *d = b'0' + (frac % 10) as u8;
        frac /= 10;
    }
    out.extend_from_slice(&digits);
}

/// Appends `x` in the shortest form that reads back to the same `f64` (NaN and infinities as
/// `NaN`, `inf`, `-inf`).
#[inline]
pub fn push_f64(out: &mut Vec<u8>, x: f64, buffer: &mut zmij::Buffer) {
    out.extend_from_slice(buffer.format(x).as_bytes());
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
    let mut out: Vec<u8> = Vec::with_capacity(1 << 16);
    out.extend_from_slice(CSV_COLUMNS.join(",").as_bytes());
    if with_temperature {
        out.push(b',');
        out.extend_from_slice(CSV_TEMPERATURE_COLUMN.as_bytes());
    }
    out.push(b'\n');
    let mut buffer = zmij::Buffer::new();
    for s in samples {
        push_ns_as_seconds(&mut out, s.time_ns);
        for v in s.gyro.iter().chain(s.accel.iter()) {
            out.push(b',');
            push_f64(&mut out, *v, &mut buffer);
        }
        if with_temperature {
            out.push(b',');
            push_f64(
                &mut out,
                s.temperature.mean().map_or(f64::NAN, |t| t.0),
                &mut buffer,
            );
        }
        out.push(b'\n');
        if out.len() > (1 << 16) - 512 {
            w.write_all(&out)?;
            out.clear();
        }
    }
    w.write_all(&out)
}
