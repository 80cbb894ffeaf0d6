//! The crate's error type.

/// Everything that can go wrong when planning, reducing or solving a calibration.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A site with an impossible latitude, height or gravity.
    #[error("invalid site: {what} = {value} ({reason})")]
    InvalidSite {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The valid range.
        reason: &'static str,
    },
    /// A run with an impossible rate, duration, angle or orientation.
    #[error("invalid run {label:?}: {reason}")]
    InvalidRun {
        /// The run's label.
        label: String,
        /// What is wrong.
        reason: String,
    },
    /// A fixture orientation matrix that is not a proper rotation.
    #[error(
        "fixture orientation is not a proper rotation: |CᵀC - I| = {orthonormality_error:e}, det = {determinant}"
    )]
    NotARotation {
        /// Largest entry of `|CᵀC - I|`.
        orthonormality_error: f64,
        /// The determinant.
        determinant: f64,
    },
    /// No samples where samples were needed.
    #[error("run {label:?}: no samples")]
    NoSamples {
        /// The run's label.
        label: String,
    },
    /// A NaN or infinite value in the data.
    #[error("run {label:?}: sample {index} has a non-finite {what}")]
    NonFiniteSample {
        /// The run's label.
        label: String,
        /// 0-based sample index.
        index: usize,
        /// Which quantity.
        what: &'static str,
    },
    /// Time stamps that do not advance by the sample interval (a gap, a repeat, or time going
    /// backwards).
    #[error(
        "run {label:?}: sample {index} ends at {time_ns} ns, expected {expected_ns} ns after an interval of {interval_ns} ns (gap or time stamp out of order)"
    )]
    TimeGap {
        /// The run's label.
        label: String,
        /// 0-based sample index.
        index: usize,
        /// Its time stamp \[ns\].
        time_ns: i64,
        /// Where it should be \[ns\].
        expected_ns: i64,
        /// Its interval \[ns\].
        interval_ns: i64,
    },
    /// The recorded window is shorter than the whole revolution(s) the method needs.
    #[error(
        "run {label:?}: the data cover {revolutions:.4} revolutions, at least {needed} whole revolution(s) are needed"
    )]
    WindowTooShort {
        /// The run's label.
        label: String,
        /// Revolutions covered by the data.
        revolutions: f64,
        /// Whole revolutions needed.
        needed: u32,
    },
    /// The run list cannot determine every parameter of a triad.
    #[error("{triad} calibration is rank deficient (rank {rank} of 4): the run list cannot separate {}", inseparable.join(", "))]
    RankDeficient {
        /// `"gyro"` or `"accelerometer"`.
        triad: &'static str,
        /// The numerical rank of the design.
        rank: usize,
        /// The parameter groups involved in the unresolved combination.
        inseparable: Vec<&'static str>,
    },
    /// Too few runs for the requested solution.
    #[error("{what}: need at least {needed} runs, got {found}")]
    TooFewRuns {
        /// Which solution.
        what: &'static str,
        /// How many are needed.
        needed: usize,
        /// How many were given.
        found: usize,
    },
    /// A plan and its data do not match (different run counts).
    #[error("plan {plan} has {expected} runs but {found} sets of means were given")]
    PlanMismatch {
        /// The plan.
        plan: crate::CalibrationMethod,
        /// Runs in the plan.
        expected: usize,
        /// Means given.
        found: usize,
    },
    /// A temperature point without any temperature reading.
    #[error("temperature point {index}: no sensor temperature (neither in the data nor given)")]
    MissingTemperature {
        /// 0-based point index.
        index: usize,
    },
    /// A node temperature that is not finite or not physical (outside [-273.15, 1000] °C).
    #[error("node temperature {value} °C is not a temperature (finite, within [-273.15, 1000] °C)")]
    InvalidNodeTemperature {
        /// The value.
        value: f64,
    },
    /// An error from the model crate (an invalid fitted model, a reader error).
    #[error(transparent)]
    Model(#[from] sins_model::Error),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = core::result::Result<T, E>;
