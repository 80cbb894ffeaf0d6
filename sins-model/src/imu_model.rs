//! The IMU error model: a gyro triad and an accelerometer triad, and its serialised form
//! (the JSON file is read and written by `sins-io`).
//!
//! JSON layout (SI units; misalignment rows are sensors, diagonal zero):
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
//! Floats are written in the shortest form that reads back to the same bits, and read with
//! correct rounding, so a model round-trips exactly. A missing field, an unknown field, a
//! non-finite or otherwise invalid value, or a `schema_version` other than
//! [`ImuModel::SCHEMA_VERSION`] is an error.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::flags::CompensationFlags;
use crate::sample::{ImuSample, SampleKind};
use crate::traits::{Compensated, Compensator, SensorModel};
use crate::triad::TriadModel;

/// A whole IMU: gyro triad (input rad/s) and accelerometer triad (input m/s²), both in the IMU
/// body (fixture) frame. 24 parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ImuModelRepr", into = "ImuModelRepr")]
pub struct ImuModel {
    /// The gyro triad: output rad/s (or rad per increment).
    pub gyro: TriadModel,
    /// The accelerometer triad: output m/s² (or m/s per increment).
    pub accel: TriadModel,
}

impl ImuModel {
    /// The schema version written into and required from JSON.
    pub const SCHEMA_VERSION: u64 = 1;

    /// An IMU from its two triads.
    pub fn new(gyro: TriadModel, accel: TriadModel) -> Self {
        Self { gyro, accel }
    }

    /// The error-free IMU.
    pub fn ideal() -> Self {
        Self::default()
    }

    /// The 24 parameters: gyro then accelerometer, each in [`crate::TRIAD_PARAM_NAMES`] order.
    pub fn params(&self) -> [f64; 24] {
        let mut p = [0.0; 24];
        p[..12].copy_from_slice(&self.gyro.params());
        p[12..].copy_from_slice(&self.accel.params());
        p
    }
}

/// The serialised form of one triad: `{"scale", "misalignment", "bias"}` (SI, row i = sensor i).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TriadRepr {
    /// Scale factors `S_x, S_y, S_z`.
    pub scale: [f64; 3],
    /// Misalignment rows, zero diagonal \[rad\].
    pub misalignment: [[f64; 3]; 3],
    /// Biases in output units.
    pub bias: [f64; 3],
}

impl From<TriadModel> for TriadRepr {
    fn from(t: TriadModel) -> Self {
        let e = t.misalignment();
        Self {
            scale: (*t.scale()).into(),
            misalignment: [0, 1, 2].map(|i| [e[(i, 0)], e[(i, 1)], e[(i, 2)]]),
            bias: (*t.bias()).into(),
        }
    }
}

impl TryFrom<TriadRepr> for TriadModel {
    type Error = Error;
    fn try_from(r: TriadRepr) -> Result<Self> {
        let m = &r.misalignment;
        TriadModel::new(
            Vector3::from(r.scale),
            Matrix3::new(
                m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
            ),
            Vector3::from(r.bias),
        )
    }
}

impl Serialize for TriadModel {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> core::result::Result<S::Ok, S::Error> {
        TriadRepr::from(*self).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for TriadModel {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> core::result::Result<Self, D::Error> {
        let repr = TriadRepr::deserialize(deserializer)?;
        TriadModel::try_from(repr).map_err(serde::de::Error::custom)
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ImuModelRepr {
    schema_version: u64,
    gyro: TriadModel,
    accel: TriadModel,
}

impl From<ImuModel> for ImuModelRepr {
    fn from(m: ImuModel) -> Self {
        Self {
            schema_version: ImuModel::SCHEMA_VERSION,
            gyro: m.gyro,
            accel: m.accel,
        }
    }
}

impl TryFrom<ImuModelRepr> for ImuModel {
    type Error = Error;
    fn try_from(r: ImuModelRepr) -> Result<Self> {
        if r.schema_version != ImuModel::SCHEMA_VERSION {
            return Err(Error::UnsupportedSchemaVersion {
                found: r.schema_version,
                supported: ImuModel::SCHEMA_VERSION,
            });
        }
        Ok(Self {
            gyro: r.gyro,
            accel: r.accel,
        })
    }
}

impl SensorModel for ImuModel {
    #[inline]
    fn forward<K: SampleKind>(&self, truth: &ImuSample<K>) -> ImuSample<K> {
        let dt = truth.interval_s();
        truth.with_values(
            self.gyro.measure::<K>(&truth.gyro, dt),
            self.accel.measure::<K>(&truth.accel, dt),
        )
    }

    #[inline]
    fn inverse<K: SampleKind>(&self, measured: &ImuSample<K>) -> ImuSample<K> {
        let dt = measured.interval_s();
        measured.with_values(
            self.gyro.compensate::<K>(&measured.gyro, dt),
            self.accel.compensate::<K>(&measured.accel, dt),
        )
    }
}

/// A constant (temperature-independent) model is also a real-time compensator; it only flags
/// non-finite input, since it needs no temperature.
impl Compensator for ImuModel {
    #[inline]
    fn compensate<K: SampleKind>(&mut self, raw: &ImuSample<K>) -> Compensated<K> {
        let mut flags = CompensationFlags::empty();
        flags.set_if(CompensationFlags::NON_FINITE_INPUT, !raw.is_finite());
        Compensated {
            sample: self.inverse(raw),
            flags,
        }
    }
}
