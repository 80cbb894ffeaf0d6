//! A calibration session: several constant-temperature points, each reduced to a node of the
//! table that `sins-tempcomp` consumes (SPEC §3.1).
//!
//! A node's temperature is the **mean sensor temperature** of its runs (SPEC §2.9.1 step 3), not
//! the chamber set point: the table is indexed by the same uncalibrated sensor that is read in
//! operation, so its offset cancels.
//!
//! JSON (SI; misalignment rows are sensors, zero diagonal):
//!
//! ```json
//! {"nodes": [{"temperature_c": 17.0,
//!             "gyro":  {"scale": [..3], "misalignment": [[..3], [..3], [..3]], "bias": [..3]},
//!             "accel": {"scale": [..3], "misalignment": [[..3], [..3], [..3]], "bias": [..3]},
//!             "report": {"method": "four-direction", "gyro": {..}, "accel": {..}, "warnings": []}}]}
//! ```

use serde::{Deserialize, Serialize};
use sins_model::TriadModel;

use crate::error::{Error, Result};
use crate::means::RunMeans;
use crate::plans::{Knowledge, Plan};
use crate::site::Site;
use crate::solver::{ImuCalibration, SolveOptions, TriadFit};

/// The residual of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResidual {
    /// The run's label.
    pub label: String,
    /// `ȳ − K x̄ − b` (output units).
    pub residual: [f64; 3],
}

/// The quality figures of one triad's fit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TriadReport {
    /// Rank of the estimated design (4 for a full fit, 1 for a bias-only fit).
    pub rank: usize,
    /// `cond(X)`, unweighted.
    pub condition_number: f64,
    /// `cond(XWXᵀ)`.
    pub condition_weighted_normal: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// RMS residual per axis (output units).
    pub residual_rms: [f64; 3],
    /// Per-run residuals.
    pub residuals: Vec<RunResidual>,
    /// Standard deviations of the 12 parameters in `TRIAD_PARAM_NAMES` order, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<Vec<f64>>,
}

impl From<&TriadFit> for TriadReport {
    fn from(fit: &TriadFit) -> Self {
        Self {
            rank: fit.rank,
            condition_number: fit.condition_number,
            condition_weighted_normal: fit.condition_weighted_normal,
            dof: fit.dof,
            residual_rms: fit.residual_rms().into(),
            residuals: fit
                .residuals
                .iter()
                .map(|(label, r)| RunResidual {
                    label: label.clone(),
                    residual: (*r).into(),
                })
                .collect(),
            sigma: fit.sigma().map(|s| s.to_vec()),
        }
    }
}

/// The quality report of one node.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// The plan or method used.
    pub method: String,
    /// Number of runs used.
    pub runs: usize,
    /// The gyro fit.
    pub gyro: TriadReport,
    /// The accelerometer fit.
    pub accel: TriadReport,
    /// Warnings from either fit and from the session.
    pub warnings: Vec<String>,
}

/// One node of the temperature table: the sensor temperature and the full IMU model there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationNode {
    /// Mean sensor temperature of the node's runs \[°C\].
    pub temperature_c: f64,
    /// The gyro triad.
    pub gyro: TriadModel,
    /// The accelerometer triad.
    pub accel: TriadModel,
    /// How good the fit is.
    pub report: CalibrationReport,
}

impl CalibrationNode {
    /// A node from a calibration at `temperature_c`.
    pub fn new(
        temperature_c: f64,
        calibration: &ImuCalibration,
        runs: usize,
        extra_warnings: Vec<String>,
    ) -> Self {
        let mut warnings: Vec<String> = calibration
            .gyro
            .warnings
            .iter()
            .chain(&calibration.accel.warnings)
            .cloned()
            .collect();
        warnings.extend(extra_warnings);
        Self {
            temperature_c,
            gyro: calibration.model.gyro,
            accel: calibration.model.accel,
            report: CalibrationReport {
                method: calibration.method.clone(),
                runs,
                gyro: TriadReport::from(&calibration.gyro),
                accel: TriadReport::from(&calibration.accel),
                warnings,
            },
        }
    }
}

/// The node table of a session, sorted by temperature.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NodeTable {
    /// The nodes, by increasing temperature.
    pub nodes: Vec<CalibrationNode>,
}

impl NodeTable {
    /// A table from nodes in any order (sorted here; `sins-tempcomp` validates spacing).
    pub fn new(mut nodes: Vec<CalibrationNode>) -> Self {
        nodes.sort_by(|a, b| a.temperature_c.total_cmp(&b.temperature_c));
        Self { nodes }
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a node table always serialises")
    }

    /// From JSON.
    pub fn from_json(json: &str) -> Result<Self> {
        serde_json::from_str(json).map_err(|e| Error::Model(sins_model::Error::Json(e)))
    }
}

/// One temperature point: one set of means per run of the plan, and optionally the sensor
/// temperature when the data carry none.
#[derive(Clone, Debug, PartialEq)]
pub struct PointMeans {
    /// Means per run, in plan order.
    pub means: Vec<RunMeans>,
    /// Sensor temperature to use when the means carry none \[°C\].
    pub temperature_c: Option<f64>,
}

impl PointMeans {
    /// The node temperature: the mean of the runs' sensor temperatures when every run has one,
    /// else the given one.
    pub fn node_temperature(&self, index: usize) -> Result<f64> {
        let temps: Option<Vec<f64>> = self.means.iter().map(|m| m.temperature_c).collect();
        match (temps, self.temperature_c) {
            (Some(t), _) if !t.is_empty() => Ok(t.iter().sum::<f64>() / t.len() as f64),
            (_, Some(t)) if t.is_finite() => Ok(t),
            _ => Err(Error::MissingTemperature { index }),
        }
    }
}

/// Calibrates every point of a session with one plan and returns the node table.
pub fn calibrate_session(
    plan: &Plan,
    points: &[PointMeans],
    site: &Site,
    knowledge: &Knowledge,
    options: &SolveOptions,
) -> Result<NodeTable> {
    let nodes = points
        .iter()
        .enumerate()
        .map(|(index, point)| {
            let temperature = point.node_temperature(index)?;
            let calibration = plan.solve(&point.means, site, knowledge, options)?;
            Ok(CalibrationNode::new(
                temperature,
                &calibration,
                point.means.len(),
                Vec::new(),
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(NodeTable::new(nodes))
}
