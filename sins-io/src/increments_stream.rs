//! The increments CSV of [`crate::read_increments_csv`] read in passes, for logs too large to hold in memory.

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::string::{String, ToString};
use std::vec::Vec;

use crate::error::{Error, Result};
use crate::increments_csv::{data_line, parse_chunk, parse_header};
use crate::numbers::parse_seconds_to_ns;
use crate::text::{excerpt, parse_error};
use crate::time_steps::{CsvGaps, Irregularity, RateSegments, SegmentCursor, TimeSteps, admit};
use sins_model::IncrementSample;

/// Bytes read per block of lines.
const BLOCK_BYTES: usize = 1 << 20;

/// A large increments CSV, read in passes (see the module docs).
///
/// The increments CSV of [`crate::read_increments_csv`] read in passes, for logs too large to hold in memory.
///
/// [`IncrementCsvStream::open`] reads the file once for its time stamps only: it checks that they
/// increase, finds the nominal interval (the median step) and classifies every gap and irregular
/// step exactly as [`crate::read_increments_csv_with`] does, refusing them or recording them
/// by the same [`CsvGaps`] policy. [`IncrementCsvStream::samples`] then yields the samples, with
/// the same intervals and the same errors for malformed rows (naming the line), as often as a
/// caller needs a pass (a smoother needs two). Each pass reads blocks of whole lines (about
/// 1 MiB) and parses a block's rows with the in-memory reader's row parser. Memory: eight bytes
/// per row for the median, and one block.
#[derive(Clone, Debug, PartialEq)]
pub struct IncrementCsvStream {
    path: PathBuf,
    name: String,
    has_temperature: bool,
    header_line: usize,
    /// The byte offset of the line after the header.
    data_offset: u64,
    /// Bytes per block of lines.
    block_bytes: usize,
    nominal_interval_ns: i64,
    /// The rate segments `(first step index, interval)`.
    segments: RateSegments,
    irregularities: Vec<Irregularity>,
    rows: usize,
    first_ns: i64,
    last_ns: i64,
}

fn io_error(name: &str, source: std::io::Error) -> Error {
    Error::Io {
        path: name.to_string(),
        source,
    }
}

/// A file's complete lines, a block at a time: each refill reads at least `block_bytes` more
/// (growing the buffer for a longer line), and hands out everything up to the last newline; the
/// partial line after it starts the next block. The last block may end without a newline.
struct LineBlocks {
    file: File,
    buf: Vec<u8>,
    /// `buf[..filled]` holds data, `buf[..ready]` was handed out last.
    filled: usize,
    ready: usize,
    end_of_file: bool,
    block_bytes: usize,
}

impl LineBlocks {
    fn open(path: &Path, name: &str, offset: u64, block_bytes: usize) -> Result<Self> {
        let mut file = File::open(path).map_err(|e| io_error(name, e))?;
        file.seek(SeekFrom::Start(offset))
            .map_err(|e| io_error(name, e))?;
        Ok(Self {
            file,
            buf: Vec::new(),
            filled: 0,
            ready: 0,
            end_of_file: false,
            block_bytes: block_bytes.max(1),
        })
    }

    /// The next run of whole lines, or `None` at the end of the file.
    fn next_block(&mut self, name: &str) -> Result<Option<&[u8]>> {
        self.buf.copy_within(self.ready..self.filled, 0);
        self.filled -= self.ready;
        self.ready = 0;
        // The carried-over partial line holds no newline: search only what is read after it.
        let mut searched = self.filled;
        loop {
            if let Some(p) = self.buf[searched..self.filled]
                .iter()
                .rposition(|&b| b == b'\n')
            {
                self.ready = searched + p + 1;
                break;
            }
            searched = self.filled;
            if self.end_of_file {
                self.ready = self.filled;
                break;
            }
            let want = self.filled + self.block_bytes;
            if self.buf.len() < want {
                self.buf.resize(want, 0);
            }
            while self.filled < want {
                match self.file.read(&mut self.buf[self.filled..want]) {
                    Ok(0) => {
                        self.end_of_file = true;
                        break;
                    }
                    Ok(n) => self.filled += n,
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => return Err(io_error(name, e)),
                }
            }
        }
        Ok((self.ready > 0).then(|| &self.buf[..self.ready]))
    }
}

