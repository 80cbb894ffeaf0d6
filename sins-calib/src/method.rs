//! How a calibration was obtained and what it warns about, as enums (they travel in the node
//! table's reports).

use core::fmt;

use serde::{Deserialize, Serialize};

/// Which triad a fit is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Triad {
    /// The gyros.
    Gyro,
    /// The accelerometers.
    Accel,
}

impl Triad {
    /// `"gyro"` or `"accelerometer"`.
    pub fn name(self) -> &'static str {
        match self {
            Triad::Gyro => "gyro",
            Triad::Accel => "accelerometer",
        }
    }
}

/// How a calibration was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CalibrationMethod {
    /// The weighted least squares over a list of observations (docs/calibration.md §2.8).
    LeastSquares,
    /// The paper's plan: +x, +y, +z, −z rotating (docs/calibration.md §2.2).
    FourDirection,
    /// ±x, ±y, ±z rotating (docs/calibration.md §2.7).
    SixDirection,
    /// Another list of rotating faces.
    RotatingFaces,
    /// The classic static six-position test (docs/calibration.md §5.1).
    StaticSixPosition,
    /// The 24-point dynamic-static hybrid (docs/calibration.md §5.3).
    Hybrid24,
    /// Six static faces and three known-angle turns (the Ferraris method).
    Ferraris,
}

impl CalibrationMethod {
    /// A short human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            CalibrationMethod::LeastSquares => "least squares",
            CalibrationMethod::FourDirection => "four-direction",
            CalibrationMethod::SixDirection => "six-direction",
            CalibrationMethod::RotatingFaces => "rotating faces",
            CalibrationMethod::StaticSixPosition => "static six-position",
            CalibrationMethod::Hybrid24 => "24-point hybrid",
            CalibrationMethod::Ferraris => "Ferraris: 6 static faces + 3 known-angle turns",
        }
    }
}

impl fmt::Display for CalibrationMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Something a calibration wants its user to know; the numbers it produced are still valid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CalibrationWarning {
    /// The weighted normal matrix of a triad's design is ill-conditioned (docs/calibration.md §2.8).
    IllConditioned {
        /// Which triad.
        triad: Triad,
        /// `cond(XWXᵀ)`.
        condition: f64,
        /// The warning threshold.
        limit: f64,
    },
    /// The gyro scale factors and misalignments were assumed known, not estimated.
    GyroScaleNotEstimated,
    /// A rotating run's window is not a whole number of revolutions and no start angle was
    /// given; the exact mean input assumed a start at 0°.
    NonIntegerRevolutions {
        /// The run.
        run: String,
        /// Revolutions in its window.
        revolutions: f64,
    },
    /// The run's data had gaps (dropped samples) that the caller chose to accept; the means
    /// exclude the missing time.
    Gaps {
        /// The run.
        run: String,
        /// How many gaps.
        gaps: usize,
        /// The missing time \[s\].
        missing_s: f64,
    },
}

impl fmt::Display for CalibrationWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CalibrationWarning::IllConditioned {
                triad,
                condition,
                limit,
            } => write!(
                f,
                "{} design is ill-conditioned: cond(XWXᵀ) = {condition:.3e} > {limit:e}",
                triad.name()
            ),
            CalibrationWarning::GyroScaleNotEstimated => {
                f.write_str("gyro scale factors and misalignments not estimated (assumed known)")
            }
            CalibrationWarning::NonIntegerRevolutions { run, revolutions } => write!(
                f,
                "{run}: {revolutions:.6} revolutions without start_angle_deg; the exact mean assumed 0°"
            ),
            CalibrationWarning::Gaps {
                run,
                gaps,
                missing_s,
            } => write!(
                f,
                "{run}: {gaps} gap(s) in the data, {missing_s} s missing (accepted)"
            ),
        }
    }
}
