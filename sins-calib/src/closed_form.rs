//! The closed-form solution (8) of the four-direction plan (docs/calibration.md §2.6), as a cross-check of the
//! least squares.
//!
//! With the directions +x, +y, +z, −z and `X_g = [[w,0,0,0],[0,w,0,0],[0,0,w,−w],[1,1,1,1]]`:
//!
//! `b = (Ḡ_3 + Ḡ_4)/2`, `K_{:,x} = (Ḡ_1 − b)/w`, `K_{:,y} = (Ḡ_2 − b)/w`,
//! `K_{:,z} = (Ḡ_3 − Ḡ_4)/(2w)`; the accelerometers the same with `w → g`.

use nalgebra::{Matrix3, Vector3};
use sins_model::{ImuModel, TriadModel};

use crate::error::Result;

/// `[K | b]` of one triad from its four direction means and the axial input magnitude
/// (`w = Ω + ω_ie sin L` for gyros, `g` for accelerometers).
pub fn closed_form_triad(
    means: &[Vector3<f64>; 4],
    magnitude: f64,
) -> (Matrix3<f64>, Vector3<f64>) {
    let [g1, g2, g3, g4] = means;
    let b = (g3 + g4) * 0.5;
    let kx = (g1 - b) / magnitude;
    let ky = (g2 - b) / magnitude;
    let kz = (g3 - g4) / (2.0 * magnitude);
    (Matrix3::from_columns(&[kx, ky, kz]), b)
}

/// The IMU model from the four direction means of each triad (docs/calibration.md eq. 8).
pub fn closed_form_four_direction(
    gyro_means: &[Vector3<f64>; 4],
    accel_means: &[Vector3<f64>; 4],
    w_rad_s: f64,
    g_mps2: f64,
) -> Result<ImuModel> {
    let (kg, bg) = closed_form_triad(gyro_means, w_rad_s);
    let (ka, ba) = closed_form_triad(accel_means, g_mps2);
    Ok(ImuModel::new(
        TriadModel::from_k(&kg, bg)?,
        TriadModel::from_k(&ka, ba)?,
    ))
}
