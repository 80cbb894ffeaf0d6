//! The crate's error type.

/// What can go wrong when building a node table or a temperature model.
///
/// Routine real-time conditions (a temperature outside the nodes, a NaN sample) are never
/// errors: they are [`sins_model::CompensationFlags`] beside the value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Fewer nodes than the model needs.
    #[error("{what} needs at least {needed} nodes, got {found}")]
    TooFewNodes {
        /// Which model or table.
        what: &'static str,
        /// How many are needed.
        needed: usize,
        /// How many there are (after merging).
        found: usize,
    },
    /// More nodes than the fixed-capacity table holds.
    #[error("at most {max} nodes are supported, got {found}")]
    TooManyNodes {
        /// The capacity, [`crate::MAX_NODES`].
        max: usize,
        /// How many were given.
        found: usize,
    },
    /// A node index beyond the table.
    #[error("node {index} does not exist: the table has {len} nodes")]
    NodeIndex {
        /// The index asked for.
        index: usize,
        /// The number of nodes.
        len: usize,
    },
    /// A node temperature outside the physical range (below absolute zero, or above 1000 °C).
    #[error("node {index}: temperature {value} °C is outside [-273.15, 1000] °C")]
    TemperatureOutOfRange {
        /// Node index in the input order.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Nodes that form a chain, each within the merging distance of the next but spanning more
    /// than it: merging them would silently move a node by more than the spacing.
    #[error(
        "nodes from {first_c} °C to {last_c} °C form a chain of {count} nodes closer than {min_spacing_c} °C to each other but spanning more: merge or remove them explicitly"
    )]
    AmbiguousMerge {
        /// The first temperature of the chain.
        first_c: f64,
        /// The last.
        last_c: f64,
        /// How many nodes.
        count: usize,
        /// The spacing, [`crate::MIN_NODE_SPACING_C`].
        min_spacing_c: f64,
    },
    /// A node temperature is NaN or infinite.
    #[error("node {index}: temperature {value} is not finite")]
    NonFiniteTemperature {
        /// Node index in the input order.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Two nodes closer than the minimum spacing, with merging refused.
    #[error("nodes at {first_c} °C and {second_c} °C are closer than {min_spacing_c} °C")]
    NodesTooClose {
        /// The lower temperature.
        first_c: f64,
        /// The higher temperature.
        second_c: f64,
        /// The minimum spacing, [`crate::MIN_NODE_SPACING_C`].
        min_spacing_c: f64,
    },
    /// An out-of-range margin that is negative or not finite.
    #[error("extrapolation margin {margin_c} °C must be finite and >= 0")]
    InvalidMargin {
        /// The margin.
        margin_c: f64,
    },
    /// A polynomial degree the nodes cannot support.
    #[error(
        "polynomial degree {degree} needs at least {needed} nodes (degree <= n − 2 keeps smoothing), got {nodes}"
    )]
    InvalidDegree {
        /// The degree asked for.
        degree: usize,
        /// Nodes needed.
        needed: usize,
        /// Nodes available.
        nodes: usize,
    },
    /// An RBF width or ridge that is not positive and finite (width) or non-negative (ridge).
    #[error("invalid RBF {what} = {value}")]
    InvalidRbf {
        /// `"width"` or `"ridge"`.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// A linear system of a fit that could not be solved (singular).
    #[error("the {what} fit is singular")]
    SingularFit {
        /// Which fit.
        what: &'static str,
    },
    /// Batch slices of different lengths.
    #[error("batch slices must have equal lengths: {what} has {found}, expected {expected}")]
    LengthMismatch {
        /// Which slice.
        what: &'static str,
        /// Its length.
        found: usize,
        /// The length of the first input.
        expected: usize,
    },
    /// The node model at the constant (mean) parameters is not a valid IMU model.
    #[error(transparent)]
    Model(#[from] sins_model::Error),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = core::result::Result<T, E>;
