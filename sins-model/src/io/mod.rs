//! Readers and writers of IMU logs (feature `std`).
//!
//! * [`psins`]: the PSINS text IMU log (header, pulse weights, integer counts), RFU body axes.
//! * [`csv`]: a plain CSV of increments, `time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z`.
//!
//! Every reader names the offending line in its error and refuses time stamps that do not
//! increase; nothing is skipped silently.

pub mod csv;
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

/// A parse error at a 1-based line.
pub(crate) fn parse_error(source_name: &str, line: usize, message: impl Into<String>) -> Error {
    Error::Parse {
        source_name: source_name.to_string(),
        line,
        message: message.into(),
    }
}
