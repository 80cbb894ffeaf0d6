//! # sins-calib
//!
//! Four-direction rotation calibration of a strapdown IMU on a single-axis turntable (SPEC §2),
//! with the classic baselines (SPEC §5). This crate is being built; see the workspace README.
