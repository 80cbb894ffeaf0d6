//! The navigation state, stored in ENU/RFU and viewed in either convention.

use nalgebra::{UnitQuaternion, Vector3};
use sins_model::frames::{Enu, Rfu, Rotation, Vector};
use sins_model::{EnuRfu, EulerAngles, LocalLevel};

use crate::error::{Error, Result};

/// The largest latitude magnitude the local-level mechanization accepts \[rad\] (89.5°).
///
/// The ENU mechanization is singular at the poles: the transport rate `v_E tan L / (R_N + h)`
/// and the longitude rate `v_E / ((R_N + h) cos L)` grow without bound, and an update near the
/// pole amplifies any east velocity into a spinning navigation frame (starting at
/// 89.99999999° a parked IMU reads 1.8 km/s after a minute). Within 0.5° (55 km) of a pole the
/// navigator refuses states and updates ([`sins_model::NavFlags::STATE_INVALID`]) instead of
/// producing such numbers; polar operation needs a wander-azimuth mechanization, which this crate
/// does not provide.
pub const MAX_LATITUDE_RAD: f64 = 89.5 * core::f64::consts::PI / 180.0;

/// `lon_rad` wrapped into `[−π, π)` (an angle's difference or a longitude; NaN stays NaN).
#[inline]
pub fn wrap_longitude(lon_rad: f64) -> f64 {
    use core::f64::consts::PI;
    if (-PI..PI).contains(&lon_rad) {
        return lon_rad;
    }
    let y = lon_rad - 2.0 * PI * sins_model::math::floor((lon_rad + PI) / (2.0 * PI));
    // Rounding can leave y at π (or a hair below −π).
    if y >= PI {
        y - 2.0 * PI
    } else if y < -PI {
        y + 2.0 * PI
    } else {
        y
    }
}

/// Position, velocity and attitude at a time.
///
/// Stored in the workspace's internal convention (velocity in ENU axes, attitude as the Hamilton
/// scalar-first quaternion `q_b^n` from RFU body axes to ENU) and read through named accessors in
/// either convention. A `NavState` that exists is finite, with `|L| ≤` [`MAX_LATITUDE_RAD`].
///
/// ```
/// use sins_model::frames::{Ned, Vector};
/// use sins_model::{EulerAngles, NedFrd};
/// use sins_nav::NavState;
/// let s = NavState::from_euler::<NedFrd>(0, 0.7, 2.0, 10.0, Vector::<Ned>::new(3.0, 4.0, -0.5),
///                                        EulerAngles::from_degrees(1.0, 2.0, 30.0))?;
/// assert_eq!((s.vel_north_mps(), s.vel_east_mps(), s.vel_up_mps()), (3.0, 4.0, 0.5));
/// # Ok::<(), sins_nav::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NavState {
    pub(crate) time_ns: i64,
    pub(crate) lat_rad: f64,
    pub(crate) lon_rad: f64,
    pub(crate) height_m: f64,
    /// ENU.
    pub(crate) vel_enu_mps: Vector3<f64>,
    /// RFU -> ENU.
    pub(crate) q_b_n: UnitQuaternion<f64>,
}

impl NavState {
    /// A state from a position, a velocity in the navigation axes of convention `C`, and heading,
    /// pitch and roll. Validates every value (finite, `|L| ≤` [`MAX_LATITUDE_RAD`]).
    pub fn from_euler<C: LocalLevel>(
        time_ns: i64,
        lat_rad: f64,
        lon_rad: f64,
        height_m: f64,
        velocity: Vector<C::Nav>,
        euler: EulerAngles,
    ) -> Result<Self> {
        for (what, value) in [
            ("roll", euler.roll_rad),
            ("pitch", euler.pitch_rad),
            ("heading", euler.heading_rad),
        ] {
            if !value.is_finite() {
                return Err(Error::InvalidParameter {
                    what,
                    value,
                    reason: "must be finite",
                });
            }
        }
        Self::new::<C>(
            time_ns,
            lat_rad,
            lon_rad,
            height_m,
            velocity,
            C::attitude_from_euler(&euler),
        )
    }

    /// A state from a typed velocity and attitude in convention `C` (validated as
    /// [`NavState::from_euler`]).
    pub fn new<C: LocalLevel>(
        time_ns: i64,
        lat_rad: f64,
        lon_rad: f64,
        height_m: f64,
        velocity: Vector<C::Nav>,
        attitude: Rotation<C::Body, C::Nav>,
    ) -> Result<Self> {
        let state = Self {
            time_ns,
            lat_rad,
            lon_rad: wrap_longitude(lon_rad),
            height_m,
            vel_enu_mps: C::vector_to_enu(velocity.raw()),
            q_b_n: C::quat_to_enu(attitude.quaternion()),
        };
        state.validate()?;
        Ok(state)
    }

