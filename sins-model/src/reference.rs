//! Reference models from the SPEC's worked examples, for tests, examples and benchmarks.

use nalgebra::{Matrix3, Vector3};

use crate::imu_model::ImuModel;
use crate::triad::TriadModel;
use crate::units::{ARCSEC, DEG_PER_H, MICRO_G, PPM};

/// The gyro misalignment of SPEC §2.10 \[arcsec\]: `E_xy = 10, E_xz = −5, E_yx = 8, E_yz = 12,
/// E_zx = −6, E_zy = 4`.
pub fn spec_gyro_misalignment() -> Matrix3<f64> {
    Matrix3::new(0.0, 10.0, -5.0, 8.0, 0.0, 12.0, -6.0, 4.0, 0.0) * ARCSEC
}

/// The accelerometer misalignment of SPEC §2.10 \[arcsec\]: `M_xy = 20, M_xz = −15, M_yx = 10,
/// M_yz = 25, M_zx = −12, M_zy = 18`.
pub fn spec_accel_misalignment() -> Matrix3<f64> {
    Matrix3::new(0.0, 20.0, -15.0, 10.0, 0.0, 25.0, -12.0, 18.0, 0.0) * ARCSEC
}

/// The true coefficients of the SPEC §2.10 worked example: `S_g = 1 + [20, −15, 10]` ppm,
/// `G_b = [0.010, −0.008, 0.012]` °/h, `S_a = 1 + [50, −40, 30]` ppm, `A_b = [50, −40, 60]` µg,
/// and the misalignments above.
pub fn spec_example_imu() -> ImuModel {
    let gyro = TriadModel::new(
        Vector3::new(1.0 + 20.0 * PPM, 1.0 - 15.0 * PPM, 1.0 + 10.0 * PPM),
        spec_gyro_misalignment(),
        Vector3::new(0.010, -0.008, 0.012) * DEG_PER_H,
    );
    let accel = TriadModel::new(
        Vector3::new(1.0 + 50.0 * PPM, 1.0 - 40.0 * PPM, 1.0 + 30.0 * PPM),
        spec_accel_misalignment(),
        Vector3::new(50.0, -40.0, 60.0) * MICRO_G,
    );
    match (gyro, accel) {
        (Ok(gyro), Ok(accel)) => ImuModel::new(gyro, accel),
        _ => unreachable!("the SPEC §2.10 coefficients are valid"),
    }
}
