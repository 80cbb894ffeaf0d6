//! The IMU model file: the 24 parameters of [`ImuModel`] as JSON.
//!
//! ```json
//! {
//!   "schema_version": 1,
//!   "gyro":  {"scale": [1.00002, 0.999985, 1.00001],
//!             "misalignment": [[0, 4.8e-5, -2.4e-5], [3.9e-5, 0, 5.8e-5], [-2.9e-5, 1.9e-5, 0]],
//!             "bias": [4.8e-8, -3.9e-8, 5.8e-8]},
//!   "accel": {"scale": [...], "misalignment": [...], "bias": [...]}
//! }
//! ```
//!
//! SI units; misalignment rows are sensors, with a zero diagonal. Floats are written in the
//! shortest form that reads back to the same bits and read with correct rounding, so a model
//! round-trips exactly. A missing or unknown field, a non-finite or otherwise invalid value, or
//! a `schema_version` other than [`ImuModel::SCHEMA_VERSION`] is an error.

use std::path::Path;

use serde::Deserialize;
use sins_model::{ImuModel, TriadModel};

use crate::error::{Error, Result};
use crate::text::{parse_json, read_text};

/// The model as pretty-printed JSON.
pub fn imu_model_json(model: &ImuModel) -> String {
    // An `ImuModel` is plain numbers: serialising it cannot fail.
    serde_json::to_string_pretty(model).unwrap_or_default()
}

/// The file's layout: the version is read first, so that a file of another version gets its
/// own error rather than a complaint about its fields.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    schema_version: u64,
    gyro: TriadModel,
    accel: TriadModel,
}

/// Parses an IMU model file's text; errors name `source_name` and the line, and a schema
/// version other than [`ImuModel::SCHEMA_VERSION`] is
/// [`sins_model::Error::UnsupportedSchemaVersion`] (in [`Error::InFile`]).
pub fn parse_imu_model(text: &str, source_name: &str) -> Result<ImuModel> {
    let file: ModelFile = parse_json(text, source_name)?;
    if file.schema_version != ImuModel::SCHEMA_VERSION {
        return Err(Error::InFile {
            path: source_name.to_string(),
            source: Box::new(
                sins_model::Error::UnsupportedSchemaVersion {
                    found: file.schema_version,
                    supported: ImuModel::SCHEMA_VERSION,
                }
                .into(),
            ),
        });
    }
    Ok(ImuModel::new(file.gyro, file.accel))
}

/// Reads an IMU model file.
pub fn read_imu_model(path: impl AsRef<Path>) -> Result<ImuModel> {
    let path = path.as_ref();
    parse_imu_model(&read_text(path)?, &path.display().to_string())
}
