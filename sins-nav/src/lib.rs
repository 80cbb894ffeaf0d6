//! # sins-nav
//!
//! WGS-84 strapdown mechanization, alignment, trajectory simulation and navigation error
//! evaluation (SPEC §4). This crate is being built; see the workspace README.
