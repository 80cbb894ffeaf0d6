//! GNSS/INS integration of recorded logs: the engine and file formats of the `integrate`

mod config_file;
mod engine;
mod gnss_file;
mod report;
mod rows;
mod start;

use std::vec::Vec;

use crate::increments_stream::{BackgroundRows, IncrementCsvStream};
use sins_model::IncrementSample;

use crate::error::Result;
use crate::replay::Convention;
use sins_nav::filter::{
    FilterStatistics, MountingEstimate, ResetReport, SensorErrors, VehicleMounting,
};

pub use config_file::{
    ConfigFile, ImuSection, InitialSigmaSection, NonHolonomicSection, RecoverySection,
    ZeroVelocitySection,
};
pub use engine::{integrate, integrate_to};

pub use gnss_file::{GNSS_COLUMNS, GNSS_VELOCITY_COLUMNS, GnssFile, parse_gnss_csv, read_gnss_csv};
pub use report::{
    EndJson, IntegrationReport, KindReport, MountingJson, OutageReport, ResetJson, StartJson,
};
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

/// Where an integration writes: the trajectory CSV, and optionally the states CSV, the SBET and
/// its smrmsg (docs/filter.md §8.24). Each is written row by row as the run goes.
pub struct Outputs<'a> {
    /// The trajectory CSV.
    pub trajectory: &'a mut dyn std::io::Write,
    /// The sensor-error states CSV.
    pub states: Option<&'a mut dyn std::io::Write>,
    /// The trajectory as an Applanix SBET ([`crate::sbet_record`]).
    pub sbet: Option<&'a mut dyn std::io::Write>,
    /// Its sigmas as an smrmsg ([`crate::smrmsg_record`]).
    pub smrmsg: Option<&'a mut dyn std::io::Write>,
    /// The sensor's pose at event times (docs/filter.md §8.25).
    pub events: Option<EventOutput<'a>>,
    /// Called as the run goes with the pass (`"forward"`, `"smoothing"`) and the fraction of
    /// the IMU log's span done, about every 4096 rows (a tool shows it on a terminal).
    pub progress: Option<&'a mut dyn FnMut(&'static str, f64)>,
}

/// The events of a run and where their rows go.
pub struct EventOutput<'a> {
    /// The event times.
    pub times: &'a crate::EventTimes,
    /// The sensor's lever arm and boresight.
    pub mount: crate::SensorMount,
    /// The events CSV: the trajectory's and the sigmas' columns, then the event file's own.
    pub writer: &'a mut dyn std::io::Write,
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

/// What a run did (see [`Self::messages`] and [`IntegrationReport`]).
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
    /// The written solution decimated to one point a second and its last row (for the maps:
    /// [`crate::write_kml`], [`crate::write_geojson`]).
    pub track: Vec<crate::TrackPoint>,
    /// With smoothing, the forward filter's solution decimated the same way (empty without).
    pub forward_track: Vec<crate::TrackPoint>,
    /// Every GNSS fix the filter was given: its innovation and what became of it.
    pub gnss_reports: Vec<GnssReportPoint>,
    /// The forward filter's sensor-error estimates and their sigmas after each GNSS fix.
    pub sensor_track: Vec<(i64, SensorErrors, SensorErrors)>,
}

/// A GNSS fix as the filter judged it (for the report's figures).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnssReportPoint {
    /// The fix's time \[ns\].
    pub time_ns: i64,
    /// The position innovation, predicted − measured \[m\], east, north, up.
    pub innovation_enu_m: [f64; 3],
    /// Its sigmas `√S_ii` \[m\].
    pub innovation_sigma_enu_m: [f64; 3],
    /// The position part's NIS with the receiver's sigmas (3 degrees of freedom).
    pub nis: f64,
    /// Applied (false: rejected by the gate, or deferred).
    pub accepted: bool,
}

/// The IMU data of an integration: its rows, as often as a pass needs them (the smoother reads
/// them twice), with their span and nominal interval known beforehand. Implemented for samples
/// in memory and for [`IncrementCsvStream`] (a file read in passes: memory does not grow with the
/// log).
pub trait ImuSource {
    /// One pass over the rows.
    type Rows<'a>: Iterator<Item = Result<IncrementSample>>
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

/// A log read whole (any format): its rows, and its nominal interval from the time-step policy.
impl ImuSource for crate::IncrementCsv {
    type Rows<'a> = <[IncrementSample] as ImuSource>::Rows<'a>;
    fn rows(&self) -> Result<Self::Rows<'_>> {
        self.samples.rows()
    }
    fn row_count(&self) -> usize {
        self.samples.len()
    }
    fn span_ns(&self) -> (i64, i64) {
        self.samples.span_ns()
    }
    fn nominal_interval_ns(&self) -> i64 {
        self.nominal_interval_ns
    }
}

impl ImuSource for [IncrementSample] {
    type Rows<'a> = core::iter::Map<
        core::iter::Copied<core::slice::Iter<'a, IncrementSample>>,
        fn(IncrementSample) -> Result<IncrementSample>,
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
        self.samples_in_background()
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
