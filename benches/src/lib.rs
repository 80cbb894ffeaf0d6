//! # sins-benches
//!
//! The paper's experiment end to end and the criterion benchmarks of the real-time path.
//!
//! ## Conventions
//!
//! As in the other crates: SI inside, ENU navigation with RFU body axes, Hamilton scalar-first
//! quaternions, integer-nanosecond time stamps, temperatures in °C (sensor readings).
//!
//! * [`experiment`]: the paper's Table 1 in simulation (binary `table1`).
//! * [`budget`]: its error budget by linear covariance analysis (binary `budget`).
//! * [`plots`]: its SVG figures.
//! * [`baseline`]: the naive implementations the benchmarks compare against.
//! * [`workload`]: seeded, realistic inputs for the benchmarks.

pub mod baseline;
pub mod budget;
pub mod experiment;
pub mod plots;
pub mod workload;

/// The workspace README's Rust examples, compiled and run as doctests (this crate depends on
/// every other, so the README can show the whole chain).
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeDoctests;
