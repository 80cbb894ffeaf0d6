//! Observations: what the least squares consume. One observation is one run's mean outputs and
//! its known mean inputs, with a weight.

use nalgebra::Vector3;

use crate::means::RunMeans;
use crate::run::{InputModel, KnownAngleRun, Run};
use crate::site::Site;
use crate::turntable::{LeverArms, TableGeometry};

/// One triad's part of an observation: the known mean input seen by each sensor row (they
/// differ only through accelerometer lever arms) and the mean output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriadObservation {
    /// Mean input at sensor `i`, `i = 0, 1, 2` (input units: rad/s or m/s²).
    pub input_per_sensor: [Vector3<f64>; 3],
    /// Mean output (output units).
    pub output: Vector3<f64>,
}

impl TriadObservation {
    /// All three sensors see the same input.
    pub fn common(input: Vector3<f64>, output: Vector3<f64>) -> Self {
        Self {
            input_per_sensor: [input; 3],
            output,
        }
    }
}

/// One run reduced to known mean inputs and measured mean outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// A label for reports ("+x @+10°/s").
    pub label: String,
    /// Window length T \[s\]; the weight is `T` (or `T/σ²`, docs/calibration.md §2.8).
    pub duration_s: f64,
    /// The gyro part, when this run informs the gyros.
    pub gyro: Option<TriadObservation>,
    /// The accelerometer part, when this run informs the accelerometers.
    pub accel: Option<TriadObservation>,
}

impl Observation {
    /// A turntable run with its measured means. `lever_arms` are the *known* ones (their mean
    /// centripetal term is then part of the known input and so removed from the estimate);
    /// `table` is the *known* base tilt. The window length comes from `means`, so a window cut
    /// from data (a fraction of a sample off whole revolutions) gets its exact input.
    pub fn from_run(
        run: &Run,
        means: &RunMeans,
        site: &Site,
        table: &TableGeometry,
        lever_arms: &LeverArms,
        input_model: InputModel,
    ) -> Self {
        let actual = Run {
            duration_s: means.duration_s,
            ..*run
        };
        let inputs = actual.mean_inputs(site, table, lever_arms, input_model);
        Self {
            label: run.label(),
            duration_s: means.duration_s,
            gyro: Some(TriadObservation::common(inputs.angular, means.gyro())),
            accel: Some(TriadObservation {
                input_per_sensor: inputs.specific_force_per_sensor,
                output: means.accel(),
            }),
        }
    }

    /// A run with a known total angle: informs the gyros only (a turn by hand or a table
    /// with an encoder).
    pub fn known_angle(
        label: impl Into<String>,
        run: &KnownAngleRun,
        gyro_mean: Vector3<f64>,
    ) -> Self {
        Self {
            label: label.into(),
            duration_s: run.duration_s,
            gyro: Some(TriadObservation::common(run.mean_rate(), gyro_mean)),
            accel: None,
        }
    }

    /// The same observation without its accelerometer part.
    pub fn gyro_only(mut self) -> Self {
        self.accel = None;
        self
    }

    /// The same observation without its gyro part.
    pub fn accel_only(mut self) -> Self {
        self.gyro = None;
        self
    }
}