    /// Checks the invariants: every value finite, `|L| ≤` [`MAX_LATITUDE_RAD`].
    pub(crate) fn validate(&self) -> Result<()> {
        for (what, value) in [
            ("latitude", self.lat_rad),
            ("longitude", self.lon_rad),
            ("height", self.height_m),
            ("velocity", self.vel_enu_mps.x),
            ("velocity", self.vel_enu_mps.y),
            ("velocity", self.vel_enu_mps.z),
            ("attitude quaternion", self.q_b_n.w),
            ("attitude quaternion", self.q_b_n.i),
            ("attitude quaternion", self.q_b_n.j),
            ("attitude quaternion", self.q_b_n.k),
        ] {
            if !value.is_finite() {
                return Err(Error::InvalidParameter {
                    what,
                    value,
                    reason: "must be finite",
                });
            }
        }
        if self.lat_rad.abs() > MAX_LATITUDE_RAD {
            return Err(Error::InvalidParameter {
                what: "latitude",
                value: self.lat_rad,
                reason: "must be within ±89.5° (the local-level mechanization is singular at the poles)",
            });
        }
        Ok(())
    }

    /// True when the invariants hold.
    #[inline]
    pub(crate) fn is_valid(&self) -> bool {
        let finite = self.lat_rad.is_finite()
            && self.lon_rad.is_finite()
            && self.height_m.is_finite()
            && self.vel_enu_mps.iter().all(|v| v.is_finite())
            && self.q_b_n.coords.iter().all(|v| v.is_finite());
        finite && self.lat_rad.abs() <= MAX_LATITUDE_RAD
    }

    /// Time stamp \[ns\].
    #[inline]
    pub fn time_ns(&self) -> i64 {
        self.time_ns
    }
    /// Geodetic latitude L \[rad\].
    #[inline]
    pub fn lat_rad(&self) -> f64 {
        self.lat_rad
    }
    /// Longitude λ \[rad\].
    #[inline]
    pub fn lon_rad(&self) -> f64 {
        self.lon_rad
    }
    /// Ellipsoidal height h \[m\].
    #[inline]
    pub fn height_m(&self) -> f64 {
        self.height_m
    }
    /// North velocity \[m/s\].
    #[inline]
    pub fn vel_north_mps(&self) -> f64 {
        self.vel_enu_mps.y
    }
    /// East velocity \[m/s\].
    #[inline]
    pub fn vel_east_mps(&self) -> f64 {
        self.vel_enu_mps.x
    }
    /// Up velocity \[m/s\].
    #[inline]
    pub fn vel_up_mps(&self) -> f64 {
        self.vel_enu_mps.z
    }
    /// Horizontal speed \[m/s\].
    #[inline]
    pub fn ground_speed_mps(&self) -> f64 {
        sins_model::math::sqrt(
            self.vel_enu_mps.x * self.vel_enu_mps.x + self.vel_enu_mps.y * self.vel_enu_mps.y,
        )
    }

    /// The velocity in the navigation axes of convention `C`.
    #[inline]
    pub fn velocity<C: LocalLevel>(&self) -> Vector<C::Nav> {
        Vector::from_raw(C::vector_from_enu(&self.vel_enu_mps))
    }

    /// The attitude `C_b^n` in convention `C`.
    #[inline]
    pub fn attitude<C: LocalLevel>(&self) -> Rotation<C::Body, C::Nav> {
        Rotation::from_quaternion(C::quat_from_enu(&self.q_b_n))
    }

    /// The attitude `C_RFU^ENU` (the internal form).
    #[inline]
    pub fn attitude_enu(&self) -> Rotation<Rfu, Enu> {
        Rotation::from_quaternion(self.q_b_n)
    }

    /// Heading, pitch and roll (the same numbers in both conventions).
    pub fn euler(&self) -> EulerAngles {
        EnuRfu::euler_of(&self.attitude::<EnuRfu>())
    }

    /// The same state at another time stamp.
    pub fn at_time(&self, time_ns: i64) -> Self {
        Self { time_ns, ..*self }
    }

    /// The same state with another velocity (validated).
    pub fn with_velocity<C: LocalLevel>(&self, velocity: Vector<C::Nav>) -> Result<Self> {
        let s = Self {
            vel_enu_mps: C::vector_to_enu(velocity.raw()),
            ..*self
        };
        s.validate()?;
        Ok(s)
    }

    /// The same state with another attitude.
    pub fn with_attitude<C: LocalLevel>(&self, attitude: Rotation<C::Body, C::Nav>) -> Self {
        Self {
            q_b_n: C::quat_to_enu(attitude.quaternion()),
            ..*self
        }
    }

    /// The same state at another position (validated).
    pub fn with_position(&self, lat_rad: f64, lon_rad: f64, height_m: f64) -> Result<Self> {
        let s = Self {
            lat_rad,
            lon_rad: wrap_longitude(lon_rad),
            height_m,
            ..*self
        };
        s.validate()?;
        Ok(s)
    }
}
