//! GNSS/INS integration of recorded logs: the engine and file formats of the `integrate`
//! example (docs/filter.md §8.10, §8.12–§8.17).
//!
//! * IMU: the increments CSV in the body axes of the chosen convention (the first row is not
//!   integrated: it precedes the start).
//! * `INIT.json` ([`StartConditions`]): `navigate`'s keys, each optional: a missing position is
//!   taken from the first GNSS fix, missing roll and pitch are levelled from the accelerometers
//!   at rest, a missing velocity is zero at rest, a missing heading is aligned in motion.
//! * GNSS ([`read_gnss_csv`]): `time,lat_deg,lon_deg,h_m,sigma_n_m,sigma_e_m,sigma_d_m`,
//!   optionally followed by `vn_mps,ve_mps,vd_mps,sigma_vn_mps,sigma_ve_mps,sigma_vd_mps`;
//!   sigmas always north/east/down; rows in strictly increasing time; a gap in the rows is an
//!   outage; fixes outside the IMU's span are ignored and counted. Every malformed value is an
//!   error naming the file, the line and the column.
//! * Configuration ([`ConfigFile`]): every key optional with the documented default, an
//!   unknown key or a value out of range an error naming it.
//! * Output: the trajectory (`navigate`'s columns, then
//!   `sigma_p1_m,sigma_p2_m,sigma_p3_m,sigma_v1_mps,sigma_v2_mps,sigma_v3_mps,sigma_roll_deg,
//!   sigma_pitch_deg,sigma_heading_deg`, axes of the convention) one row per navigation update
//!   from the start, forward or smoothed; the sensor-error states ([`STATES_COLUMNS`]) one row
//!   per GNSS epoch; and what the run did ([`IntegrationSummary`]: its messages for stderr and
//!   its JSON report). Every float in its shortest round-trip form.
//!
//! What the engine does besides the filter: the stationary detector and the zero-velocity and
//! zero-angular-rate updates at rest, the non-holonomic constraint in the vehicle's axes (the
//! mounting given or estimated), and a restart (not a stop) after an IMU gap too long to bridge.
//! A covariance that fails its check, a navigation update refused, or a malformed row stops the
//! run with the time or the line named.

mod config_file;
mod engine;
mod gnss_file;
mod report;
mod start;

use std::vec::Vec;

use sins_model::IncrementSample;
use sins_model::io::csv_stream::{BackgroundRows, IncrementCsvStream};

use crate::error::Result;
use crate::filter::{FilterStatistics, MountingEstimate, ResetReport, VehicleMounting};
use crate::replay::Convention;

pub use config_file::{
    ConfigFile, ImuSection, InitialSigmaSection, NonHolonomicSection, RecoverySection,
    ZeroVelocitySection,
};
pub use engine::integrate;
pub use gnss_file::{GNSS_COLUMNS, GNSS_VELOCITY_COLUMNS, GnssFile, parse_gnss_csv, read_gnss_csv};
pub use report::Report;
pub use start::{LEVEL_S, StartConditions, level_from_specific_force};

/// The sigma columns appended to the trajectory.
pub const SIGMA_COLUMNS: &str = "sigma_p1_m,sigma_p2_m,sigma_p3_m,sigma_v1_mps,sigma_v2_mps,sigma_v3_mps,sigma_roll_deg,sigma_pitch_deg,sigma_heading_deg";
/// The sensor-error states file header.
pub const STATES_COLUMNS: &str = "time,bg1_deg_per_h,bg2_deg_per_h,bg3_deg_per_h,ba1_ug,ba2_ug,ba3_ug,sg1_ppm,sg2_ppm,sg3_ppm,sa1_ppm,sa2_ppm,sa3_ppm,sigma_bg1_deg_per_h,sigma_bg2_deg_per_h,sigma_bg3_deg_per_h,sigma_ba1_ug,sigma_ba2_ug,sigma_ba3_ug,sigma_sg1_ppm,sigma_sg2_ppm,sigma_sg3_ppm,sigma_sa1_ppm,sigma_sa2_ppm,sigma_sa3_ppm";

/// Options of an integration run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegrateOptions {
    /// The convention of the files.
    pub frame: Convention,
    /// Smoothed output instead of the forward filter's.
    pub smooth: bool,
}

/// How the start was found (see [`StartConditions`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StartReport {
    /// The start's time \[ns\] (the first row's, or later when the start waited for a fix or
    /// for rest).
    pub time_ns: i64,
    /// The position came from the GNSS fix of this line.
    pub position_from_fix_line: Option<usize>,
    /// Roll and pitch were levelled over this much rest \[s\] (and are these \[rad\]).
    pub levelled: Option<(f64, f64, f64)>,
    /// The velocity was zero at rest (`Some(true)`), from GNSS (`Some(false)`), or given.
    pub velocity_at_rest: Option<bool>,
    /// The heading was unknown at the start (aligned in motion).
    pub heading_unknown: bool,
}

/// Where the vehicle mounting of the non-holonomic constraint came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MountingSource {
    /// Given in `CONFIG.json`.
    Given(VehicleMounting),
    /// Estimated from straight driving, first at this time \[ns\].
    Estimated(MountingEstimate, i64),
}

