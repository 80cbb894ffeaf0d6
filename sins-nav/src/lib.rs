//! # sins-nav
//!
//! A WGS-84 strapdown navigator built so that the errors it shows come from the sensors, never
//! from the algorithm: two-sample (or one-sample-plus-previous) coning and sculling, Earth and
//! transport rates at mid-interval, trapezoidal position, normalised quaternion attitude (docs/navigation.md
//! §4.4); streaming analytic, inertial-frame and Kalman fine alignment (§4.6, §4.6.1, §4.8); the
//! real-time chain of a POS as one type ([`CompensatedNavigator`]: raw sample -> compensator ->
//! navigator); a trajectory generator producing the exact increments of an ideal IMU (§6.5);
//! and the error metrics of the paper's Table 1 (§4.7). Beyond it, the POS core: the GNSS/INS
//! error-state filter and its RTS smoother ([`filter`], docs/filter.md §8), robust to real logs
//! (outliers, optimistic sigmas, wrong starts, outages and gaps: §8.11–§8.17), the stationary
//! detector behind zero-velocity updates ([`stationary`]), and the linear covariance analysis of
//! the error budget ([`analysis`], docs/budget.md §9). The crate reads and writes no file: the
//! log formats, and the engines that run a recorded log through the navigator or the filter
//! (`sins navigate`, `sins integrate`), are in `sins-io`.
//!
//! ## Conventions
//!
//! * **Frames.** Internally ENU navigation axes with RFU body axes (docs/navigation.md §4.1). At the API both
//!   conventions are accepted and produced: [`Navigator<NedFrd>`](Navigator) takes FRD
//!   samples ([`BodySample<Frd>`](sins_model::BodySample)) and reports NED velocity and
//!   `C_FRD^NED`; the conversion is the exact permutation `P = [[0,1,0],[1,0,0],[0,0,−1]]`, so the
//!   same data in either convention give the same trajectory bit for bit. Samples carry their
//!   body frame in their type: RFU data do not compile into an FRD navigator.
//! * **Attitude** `q_b^n`, Hamilton, scalar first, `v^n = q ⊗ v^b ⊗ q*`. Heading ψ clockwise
//!   from North, pitch nose-up, roll right-side-down. Attitude error φ: `C_b^{n̂} = (I − [φ×])
//!   C_b^n`; heading error ≈ `+φ_U`.
//! * **Earth.** WGS-84 (a = 6378137 m, f = 1/298.257223563, ω_ie = 7.2921151467e-5 rad/s);
//!   gravity Somigliana with height terms by default, or the GRS80 series ([`Earth`]);
//!   `ω_ie^n = [0, ω cos L, ω sin L]`, `ω_en^n = [−v_N/(R_M+h), v_E/(R_N+h), v_E tan L/(R_N+h)]`,
//!   `g^n = [0, 0, −γ]` (ENU). The local-level mechanization is refused within 0.5° of a pole
//!   ([`MAX_LATITUDE_RAD`]).
//! * **Units and time.** SI inside; time stamps in integer nanoseconds, intervals from their
//!   differences; position errors also in nautical miles of 1852 m.
//! * **Inputs** are *compensated* increments (angle \[rad\] and velocity \[m/s\] over each
//!   interval) from the [`sins_model::Compensator`] of the user's choice; this crate does not
//!   depend on the calibration or temperature crates.
//! * **Bad samples** never stop the navigator: gaps are bridged, unusable samples replaced,
//!   out-of-order ones rejected, each reported in the returned [`sins_model::NavStep`]
//!   (policy in [`Strapdown`]).
//!
//! ```
//! use sins_model::frames::{Rfu, Vector};
//! use sins_model::{BodySample, EnuRfu, EulerAngles, IncrementSample, Mechanization};
//! use sins_nav::{Config, Earth, NavState, Strapdown, VerticalChannel};
//!
//! // A perfect IMU at rest for 10 s at 100 Hz: the state must not move.
//! let lat = 40f64.to_radians();
//! let earth = Earth::wgs84();
//! let start = NavState::from_euler::<EnuRfu>(0, lat, 116f64.to_radians(), 0.0, Vector::zeros(), EulerAngles::default())?;
//! let mut config = Config::at_rate(100.0);
//! config.vertical = VerticalChannel::Hold { height_m: 0.0 };
//! let mut nav = Strapdown::new(config, start)?;
//! let w = earth.earth_rate_enu(lat) * 0.01;
//! let f = nalgebra::Vector3::new(0.0, 0.0, earth.gravity_magnitude(lat, 0.0)) * 0.01;
//! for k in 1..=1000 {
//!     let step = nav.push(&BodySample::<Rfu>::new(IncrementSample::new(k * 10_000_000, 10_000_000, w, f, Default::default())));
//!     assert!(step.is_clean());
//! }
//! assert!(nav.state().ground_speed_mps() < 1e-9);
//! # Ok::<(), sins_nav::Error>(())
//! ```
//!
//! ## The parts
//!
//! | part | items | docs |
//! |---|---|---|
//! | the mechanization | [`Strapdown`], [`Config`], [`Algorithm`], [`VerticalChannel`], [`GapPolicy`], [`SampleLimits`], [`NavState`], [`Navigator`] | navigation.md §4.3–§4.4 |
//! | the Earth | [`Earth`], [`EarthQuantities`], [`GravityModel`](sins_model::earth::GravityModel) (in `sins_model::earth`), [`MAX_LATITUDE_RAD`], [`wrap_longitude`] | §4.2 |
//! | the real-time chain | [`CompensatedNavigator`], [`ChainStep`], [`TemperatureFallback`], [`TemperatureUse`], [`CHAIN_STAGE`] | §4.10 |
//! | alignment | [`StaticAligner`], [`StaticAlignerConfig`], [`AlignmentTiming`], [`coarse_analytic`], [`coarse_inertial`], [`fine_alignment`], [`AnalyticAligner`], [`InertialAligner`], [`FineAligner`], [`FineAlignmentConfig`], [`Alignment`], [`AlignmentMethod`], [`MotionLimits`], [`MotionStatistics`], [`Position`], [`double_vector`], [`MAX_STEP_NS`] | §4.6 |
//! | GNSS/INS filter and smoother | [`filter`]: `GnssIns`, `FilterConfig`, `GnssEpoch`, `Observation`, `Measurement`, `SmoothedTrajectory`, `FilterSnapshot`, … | filter.md §8 |
//! | rest detection | [`stationary`] | §8.16 |
//! | linear covariance analysis | [`analysis`] | budget.md §9 |
//! | trajectories and error metrics | [`TrajectoryGenerator`], [`MotionProfile`], [`Segment`], [`GeneratedSample`], [`NavErrors`], [`ErrorTrack`] | experiment.md §6.5, §4.7 |
//! | errors | [`Error`], [`Result`] | — |
//!
//! ## Features
//!
//! | feature | default | what it adds |
//! |---|---|---|
//! | `std` | yes | `std::error::Error` |
//! | `serde` | with `std` | serialization of the filter's settings, state and snapshots (docs/filter.md §8.20) |
//!
//! Without default features the crate is `no_std` with `alloc` (math through `libm`): the
//! mechanization, the Earth model, the state, the chain and the aligners never allocate; the
//! trajectory generator and the error tracks use `alloc`.

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

mod alignment;
pub mod analysis;
mod chain;
mod config;
mod earth;
mod error;
mod evaluation;
pub mod filter;
mod mechanization;
mod navigator;
mod state;
pub mod stationary;
mod trajectory;

pub use alignment::{
    Alignment, AlignmentMethod, AlignmentTiming, AnalyticAligner, FineAligner, FineAlignmentConfig,
    InertialAligner, MAX_STEP_NS, MotionLimits, MotionStatistics, Position, StaticAligner,
    StaticAlignerConfig, coarse_analytic, coarse_inertial, double_vector, fine_alignment,
};
pub use chain::{
    CHAIN_STAGE, ChainStep, CompensatedNavigator, TemperatureFallback, TemperatureUse,
};
pub use config::{Algorithm, Config, GapPolicy, SampleLimits, VerticalChannel};
pub use earth::{Earth, EarthQuantities};
pub use error::{Error, Result};
pub use evaluation::{ErrorTrack, NavErrors};
pub use mechanization::Strapdown;
pub use navigator::Navigator;
pub use state::{MAX_LATITUDE_RAD, NavState, wrap_longitude};
pub use trajectory::{GeneratedSample, MotionProfile, Segment, TrajectoryGenerator};
