//! Initial alignment on compensated data: analytic coarse (docs/navigation.md §4.6), inertial-frame coarse

mod analytic;
mod fine;
mod inertial;
mod motion;
mod staged;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::Serialize;
use sins_model::frames::{Rfu, Rotation, Vector};
use sins_model::rotation::dcm_from_quat;
use sins_model::{EnuRfu, EulerAngles, ImuModel, LocalLevel, TriadModel, math};

pub use analytic::{AnalyticAligner, coarse_analytic, double_vector};
pub use fine::{FineAligner, FineAlignmentConfig, fine_alignment};
pub use inertial::{InertialAligner, coarse_inertial};
pub use motion::{MotionLimits, MotionStatistics};
pub use staged::{AlignmentTiming, StaticAligner, StaticAlignerConfig};

use crate::error::{Error, Result};
use crate::state::NavState;

/// A geodetic position: latitude, longitude, ellipsoidal height.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Position {
    /// Latitude \[rad\].
    pub lat_rad: f64,
    /// Longitude \[rad\].
    pub lon_rad: f64,
    /// Height \[m\].
    pub height_m: f64,
}

impl Position {
    /// A validated position (finite, `|L| ≤` [`crate::MAX_LATITUDE_RAD`]).
    pub fn new(lat_rad: f64, lon_rad: f64, height_m: f64) -> Result<Self> {
        let p = Self {
            lat_rad,
            lon_rad,
            height_m,
        };
        p.validate()?;
        Ok(p)
    }

    /// From degrees and metres.
    pub fn from_degrees(lat_deg: f64, lon_deg: f64, height_m: f64) -> Result<Self> {
        Self::new(
            lat_deg * sins_model::units::DEG,
            lon_deg * sins_model::units::DEG,
            height_m,
        )
    }

    pub(crate) fn validate(&self) -> Result<()> {
        for (what, value) in [
            ("latitude", self.lat_rad),
            ("longitude", self.lon_rad),
            ("height", self.height_m),
        ] {
            if !value.is_finite() {
                return Err(Error::InvalidParameter {
                    what,
                    value,
                    reason: "must be finite",
                });
            }
        }
        if self.lat_rad.abs() > crate::state::MAX_LATITUDE_RAD {
            return Err(Error::InvalidParameter {
                what: "latitude",
                value: self.lat_rad,
                reason: "must be within ±89.5°",
            });
        }
        Ok(())
    }
}

/// How an attitude was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AlignmentMethod {
    /// Analytic double vector on the window means (docs/navigation.md §4.6).
    Analytic,
    /// Inertial-frame coarse alignment (docs/navigation.md §4.6.1).
    InertialFrame,
    /// Kalman fine alignment on zero velocity.
    Fine,
}

impl AlignmentMethod {
    /// `"analytic"`, `"inertial-frame"` or `"fine"`.
    pub fn name(self) -> &'static str {
        match self {
            AlignmentMethod::Analytic => "analytic",
            AlignmentMethod::InertialFrame => "inertial-frame",
            AlignmentMethod::Fine => "fine",
        }
    }
}

/// An alignment result (ENU/RFU inside; typed accessors for either convention).
///
/// Initial alignment on compensated data: analytic coarse (docs/navigation.md §4.6), inertial-frame coarse
/// robust to base sway (§4.6.1), and a Kalman fine alignment on zero velocity (error model §4.8).
///
/// The aligners are **streaming**: push compensated samples (RFU body axes, [`BodySample<Rfu>`])
/// one at a time, then read the result; nothing is stored per sample. The batch functions
/// ([`coarse_analytic`], [`coarse_inertial`], [`fine_alignment`]) are wrappers over a slice.
/// [`StaticAligner`] chains the inertial-frame coarse alignment and the fine alignment over one
/// window, and an [`Alignment`] hands over to the navigator directly: its start state
/// ([`Alignment::initial_state`]) and its bias estimates as a correction of the compensator
/// ([`Alignment::bias_correction`], applied by [`sins_model::Corrected`]).
///
/// Every method returns the attitude at the end of its window and a standard deviation of roll,
/// pitch and heading. The standard deviations cover the noise and the base motion seen in the
/// data; a constant sensor bias is not observable from a static window and is not in them (its
/// effect is docs/navigation.md §4.9 O6: `φ_E = −∇_N/g`, `φ_N = ∇_E/g`, `φ_U = −ε_E/(ω_ie cos L) + ∇_E tan L/g`).
///
/// **Motion.** Alignment assumes a parked vehicle. Each aligner measures how far the data are
/// from rest ([`MotionStatistics`], from 1 s means) and refuses, with
/// [`Error::MotionDetected`], data beyond [`MotionLimits`] instead of returning a confident
/// attitude from a moving vehicle.
///
/// [`BodySample<Rfu>`]: sins_model::BodySample
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Alignment {
    /// The method.
    pub method: AlignmentMethod,
    /// End of the window \[ns\].
    pub time_ns: i64,
    #[serde(skip)]
    q_b_n: UnitQuaternion<f64>,
    /// Heading, pitch and roll.
    pub euler: EulerAngles,
    /// Standard deviations of roll, pitch and heading \[rad\] (the fields of an `EulerAngles`).
    pub sigma: EulerAngles,
    /// Estimated gyro bias of the compensated data, body axes \[rad/s\] (fine alignment only,
    /// zero otherwise).
    pub gyro_bias_rad_s: [f64; 3],
    /// Estimated accelerometer bias of the compensated data, body axes \[m/s²\] (fine alignment
    /// only).
    pub accel_bias_mps2: [f64; 3],
    /// How far the window was from rest.
    pub motion: MotionStatistics,
}

