//! GNSS/INS integration: an error-state Kalman filter in closed loop with the strapdown
//! mechanization, a Rauch-Tung-Striebel smoother, and the error model they share
//! (docs/filter.md).
//!
//! * [`GnssIns`]: the streaming forward filter. It is a [`sins_model::Mechanization`], so it
//!   sits wherever a [`crate::Strapdown`] does: in a [`crate::Navigator`] of either convention,
//!   at the end of a [`crate::CompensatedNavigator`] chain. IMU samples go through `push`; GNSS
//!   epochs ([`GnssEpoch`]), zero-velocity updates and the non-holonomic constraint through
//!   their own calls, each returning a [`MeasurementReport`] (innovation, NIS, gate, accepted).
//! * [`SmootherLog`] / [`SmoothedRun`]: the smoother, over epochs recorded by the forward pass;
//!   memory grows with epochs (about one per second), not with IMU samples.
//!   [`SmoothedTrajectory`]: its rows with the state at any time, from
//!   [`crate::CompensatedNavigator::smooth`].
//! * [`Observation`] / [`Measurement`]: one update type for every measurement, and the trait a
//!   user implements for one of their own (odometer, barometer, dual-antenna heading;
//!   [`GnssIns::apply`], docs/filter.md §8.19).
//! * [`StateAt`]: the solution at any recent time, at the IMU or at a sensor on a lever arm
//!   ([`GnssIns::state_at`], §8.18.2); [`held`]: fixes ahead of the filter's time.
//! * [`FilterSnapshot`]: the whole filter, versioned, for warm restarts (feature `serde`, §8.20);
//!   [`GnssIns::take_sensor_correction`] moves the estimate into a compensator (§8.18.3).
//! * [`continuous_model`]: `F`, `G`, `Q` in either convention ([`continuous_model`]), shared with the
//!   error budget.
//! * [`chi_square`]: the distribution behind the gate and the consistency tests.
//!
//! ## Conventions
//!
//! * States (25, [`StateBlock`]): position error δr \[m\], velocity error δv \[m/s\], attitude error φ
//!   \[rad\] in ENU navigation axes; residual gyro and accelerometer biases \[rad/s, m/s²\],
//!   scale-factor errors \[1\] and the lever-arm error \[m\] in RFU body axes; the GNSS
//!   time-offset error \[s\]. Errors are computed − true; `C_b^{n̂} = (I − [φ×]) C_b^n`. Blocks not
//!   estimated are frozen.
//! * The filter's inputs are *compensated* samples (a calibration and temperature model
//!   already applied); its estimates are the errors those samples still have, and it corrects
//!   them itself: `Δθ' = (Δθ − b̂_g Δt) ⊘ (1 + ŝ_g)`.
//! * One axis convention in and out: every navigation-axis vector and sigma of the API (GNSS
//!   epochs, initial sigmas, innovations, output sigmas) is east, north, up, named `_enu_`;
//!   body-axis ones are RFU, named `_rfu_` (a receiver's north/east/down converts through
//!   [`sins_model::convention`], e.g. [`GnssVelocity::from_ned`]). The lever arm goes from the
//!   IMU to the antenna in body axes ([`FilterConfig::with_lever_arm`] for either body frame).
//!
//! ```
//! use sins_model::frames::Vector;
//! use sins_model::{BodySample, EnuRfu, EulerAngles, Mechanization};
//! use sins_nav::filter::{FilterConfig, GnssEpoch, GnssIns};
//! use sins_nav::{Config, Earth, NavState, TrajectoryGenerator, MotionProfile};
//!
//! // A parked IMU (perfect data) with a GNSS fix every second.
//! let profile = MotionProfile::parked(10.0);
//! let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), 100.0)?;
//! let start = generator.initial_state();
//! let mut filter = GnssIns::new(Config::at_rate(100.0), start, FilterConfig::default())?;
//! for g in generator {
//!     filter.push(&BodySample::new(g.imu));
//!     if g.imu.time_ns % 1_000_000_000 == 0 && filter.state().time_ns() == g.imu.time_ns {
//!         let fix = GnssEpoch {
//!             time_ns: g.imu.time_ns,
//!             lat_rad: g.truth.lat_rad(), lon_rad: g.truth.lon_rad(), height_m: g.truth.height_m(),
//!             sigma_enu_m: [0.05, 0.05, 0.1], cross_covariance_m2: [0.0; 3], velocity: None,
//!         };
//!         assert!(filter.push_gnss(&fix)?.accepted);
//!     }
//! }
//! assert!(filter.sigmas().position_enu_m.x < 0.1);
//! # Ok::<(), sins_nav::Error>(())
//! ```

mod adaptive;
pub mod chi_square;
mod config;
mod constraints;
mod error_state;
mod gnss_ins;
mod gnss_update;
mod heading;
mod health;
pub mod held;
pub mod history;
mod measurement;
pub(crate) mod model;
mod mounting;
mod observation;
mod outputs;
mod pose;
pub(crate) mod recovery;
mod reset;
mod robust;
#[cfg(feature = "serde")]
mod serde_support;
mod smoothed;
mod smoother;
mod snapshot;
mod states;
mod statistics;

pub use config::{
    ErrorProcess, FilterConfig, GnssTimeOffset, ImuErrorModel, InitialUncertainty, MAX_ACCEL_VRW,
    MAX_GYRO_ARW, MAX_HISTORY_S, MAX_SIGMA, MAX_TIME_OFFSET_RANDOM_WALK, MAX_TIME_OFFSET_S,
    MIN_SMOOTHER_INTERVAL_NS, body_sigmas_to_rfu, body_to_rfu, max_sigma, rfu_sigmas_to_body,
};
pub use error_state::{euler_error_map, euler_sigmas, navigation_error};
pub use gnss_ins::{GnssIns, UNKNOWN_HEADING_SIGMA_RAD};
pub use heading::STATIONARY_SPEED_MPS;
pub use health::{CovarianceFailure, CovarianceStage};
pub use measurement::{
    GnssEpoch, GnssVelocity, MAX_POSITION_SIGMA_M, MAX_RATE_SIGMA_RAD_S, MAX_VELOCITY_SIGMA_MPS,
    MeasurementKind, MeasurementReport,
};
pub use model::{ContinuousModel, LinearizationPoint, NOISES, continuous_model};
pub use mounting::{MountingEstimate, MountingEstimator, StraightDriving, VehicleMounting};
pub use observation::{MAX_OBSERVATION_SIGMA, Measurement, MeasurementContext, Observation};
pub use outputs::{NavSigmas, SensorErrors};
pub use pose::StateAt;
pub use recovery::{RecoveryConfig, ResetReason, ResetReport};
pub use robust::RobustWeighting;
pub use smoothed::SmoothedTrajectory;
pub use smoother::{SmoothedEpoch, SmoothedRow, SmoothedRun, SmootherLog};
pub use snapshot::{FilterSnapshot, SNAPSHOT_VERSION};
pub use states::{ActiveStates, STATES, StateBlock, StateMatrix, StateVector};
pub use statistics::{
    Consistency, FilterStatistics, KINDS, KindStatistics, NIS_WINDOW, OUTAGE_S, OutageStatistics,
    StatisticKind,
};
