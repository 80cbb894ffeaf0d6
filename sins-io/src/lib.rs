//! # sins-io
//!
//! The file formats of the workspace, above the algorithm crates: the algorithm crates take and
//! give typed values and touch no file; this crate reads and writes them, and runs recorded
//! logs through the navigator ([`replay`], the engine of `sins navigate`) and the GNSS/INS
//! filter ([`integrate`], the engine of `sins integrate`).
//!
//! ## Conventions
//!
//! * **Trust rules.** A reader refuses what it cannot read exactly: an error names the file, and
//!   for a format error the line and the column or key ([`Error`]); nothing is guessed, nothing
//!   is dropped silently. Time stamps must increase; gaps and irregular steps in an IMU log are
//!   refused unless accepted ([`CsvGaps`]), and then reported row by row. Every float written
//!   is in its shortest round-trip form, so that it reads back to the same `f64`; every output
//!   file appears only when complete ([`AtomicFile`]).
//! * **Units** are SI unless the key or column names another (`temperature_c`, `lat_deg`,
//!   `sigma_n_m`, …). **Time** is read as an exact decimal into integer nanoseconds.
//! * **Axes.** The IMU files are in the body axes, the trajectory's velocity in the navigation
//!   axes, of the [`Convention`] chosen for the run (RFU/ENU or FRD/NED); the GNSS CSV's and
//!   `CONFIG.json`'s sigmas are north/east/down whatever the convention (converted on reading).
//!
//! ## The parts
//!
//! | file | read | write | docs |
//! |---|---|---|---|
//! | increments CSV (`time,dtheta_x,…,dv_z[,temperature_c]`) | [`read_increments_csv`], [`read_increments_csv_with`], [`parse_increments_csv`], [`parse_increments_csv_bytes`] ([`IncrementCsv`]); streamed in passes: [`IncrementCsvStream`] ([`IncrementRows`], [`BackgroundRows`]); the time-step policy: [`CsvGaps`], [`Irregularity`], [`IrregularityKind`], [`INTERVAL_TOLERANCE`], [`RATE_CHANGE_STEPS`] | [`write_increments_csv`], [`push_f64`], [`push_ns_as_seconds`], [`format_ns_as_seconds`] | the format in [`read_increments_csv`] |
//! | KF-GINS IMU text (FRD increments) and rates in °/s and g (trapezoid per step) | [`read_kf_gins_imu`], [`parse_kf_gins_imu`], [`read_rates_dps_g`], [`parse_rates_dps_g`] ([`RATES_COLUMNS`]) | — | navigation.md §4.11 |
//! | PSINS text IMU log | [`read_psins_imu`], [`parse_psins_imu`] ([`PsinsLog`], [`PsinsHeader`]) | — | — |
//! | GNSS CSV | [`read_gnss_csv`], [`parse_gnss_csv`] ([`GnssFile`], [`GNSS_COLUMNS`], [`GNSS_VELOCITY_COLUMNS`]) | — | filter.md §8.10 |
//! | RTKLIB `.pos` (llh form, GPST/UTC/JST, quality policy, full covariances, velocity) | [`read_rtklib_pos`], [`parse_rtklib_pos`] ([`RtklibOptions`], [`QualityPolicy`], [`RtklibPos`]) | — | filter.md §8.23 |
//! | NMEA 0183 (`GGA` with `RMC`/`ZDA` dates, `GST` sigmas, `RMC`/`VTG` velocity; checksums enforced) | [`read_nmea`], [`parse_nmea`] ([`NmeaOptions`], [`NmeaLog`], [`default_sigmas_m`], [`NMEA_SPEED_SIGMA_MPS`]) | — | filter.md §8.27 |
//! | GNSS time systems and the IMU's time base | [`parse_calendar_ns`], [`calendar_to_gps_ns`], [`week_to_gps_ns`], [`gps_to_unix_ns`], [`gps_minus_utc_s`], [`to_time_base`] ([`TimeSystem`], [`TimeBase`], [`LEAP_SECONDS`], [`days_from_civil`], [`gps_week`], [`GPS_EPOCH_UNIX_S`], [`WEEK_S`]) | — | filter.md §8.23 |
//! | `CONFIG.json` of `sins integrate` | [`ConfigFile`] ([`ImuSection`], [`InitialSigmaSection`], [`NonHolonomicSection`], [`ZeroVelocitySection`], [`RecoverySection`]); every default from the library's `Default`s | — | filter.md §8.10 |
//! | `INIT.json` | [`InitialConditions`] (every key), [`StartConditions`] (each optional; [`level_from_specific_force`], [`LEVEL_S`]) | [`InitialConditions`] is `Serialize` | navigation.md §4.10, filter.md §8.13 |
//! | Applanix SBET and smrmsg (binary trajectory and its sigmas) | — | [`sbet_record`], [`smrmsg_record`], [`write_record`] ([`SBET_VALUES`], [`SMRMSG_VALUES`]); from `sins integrate` through [`integrate_to`] ([`Outputs`]) | filter.md §8.24 |
//! | events (a sensor's pose at given times) | [`read_event_times`], [`parse_event_times`] ([`EventTimes`]) | through [`integrate_to`] ([`EventOutput`], [`SensorMount`]) | filter.md §8.25 |
//! | KML and GeoJSON tracks (outages, resets and fixes marked) | — | [`write_kml`], [`write_geojson`] ([`TrackPoint`], [`TRACK_INTERVAL_NS`], [`IntegrationSummary::track`]) | filter.md §8.26 |
//! | the trajectory and states CSVs | — | [`write_trajectory`], [`push_trajectory_row`], [`TRAJECTORY_COLUMNS`], [`SIGMA_COLUMNS`], [`STATES_COLUMNS`] | filter.md §8.10 |
//! | `REPORT.json` of `sins integrate` | — | [`IntegrationSummary::report`] ([`IntegrationReport`], [`StartJson`], [`KindReport`], [`ResetJson`], [`OutageReport`], [`MountingJson`], [`EndJson`]) | filter.md §8.14 |
//! | the IMU model (24 parameters) | [`read_imu_model`], [`parse_imu_model`] | [`imu_model_json`] | error-model.md §1 |
//! | the node table (calibration -> compensation) | [`read_node_table`], [`parse_node_table`], [`read_calibration_table`], [`parse_calibration_table`] | [`node_table_json`] | temperature.md §3.2 |
//! | a turntable calibration session | [`SessionFile`] ([`SiteSpec`], [`PointSpec`], [`RunSpec`]) | — | the format in [`SessionFile`] |
//! | a MEMS session by hand (imucal CSV and sections) | [`read_ferraris_session`], [`parse_ferraris_session`] | — | — |
//! | JSON and text helpers | [`read_json`], [`parse_json`], [`excerpt`], [`parse_f64`] (decimal text, identical to `str::parse`, faster) | | |
//! | outputs | — | [`AtomicFile`], [`write_atomically`], [`check_output_path`], [`check_distinct`], [`write_stdout`], [`remove_partial_files_on_signal`] | filter.md §8.17 |
//! | command-line values | [`positive_f64`], [`non_negative_f64`], [`factor_at_least_one`] (clap value parsers) | | |
//! | running a log through the navigator | [`replay`], [`replay_each`] ([`ReplayOptions`], [`Convention`], [`Replay`], [`TrajectoryRow`], [`ReplaySummary`]) | | navigation.md §4.10 |
//! | running a log through the GNSS/INS filter | [`integrate`] ([`IntegrateOptions`], [`ImuSource`], [`IntegrationSummary`], [`StartReport`], [`MountingSource`], [`EndCheck`]) | | filter.md §8.10–§8.17 |
//! | errors | [`Error`], [`Result`] | | |
//!
//! ```
//! use sins_tempcomp::{CloseNodes, ParameterSet};
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../sins-tempcomp/examples/data/nodes.json");
//! let table = sins_io::read_node_table(path, ParameterSet::PAPER, CloseNodes::Refuse)?;
//! assert_eq!(table.len(), 6);
//! let calibration = sins_io::read_calibration_table(path)?;
//! assert_eq!(calibration.nodes.len(), 6);
//! # Ok::<(), sins_io::Error>(())
//! ```

