//! The one error type of the file formats.

/// What went wrong reading or writing a file. The `Display` form names the file, and for a
/// format error the line and the column or key (`nodes.json:12: unknown field "bais"`,
/// `gnss.csv:40: column 3 (lat_deg): "4x.1" is not a number`); the wrapped errors of the
/// algorithm crates keep their own messages and get the file added by [`Error::InFile`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be opened or read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path or source name.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A malformed line, field or key, at its line and, when it is one field's, its column
    /// and field name (`gnss.csv:4: field \`lon_deg\` (column 3): 400 is outside [-180, 360)`);
    /// a JSON error's key is named in the message. Echoes at most a few dozen characters of the
    /// offending text.
    #[error("{source_name}:{line}: {}{message}", place(field.as_deref(), *column))]
    Parse {
        /// The file or source name.
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// 1-based column: the field's position in a CSV row, the character in a JSON line.
        column: Option<usize>,
        /// The CSV field's name (its header column).
        field: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// A time stamp that is not later than the previous one.
    #[error(
        "{source_name}:{line}: time stamp {time_ns} ns does not increase (previous {previous_ns} ns)"
    )]
    NonIncreasingTime {
        /// The file or source name.
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// The previous time stamp \[ns\].
        previous_ns: i64,
        /// The offending time stamp \[ns\].
        time_ns: i64,
    },
    /// A file with too few rows (or no header) for what it must hold.
    #[error("too little data in {what}: need at least {needed}, got {found}")]
    TooShort {
        /// What was being read.
        what: &'static str,
        /// How many are needed.
        needed: usize,
        /// How many there are.
        found: usize,
    },
    /// A configuration file's value out of its range, named by its key.
    #[error("CONFIG.json key `{key}` = {value} is outside {range}")]
    InvalidConfig {
        /// The key, with its section (`initial_sigma.position_m`).
        key: &'static str,
        /// The value.
        value: f64,
        /// The accepted range.
        range: String,
    },
    /// No GNSS fix inside the IMU log's span: an integration would be pure inertial. Most often
    /// the two files count time from different origins (the RTKLIB reader's time base).
    #[error(
        "{gnss}: none of its {fixes} GNSS fixes ({first_fix_s} s to {last_fix_s} s) is inside the IMU log's span ({imu_first_s} s to {imu_last_s} s): do the two count time from the same origin (`--time-base`)?"
    )]
    NoGnssInSpan {
        /// The GNSS file.
        gnss: String,
        /// How many fixes it has.
        fixes: usize,
        /// Its first fix \[s\] (the IMU's time base).
        first_fix_s: f64,
        /// Its last fix \[s\].
        last_fix_s: f64,
        /// The IMU log's first row \[s\].
        imu_first_s: f64,
        /// The IMU log's last row \[s\].
        imu_last_s: f64,
    },
    /// A reader's option out of its range (an [`crate::RtklibOptions`] value).
    #[error("option {what} = {value} is outside {range}")]
    InvalidOption {
        /// The option.
        what: &'static str,
        /// The value.
        value: f64,
        /// The accepted range.
        range: &'static str,
    },
    /// An output file or stream that could not be created or written (an [`crate::AtomicFile`]
    /// is then not left half-written).
    #[error("cannot write {path}: {source}")]
    Output {
        /// The path, or which output.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An output path that must not be written: an input or another output of the same run, or
    /// an existing file that is not a regular one (a device, a FIFO, a directory).
    #[error("refusing to write {path}: {reason}")]
    UnsafeOutput {
        /// The path.
        path: String,
        /// Why.
        reason: String,
    },
    /// The model refused what the file describes (a non-finite or absurd value, too few rows,
    /// a schema version).
    #[error(transparent)]
    Model(#[from] sins_model::Error),
    /// The navigation refused what the file describes (a bad initial state, a filter setting,
    /// a navigation update that failed during a run).
    #[error(transparent)]
    Nav(#[from] sins_nav::Error),
    /// A calibration refused what the file describes.
    #[error(transparent)]
    Calibration(#[from] sins_calib::Error),
    /// A node table refused by the temperature compensation (spacing, count, validity).
    #[error(transparent)]
    NodeTable(#[from] sins_tempcomp::Error),
    /// An error about a whole file that does not name it itself (a schema version, what its
    /// values describe), with the file.
    #[error("{path}: {source}")]
    InFile {
        /// The file.
        path: String,
        /// What is wrong with it.
        source: Box<Error>,
    },
}

impl Error {
    /// The error with the file named, unless it names the file already (a read or format error
    /// does).
    pub(crate) fn in_file(self, path: &std::path::Path) -> Self {
        match self {
            e @ (Error::Io { .. }
            | Error::Parse { .. }
            | Error::NonIncreasingTime { .. }
            | Error::InFile { .. }) => e,
            other => Error::InFile {
                path: path.display().to_string(),
                source: Box::new(other),
            },
        }
    }
}

/// `field `name` (column c): ` or `column c: ` before a parse error's message.
fn place(field: Option<&str>, column: Option<usize>) -> String {
    match (field, column) {
        (Some(f), Some(c)) => format!("field `{f}` (column {c}): "),
        (Some(f), None) => format!("field `{f}`: "),
        (None, Some(c)) => format!("column {c}: "),
        (None, None) => String::new(),
    }
}

/// A result with [`Error`].
pub type Result<T, E = Error> = core::result::Result<T, E>;
