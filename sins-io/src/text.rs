//! Text helpers of the readers: opening a file with its name in the error, echoing a field
//! safely, JSON with the line and column in the error.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use crate::error::{Error, Result};

/// Opens a file for buffered reading, with the path in the error.
pub(crate) fn open(path: &Path) -> Result<BufReader<File>> {
    File::open(path)
        .map(BufReader::new)
        .map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })
}

/// At most 40 characters of `text`, quoted, with an ellipsis when cut: what an error echoes of a
/// field (a 200 MB field must not be echoed whole).
pub fn excerpt(text: &str) -> String {
    const MAX: usize = 40;
    let mut chars = text.chars();
    let head: String = chars.by_ref().take(MAX).collect();
    if chars.next().is_some() {
        format!("{head:?}… ({} bytes)", text.len())
    } else {
        format!("{head:?}")
    }
}

/// Parses JSON text into `T`; a syntax error, a missing or unknown field, or a value of the
/// wrong type is an [`Error::Parse`] naming `source_name`, the line and the column.
pub fn parse_json<T: serde::de::DeserializeOwned>(text: &str, source_name: &str) -> Result<T> {
    serde_json::from_str(text).map_err(|e| {
        let text = e.to_string();
        let at = format!(" at line {} column {}", e.line(), e.column());
        Error::Parse {
            source_name: source_name.to_string(),
            line: e.line(),
            column: (e.column() > 0).then_some(e.column()),
            field: None,
            message: text.strip_suffix(&at).unwrap_or(&text).to_string(),
        }
    })
}

/// Reads a whole text file, with the path in the error.
pub(crate) fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Reads a whole file as bytes, with the path in the error.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })
}

/// The bytes of a text file as UTF-8 without its byte-order mark; an error names the line of
/// the first invalid byte.
pub(crate) fn utf8_text<'a>(bytes: &'a [u8], source_name: &str) -> Result<&'a str> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        parse_error(source_name, line, "not UTF-8 text")
    })?;
    Ok(text.strip_prefix('\u{feff}').unwrap_or(text))
}

/// The non-blank lines of a text with their 1-based numbers, without a trailing `\r` (CR LF
/// files, as RTKLIB writes them).
pub(crate) fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty())
}

/// The header of a CSV: the first of `lines` ([`numbered_lines`]), or an error naming the empty
/// file.
pub(crate) fn csv_header<'a>(
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    source_name: &str,
) -> Result<(usize, &'a str)> {
    lines
        .next()
        .ok_or_else(|| parse_error(source_name, 1, "empty file: no header"))
}

/// Reads and parses a JSON file (see [`parse_json`]).
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    parse_json(&read_text(path)?, &path.display().to_string())
}

/// A parse error at a 1-based line.
pub(crate) fn parse_error(source_name: &str, line: usize, message: impl Into<String>) -> Error {
    Error::Parse {
        source_name: source_name.to_string(),
        line,
        column: None,
        field: None,
        message: message.into(),
    }
}

/// A parse error of one CSV field: `index` is 0-based, `field` its header name.
pub(crate) fn field_error(
    source_name: &str,
    line: usize,
    index: usize,
    field: &str,
    message: impl Into<String>,
) -> Error {
    Error::Parse {
        source_name: source_name.to_string(),
        line,
        column: Some(index + 1),
        field: Some(field.to_string()),
        message: message.into(),
    }
}
