//! The increments CSV of [`super::csv`] read in passes, for logs too large to hold in memory.
//!
//! [`IncrementCsvStream::open`] reads the file once for its time stamps only: it checks that they
//! increase, finds the nominal interval (the median step) and classifies every gap and irregular
//! step exactly as [`super::csv::read_increments_csv_with`] does, refusing them or recording them
//! by the same [`CsvGaps`] policy. [`IncrementCsvStream::samples`] then yields the samples, with
//! the same intervals and the same errors for malformed rows (naming the line), as often as a
//! caller needs a pass (a smoother needs two). Memory: eight bytes per row for the median, and
//! one line at a time.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::string::{String, ToString};
use std::vec::Vec;

use nalgebra::Vector3;

use super::csv::{
    CsvGaps, Irregularity, IrregularityKind, classify, describe, parse_header, parse_row,
    parse_seconds_to_ns,
};
use super::{excerpt, parse_error};
use crate::Celsius;
use crate::error::{Error, Result};
use crate::sample::{IncrementSample, SensorTemperature};

/// A large increments CSV, read in passes (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct IncrementCsvStream {
    path: PathBuf,
    name: String,
    has_temperature: bool,
    header_line: usize,
    nominal_interval_ns: i64,
    irregularities: Vec<Irregularity>,
    rows: usize,
    first_ns: i64,
    last_ns: i64,
}

fn open_reader(path: &Path, name: &str) -> Result<BufReader<File>> {
    File::open(path)
        .map(|f| BufReader::with_capacity(1 << 16, f))
        .map_err(|source| Error::Io {
            path: name.to_string(),
            source,
        })
}

/// Reads the next line into `buf` (without the newline); `false` at the end.
fn next_line(reader: &mut BufReader<File>, buf: &mut String, name: &str) -> Result<bool> {
    buf.clear();
    match reader.read_line(buf) {
        Ok(0) => Ok(false),
        Ok(_) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::InvalidData => Err(Error::Parse {
            source_name: name.to_string(),
            line: 0,
            message: "the file is not UTF-8 text".into(),
        }),
        Err(source) => Err(Error::Io {
            path: name.to_string(),
            source,
        }),
    }
}

