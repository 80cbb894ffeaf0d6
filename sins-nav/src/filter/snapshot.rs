//! The whole filter as a versioned snapshot, for warm restarts (docs/filter.md §8.20).
//!
//! [`GnssIns`] serializes (feature `serde`, on with `std`) as a [`FilterSnapshot`]: the format
//! version, the mechanization (state, pending half-pair, extrapolation memory), the
//! configuration, the covariance, the sensor correction, the recent states, the statistics,
//! the recovery's memory, the held fixes and, when smoothing, the smoother's record. What is
//! derived from the configuration (process noise, decay rates, gates) is rebuilt, and the
//! snapshot is checked ([`GnssIns::from_snapshot`]: the version, the configuration, the
//! covariance, the state) before a filter is made of it; a restored filter continues bit for
//! bit as the saved one would have. Reports of held fixes not yet taken are not kept. Floats
//! that may be NaN or infinite are written as strings in text formats.

use super::adaptive::NoiseScale;
use super::config::{FilterConfig, MAX_TIME_OFFSET_S};
use super::gnss_ins::{GnssIns, Sums, gates, hold_heading};
use super::health::{CovarianceFailure, CovarianceStage, first_invalid_state};
use super::held::HeldFixes;
use super::history::History;
use super::model::{ModelInputs, decay_rates, process_noise_diagonal};
use super::outputs::SensorErrors;
use super::recovery::Recovery;
use super::smoother::SmootherLog;
use super::states::StateMatrix;
use super::statistics::FilterStatistics;
use crate::error::{Error, Result};
use crate::mechanization::Strapdown;
use nalgebra::Vector3;
use sins_model::Mechanization;

/// The snapshot format written by this version.
///
/// Version 2 added the GNSS time-offset state (25 states, the offset in use); a version-1
/// snapshot is refused with [`Error::SnapshotVersion`].
pub const SNAPSHOT_VERSION: u32 = 2;

/// A saved filter (see the module docs). Made by [`GnssIns::snapshot`], turned back into a
/// filter by [`GnssIns::from_snapshot`].
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FilterSnapshot {
    /// The format version ([`SNAPSHOT_VERSION`] when written by this crate).
    pub version: u32,
    filter: Body,
}

#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct Body {
    nav: Strapdown,
    config: FilterConfig,
    p: StateMatrix,
    correction: SensorErrors,
    lever_arm: Vector3<f64>,
    time_offset_s: f64,
    sums: Sums,
    last_inputs: ModelInputs,
    covariance_time_ns: i64,
    rate: Vector3<f64>,
    history: History,
    statistics: FilterStatistics,
    recording: Option<SmootherLog>,
    recovery: Recovery,
    failure: Option<CovarianceFailure>,
    noise_scale: [NoiseScale; 2],
    held: HeldFixes,
}

impl FilterSnapshot {
    /// The saved filter's configuration.
    pub fn config(&self) -> &FilterConfig {
        &self.filter.config
    }

    /// The saved error-state covariance.
    pub fn covariance(&self) -> &StateMatrix {
        &self.filter.p
    }
}

impl GnssIns {
    /// The whole filter, to save (see the module docs).
    pub fn snapshot(&self) -> FilterSnapshot {
        FilterSnapshot {
            version: SNAPSHOT_VERSION,
            filter: Body {
                nav: self.nav,
                config: self.config,
                p: self.p,
                correction: self.correction,
                lever_arm: self.lever_arm,
                time_offset_s: self.time_offset_s,
                sums: self.sums,
                last_inputs: self.last_inputs,
                covariance_time_ns: self.covariance_time_ns,
                rate: self.rate,
                history: self.history.clone(),
                statistics: self.statistics,
                recording: self.recording.clone(),
                recovery: self.recovery,
                failure: self.failure,
                noise_scale: self.noise_scale,
                held: self.held,
            },
        }
    }

    /// The filter a snapshot saved, checked: the version must be [`SNAPSHOT_VERSION`], the
    /// configuration valid, the state valid, the covariance symmetric with finite entries and a
    /// positive diagonal (frozen states at unit variance).
    pub fn from_snapshot(snapshot: FilterSnapshot) -> Result<Self> {
        if snapshot.version != SNAPSHOT_VERSION {
            return Err(Error::SnapshotVersion {
                found: snapshot.version,
                expected: SNAPSHOT_VERSION,
            });
        }
        let b = snapshot.filter;
        b.config.validate()?;
        b.nav.state().validate()?;
        let invalid = |what: &'static str| Error::SnapshotInvalid { what };
        if !b.history.is_consistent() {
            return Err(invalid("recent states"));
        }
        if !b.held.is_consistent() {
            return Err(invalid("held fixes"));
        }
        if !b.noise_scale.iter().all(NoiseScale::is_consistent) {
            return Err(invalid("adaptive noise scales"));
        }
        if !b.statistics.kinds.iter().all(|k| k.is_consistent()) {
            return Err(invalid("statistics"));
        }
        let mut held = b.p;
        if !b.recovery.heading_known() {
            hold_heading(&mut held);
        }
        let invalid = first_invalid_state(&b.p)
            .or_else(|| (b.p != b.p.transpose()).then_some(0))
            .or_else(|| (held != b.p).then_some(8))
            .or_else(|| (!b.lever_arm.iter().all(|x| x.is_finite())).then_some(21))
            .or_else(|| {
                (!(b.time_offset_s.is_finite() && b.time_offset_s.abs() <= MAX_TIME_OFFSET_S))
                    .then_some(24)
            });
        // A filter saved after its covariance failed is restored as failed.
        if let (None, Some(state)) = (b.failure, invalid) {
            return Err(Error::CovarianceInvalid {
                time_ns: b.nav.state().time_ns,
                stage: CovarianceStage::Reset.name(),
                state,
            });
        }
        Ok(Self {
            nav: b.nav,
            q_diag: process_noise_diagonal(
                &b.config.imu,
                &b.config.states,
                b.config.gnss_time.psd(),
            ),
            decay: decay_rates(&b.config.imu, &b.config.states),
            gates: gates(&b.config),
            config: b.config,
            p: b.p,
            correction: b.correction,
            lever_arm: b.lever_arm,
            time_offset_s: b.time_offset_s,
            sums: b.sums,
            last_inputs: b.last_inputs,
            covariance_time_ns: b.covariance_time_ns,
            rate: b.rate,
            history: b.history,
            statistics: b.statistics,
            recording: b.recording,
            recovery: b.recovery,
            failure: b.failure,
            noise_scale: b.noise_scale,
            held: b.held,
        })
    }
}
