//! # sins-calib
//!
//! Calibration of the 24 coefficients of a strapdown IMU (scale factors, misalignments and
//! biases of the gyro and accelerometer triads, docs/error-model.md §1) on a single-axis turntable: the paper's
//! **four-direction rotation method** (docs/calibration.md §2), generalised to a weighted least squares over any
//! list of runs (§2.8), with the classic baselines (§5) and a node table per temperature point
//! for `sins-tempcomp` (§3.1).
//!
//! ## Conventions
//!
//! * **Frames** (docs/calibration.md §2.1): `n` local level **ENU**; `p` the table base (level unless tilted);
//!   `t` the rotor; `b` the fixture (cube) frame, whose axes are the IMU body axes. `C_a^b` maps
//!   coordinates from `a` to `b`.
//! * **Table angle** θ is right-handed about the spin axis `Z_t` = Up (counter-clockwise seen
//!   from above), from East to `X_t`: `X_t^n = [cos θ, sin θ, 0]`. A positive rate Ω turns
//!   counter-clockwise. The heading of `Y_t` is −θ.
//! * **Directions**: the fixture orientation `C_b^t` has the body axes as columns in table
//!   coordinates; the paper's four are +x, +y, +z, −z up ([`UpAxis`], docs/calibration.md §2.2).
//! * **Error model** (docs/error-model.md §1): `y = S(I+E)x + b` per triad, `E` zero-diagonal with row `i` =
//!   sensor `i`, bias in output units (rad/s and m/s² after the nominal pulse weight).
//! * **Units**: SI inside (rad, rad/s, m/s², s, m); quaternions are Hamilton, scalar first.
//! * **Earth**: WGS-84 Earth rate ω_ie = 7.2921151467e-5 rad/s; gravity is the site's measured
//!   value or WGS-84 normal gravity (Somigliana) at its latitude and height.
//!
//! ## How the pieces fit
//!
//! 1. A [`Run`] (orientation, signed rate, start angle, window) gives its exact mean inputs
//!    ([`Run::mean_inputs`], docs/calibration.md §2.4, §2.9.3); static positions are runs with zero rate.
//! 2. Data give its mean outputs ([`means_from_increments`], §2.9.2), cut to whole revolutions.
//! 3. An [`Observation`] pairs the two; [`calibrate`] solves the weighted least squares with
//!    faer's SVD, rank check, condition numbers, residuals and covariance.
//! 4. A [`Plan`] bundles runs and a method (four-direction, six-direction, static six-position,
//!    24-point hybrid) and states its time budget; [`calibrate_session`] turns the points of a
//!    temperature session into a [`CalibrationTable`].
//! 5. With feature `sim`, `simulate_run` produces exact increments through any error
//!    model, with tilt, placement error, lever arms, noise and quantization.
//!
//! ```
//! use sins_calib::{Knowledge, Plan, RunMeans, Site, SolveOptions};
//! use sins_model::units::DEG;
//! use sins_model::ImuModel;
//!
//! let site = Site::from_degrees(40.0, 0.0)?;
//! let plan = Plan::four_direction(10.0 * DEG, 25.0)?;
//! // Means from a perfect IMU (in practice: from data, `means_from_increments`).
//! let truth = ImuModel::ideal();
//! let means: Vec<RunMeans> = plan
//!     .runs
//!     .iter()
//!     .map(|p| {
//!         let x = p.run.mean_inputs(&site, &Default::default(), &Default::default(), Default::default());
//!         RunMeans::new(truth.gyro.measure_rate(&x.angular), truth.accel.measure_rate(&x.specific_force), p.run.duration_s)
//!     })
//!     .collect();
//! let cal = plan.solve(&means, &site, &Knowledge::default(), &SolveOptions::default())?;
//! assert!((cal.model.gyro.scale().x - 1.0).abs() < 1e-14);
//! # Ok::<(), sins_calib::Error>(())
//! ```