/// A block as text; invalid UTF-8 is refused with its line, as the in-memory reader does.
fn block_text<'b>(block: &'b [u8], first_line: usize, name: &str) -> Result<&'b str> {
    std::str::from_utf8(block).map_err(|e| {
        let bad = first_line
            + 1
            + block[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
        parse_error(name, bad, "the line is not UTF-8 text")
    })
}

/// Calls `each(time, line)` for every non-blank line of `block`; returns the block's last line.
fn times_of_block(
    block: &[u8],
    first_line: usize,
    name: &str,
    mut each: impl FnMut(i64, usize) -> Result<()>,
) -> Result<usize> {
    let text = block_text(block, first_line, name)?;
    let mut line = first_line;
    let mut at = 0;
    while at < text.len() {
        line += 1;
        let end = text[at..].find('\n').map_or(text.len(), |p| at + p);
        let row = text[at..end].trim_ascii();
        at = end + 1;
        if row.is_empty() {
            continue;
        }
        let field = row.split(',').next().unwrap_or("").trim_ascii();
        let t = parse_seconds_to_ns(field).ok_or_else(|| {
            parse_error(
                name,
                line,
                format!("time {} is not a finite number of seconds", excerpt(field)),
            )
        })?;
        each(t, line)?;
    }
    Ok(line)
}

impl IncrementCsvStream {
    /// The first pass: header, time stamps, nominal interval, gaps (see the module docs).
    pub fn open(path: impl AsRef<Path>, gaps: CsvGaps) -> Result<Self> {
        Self::open_with_blocks(path.as_ref(), gaps, BLOCK_BYTES)
    }

    fn open_with_blocks(path: &Path, gaps: CsvGaps, block_bytes: usize) -> Result<Self> {
        let path = path.to_path_buf();
        let name = path.display().to_string();
        let (header_line, data_offset, has_temperature) = read_header(&path, &name)?;
        let mut stream = Self {
            path,
            name,
            has_temperature,
            header_line,
            data_offset,
            block_bytes,
            nominal_interval_ns: 0,
            segments: RateSegments::default(),
            irregularities: Vec::new(),
            rows: 0,
            first_ns: 0,
            last_ns: 0,
        };
        let mut times = TimeSteps::default();
        stream.for_each_time(|t, line| times.push(t, || line, &stream.name))?;
        let plan = times.plan()?;
        stream.nominal_interval_ns = plan.nominal_ns;
        stream.rows = plan.rows();
        stream.first_ns = plan.first_ns;
        stream.last_ns = plan.last_ns;
        // The lines of the irregular steps (rare): one more pass over the times, only then.
        if plan.any_irregular() {
            let mut irregularities = Vec::new();
            let mut cursor = SegmentCursor::default();
            let mut k = 0usize;
            let mut first = true;
            stream.for_each_time(|t, line| {
                if first {
                    first = false;
                    return Ok(());
                }
                let step = plan.steps[k];
                if let (Some(kind), _, nominal) = cursor.classify(&plan.segments, k, step) {
                    admit(
                        gaps,
                        kind,
                        step,
                        nominal,
                        t,
                        line,
                        &stream.name,
                        &mut irregularities,
                    )?;
                }
                k += 1;
                Ok(())
            })?;
            stream.irregularities = irregularities;
        }
        stream.segments = plan.segments;
        Ok(stream)
    }

    /// One pass over the time stamps: `each(time, line)` for every data row.
    fn for_each_time(&self, mut each: impl FnMut(i64, usize) -> Result<()>) -> Result<()> {
        let mut blocks =
            LineBlocks::open(&self.path, &self.name, self.data_offset, self.block_bytes)?;
        let mut line = self.header_line;
        while let Some(block) = blocks.next_block(&self.name)? {
            line = times_of_block(block, line, &self.name, &mut each)?;
        }
        Ok(())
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
        Ok(IncrementRows {
            blocks: LineBlocks::open(&self.path, &self.name, self.data_offset, self.block_bytes)?,
            block: Vec::new(),
            next: 0,
            line: self.header_line,
            name: self.name.clone(),
            expected: 7 + self.has_temperature as usize,
            has_temperature: self.has_temperature,
            segments: self.segments.clone(),
            cursor: SegmentCursor::default(),
            step: 0,
            previous: None,
            pending: None,
            failed: false,
        })
    }
}