/// The end of the run against the last GNSS fix.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EndCheck {
    /// The last fix's time \[ns\].
    pub last_fix_ns: i64,
    /// It was rejected.
    pub last_rejected: bool,
    /// Fixes rejected in a row at the end, and over how long \[s\].
    pub rejected_run: (u32, f64),
    /// The last fix's horizontal position innovation \[m\] and its sigma \[m\].
    pub innovation_m: f64,
    /// See [`Self::innovation_m`].
    pub innovation_sigma_m: f64,
}

impl EndCheck {
    /// True when the solution's end disagrees with the GNSS beyond doubt: the last fix rejected
    /// with a horizontal innovation over 10 m and over 10 of its sigmas.
    pub fn unconfirmed(&self) -> bool {
        self.last_rejected
            && self.innovation_m > 10.0
            && self.innovation_m > 10.0 * self.innovation_sigma_m
    }
}

/// What a run did (see [`Self::messages`] and [`Report`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IntegrationSummary {
    /// Trajectory rows written.
    pub rows: usize,
    /// GNSS epochs applied.
    pub applied: u64,
    /// GNSS epochs rejected by the innovation gate.
    pub rejected: u64,
    /// Samples after a bridged gap.
    pub bridged_gaps: usize,
    /// Samples replaced with held rates.
    pub replaced_samples: usize,
    /// Mean NIS of the applied GNSS position fixes (nominal noise; NHC and ZUPT apart).
    pub mean_nis: f64,
    /// The filter's statistics at the end (per measurement kind).
    pub statistics: Option<FilterStatistics>,
    /// How the start was found.
    pub start: StartReport,
    /// Every reset of the navigation state.
    pub resets: Vec<ResetReport>,
    /// Times of restarts after IMU gaps too long to bridge \[ns\].
    pub restarts: Vec<i64>,
    /// Rest detected from the IMU, `[start, end]` \[ns\].
    pub rest_intervals: Vec<(i64, i64)>,
    /// GNSS fixes ignored before the IMU's first row and after its last.
    pub fixes_outside: (usize, usize),
    /// GNSS fixes ignored inside IMU gaps (no navigation state at their time).
    pub fixes_in_gaps: usize,
    /// The mounting of the non-holonomic constraint, once known.
    pub mounting: Option<MountingSource>,
    /// The end against the last fix.
    pub end: EndCheck,
    /// The adaptive scale of the GNSS position and velocity variances at the end and the
    /// largest each reached.
    pub noise_scales: [(f64, f64); 2],
    /// With the heading still unknown at the end: the velocity-change fit's residual over its
    /// expected value and its number of pairs.
    pub heading_evidence: Option<(f64, u32)>,
    /// The GNSS time offset in use at the end and its sigma \[s\] (sigma zero when it was
    /// given, not estimated; docs/filter.md §8.21).
    pub gnss_time_offset_s: (f64, f64),
}

/// The IMU data of an integration: its rows, as often as a pass needs them (the smoother reads
/// them twice), with their span and nominal interval known beforehand. Implemented for samples
/// in memory and for [`IncrementCsvStream`] (a file read in passes: memory does not grow with the
/// log).
pub trait ImuSource {
    /// One pass over the rows.
    type Rows<'a>: Iterator<Item = sins_model::Result<IncrementSample>>
    where
        Self: 'a;
    /// A new pass over the rows, the first (start) row included.
    fn rows(&self) -> Result<Self::Rows<'_>>;
    /// Number of rows.
    fn row_count(&self) -> usize;
    /// The first and the last row's times \[ns\].
    fn span_ns(&self) -> (i64, i64);
    /// The nominal sample interval \[ns\].
    fn nominal_interval_ns(&self) -> i64;
}

impl ImuSource for [IncrementSample] {
    type Rows<'a> = core::iter::Map<
        core::iter::Copied<core::slice::Iter<'a, IncrementSample>>,
        fn(IncrementSample) -> sins_model::Result<IncrementSample>,
    >;
    fn rows(&self) -> Result<Self::Rows<'_>> {
        Ok(self.iter().copied().map(Ok as fn(_) -> _))
    }
    fn row_count(&self) -> usize {
        self.len()
    }
    fn span_ns(&self) -> (i64, i64) {
        match (self.first(), self.last()) {
            (Some(a), Some(b)) => (a.time_ns, b.time_ns),
            _ => (0, 0),
        }
    }
    fn nominal_interval_ns(&self) -> i64 {
        self.get(1).map_or(0, |s| s.interval_ns)
    }
}

/// Each pass is parsed on a second thread ([`IncrementCsvStream::samples_in_background`]), so
/// that reading overlaps the filter.
impl ImuSource for IncrementCsvStream {
    type Rows<'a> = BackgroundRows;
    fn rows(&self) -> Result<BackgroundRows> {
        Ok(self.samples_in_background()?)
    }
    fn row_count(&self) -> usize {
        self.len()
    }
    fn span_ns(&self) -> (i64, i64) {
        IncrementCsvStream::span_ns(self)
    }
    fn nominal_interval_ns(&self) -> i64 {
        IncrementCsvStream::nominal_interval_ns(self)
    }
}