//! ## The parts (every item at the crate root, one path each)
//!
//! | part | items | docs |
//! |---|---|---|
//! | runs and their exact inputs | [`Run`], [`RunKind`], [`KnownAngleRun`], [`InputModel`], [`Orientation`], [`UpAxis`], [`Site`] | calibration.md §2.1–§2.4 |
//! | the turntable's geometry | [`TableGeometry`], [`LeverArms`], [`RotorIntegrals`], [`BodyInputs`], [`sinc`] | §2.4, §2.9.3 |
//! | means from data | [`means_from_increments`], [`means_from_increments_accepting_gaps`], [`RunMeans`], [`WindowSelection`], [`WindowedMeans`], [`validate_samples`], [`validate_samples_with_gaps`] | §2.9.2 |
//! | the least squares | [`Observation`], [`TriadObservation`], [`calibrate`], [`fit_triad`], [`fit_bias_known_k`], [`SolveOptions`], [`ImuCalibration`], [`TriadFit`], [`Triad`], [`RowDesign`], [`RowSolution`], [`triad_residuals`], [`validate_observations`], [`RANK_TOLERANCE`], [`CONDITION_WARNING`] | §2.8 |
//! | the closed form of the paper | [`closed_form_four_direction`], [`closed_form_triad`] | §2.5 |
//! | plans and baselines | [`Plan`], [`PlannedRun`], [`RunRole`], [`Estimator`], [`Knowledge`], [`TimeAssumptions`], [`TimeBudget`] | §2.7, §5 |
//! | sessions per temperature | [`calibrate_session`], [`CalibrationTable`], [`CalibrationNode`], [`CalibrationReport`], [`TriadReport`], [`RunResidual`], [`PointMeans`], [`check_node_temperature`], [`CalibrationMethod`], [`CalibrationWarning`] | §3.1 |
//! | session files | in `sins-io` (`SessionFile`), as every file format | — |
//! | a MEMS session by hand | [`FerrarisSession`], [`Consistency`], [`Section`], [`FACES`], [`TURNS`] | — |
//! | simulation (feature `sim`) | `simulate_run`, `SimulationConfig`, `RunTruth`, `derive_seed`, `sample_interval_ns` | — |
//! | errors | [`Error`], [`Result`] | — |

mod closed_form;
mod error;
mod ferraris;
mod means;
mod method;
mod observation;
mod orientation;
mod plans;
mod run;
mod session;
#[cfg(feature = "sim")]
mod sim;
mod site;
mod solver;
mod turntable;

pub use closed_form::{closed_form_four_direction, closed_form_triad};
pub use error::{Error, Result};
pub use ferraris::{Consistency, FACES, FerrarisSession, Section, TURNS};
pub use means::{
    RunMeans, WindowSelection, WindowedMeans, means_from_increments,
    means_from_increments_accepting_gaps, validate_samples, validate_samples_with_gaps,
};
pub use method::{CalibrationMethod, CalibrationWarning, Triad};
pub use observation::{Observation, TriadObservation};
pub use orientation::{Orientation, UpAxis};
pub use plans::{Estimator, Knowledge, Plan, PlannedRun, RunRole, TimeAssumptions, TimeBudget};
pub use run::{InputModel, KnownAngleRun, Run, RunKind};
pub use session::{
    CalibrationNode, CalibrationReport, CalibrationTable, PointMeans, RunResidual, TriadReport,
    calibrate_session, check_node_temperature,
};
#[cfg(feature = "sim")]
pub use sim::{RunTruth, SimulationConfig, derive_seed, sample_interval_ns, simulate_run};
pub use site::Site;
pub use solver::{
    CONDITION_WARNING, ImuCalibration, RANK_TOLERANCE, RowDesign, RowSolution, SolveOptions,
    TriadFit, calibrate, fit_bias_known_k, fit_triad, triad_residuals, validate_observations,
};
pub use turntable::{BodyInputs, LeverArms, RotorIntegrals, TableGeometry, sinc};