impl IncrementCsvStream {
    /// A pass over the samples parsed a block ahead on a second thread, so that reading overlaps
    /// the caller's work: the same samples and the same errors as [`IncrementCsvStream::samples`].
    /// The thread ends with the pass (or when the rows are dropped).
    pub fn samples_in_background(&self) -> Result<BackgroundRows> {
        let mut rows = self.samples()?;
        let (sender, receiver) = std::sync::mpsc::sync_channel(2);
        std::thread::Builder::new()
            .name("sins-csv-rows".into())
            .spawn(move || {
                loop {
                    let (samples, last) = match rows.refill() {
                        Ok(true) => (
                            Block::Samples(core::mem::take(&mut rows.block)),
                            rows.pending.take().map(Block::Failed),
                        ),
                        Ok(false) => (Block::End, None),
                        Err(e) => (Block::Failed(e), None),
                    };
                    let more = matches!(samples, Block::Samples(_));
                    if sender.send(samples).is_err() {
                        return;
                    }
                    if let Some(error) = last {
                        let _ = sender.send(error);
                        return;
                    }
                    if !more {
                        return;
                    }
                }
            })
            .map_err(|e| io_error(&self.name, e))?;
        Ok(BackgroundRows {
            blocks: receiver,
            block: Vec::new(),
            next: 0,
            done: false,
            name: self.name.clone(),
        })
    }
}

/// What the background thread hands over.
enum Block {
    Samples(Vec<IncrementSample>),
    End,
    Failed(Error),
}

/// The samples of one pass parsed on a second thread
/// ([`IncrementCsvStream::samples_in_background`]): `Result`s, ending after the first error.
pub struct BackgroundRows {
    blocks: std::sync::mpsc::Receiver<Block>,
    block: Vec<IncrementSample>,
    next: usize,
    done: bool,
    name: String,
}

impl Iterator for BackgroundRows {
    type Item = Result<IncrementSample>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(&sample) = self.block.get(self.next) {
                self.next += 1;
                return Some(Ok(sample));
            }
            if self.done {
                return None;
            }
            match self.blocks.recv() {
                Ok(Block::Samples(block)) => {
                    self.block = block;
                    self.next = 0;
                }
                Ok(Block::End) => self.done = true,
                Ok(Block::Failed(e)) => {
                    self.done = true;
                    return Some(Err(e));
                }
                // The thread ended without saying so: never a silently short pass.
                Err(_) => {
                    self.done = true;
                    return Some(Err(parse_error(
                        &self.name,
                        0,
                        "the reading thread stopped before the end of the file",
                    )));
                }
            }
        }
    }
}

/// The header: its line number, the byte offset after it, and whether the temperature column is
/// there. Blank lines before it are skipped; a UTF-8 byte-order mark is accepted.
fn read_header(path: &Path, name: &str) -> Result<(usize, u64, bool)> {
    let file = File::open(path).map_err(|e| io_error(name, e))?;
    let mut reader = BufReader::with_capacity(1 << 12, file);
    let mut buf = Vec::new();
    let (mut line, mut offset) = (0, 0u64);
    loop {
        buf.clear();
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|e| io_error(name, e))?;
        if n == 0 {
            return Err(Error::TooShort {
                what: "increments CSV header",
                needed: 1,
                found: 0,
            });
        }
        line += 1;
        offset += n as u64;
        let text = if line == 1 {
            buf.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&buf)
        } else {
            &buf
        };
        let text = text.trim_ascii();
        if !text.is_empty() {
            return Ok((line, offset, parse_header(text, name, line)?));
        }
    }
}

/// The samples of one pass over an [`IncrementCsvStream`]: `Result`s, ending after the first
/// error.
pub struct IncrementRows {
    blocks: LineBlocks,
    /// The current block's samples, and the next one to hand out.
    block: Vec<IncrementSample>,
    next: usize,
    /// The last line read.
    line: usize,
    name: String,
    expected: usize,
    has_temperature: bool,
    /// The rate segments, the walk over them, and the index of the next step.
    segments: RateSegments,
    cursor: SegmentCursor,
    step: usize,
    previous: Option<i64>,
    /// The error of a malformed row, handed out after the rows before it.
    pending: Option<Error>,
    failed: bool,
}

