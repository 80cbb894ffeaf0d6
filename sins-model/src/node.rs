//! A temperature node: the IMU model calibrated at one sensor temperature (docs/temperature.md §3.1).
//!
//! The one node type of the workspace: `sins-calib` produces nodes (with a quality report beside
//! them), `sins-tempcomp` builds its tables from them, so a calibration reaches the compensator
//! without a conversion. The temperature is the **mean sensor reading** during the node's
//! calibration, not the chamber set point: the table is indexed by the same uncalibrated sensor
//! that is read in operation, so its offset cancels.
//!
//! JSON form (SI; the node-table files of both crates list these objects under `"nodes"`, with
//! `"schema_version": `[`NODE_TABLE_SCHEMA_VERSION`]):
//!
//! ```json
//! {"temperature_c": 17.0,
//!  "gyro":  {"scale": [..3], "misalignment": [[..3], [..3], [..3]], "bias": [..3]},
//!  "accel": {"scale": [..3], "misalignment": [[..3], [..3], [..3]], "bias": [..3]}}
//! ```

use serde::{Deserialize, Serialize};

use crate::imu_model::ImuModel;
use crate::temperature::Celsius;
use crate::triad::TriadModel;

/// The schema version of node-table files (written by `sins-calib`, read by `sins-tempcomp`).
pub const NODE_TABLE_SCHEMA_VERSION: u64 = 1;

/// An IMU model at a sensor temperature.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "NodeRepr", into = "NodeRepr")]
pub struct TemperatureNode {
    /// Mean sensor temperature of the node's calibration runs.
    pub temperature: Celsius,
    /// The IMU model calibrated there.
    pub model: ImuModel,
}

impl TemperatureNode {
    /// A node at `temperature` with `model`.
    pub fn new(temperature: Celsius, model: ImuModel) -> Self {
        Self { temperature, model }
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeRepr {
    temperature_c: f64,
    gyro: TriadModel,
    accel: TriadModel,
}

impl From<NodeRepr> for TemperatureNode {
    fn from(r: NodeRepr) -> Self {
        Self::new(Celsius(r.temperature_c), ImuModel::new(r.gyro, r.accel))
    }
}

impl From<TemperatureNode> for NodeRepr {
    fn from(n: TemperatureNode) -> Self {
        Self {
            temperature_c: n.temperature.0,
            gyro: n.model.gyro,
            accel: n.model.accel,
        }
    }
}
