//! Fixture orientations on the table: which body axis points up, or any proper rotation.
//!
//! An orientation is the constant DCM `C_b^t` whose columns are the body axes in table (rotor)
//! coordinates. The six faces (docs/calibration.md §2.2 and §5.1):
//!
//! | face | `x_b` | `y_b` | `z_b` |
//! |---|---|---|---|
//! | +x | `Z_t` | `X_t` | `Y_t` |
//! | −x | `−Z_t` | `X_t` | `−Y_t` |
//! | +y | `Y_t` | `Z_t` | `X_t` |
//! | −y | `−Y_t` | `−Z_t` | `X_t` |
//! | +z | `X_t` | `Y_t` | `Z_t` |
//! | −z | `X_t` | `−Y_t` | `−Z_t` |
//!
//! The paper's four directions are +x, +y, +z, −z (docs/calibration.md §2.2).

use core::fmt;
use core::str::FromStr;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use sins_model::rotation::{dcm_from_rotation_vector, orthonormality_error};

use crate::error::{Error, Result};

/// The body axis that points up (along `+Z_t`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum UpAxis {
    /// +x up.
    #[serde(rename = "+x")]
    PlusX,
    /// −x up.
    #[serde(rename = "-x")]
    MinusX,
    /// +y up.
    #[serde(rename = "+y")]
    PlusY,
    /// −y up.
    #[serde(rename = "-y")]
    MinusY,
    /// +z up.
    #[serde(rename = "+z")]
    PlusZ,
    /// −z up.
    #[serde(rename = "-z")]
    MinusZ,
}

impl UpAxis {
    /// All six faces in the order +x, −x, +y, −y, +z, −z.
    pub const ALL: [UpAxis; 6] = [
        UpAxis::PlusX,
        UpAxis::MinusX,
        UpAxis::PlusY,
        UpAxis::MinusY,
        UpAxis::PlusZ,
        UpAxis::MinusZ,
    ];

    /// The paper's four directions: +x, +y, +z, −z (docs/calibration.md §2.2).
    pub const FOUR_DIRECTIONS: [UpAxis; 4] =
        [UpAxis::PlusX, UpAxis::PlusY, UpAxis::PlusZ, UpAxis::MinusZ];

    /// `"+x"`, `"-x"`, ….
    pub fn label(self) -> &'static str {
        match self {
            UpAxis::PlusX => "+x",
            UpAxis::MinusX => "-x",
            UpAxis::PlusY => "+y",
            UpAxis::MinusY => "-y",
            UpAxis::PlusZ => "+z",
            UpAxis::MinusZ => "-z",
        }
    }

    /// The up axis in body coordinates, `u` (the body coordinates of `Z_t`).
    pub fn up_in_body(self) -> Vector3<f64> {
        self.c_b_t().row(2).transpose()
    }

    /// `C_b^t` of the face, from the table above.
    pub fn c_b_t(self) -> Matrix3<f64> {
        // Columns are x_b, y_b, z_b in table coordinates.
        let (xt, yt, zt) = (Vector3::x(), Vector3::y(), Vector3::z());
        let (x, y, z) = match self {
            UpAxis::PlusX => (zt, xt, yt),
            UpAxis::MinusX => (-zt, xt, -yt),
            UpAxis::PlusY => (yt, zt, xt),
            UpAxis::MinusY => (-yt, -zt, xt),
            UpAxis::PlusZ => (xt, yt, zt),
            UpAxis::MinusZ => (xt, -yt, -zt),
        };
        Matrix3::from_columns(&[x, y, z])
    }
}

impl fmt::Display for UpAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

impl FromStr for UpAxis {
    type Err = String;
    fn from_str(s: &str) -> core::result::Result<Self, String> {
        UpAxis::ALL
            .into_iter()
            .find(|a| a.label() == s)
            .ok_or_else(|| format!("up axis must be one of +x, -x, +y, -y, +z, -z; got {s:?}"))
    }
}

/// A fixture orientation `C_b^t` (a proper rotation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orientation {
    c_b_t: Matrix3<f64>,
    face: Option<UpAxis>,
}

impl Orientation {
    /// The orientation of a cube face.
    pub fn face(up: UpAxis) -> Self {
        Self {
            c_b_t: up.c_b_t(),
            face: Some(up),
        }
    }

    /// Any proper rotation `C_b^t` (orthonormal to 1e-9, determinant +1).
    pub fn from_c_b_t(c_b_t: Matrix3<f64>) -> Result<Self> {
        let (ortho, det) = orthonormality_error(&c_b_t);
        if !(ortho < 1e-9 && (det - 1.0).abs() < 1e-9) {
            return Err(Error::NotARotation {
                orthonormality_error: ortho,
                determinant: det,
            });
        }
        Ok(Self { c_b_t, face: None })
    }

    /// The same orientation with the cube seated off by a small rotation `epsilon_body_rad`
    /// (rotation vector in body axes, docs/calibration.md §2.9.6): `C_b^t ← C_b^t R(ε)`, so that body-frame
    /// inputs become `R(ε)ᵀ` times the nominal ones, `≈ (I − [ε×]) x^b`.
    pub fn with_placement_error(&self, epsilon_body_rad: &Vector3<f64>) -> Self {
        Self {
            c_b_t: self.c_b_t * dcm_from_rotation_vector(epsilon_body_rad),
            face: None,
        }
    }

    /// `C_b^t`.
    pub fn c_b_t(&self) -> &Matrix3<f64> {
        &self.c_b_t
    }

    /// `C_t^b = (C_b^t)ᵀ`.
    pub fn c_t_b(&self) -> Matrix3<f64> {
        self.c_b_t.transpose()
    }

    /// The nominal face, when built from one (and not perturbed).
    pub fn up_axis(&self) -> Option<UpAxis> {
        self.face
    }

    /// The body coordinates of the table's up axis `Z_t`.
    pub fn up_in_body(&self) -> Vector3<f64> {
        self.c_b_t.row(2).transpose()
    }
}
