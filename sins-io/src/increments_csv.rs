//! A plain CSV of increments.

use std::io::{BufRead, Write};
use std::path::Path;
use std::string::ToString;
use std::vec::Vec;

use nalgebra::Vector3;

use crate::decimal::parse_f64;
use crate::error::{Error, Result};
use crate::numbers::{parse_seconds_to_ns, push_f64, push_ns_as_seconds};
use crate::text::{excerpt, field_error, parse_error};
use crate::time_steps::{CsvGaps, Irregularity, SegmentCursor, TimeSteps, admit};
use sins_model::Celsius;
use sins_model::{IncrementSample, SensorTemperature};

/// The required columns, in order.
pub const CSV_COLUMNS: [&str; 7] = [
    "time", "dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z",
];
/// The optional temperature column.
pub const CSV_TEMPERATURE_COLUMN: &str = "temperature_c";

/// The samples of an increments CSV.
///
/// A plain CSV of increments.
///
/// ```text
/// time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z
/// 0.01,1.7e-6,-2.0e-7,7.3e-7,1.2e-5,3.0e-6,0.0980
/// ```
///
/// * `time` \[s\]: the **end** of the row's interval; each row is the increment over the interval
///   ending at its time. Times are read as exact decimals into integer nanoseconds and must
///   strictly increase.
/// * `dtheta_*` \[rad\] and `dv_*` [m/s]: angle and velocity increments in the body axes of the
///   caller's convention.
/// * Optional extra column `temperature_c` [°C]: one IMU temperature per row. Other extra columns
///   are an error (a typo must not be ignored).
/// * A UTF-8 byte-order mark at the start is accepted; blank lines are skipped.
///
/// **Intervals.** The IMU samples at a fixed rate: the nominal interval is the median of the time
/// steps (of the current stretch: a lasting change of the rate starts a new stretch, see
/// [`IrregularityKind::RateChange`](crate::IrregularityKind::RateChange)). Each row's interval is that nominal interval; a time step
/// that departs from it is either a **gap** (about twice the nominal or more: rows are missing
/// before this one) or **irregular** (any other departure of more than 25%). By default
/// ([`CsvGaps::Refuse`]) both are errors naming the line, so that a dropped row can never silently
/// turn into a sample that claims two intervals' worth of motion. With [`CsvGaps::Accept`] they are
/// reported, one entry per row, in [`IncrementCsv::irregularities`], and the row keeps the nominal
/// interval (a gap) or its own time step (an irregular step); consumers such as the navigator then
/// see the gap as the difference between a row's start and the previous row's end. Time-stamp
/// jitter within 25% is accepted silently, each row taking its own time step.
///
/// The first row's interval is not in the file; it takes the nominal one, and
/// [`IncrementCsv::first_interval_assumed`] says so: navigators start at the first row and do
/// not integrate its increment.
///
/// Malformed rows are errors that name their line and column; echoed fields are cut to a few
/// dozen characters. Fields are counted before anything is collected, so a line of millions of
/// commas costs no memory.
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
    let samples = parse_rows(body, line, expected, has_temperature, source_name)?;
    // The rows' line numbers, needed only to name a line in an error (rare): recomputed then.
    let line_of = |k: usize| data_line(body, line, k);
    apply_time_step_policy(samples, line_of, source_name, gaps)
}

/// The time-step policy of the module docs over samples read from any format: each row's
/// interval from its step (the first row's from the first stretch), gaps and irregular steps
/// refused with `line_of(row)` or, accepted, listed.
pub(crate) fn apply_time_step_policy(
    mut samples: Vec<IncrementSample>,
    line_of: impl Fn(usize) -> usize,
    source_name: &str,
    gaps: CsvGaps,
) -> Result<IncrementCsv> {
    let mut times = TimeSteps::default();
    for (k, sample) in samples.iter().enumerate() {
        times.push(sample.time_ns, || line_of(k), source_name)?;
    }
    let plan = times.plan()?;
    let mut irregularities = Vec::new();
    samples[0].interval_ns = plan.segments.first_interval_ns();
    let mut cursor = SegmentCursor::default();
    for (k, &step) in plan.steps.iter().enumerate() {
        let (kind, interval, nominal) = cursor.classify(&plan.segments, k, step);
        let row = k + 1;
        if let Some(kind) = kind {
            let time_ns = samples[row].time_ns;
            admit(
                gaps,
                kind,
                step,
                nominal,
                time_ns,
                line_of(row),
                source_name,
                &mut irregularities,
            )?;
        }
        samples[row].interval_ns = interval;
    }
    let nominal = plan.nominal_ns;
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
                column,
                field,
                message,
            } => Error::Parse {
                source_name,
                line: line + second_line(),
                column,
                field,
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
                field_error(
                    source_name,
                    line,
                    0,
                    "time",
                    format!("{} is not a finite number of seconds", excerpt(field)),
                )
            })?;
        } else {
            values[n - 1] = parse_f64(field).filter(|x| x.is_finite()).ok_or_else(|| {
                field_error(
                    source_name,
                    line,
                    n,
                    column_name(n),
                    format!("{} is not a finite number", excerpt(field)),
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
