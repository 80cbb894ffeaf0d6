//! Readers and writers of IMU logs (feature `std`).
//!
//! * [`psins`]: the PSINS text IMU log (header, pulse weights, integer counts), RFU body axes.
//! * [`csv`]: a plain CSV of increments, `time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z`;
//!   [`csv_stream`] reads the same format in passes, for logs too large to hold in memory.
//!
//! * [`decimal`]: decimal text to `f64`, identical to `str::parse`, faster on the CSV fields.
//! * [`output`]: atomic output files, output-path checks, standard output that a closed pipe
//!   ends quietly.
//!
//! Every reader names the offending line in its error and refuses time stamps that do not
//! increase; nothing is skipped silently. Every writer uses the shortest representation of each
//! float that reads back to the same `f64`.

pub mod cli;
pub mod csv;
pub mod csv_stream;
pub mod decimal;
pub mod output;
pub mod psins;

use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use std::string::{String, ToString};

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
    serde_json::from_str(text).map_err(|e| Error::Parse {
        source_name: source_name.to_string(),
        line: e.line(),
        message: format!("{e}"),
    })
}

/// Reads and parses a JSON file (see [`parse_json`]).
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: name.clone(),
        source,
    })?;
    parse_json(&text, &name)
}

/// A parse error at a 1-based line.
pub(crate) fn parse_error(source_name: &str, line: usize, message: impl Into<String>) -> Error {
    Error::Parse {
        source_name: source_name.to_string(),
        line,
        message: message.into(),
    }
}
