//! The node-table file (docs/temperature.md §3.2): one codec, written by the calibration and
//! read by the temperature compensation.
//!
//! ```json
//! {"schema_version": 1,
//!  "nodes": [{"temperature_c": 17.0,
//!             "gyro":  {"scale": [..3], "misalignment": [[..3], [..3], [..3]], "bias": [..3]},
//!             "accel": {"scale": [..3], "misalignment": [[..3], [..3], [..3]], "bias": [..3]},
//!             "report": {…}}, …]}
//! ```
//!
//! SI units; every float in its shortest round-trip form. The calibration's `report` of each
//! node is written by [`node_table_json`] and read back by [`parse_calibration_table`]; the
//! compensation's reader [`parse_node_table`] reads past it. Any other unknown field, or another
//! schema version, is an error naming the file and the line.

use std::path::Path;

use serde::{Deserialize, Serialize};
use sins_calib::{CalibrationNode, CalibrationTable};
use sins_model::{Celsius, ImuModel, NODE_TABLE_SCHEMA_VERSION, TemperatureNode, TriadModel};
use sins_tempcomp::{CloseNodes, MAX_NODES, NodeTable, ParameterSet};

use crate::error::Result;
use crate::text::read_text;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CalibrationRepr {
    schema_version: u64,
    nodes: Vec<CalibrationNode>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeRepr {
    temperature_c: f64,
    gyro: TriadModel,
    accel: TriadModel,
    #[serde(default)]
    #[allow(dead_code)] // read past: the calibration's quality report
    report: Option<serde::de::IgnoredAny>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TableRepr {
    schema_version: u64,
    nodes: Vec<NodeRepr>,
}

fn check_version(found: u64) -> Result<()> {
    if found != NODE_TABLE_SCHEMA_VERSION {
        return Err(sins_model::Error::UnsupportedSchemaVersion {
            found,
            supported: NODE_TABLE_SCHEMA_VERSION,
        }
        .into());
    }
    Ok(())
}

/// A calibration's node table as the file's pretty JSON, with the schema version.
pub fn node_table_json(table: &CalibrationTable) -> String {
    let repr = CalibrationRepr {
        schema_version: NODE_TABLE_SCHEMA_VERSION,
        nodes: table.nodes.clone(),
    };
    serde_json::to_string_pretty(&repr).expect("a node table always serialises")
}

/// A calibration's node table (nodes and reports) from the file's text; `source_name` labels
/// errors.
pub fn parse_calibration_table(text: &str, source_name: &str) -> Result<CalibrationTable> {
    let repr: CalibrationRepr = crate::text::parse_json(text, source_name)?;
    check_version(repr.schema_version)?;
    Ok(CalibrationTable::new(repr.nodes))
}

/// The compensation's node table from the file's text (see the module docs): the parameters of
/// `varying` vary with temperature, the others are their mean; close nodes per `close`.
pub fn parse_node_table(
    text: &str,
    source_name: &str,
    varying: ParameterSet,
    close: CloseNodes,
) -> Result<NodeTable> {
    let parsed: TableRepr = crate::text::parse_json(text, source_name)?;
    check_version(parsed.schema_version)?;
    if parsed.nodes.len() > MAX_NODES {
        return Err(sins_tempcomp::Error::TooManyNodes {
            max: MAX_NODES,
            found: parsed.nodes.len(),
        }
        .into());
    }
    let nodes: Vec<TemperatureNode> = parsed
        .nodes
        .iter()
        .map(|n| TemperatureNode::new(Celsius(n.temperature_c), ImuModel::new(n.gyro, n.accel)))
        .collect();
    Ok(NodeTable::new(&nodes, varying, close)?)
}

/// Reads a node-table file for the compensation ([`parse_node_table`]); errors name the file.
pub fn read_node_table(
    path: impl AsRef<Path>,
    varying: ParameterSet,
    close: CloseNodes,
) -> Result<NodeTable> {
    let path = path.as_ref();
    parse_node_table(
        &read_text(path)?,
        &path.display().to_string(),
        varying,
        close,
    )
    .map_err(|e| e.in_file(path))
}

/// Reads a calibration's node-table file ([`parse_calibration_table`]).
pub fn read_calibration_table(path: impl AsRef<Path>) -> Result<CalibrationTable> {
    let path = path.as_ref();
    parse_calibration_table(&read_text(path)?, &path.display().to_string())
        .map_err(|e| e.in_file(path))
}
