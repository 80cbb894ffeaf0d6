//! The crate's error type.

/// What the navigator, the aligners and the generator refuse.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A sample whose time stamp is not after the last one (an aligner refuses it).
    #[error("time stamp {time_ns} ns is not after the previous {previous_ns} ns")]
    NonIncreasingTime {
        /// The previous time stamp.
        previous_ns: i64,
        /// The offending one.
        time_ns: i64,
    },
    /// A sample interval that is not positive, or an interval or time step longer than an aligner
    /// accepts ([`crate::MAX_STEP_NS`]).
    #[error(
        "sample interval {interval_ns} ns is not usable (time since the previous sample {nominal_ns} ns)"
    )]
    BadInterval {
        /// The sample's interval (time since the previous sample).
        interval_ns: i64,
        /// The nominal interval.
        nominal_ns: i64,
    },
    /// Two slices that must be as long as each other are not (nothing was done).
    #[error("{what}: {found} entries for {expected} samples")]
    LengthMismatch {
        /// Which slice.
        what: &'static str,
        /// Its length.
        found: usize,
        /// The length it must have.
        expected: usize,
    },
    /// A NaN or infinite increment (an aligner refuses it).
    #[error("non-finite increment at {time_ns} ns")]
    NonFiniteIncrement {
        /// The sample's time stamp.
        time_ns: i64,
    },
    /// An initial state or configuration value out of range.
    #[error("invalid {what} = {value}: {reason}")]
    InvalidParameter {
        /// Which value.
        what: &'static str,
        /// The value.
        value: f64,
        /// The valid range.
        reason: &'static str,
    },
    /// Too few samples for an alignment or an evaluation.
    #[error("{what} needs at least {needed} samples, got {found}")]
    TooFewSamples {
        /// What was attempted.
        what: &'static str,
        /// How many are needed.
        needed: usize,
        /// How many there are.
        found: usize,
    },
    /// The data cannot determine the attitude (for example no gravity or no Earth rate seen).
    #[error("alignment is not observable: {reason}")]
    Unobservable {
        /// Why.
        reason: &'static str,
    },
    /// The alignment window shows motion: the vehicle was not at rest.
    #[error(
        "the alignment window is not at rest: {statistic} = {value:e} exceeds the limit {limit:e}"
    )]
    MotionDetected {
        /// Which statistic.
        statistic: &'static str,
        /// Its value.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// A replay or filter whose navigator rejected a sample or lost its state.
    #[error("navigation stopped at {time_ns} ns: {flags}")]
    StateLost {
        /// The sample's time stamp.
        time_ns: i64,
        /// What the navigator reported.
        flags: sins_model::NavFlags,
    },
    /// A measurement later than the filter's time: push the IMU samples up to it first.
    #[error(
        "measurement at {time_ns} ns is after the filter's time {filter_time_ns} ns (push the IMU samples up to it first)"
    )]
    MeasurementAhead {
        /// The measurement's time \[ns\].
        time_ns: i64,
        /// The filter's time \[ns\].
        filter_time_ns: i64,
    },
    /// A filter snapshot of another format version.
    #[error("filter snapshot of version {found}; this crate reads version {expected}")]
    SnapshotVersion {
        /// The snapshot's version.
        found: u32,
        /// The version this crate reads.
        expected: u32,
    },
    /// A filter snapshot whose inner state is inconsistent (damaged or edited).
    #[error("filter snapshot refused: its {what} are inconsistent")]
    SnapshotInvalid {
        /// Which part.
        what: &'static str,
    },
    /// A time outside the span of the filter's recent states.
    #[error("time {time_ns} ns is outside the recent states ({oldest_ns} ns to {newest_ns} ns)")]
    TimeOutsideHistory {
        /// The time asked for \[ns\].
        time_ns: i64,
        /// The oldest state kept \[ns\].
        oldest_ns: i64,
        /// The newest \[ns\].
        newest_ns: i64,
    },
    /// A GNSS fix later than the filter's time when the queue of held fixes is full.
    #[error(
        "GNSS fix at {time_ns} ns is after the filter's time {filter_time_ns} ns and {held} fixes are already held (push the IMU samples up to them first)"
    )]
    TooManyHeldFixes {
        /// The fix's time \[ns\].
        time_ns: i64,
        /// The filter's time \[ns\].
        filter_time_ns: i64,
        /// The most fixes held.
        held: usize,
    },
    /// A measurement older than the filter's recent states.
    #[error("measurement at {time_ns} ns is older than the oldest recent state ({oldest_ns} ns)")]
    MeasurementTooOld {
        /// The measurement's time \[ns\].
        time_ns: i64,
        /// The oldest state kept \[ns\].
        oldest_ns: i64,
    },
    /// A measurement value that cannot be used (NaN, a sigma not positive, a latitude beyond
    /// the poles' limit).
    #[error("invalid measurement: {what} = {value}: {reason}")]
    InvalidMeasurement {
        /// Which value.
        what: &'static str,
        /// The value.
        value: f64,
        /// The valid range.
        reason: &'static str,
    },
    /// The filter's covariance failed its check (non-finite, or not positive): it stopped
    /// estimating at this time, and nothing it would produce after it can be trusted.
    #[error(
        "the filter's covariance became invalid at {time_ns} ns after a {stage} (state {state}): the estimate cannot be trusted from here"
    )]
    CovarianceInvalid {
        /// The filter's time \[ns\].
        time_ns: i64,
        /// What had just been done.
        stage: &'static str,
        /// The first offending state index.
        state: usize,
    },
    /// The smoother's record could not be reserved.
    #[error(
        "the smoother cannot reserve {bytes} bytes for {epochs} epochs: lengthen the smoother interval (`smoother_interval_s`) or run without smoothing"
    )]
    SmootherMemory {
        /// Epochs asked for.
        epochs: usize,
        /// Their size \[bytes\].
        bytes: usize,
    },
    /// Post-processing could not reserve the memory for what it records (the samples the chain
    /// fed the filter, the smoothed rows).
    #[error(
        "cannot reserve {bytes} bytes for {items} {what}: process the run in parts or run without smoothing"
    )]
    RecordingMemory {
        /// What was to be recorded.
        what: &'static str,
        /// How many.
        items: usize,
        /// Their size \[bytes\].
        bytes: usize,
    },
    /// The smoother's output pass could not follow its record.
    #[error("smoother: {reason}")]
    Smoother {
        /// Why.
        reason: &'static str,
    },
    /// An error from the model crate (a sample or a model refused).
    #[error(transparent)]
    Model(#[from] sins_model::Error),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = core::result::Result<T, E>;
