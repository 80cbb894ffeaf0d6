//! A calibration session: several constant-temperature points, each reduced to a node of the
//! table that `sins-tempcomp` consumes (docs/temperature.md §3.1).
//!
//! A node's temperature is the **mean sensor temperature** of its runs (docs/calibration.md §2.9.1 step 3), not
//! the chamber set point: the table is indexed by the same uncalibrated sensor that is read in
//! operation, so its offset cancels.
//!
//! JSON (SI; misalignment rows are sensors, zero diagonal; `schema_version` is
//! [`sins_model::NODE_TABLE_SCHEMA_VERSION`]; `sins-tempcomp` reads the same file):
//!
//! ```json
//! {"schema_version": 1,
//!  "nodes": [{"temperature_c": 17.0,
//!             "gyro":  {"scale": [..3], "misalignment": [[..3], [..3], [..3]], "bias": [..3]},
//!             "accel": {"scale": [..3], "misalignment": [[..3], [..3], [..3]], "bias": [..3]},
//!             "report": {"method": "four-direction", "gyro": {..}, "accel": {..}, "warnings": []}}]}
//! ```
//!
//! The node itself is the workspace's one node type, [`TemperatureNode`] (temperature as
//! [`sins_model::Celsius`], the [`sins_model::ImuModel`] beside it); [`CalibrationTable::temperature_nodes`]
//! hands the nodes to `sins-tempcomp` without conversion:
//!
//! ```text
//! let table = sins_tempcomp::NodeTable::new(&session.temperature_nodes(), ParameterSet::PAPER, CloseNodes::Refuse)?;
//! ```

use serde::{Deserialize, Serialize};
use sins_model::{Celsius, ImuModel, TemperatureNode, TriadModel};

use crate::error::{Error, Result};
use crate::means::RunMeans;
use crate::method::{CalibrationMethod, CalibrationWarning};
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
    pub method: CalibrationMethod,
    /// Number of runs used.
    pub runs: usize,
    /// The gyro fit.
    pub gyro: TriadReport,
    /// The accelerometer fit.
    pub accel: TriadReport,
    /// Warnings from either fit and from the session.
    pub warnings: Vec<CalibrationWarning>,
}

/// One node of the temperature table: the node (sensor temperature and IMU model) and how good
/// its calibration is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NodeRepr", into = "NodeRepr")]
pub struct CalibrationNode {
    /// The node: mean sensor temperature of its runs and the calibrated model.
    pub node: TemperatureNode,
    /// How good the fit is.
    pub report: CalibrationReport,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeRepr {
    temperature_c: f64,
    gyro: TriadModel,
    accel: TriadModel,
    report: CalibrationReport,
}

impl TryFrom<NodeRepr> for CalibrationNode {
    type Error = Error;
    fn try_from(r: NodeRepr) -> Result<Self> {
        check_node_temperature(r.temperature_c)?;
        Ok(Self {
            node: TemperatureNode::new(Celsius(r.temperature_c), ImuModel::new(r.gyro, r.accel)),
            report: r.report,
        })
    }
}

impl From<CalibrationNode> for NodeRepr {
    fn from(n: CalibrationNode) -> Self {
        Self {
            temperature_c: n.node.temperature.0,
            gyro: n.node.model.gyro,
            accel: n.node.model.accel,
            report: n.report,
        }
    }
}

/// A node temperature must be finite and physical: within [-273.15, 1000] °C.
pub fn check_node_temperature(value: f64) -> Result<()> {
    if (-273.15..=1000.0).contains(&value) {
        Ok(())
    } else {
        Err(Error::InvalidNodeTemperature { value })
    }
}

impl CalibrationNode {
    /// A node from a calibration at `temperature`.
    pub fn new(
        temperature: Celsius,
        calibration: &ImuCalibration,
        runs: usize,
        extra_warnings: Vec<CalibrationWarning>,
    ) -> Self {
        let mut warnings: Vec<CalibrationWarning> = calibration
            .gyro
            .warnings
            .iter()
            .chain(&calibration.accel.warnings)
            .cloned()
            .collect();
        warnings.extend(extra_warnings);
        Self {
            node: TemperatureNode::new(temperature, calibration.model),
            report: CalibrationReport {
                method: calibration.method,
                runs,
                gyro: TriadReport::from(&calibration.gyro),
                accel: TriadReport::from(&calibration.accel),
                warnings,
            },
        }
    }
}

/// The node table of a session, sorted by temperature.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CalibrationTable {
    /// The nodes, by increasing temperature.
    pub nodes: Vec<CalibrationNode>,
}

impl CalibrationTable {
    /// A table from nodes in any order (sorted here; `sins-tempcomp` validates spacing).
    pub fn new(mut nodes: Vec<CalibrationNode>) -> Self {
        nodes.sort_by(|a, b| a.node.temperature.0.total_cmp(&b.node.temperature.0));
        Self { nodes }
    }

    /// The nodes without their reports: what `sins-tempcomp::NodeTable::new` takes.
    pub fn temperature_nodes(&self) -> Vec<TemperatureNode> {
        self.nodes.iter().map(|n| n.node).collect()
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
) -> Result<CalibrationTable> {
    let nodes = points
        .iter()
        .enumerate()
        .map(|(index, point)| {
            let temperature = point.node_temperature(index)?;
            check_node_temperature(temperature)?;
            let calibration = plan.solve(&point.means, site, knowledge, options)?;
            Ok(CalibrationNode::new(
                Celsius(temperature),
                &calibration,
                point.means.len(),
                Vec::new(),
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(CalibrationTable::new(nodes))
}