impl IncrementRows {
    /// Parses the next block of lines into `self.block`, with the intervals: `false` at the end.
    /// A malformed row keeps the block's rows before it, and its error is handed out after
    /// them (`self.pending`), as a line-by-line reader would.
    fn refill(&mut self) -> Result<bool> {
        self.block.clear();
        self.next = 0;
        while self.block.is_empty() && self.pending.is_none() {
            let Some(bytes) = self.blocks.next_block(&self.name)? else {
                return Ok(false);
            };
            let first_line = self.line;
            match parse_chunk(
                bytes,
                first_line,
                self.expected,
                self.has_temperature,
                &self.name,
                &mut self.block,
            ) {
                Ok(last_line) => self.line = last_line,
                Err(e) => self.pending = Some(e),
            }
            for k in 0..self.block.len() {
                let time_ns = self.block[k].time_ns;
                self.block[k].interval_ns = match self.previous {
                    None => self.segments.first_interval_ns(),
                    Some(p) if time_ns <= p => {
                        return Err(Error::NonIncreasingTime {
                            source_name: self.name.clone(),
                            line: data_line(bytes, first_line, k),
                            previous_ns: p,
                            time_ns,
                        });
                    }
                    Some(p) => {
                        let step = time_ns - p;
                        let k = self.step;
                        self.step += 1;
                        self.cursor.classify(&self.segments, k, step).1
                    }
                };
                self.previous = Some(time_ns);
            }
        }
        Ok(true)
    }

