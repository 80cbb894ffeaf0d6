//! Human-readable reports of error models in the customary units: deg/h for gyro bias, micro-g
//! for accelerometer bias (1 micro-g = 9.80665e-6 m/s²), ppm for scale-factor error and arcsec for
//! misalignment.
//!
//! ```
//! use sins_model::{ImuModel, TriadModel};
//! let m = ImuModel::ideal();
//! let text = format!("{}", m.display());
//! assert!(text.contains("gyro") && text.contains("deg/h") && text.contains("ug"));
//! ```

use core::fmt;

use crate::imu_model::ImuModel;
use crate::triad::{OFF_DIAGONAL, TriadModel};
use crate::units::{ARCSEC, DEG_PER_H, MICRO_G, PPM};

/// How to label and scale a triad's bias.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TriadKind {
    /// Gyro: bias in deg/h.
    Gyro,
    /// Accelerometer: bias in micro-g.
    Accel,
}

/// Displays one triad: scale-factor error `S - 1` \[ppm\], misalignment \[arcsec\], bias [deg/h or
/// micro-g].
#[derive(Clone, Copy, Debug)]
pub struct TriadDisplay<'a> {
    triad: &'a TriadModel,
    kind: TriadKind,
}

impl TriadModel {
    /// A display of this triad as a gyro (bias in deg/h).
    pub fn display_gyro(&self) -> TriadDisplay<'_> {
        TriadDisplay {
            triad: self,
            kind: TriadKind::Gyro,
        }
    }
    /// A display of this triad as an accelerometer (bias in micro-g).
    pub fn display_accel(&self) -> TriadDisplay<'_> {
        TriadDisplay {
            triad: self,
            kind: TriadKind::Accel,
        }
    }
}

impl fmt::Display for TriadDisplay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = self.triad;
        let (bias_unit, bias_scale) = match self.kind {
            TriadKind::Gyro => ("deg/h", DEG_PER_H),
            TriadKind::Accel => ("ug", MICRO_G),
        };
        let s = t.scale();
        write!(
            f,
            "scale error [ppm] x {:.4} y {:.4} z {:.4}; misalignment [arcsec]",
            (s.x - 1.0) / PPM,
            (s.y - 1.0) / PPM,
            (s.z - 1.0) / PPM
        )?;
        const LABELS: [&str; 6] = ["xy", "xz", "yx", "yz", "zx", "zy"];
        for (label, (i, j)) in LABELS.iter().zip(OFF_DIAGONAL) {
            write!(f, " {label} {:.4}", t.misalignment()[(i, j)] / ARCSEC)?;
        }
        let b = t.bias();
        write!(
            f,
            "; bias [{bias_unit}] x {:.6} y {:.6} z {:.6}",
            b.x / bias_scale,
            b.y / bias_scale,
            b.z / bias_scale
        )
    }
}

/// Displays a whole IMU model, one line per triad.
#[derive(Clone, Copy, Debug)]
pub struct ImuDisplay<'a>(&'a ImuModel);

impl ImuModel {
    /// A two-line display: gyro then accelerometer.
    pub fn display(&self) -> ImuDisplay<'_> {
        ImuDisplay(self)
    }
}

impl fmt::Display for ImuDisplay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "gyro:  {}", self.0.gyro.display_gyro())?;
        write!(f, "accel: {}", self.0.accel.display_accel())
    }
}
