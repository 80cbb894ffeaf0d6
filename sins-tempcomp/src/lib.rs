//! # sins-tempcomp
//!
//! Temperature compensation of gyro bias, accelerometer bias and accelerometer scale factor by
//! piecewise-linear interpolation in a table of calibration temperatures (SPEC §3). This crate is
//! being built; see the workspace README.
#![cfg_attr(not(feature = "std"), no_std)]