    fn next_sample(&mut self) -> Result<Option<IncrementSample>> {
        loop {
            if let Some(&sample) = self.block.get(self.next) {
                self.next += 1;
                return Ok(Some(sample));
            }
            if let Some(e) = self.pending.take() {
                return Err(e);
            }
            if !self.refill()? {
                return Ok(None);
            }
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

#[cfg(test)]
mod tests {
    //! Block boundaries anywhere: the stream with tiny blocks reads what the in-memory reader
    //! reads, errors and lines included.
    use super::*;
    use crate::increments_csv::read_increments_csv_with;
    use std::format;

    fn compare(name: &str, text: &[u8], gaps: CsvGaps) {
        let dir = std::env::temp_dir().join(format!("sins-stream-blocks-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let whole = read_increments_csv_with(&path, gaps);
        for block_bytes in [1, 2, 7, 33, 64, 4096, BLOCK_BYTES] {
            let stream = IncrementCsvStream::open_with_blocks(&path, gaps, block_bytes);
            let context = format!("{name}, blocks of {block_bytes}");
            match (&whole, stream) {
                (Ok(w), Ok(s)) => {
                    assert_eq!(s.nominal_interval_ns(), w.nominal_interval_ns, "{context}");
                    assert_eq!(s.irregularities(), &w.irregularities[..], "{context}");
                    let rows: Vec<IncrementSample> =
                        s.samples().unwrap().collect::<Result<_>>().unwrap();
                    assert_eq!(rows, w.samples, "{context}");
                    let rows: Vec<IncrementSample> = s
                        .samples_in_background()
                        .unwrap()
                        .collect::<Result<_>>()
                        .unwrap();
                    assert_eq!(rows, w.samples, "{context}, in the background");
                }
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{context}"),
                (Err(a), Ok(s)) => {
                    let b = s.samples().unwrap().find_map(|r| r.err());
                    assert_eq!(Some(a.to_string()), b.map(|e| e.to_string()), "{context}");
                    // The background pass fails the same way, and stops there.
                    let mut rows = s.samples_in_background().unwrap();
                    let b = rows.by_ref().find_map(|r| r.err());
                    assert_eq!(Some(a.to_string()), b.map(|e| e.to_string()));
                    assert!(rows.next().is_none(), "{context}: rows after the error");
                }
                (Ok(_), Err(e)) => panic!("{context}: the stream refused it: {e}"),
            }
        }
    }

    fn rows(n: usize, step_ms: usize) -> std::string::String {
        let mut text = std::string::String::new();
        for k in 0..n {
            let t = k * step_ms;
            text.push_str(&format!(
                "{}.{:03},{},-2.5e-7,0.0,{},0.1,-9.8\n",
                t / 1000,
                t % 1000,
                k as f64 * 1.0e-6,
                1.0 / (k as f64 + 3.0)
            ));
        }
        text
    }

    #[test]
    fn tiny_blocks_read_what_the_whole_file_reads() {
        let header = "time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n";
        let body = rows(60, 10);
        let plain = format!("{header}{body}");
        compare("plain.csv", plain.as_bytes(), CsvGaps::Refuse);
        // No newline at the end, CR LF endings, blank lines, a byte-order mark, blank lines
        // before the header, a line much longer than a block (spaces inside the fields).
        compare(
            "no_newline.csv",
            plain.trim_end().as_bytes(),
            CsvGaps::Refuse,
        );
        compare(
            "crlf.csv",
            plain.replace('\n', "\r\n").as_bytes(),
            CsvGaps::Refuse,
        );
        let blanks = plain.replacen("\n0.1", "\n\n  \n0.1", 1);
        compare("blanks.csv", blanks.as_bytes(), CsvGaps::Refuse);
        compare(
            "bom.csv",
            format!("\u{feff}{plain}").as_bytes(),
            CsvGaps::Refuse,
        );
        compare(
            "before.csv",
            format!("\n \n{plain}").as_bytes(),
            CsvGaps::Refuse,
        );
        let long = plain.replacen(",0.1,", &format!(",{}0.1,", " ".repeat(5000)), 3);
        compare("long_line.csv", long.as_bytes(), CsvGaps::Refuse);
        // Gaps, refused and accepted; time going backwards; a bad value; bad UTF-8.
        let mut lines: Vec<&str> = plain.lines().collect();
        lines.remove(30);
        lines.remove(40);
        let gapped = lines.join("\n");
        compare("gap_refused.csv", gapped.as_bytes(), CsvGaps::Refuse);
        compare("gap_accepted.csv", gapped.as_bytes(), CsvGaps::Accept);
        let mut back: Vec<&str> = plain.lines().collect();
        back.swap(20, 21);
        compare("back.csv", back.join("\n").as_bytes(), CsvGaps::Refuse);
        let bad_value = plain.replacen(",0.1,", ",0.1x,", 1);
        compare("bad_value.csv", bad_value.as_bytes(), CsvGaps::Refuse);
        let mut bad_utf8 = plain.clone().into_bytes();
        let at = plain.match_indices('\n').nth(25).unwrap().0 + 3;
        bad_utf8[at] = 0xFF;
        compare("bad_utf8.csv", &bad_utf8, CsvGaps::Refuse);
        compare("header_only.csv", header.as_bytes(), CsvGaps::Refuse);
        compare("empty.csv", b"", CsvGaps::Refuse);
    }

    /// A malformed row ends a pass after exactly the rows before it, in the foreground and in the
    /// background, wherever the block boundaries fall; the first data row included.
    #[test]
    fn a_malformed_row_ends_the_pass_after_the_rows_before_it() {
        let header = "time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n";
        let plain = format!("{header}{}", rows(50, 10));
        let dir = std::env::temp_dir().join(format!("sins-stream-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let clean_path = dir.join("clean.csv");
        std::fs::write(&clean_path, &plain).unwrap();
        let clean = read_increments_csv_with(&clean_path, CsvGaps::Refuse).unwrap();
        for bad_row in [0, 1, 29, 49] {
            let mut lines: Vec<std::string::String> = plain.lines().map(Into::into).collect();
            lines[bad_row + 1] = lines[bad_row + 1].replacen(",-2.5e-7,", ",-2.5e-7x,", 1);
            let path = dir.join(format!("bad_{bad_row}.csv"));
            std::fs::write(&path, lines.join("\n")).unwrap();
            for block_bytes in [1, 40, 200, BLOCK_BYTES] {
                let stream =
                    IncrementCsvStream::open_with_blocks(&path, CsvGaps::Refuse, block_bytes)
                        .unwrap();
                let passes: [std::boxed::Box<dyn Iterator<Item = Result<IncrementSample>>>; 2] = [
                    std::boxed::Box::new(stream.samples().unwrap()),
                    std::boxed::Box::new(stream.samples_in_background().unwrap()),
                ];
                for (pass, rows) in passes.into_iter().enumerate() {
                    let got: Vec<Result<IncrementSample>> = rows.collect();
                    let context = format!("row {bad_row}, blocks of {block_bytes}, pass {pass}");
                    assert_eq!(got.len(), bad_row + 1, "{context}");
                    for (k, r) in got[..bad_row].iter().enumerate() {
                        assert_eq!(r.as_ref().unwrap(), &clean.samples[k], "{context}");
                    }
                    let error = got[bad_row].as_ref().unwrap_err().to_string();
                    assert!(
                        error.contains(&format!(":{}: field `dtheta_y` (column 3)", bad_row + 2)),
                        "{context}: {error}"
                    );
                }
            }
        }
    }

    /// A file that changes between the passes: the samples pass still refuses time going
    /// backwards, naming its line (here after a blank line).
    #[test]
    fn a_file_changed_between_passes_is_refused_at_its_line() {
        let header = "time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n";
        let plain = format!("{header}{}", rows(40, 10));
        let dir = std::env::temp_dir().join(format!("sins-stream-change-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("changing.csv");
        for block_bytes in [5, 64, BLOCK_BYTES] {
            std::fs::write(&path, &plain).unwrap();
            let stream =
                IncrementCsvStream::open_with_blocks(&path, CsvGaps::Refuse, block_bytes).unwrap();
            let mut lines: Vec<std::string::String> = plain.lines().map(Into::into).collect();
            lines.swap(20, 21);
            lines.insert(5, std::string::String::new());
            std::fs::write(&path, lines.join("\n")).unwrap();
            let error = stream.samples().unwrap().find_map(|r| r.err()).unwrap();
            // Line 22 of the original file (the 21st data row) moved down by the blank line.
            assert!(
                error
                    .to_string()
                    .starts_with(&format!("{}:23: ", path.display())),
                "blocks of {block_bytes}: {error}"
            );
        }
    }
}

#[cfg(test)]
mod fuzz {
    //! Mutated files: the stream never panics, never accepts what the in-memory reader refuses,
    //! and never refuses what it accepts (then reading the same samples), for any block size.
    use super::*;
    use crate::increments_csv::read_increments_csv_with;
    use proptest::prelude::*;
    use std::format;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        #[test]
        fn the_stream_agrees_with_the_reader_on_mutated_files(
            cut in 0usize..2000,
            flips in prop::collection::vec((0usize..2000, any::<u8>()), 0..6),
            blocks in prop::sample::select(std::vec![1usize, 13, 4096]),
            gaps in prop::sample::select(std::vec![CsvGaps::Refuse, CsvGaps::Accept]),
        ) {
            let mut text = std::string::String::from("time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n");
            for k in 0..25 {
                text.push_str(&format!("{}.{:02}0000000,{:e},0.5,-1,{},2e-3,9.8\n", k / 100, k % 100, k as f64 * 1e-7, 1.0 / 7.0));
            }
            let mut bytes = text.into_bytes();
            for (i, b) in &flips {
                let n = bytes.len();
                bytes[*i % n] = *b;
            }
            bytes.truncate(cut.min(bytes.len()));
            let dir = std::env::temp_dir().join(format!("sins-stream-fuzz-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let path = dir.join("fuzz.csv");
            std::fs::write(&path, &bytes).unwrap();
            let whole = read_increments_csv_with(&path, gaps);
            let read = |background: bool| -> Result<Vec<IncrementSample>> {
                let stream = IncrementCsvStream::open_with_blocks(&path, gaps, blocks)?;
                if background {
                    stream.samples_in_background()?.collect()
                } else {
                    stream.samples()?.collect()
                }
            };
            for background in [false, true] {
                match (&whole, read(background)) {
                    (Ok(w), Ok(s)) => prop_assert_eq!(&w.samples, &s),
                    (Err(_), Err(_)) => {}
                    (Ok(_), Err(e)) => prop_assert!(false, "the stream refused it: {}", e),
                    (Err(e), Ok(_)) => prop_assert!(false, "the stream accepted it: {}", e),
                }
            }
        }
    }
}