mod calibration_session;
mod decimal;
mod error;
mod events;
mod gnss_time;
mod imu_model;
mod imu_text;
mod imucal;
mod increments_csv;
mod increments_stream;
mod integrate;
mod map;
mod nmea;
mod node_table;
mod numbers;
mod output;
mod psins;
mod replay;
mod rtklib_pos;
mod sbet;
mod text;
mod time_steps;
mod values;

pub use calibration_session::{PointSpec, RunSpec, SessionFile, SiteSpec};
pub use decimal::parse_f64;
pub use error::{Error, Result};
pub use events::{EventTimes, SensorMount, parse_event_times, read_event_times};
pub use gnss_time::{
    GPS_EPOCH_UNIX_S, LEAP_SECONDS, TimeBase, TimeSystem, WEEK_S, calendar_to_gps_ns,
    days_from_civil, gps_minus_utc_s, gps_to_unix_ns, gps_week, parse_calendar_ns, to_time_base,
    week_to_gps_ns,
};
pub use imu_model::{imu_model_json, parse_imu_model, read_imu_model};
pub use imu_text::{
    RATES_COLUMNS, parse_kf_gins_imu, parse_rates_dps_g, read_kf_gins_imu, read_rates_dps_g,
};
pub use imucal::{parse_ferraris_session, read_ferraris_session};
pub use increments_csv::{
    CSV_COLUMNS, CSV_TEMPERATURE_COLUMN, IncrementCsv, parse_increments_csv,
    parse_increments_csv_bytes, read_increments_csv, read_increments_csv_with,
    write_increments_csv,
};
pub use increments_stream::{BackgroundRows, IncrementCsvStream, IncrementRows};
pub use integrate::{
    ConfigFile, EndCheck, EndJson, EventOutput, GNSS_COLUMNS, GNSS_VELOCITY_COLUMNS, GnssFile,
    GnssReportPoint, ImuSection, ImuSource, InitialSigmaSection, IntegrateOptions,
    IntegrationReport, IntegrationSummary, KindReport, LEVEL_S, MountingJson, MountingSource,
    NonHolonomicSection, OutageReport, Outputs, RecoverySection, ResetJson, SIGMA_COLUMNS,
    STATES_COLUMNS, StartConditions, StartJson, StartReport, ZeroVelocitySection, integrate,
    integrate_to, level_from_specific_force, parse_gnss_csv, read_gnss_csv,
};
pub use map::{TRACK_INTERVAL_NS, TrackPoint, write_geojson, write_kml};
pub use nmea::{
    NMEA_SPEED_SIGMA_MPS, NmeaLog, NmeaOptions, default_sigmas_m, parse_nmea, read_nmea,
};
pub use node_table::{
    node_table_json, parse_calibration_table, parse_node_table, read_calibration_table,
    read_node_table,
};
pub use numbers::{format_ns_as_seconds, parse_seconds_to_ns, push_f64, push_ns_as_seconds};
pub use output::{
    AtomicFile, check_distinct, check_output_path, remove_partial_files_on_signal,
    write_atomically, write_stdout,
};
pub use psins::{PsinsHeader, PsinsLog, parse_psins_imu, read_psins_imu};
pub use replay::{
    Convention, InitialConditions, Replay, ReplayOptions, ReplaySummary, TRAJECTORY_COLUMNS,
    TrajectoryRow, push_trajectory_row, replay, replay_each, write_trajectory,
};
pub use rtklib_pos::{QualityPolicy, RtklibOptions, RtklibPos, parse_rtklib_pos, read_rtklib_pos};
pub use sbet::{SBET_VALUES, SMRMSG_VALUES, sbet_record, smrmsg_record, write_record};
pub use text::{excerpt, parse_json, read_json};
pub use time_steps::{
    CsvGaps, INTERVAL_TOLERANCE, Irregularity, IrregularityKind, RATE_CHANGE_STEPS,
};
pub use values::{factor_at_least_one, non_negative_f64, positive_f64};
