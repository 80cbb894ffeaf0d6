//! # sins-benches
//!
//! The paper's experiment end to end and the criterion benchmarks of the real-time path. This
//! package is being built; see the workspace README.
