//! Heading, pitch and roll (docs/navigation.md §4.1).

use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

use crate::math;
use crate::rotation::{rot_x, rot_y, rot_z};
use crate::units::DEG;

/// Roll, pitch and heading in radians.
///
/// Heading, pitch and roll (docs/navigation.md §4.1).
///
/// Heading ψ is clockwise from North, pitch ϑ is nose-up, roll γ is right-side-down. The same
/// three numbers describe the same physical attitude in both local-level conventions:
///
/// | convention | body -> navigation DCM | extraction |
/// |---|---|---|
/// | ENU / RFU | `C = R_z(-ψ) R_x(ϑ) R_y(γ)` | `ϑ = asin C32`, `γ = atan2(-C31, C33)`, `ψ = atan2(C12, C22)` |
/// | NED / FRD | `C = R_z(ψ) R_y(ϑ) R_x(γ)` | `ϑ = -asin C31`, `γ = atan2(C32, C33)`, `ψ = atan2(C21, C11)` |
///
/// `R_x`, `R_y`, `R_z` are the right-handed elementary rotations of [`crate::rotation`]. PSINS
/// stores yaw = -ψ (counter-clockwise); convert with [`EulerAngles::from_psins_deg`]. At pitch ±90°
/// heading and roll are not separable; extraction then returns the heading-roll combination with
/// roll set by the formula above.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EulerAngles {
    /// Roll γ, right side down positive \[rad\].
    pub roll_rad: f64,
    /// Pitch ϑ, nose up positive \[rad\].
    pub pitch_rad: f64,
    /// Heading ψ, clockwise from North \[rad\].
    pub heading_rad: f64,
}

impl EulerAngles {
    /// From radians.
    pub const fn new(roll_rad: f64, pitch_rad: f64, heading_rad: f64) -> Self {
        Self {
            roll_rad,
            pitch_rad,
            heading_rad,
        }
    }

    /// From degrees.
    pub fn from_degrees(roll_deg: f64, pitch_deg: f64, heading_deg: f64) -> Self {
        Self::new(roll_deg * DEG, pitch_deg * DEG, heading_deg * DEG)
    }

    /// From a PSINS attitude `[pitch, roll, yaw]` in degrees, where yaw = -heading.
    pub fn from_psins_deg(pitch_deg: f64, roll_deg: f64, yaw_deg: f64) -> Self {
        Self::from_degrees(roll_deg, pitch_deg, -yaw_deg)
    }

    /// `[roll, pitch, heading]` in degrees, heading as stored.
    pub fn to_degrees(&self) -> [f64; 3] {
        [
            self.roll_rad / DEG,
            self.pitch_rad / DEG,
            self.heading_rad / DEG,
        ]
    }

    /// Heading in degrees, wrapped into `[0, 360)`.
    pub fn heading_deg_0_360(&self) -> f64 {
        let mut h = self.heading_rad / DEG % 360.0;
        if h < 0.0 {
            h += 360.0;
        }
        if h >= 360.0 { 0.0 } else { h }
    }

    /// `C_b^n` for ENU navigation axes and RFU body axes: `R_z(-ψ) R_x(ϑ) R_y(γ)`.
    pub fn dcm_enu(&self) -> Matrix3<f64> {
        rot_z(-self.heading_rad) * rot_x(self.pitch_rad) * rot_y(self.roll_rad)
    }

    /// `C_b^n` for NED navigation axes and FRD body axes: `R_z(ψ) R_y(ϑ) R_x(γ)`.
    pub fn dcm_ned(&self) -> Matrix3<f64> {
        rot_z(self.heading_rad) * rot_y(self.pitch_rad) * rot_x(self.roll_rad)
    }

    /// The angles of an ENU/RFU `C_b^n`. Heading is in `(-π, π]`.
    pub fn from_dcm_enu(c: &Matrix3<f64>) -> Self {
        Self {
            pitch_rad: math::asin(c[(2, 1)].clamp(-1.0, 1.0)),
            roll_rad: math::atan2(-c[(2, 0)], c[(2, 2)]),
            heading_rad: math::atan2(c[(0, 1)], c[(1, 1)]),
        }
    }

    /// The angles of an NED/FRD `C_b^n`. Heading is in `(-π, π]`.
    pub fn from_dcm_ned(c: &Matrix3<f64>) -> Self {
        Self {
            pitch_rad: -math::asin(c[(2, 0)].clamp(-1.0, 1.0)),
            roll_rad: math::atan2(c[(2, 1)], c[(2, 2)]),
            heading_rad: math::atan2(c[(1, 0)], c[(0, 0)]),
        }
    }
}
