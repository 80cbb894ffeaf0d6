//! The navigation state, stored in ENU/RFU and viewed in either convention.

use nalgebra::{UnitQuaternion, Vector3};
use sins_model::frames::{Rotation, Vector};
use sins_model::{EnuRfu, EulerAngles, LocalLevel};

use crate::error::{Error, Result};

/// Position, velocity and attitude at a time.
///
/// Stored in the workspace's internal convention: velocity in ENU axes, attitude as the
/// Hamilton scalar-first quaternion `q_b^n` from RFU body axes to ENU. Use the generic accessors
/// to read or build it in NED/FRD.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavState {
    /// Time stamp \[ns\].
    pub time_ns: i64,
    /// Geodetic latitude L \[rad\].
    pub lat_rad: f64,
    /// Longitude λ \[rad\].
    pub lon_rad: f64,
    /// Ellipsoidal height h \[m\].
    pub height_m: f64,
    /// Velocity, ENU axes \[m/s\].
    pub vel_enu_mps: Vector3<f64>,
    /// Attitude `q_b^n`, RFU -> ENU.
    pub q_b_n: UnitQuaternion<f64>,
}

impl NavState {
    /// A state from a position, a velocity in the navigation axes of convention `C`, and heading,
    /// pitch and roll. Validates finite values and |latitude| < 90°.
    pub fn from_euler<C: LocalLevel>(
        time_ns: i64,
        lat_rad: f64,
        lon_rad: f64,
        height_m: f64,
        velocity: Vector<C::Nav>,
        euler: EulerAngles,
    ) -> Result<Self> {
        Self::new::<C>(
            time_ns,
            lat_rad,
            lon_rad,
            height_m,
            velocity,
            C::attitude_from_euler(&euler),
        )
    }

    /// A state from a typed velocity and attitude in convention `C`.
    pub fn new<C: LocalLevel>(
        time_ns: i64,
        lat_rad: f64,
        lon_rad: f64,
        height_m: f64,
        velocity: Vector<C::Nav>,
        attitude: Rotation<C::Body, C::Nav>,
    ) -> Result<Self> {
        for (what, value) in [
            ("latitude", lat_rad),
            ("longitude", lon_rad),
            ("height", height_m),
        ] {
            if !value.is_finite() {
                return Err(Error::InvalidParameter {
                    what,
                    value,
                    reason: "must be finite",
                });
            }
        }
        if lat_rad.abs() >= core::f64::consts::FRAC_PI_2 {
            return Err(Error::InvalidParameter {
                what: "latitude",
                value: lat_rad,
                reason: "must be within ±90° (exclusive)",
            });
        }
        if let Some(v) = velocity.raw().iter().find(|v| !v.is_finite()) {
            return Err(Error::InvalidParameter {
                what: "velocity",
                value: *v,
                reason: "must be finite",
            });
        }
        let q = C::quat_to_enu(attitude.quaternion());
        Ok(Self {
            time_ns,
            lat_rad,
            lon_rad,
            height_m,
            vel_enu_mps: C::vector_to_enu(velocity.raw()),
            q_b_n: q,
        })
    }

    /// The velocity in the navigation axes of convention `C`.
    pub fn velocity<C: LocalLevel>(&self) -> Vector<C::Nav> {
        Vector::from_raw(C::vector_from_enu(&self.vel_enu_mps))
    }

    /// The attitude `C_b^n` in convention `C`.
    pub fn attitude<C: LocalLevel>(&self) -> Rotation<C::Body, C::Nav> {
        Rotation::from_quaternion(C::quat_from_enu(&self.q_b_n))
    }

    /// Heading, pitch and roll (the same numbers in both conventions).
    pub fn euler(&self) -> EulerAngles {
        EnuRfu::euler_of(&self.attitude::<EnuRfu>())
    }
}