impl Alignment {
    pub(crate) fn new(
        method: AlignmentMethod,
        time_ns: i64,
        q_b_n: UnitQuaternion<f64>,
        phi_cov: &Matrix3<f64>,
        motion: MotionStatistics,
    ) -> Self {
        Self {
            method,
            time_ns,
            q_b_n,
            euler: EulerAngles::from_dcm_enu(&dcm_from_quat(&q_b_n)),
            sigma: euler_sigma(&q_b_n, phi_cov),
            gyro_bias_rad_s: [0.0; 3],
            accel_bias_mps2: [0.0; 3],
            motion,
        }
    }

    /// The attitude `C_b^n` in convention `C`.
    pub fn attitude<C: LocalLevel>(&self) -> Rotation<C::Body, C::Nav> {
        Rotation::from_quaternion(C::quat_from_enu(&self.q_b_n))
    }

    /// The attitude `C_RFU^ENU`.
    pub fn attitude_enu(&self) -> Rotation<Rfu, sins_model::frames::Enu> {
        Rotation::from_quaternion(self.q_b_n)
    }

    /// The navigator's start: at rest at `position`, at the end of the window, with this
    /// attitude.
    pub fn initial_state(&self, position: &Position) -> Result<NavState> {
        NavState::new::<EnuRfu>(
            self.time_ns,
            position.lat_rad,
            position.lon_rad,
            position.height_m,
            Vector::zeros(),
            self.attitude_enu(),
        )
    }

    /// The estimated biases as a residual-error model of the compensated sensors (scale 1, no
    /// misalignment), to apply with [`sins_model::Corrected`]. Zero biases for a coarse
    /// alignment.
    pub fn bias_correction(&self) -> Result<ImuModel> {
        Ok(ImuModel::new(
            TriadModel::ideal().with_bias(Vector3::from(self.gyro_bias_rad_s))?,
            TriadModel::ideal().with_bias(Vector3::from(self.accel_bias_mps2))?,
        ))
    }
}

/// Roll, pitch and heading standard deviations from the covariance of φ (ENU): pitch is the tilt
/// about the body right axis, roll about the forward axis, heading about Up.
pub(crate) fn euler_sigma(q_b_n: &UnitQuaternion<f64>, p: &Matrix3<f64>) -> EulerAngles {
    let c = dcm_from_quat(q_b_n);
    let (right, forward) = (c.column(0).into_owned(), c.column(1).into_owned());
    let sd = |axis: &Vector3<f64>| math::sqrt((axis.transpose() * p * axis)[(0, 0)].max(0.0));
    EulerAngles::new(sd(&forward), sd(&right), math::sqrt(p[(2, 2)].max(0.0)))
}

/// The longest interval, or time step between samples, an aligner accepts \[ns\] (10 s): an
/// alignment window is a continuous recording at the IMU's rate.
pub const MAX_STEP_NS: i64 = 10_000_000_000;

/// Checks a sample for an aligner: finite increments, a time after the previous one, an interval
/// and a step of at most [`MAX_STEP_NS`].
pub(crate) fn check_sample(
    sample: &sins_model::IncrementSample,
    previous_ns: Option<i64>,
) -> Result<()> {
    if !(sample.gyro.norm_squared().is_finite() && sample.accel.norm_squared().is_finite()) {
        return Err(Error::NonFiniteIncrement {
            time_ns: sample.time_ns,
        });
    }
    if let Some(prev) = previous_ns
        && sample.time_ns <= prev
    {
        return Err(Error::NonIncreasingTime {
            previous_ns: prev,
            time_ns: sample.time_ns,
        });
    }
    let step_ns = previous_ns.map_or(sample.interval_ns, |p| {
        sample.time_ns.checked_sub(p).unwrap_or(i64::MAX)
    });
    if sample.interval_ns <= 0
        || sample.interval_ns > MAX_STEP_NS
        || step_ns > MAX_STEP_NS
        || sample.time_ns.checked_sub(sample.interval_ns).is_none()
    {
        return Err(Error::BadInterval {
            interval_ns: sample.interval_ns,
            nominal_ns: step_ns,
        });
    }
    Ok(())
}