impl IncrementCsvStream {
    /// The first pass: header, time stamps, nominal interval, gaps (see the module docs).
    pub fn open(path: impl AsRef<Path>, gaps: CsvGaps) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let name = path.display().to_string();
        let mut reader = open_reader(&path, &name)?;
        let mut buf = String::new();
        let mut line = 0;
        let mut has_temperature = None;
        while next_line(&mut reader, &mut buf, &name)? {
            line += 1;
            let text = buf.strip_prefix('\u{feff}').unwrap_or(&buf).trim_ascii();
            if !text.is_empty() {
                has_temperature = Some(parse_header(text.as_bytes(), &name, line)?);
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
        let header_line = line;
        let (mut first_ns, mut last_ns): (Option<i64>, i64) = (None, 0);
        let mut steps: Vec<i64> = Vec::new();
        while next_line(&mut reader, &mut buf, &name)? {
            line += 1;
            let text = buf.trim_ascii();
            if text.is_empty() {
                continue;
            }
            let field = text.split(',').next().unwrap_or("").trim_ascii();
            let t = parse_seconds_to_ns(field).ok_or_else(|| {
                parse_error(
                    &name,
                    line,
                    format!("time {} is not a finite number of seconds", excerpt(field)),
                )
            })?;
            if first_ns.is_some() {
                if t <= last_ns {
                    return Err(Error::NonIncreasingTime {
                        source_name: name,
                        line,
                        previous_ns: last_ns,
                        time_ns: t,
                    });
                }
                steps.push(t.checked_sub(last_ns).ok_or_else(|| {
                    parse_error(&name, line, "time step overflows i64 nanoseconds")
                })?);
            } else {
                first_ns = Some(t);
            }
            last_ns = t;
        }
        let rows = steps.len() + usize::from(first_ns.is_some());
        if rows < 2 {
            return Err(Error::TooShort {
                what: "increments CSV rows",
                needed: 2,
                found: rows,
            });
        }
        let nominal = {
            let mut sorted = steps.clone();
            let mid = sorted.len() / 2;
            *sorted.select_nth_unstable(mid).1
        };
        let mut stream = Self {
            path,
            name,
            has_temperature,
            header_line,
            nominal_interval_ns: nominal,
            irregularities: Vec::new(),
            rows,
            first_ns: first_ns.unwrap_or(0),
            last_ns,
        };
        // The lines of the irregular steps (rare): one more pass over the times, only then.
        if steps.iter().any(|&s| classify(s, nominal).is_some()) {
            let mut pass = stream.times()?;
            let mut previous: Option<i64> = None;
            while let Some((t, line)) = pass.next_time()? {
                if let Some(p) = previous {
                    let step = t - p;
                    if let Some(kind) = classify(step, nominal) {
                        if gaps == CsvGaps::Refuse {
                            return Err(parse_error(
                                &stream.name,
                                line,
                                describe(step, nominal, &kind),
                            ));
                        }
                        stream.irregularities.push(Irregularity {
                            line,
                            time_ns: t,
                            step_ns: step,
                            kind,
                        });
                    }
                }
                previous = Some(t);
            }
        }
        Ok(stream)
    }

    /// The file opened past its header.
    fn after_header(&self) -> Result<(BufReader<File>, String)> {
        let mut reader = open_reader(&self.path, &self.name)?;
        let mut buf = String::new();
        for _ in 0..self.header_line {
            next_line(&mut reader, &mut buf, &self.name)?;
        }
        Ok((reader, buf))
    }

    fn times(&self) -> Result<TimePass> {
        let (reader, buf) = self.after_header()?;
        Ok(TimePass {
            reader,
            buf,
            line: self.header_line,
            name: self.name.clone(),
        })
    }

    /// The file name.
    pub fn source_name(&self) -> &str {
        &self.name
    }

    /// The nominal interval: the median time step \[ns\].
    pub fn nominal_interval_ns(&self) -> i64 {
        self.nominal_interval_ns
    }

    /// The gaps and irregular steps (empty unless accepted).
    pub fn irregularities(&self) -> &[Irregularity] {
        &self.irregularities
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows
    }

    /// Always false (a stream has at least two rows).
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// The first and last row's times \[ns\].
    pub fn span_ns(&self) -> (i64, i64) {
        (self.first_ns, self.last_ns)
    }

    /// A pass over the samples (see the module docs).
    pub fn samples(&self) -> Result<IncrementRows> {
        let (reader, buf) = self.after_header()?;
        Ok(IncrementRows {
            reader,
            buf,
            line: self.header_line,
            name: self.name.clone(),
            expected: 7 + self.has_temperature as usize,
            has_temperature: self.has_temperature,
            nominal: self.nominal_interval_ns,
            previous: None,
            failed: false,
        })
    }
}

/// The time stamps of a pass.
struct TimePass {
    reader: BufReader<File>,
    buf: String,
    line: usize,
    name: String,
}

impl TimePass {
    fn next_time(&mut self) -> Result<Option<(i64, usize)>> {
        loop {
            if !next_line(&mut self.reader, &mut self.buf, &self.name)? {
                return Ok(None);
            }
            self.line += 1;
            let text = self.buf.trim_ascii();
            if text.is_empty() {
                continue;
            }
            let field = text.split(',').next().unwrap_or("").trim_ascii();
            let t = parse_seconds_to_ns(field)
                .ok_or_else(|| parse_error(&self.name, self.line, "time changed while reading"))?;
            return Ok(Some((t, self.line)));
        }
    }
}

/// The samples of one pass over an [`IncrementCsvStream`]: `Result`s, ending after the first
/// error.
pub struct IncrementRows {
    reader: BufReader<File>,
    buf: String,
    line: usize,
    name: String,
    expected: usize,
    has_temperature: bool,
    nominal: i64,
    previous: Option<i64>,
    failed: bool,
}

impl IncrementRows {
    fn next_sample(&mut self) -> Result<Option<IncrementSample>> {
        loop {
            if !next_line(&mut self.reader, &mut self.buf, &self.name)? {
                return Ok(None);
            }
            self.line += 1;
            let text = self.buf.trim_ascii();
            if text.is_empty() {
                continue;
            }
            let (time_ns, v) = parse_row(text, self.expected, &self.name, self.line)?;
            let interval_ns = match self.previous {
                None => self.nominal,
                Some(p) => {
                    if time_ns <= p {
                        return Err(Error::NonIncreasingTime {
                            source_name: self.name.clone(),
                            line: self.line,
                            previous_ns: p,
                            time_ns,
                        });
                    }
                    let step = time_ns - p;
                    match classify(step, self.nominal) {
                        None | Some(IrregularityKind::Irregular) => step,
                        Some(IrregularityKind::Gap { .. }) => self.nominal,
                    }
                }
            };
            self.previous = Some(time_ns);
            let temperature = if self.has_temperature {
                SensorTemperature::Imu(Celsius(v[6]))
            } else {
                SensorTemperature::Unknown
            };
            return Ok(Some(IncrementSample::new(
                time_ns,
                interval_ns,
                Vector3::new(v[0], v[1], v[2]),
                Vector3::new(v[3], v[4], v[5]),
                temperature,
            )));
        }
    }
}

impl Iterator for IncrementRows {
    type Item = Result<IncrementSample>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        match self.next_sample() {
            Ok(Some(s)) => Some(Ok(s)),
            Ok(None) => None,
            Err(e) => {
                self.failed = true;
                Some(Err(e))
            }
        }
    }
}
