//! The crate's error type.

/// Everything that can go wrong when building a model or reading data.
///
/// Real-time conditions (a NaN sample, a temperature outside the table) are not errors: they are
/// reported as [`crate::CompensationFlags`] beside the value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter or data value is NaN or infinite.
    #[error("{what} is not finite (component {index} = {value})")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Which component (row-major for matrices).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A scale factor is zero or negative.
    #[error("scale factor of axis {axis} must be positive, got {value}")]
    NonPositiveScale {
        /// Axis 0, 1 or 2 (x, y, z).
        axis: usize,
        /// The offending value.
        value: f64,
    },
    /// A model value outside its physically meaningful range (an absurd magnitude).
    #[error("{what} {index} = {value:e} is outside [{:e}, {:e}]", range.0, range.1)]
    OutOfRange {
        /// Which quantity.
        what: &'static str,
        /// Which component (row-major for matrices).
        index: usize,
        /// The offending value.
        value: f64,
        /// The accepted range.
        range: (f64, f64),
    },
    /// A misalignment matrix has a non-zero diagonal (a diagonal term is a scale factor).
    #[error("misalignment must have a zero diagonal: element ({axis}, {axis}) is {value}")]
    NonZeroMisalignmentDiagonal {
        /// Axis 0, 1 or 2.
        axis: usize,
        /// The offending value.
        value: f64,
    },
    /// `K = S(I + E)` is singular or too badly conditioned to invert reliably.
    #[error(
        "K = S(I+E) is singular or ill-conditioned: cond_1(K) = {condition:e} exceeds the limit {limit:e}"
    )]
    IllConditioned {
        /// The 1-norm condition number found (infinite when singular).
        condition: f64,
        /// The limit, [`crate::TriadModel::CONDITION_LIMIT`].
        limit: f64,
    },
    /// A saved IMU model declares a schema version this library does not read.
    #[error("unsupported IMU model schema version {found}; this library reads version {supported}")]
    UnsupportedSchemaVersion {
        /// The version in the file.
        found: u64,
        /// The version this library reads and writes.
        supported: u64,
    },
    /// A configuration value is out of its valid range (noise density, quantum, time constant).
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = core::result::Result<T, E>;

/// Checks that every value is finite, naming the quantity in the error.
pub(crate) fn check_finite<'a>(
    what: &'static str,
    values: impl IntoIterator<Item = &'a f64>,
) -> Result<()> {
    for (index, &value) in values.into_iter().enumerate() {
        if !value.is_finite() {
            return Err(Error::NonFinite { what, index, value });
        }
    }
    Ok(())
}
