//! Reference models from the worked example of docs/calibration.md §2.10s, for tests, examples and benchmarks.

use nalgebra::{Matrix3, Vector3};

use crate::imu_model::ImuModel;
use crate::triad::TriadModel;
use crate::units::{ARCSEC, DEG_PER_H, MICRO_G, PPM};

/// The gyro misalignment of docs/calibration.md §2.10 \[arcsec\]: `E_xy = 10, E_xz = −5, E_yx = 8, E_yz = 12,
/// E_zx = −6, E_zy = 4`.
pub fn example_gyro_misalignment() -> Matrix3<f64> {
    Matrix3::new(0.0, 10.0, -5.0, 8.0, 0.0, 12.0, -6.0, 4.0, 0.0) * ARCSEC
}

/// The accelerometer misalignment of docs/calibration.md §2.10 \[arcsec\]: `M_xy = 20, M_xz = −15, M_yx = 10,
/// M_yz = 25, M_zx = −12, M_zy = 18`.
pub fn example_accel_misalignment() -> Matrix3<f64> {
    Matrix3::new(0.0, 20.0, -15.0, 10.0, 0.0, 25.0, -12.0, 18.0, 0.0) * ARCSEC
}

/// docs/calibration.md §2.10 mean gyro outputs \[rad/s\] over whole revolutions at 10 °/s, L = 40°, directions
/// +x, +y, +z, −z (13 significant digits, as printed in docs/calibration.md §2.10).
pub const EXAMPLE_GYRO_MEANS: [[f64; 3]; 4] = [
    [1.745833380894e-01, 6.732207300829e-06, -5.020193612767e-06],
    [8.512518097620e-06, 1.745771405300e-01, 3.443758478067e-06],
    [-4.183536996643e-06, 1.011770349849e-05, 1.745816019877e-01],
    [4.280499732865e-06, -1.019527368747e-05, -1.745814856324e-01],
];

/// docs/calibration.md §2.10 mean accelerometer outputs \[m/s²\], directions +x, +y, +z, −z.
pub const EXAMPLE_ACCEL_MEANS: [[f64; 3]; 4] = [
    [9.802677280124, 0.000082914666, 0.000018142284],
    [0.001440779367, 9.800912528906, 0.001443784073],
    [-0.000222502651, 0.000795685664, 9.802579312686],
    [0.001203167651, -0.001580217664, -9.801402514686],
];

/// The true coefficients of the docs/calibration.md §2.10 worked example: `S_g = 1 + [20, −15, 10]` ppm,
/// `G_b = [0.010, −0.008, 0.012]` °/h, `S_a = 1 + [50, −40, 30]` ppm, `A_b = [50, −40, 60]` µg,
/// and the misalignments above.
pub fn example_imu() -> ImuModel {
    let gyro = TriadModel::new(
        Vector3::new(1.0 + 20.0 * PPM, 1.0 - 15.0 * PPM, 1.0 + 10.0 * PPM),
        example_gyro_misalignment(),
        Vector3::new(0.010, -0.008, 0.012) * DEG_PER_H,
    );
    let accel = TriadModel::new(
        Vector3::new(1.0 + 50.0 * PPM, 1.0 - 40.0 * PPM, 1.0 + 30.0 * PPM),
        example_accel_misalignment(),
        Vector3::new(50.0, -40.0, 60.0) * MICRO_G,
    );
    match (gyro, accel) {
        (Ok(gyro), Ok(accel)) => ImuModel::new(gyro, accel),
        _ => unreachable!("the docs/calibration.md §2.10 coefficients are valid"),
    }
}

/// The truth sensor of docs/experiment.md §6.1: gyro bias, accelerometer bias and accelerometer scale factor
/// varying nonlinearly with the **sensor** temperature, everything else constant.
///
/// With `x = (T − 20 °C)/30`:
///
/// | quantity | axis x | axis y | axis z |
/// |---|---|---|---|
/// | gyro bias ε \[°/h\] | `0.010 + 0.006x + 0.040x² − 0.020x³` | `−0.008 − 0.004x + 0.050x² + 0.016x³` | `0.012 + 0.005x − 0.036x² + 0.024x³` |
/// | accel bias \[µg\] | `50 + 40x + 120x² − 60x³` | `−40 + 30x − 140x² + 40x³` | `60 − 20x + 100x² + 50x³` |
/// | accel scale \[ppm\] | `50 + 60x + 160x²` | `−40 + 50x − 180x²` | `30 − 40x + 140x²` |
///
/// The gyro bias is input-referred (`G_b = S_g ε`); `S_g = 1 + [20, −15, 10]` ppm and the
/// misalignments are those of docs/calibration.md §2.10. The polynomials are for `NL = 2`; `nl` scales every
/// nonlinear (x², x³) term by `nl / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThermalTruth {
    /// The nonlinearity factor NL (2 reproduces the docs/experiment.md §6.1 polynomials).
    pub nl: f64,
    gyro_k: Matrix3<f64>,
    gyro_scale: Vector3<f64>,
    accel_misalignment: Matrix3<f64>,
}

const GYRO_BIAS_DEG_H: [[f64; 4]; 3] = [
    [0.010, 0.006, 0.040, -0.020],
    [-0.008, -0.004, 0.050, 0.016],
    [0.012, 0.005, -0.036, 0.024],
];
const ACCEL_BIAS_UG: [[f64; 4]; 3] = [
    [50.0, 40.0, 120.0, -60.0],
    [-40.0, 30.0, -140.0, 40.0],
    [60.0, -20.0, 100.0, 50.0],
];
const ACCEL_SCALE_PPM: [[f64; 4]; 3] = [
    [50.0, 60.0, 160.0, 0.0],
    [-40.0, 50.0, -180.0, 0.0],
    [30.0, -40.0, 140.0, 0.0],
];

impl ThermalTruth {
    /// The docs/experiment.md §6.1 sensor with nonlinearity factor `nl`.
    pub fn new(nl: f64) -> Self {
        let gyro = example_imu().gyro;
        Self {
            nl,
            gyro_k: *gyro.k(),
            gyro_scale: *gyro.scale(),
            accel_misalignment: example_accel_misalignment(),
        }
    }

    fn poly(&self, c: &[f64; 4], temperature_c: f64) -> f64 {
        let x = (temperature_c - 20.0) / 30.0;
        let k = self.nl / 2.0;
        c[0] + c[1] * x + k * (c[2] * x * x + c[3] * x * x * x)
    }

    /// Input-referred gyro bias ε(T) \[°/h\].
    pub fn gyro_bias_deg_per_h(&self, temperature_c: f64) -> [f64; 3] {
        core::array::from_fn(|i| self.poly(&GYRO_BIAS_DEG_H[i], temperature_c))
    }
    /// Accelerometer bias A_b(T) \[µg\].
    pub fn accel_bias_ug(&self, temperature_c: f64) -> [f64; 3] {
        core::array::from_fn(|i| self.poly(&ACCEL_BIAS_UG[i], temperature_c))
    }
    /// Accelerometer scale-factor deviation s(T) \[ppm\], `S_a = 1 + 1e-6 s`.
    pub fn accel_scale_ppm(&self, temperature_c: f64) -> [f64; 3] {
        core::array::from_fn(|i| self.poly(&ACCEL_SCALE_PPM[i], temperature_c))
    }

    /// The gyro bias in output units, `G_b = S_g ε` \[rad/s\].
    pub fn gyro_bias(&self, temperature_c: f64) -> Vector3<f64> {
        Vector3::from(self.gyro_bias_deg_per_h(temperature_c)).component_mul(&self.gyro_scale)
            * DEG_PER_H
    }
    /// The accelerometer bias \[m/s²\].
    pub fn accel_bias(&self, temperature_c: f64) -> Vector3<f64> {
        Vector3::from(self.accel_bias_ug(temperature_c)) * MICRO_G
    }
    /// The accelerometer scale factors.
    pub fn accel_scale(&self, temperature_c: f64) -> Vector3<f64> {
        Vector3::from(self.accel_scale_ppm(temperature_c)).map(|s| 1.0 + s * PPM)
    }

    /// The full IMU model at one temperature.
    pub fn model_at(&self, temperature_c: f64) -> crate::Result<ImuModel> {
        let gyro = TriadModel::new(
            self.gyro_scale,
            example_gyro_misalignment(),
            self.gyro_bias(temperature_c),
        )?;
        let accel = TriadModel::new(
            self.accel_scale(temperature_c),
            self.accel_misalignment,
            self.accel_bias(temperature_c),
        )?;
        Ok(ImuModel::new(gyro, accel))
    }
}

/// Forward: `ΔN = K(T) Δx + b(T) w` at the sample's (mean) sensor temperature; a sample without a
/// temperature gives NaN outputs. Inverse: the compensation with the true model at that
/// temperature.
impl crate::SensorModel for ThermalTruth {
    fn forward<K: crate::SampleKind>(&self, truth: &crate::ImuSample<K>) -> crate::ImuSample<K> {
        let t = truth.temperature.mean().map_or(f64::NAN, |c| c.0);
        let w = K::bias_weight(truth.interval_s());
        let k_a = Matrix3::from_diagonal(&self.accel_scale(t))
            * (Matrix3::identity() + self.accel_misalignment);
        truth.with_values(
            self.gyro_k * truth.gyro + self.gyro_bias(t) * w,
            k_a * truth.accel + self.accel_bias(t) * w,
        )
    }

    fn inverse<K: crate::SampleKind>(&self, measured: &crate::ImuSample<K>) -> crate::ImuSample<K> {
        let t = measured.temperature.mean().map_or(f64::NAN, |c| c.0);
        match self.model_at(t) {
            Ok(m) => crate::SensorModel::inverse(&m, measured),
            Err(_) => measured.with_values(Vector3::repeat(f64::NAN), Vector3::repeat(f64::NAN)),
        }
    }
}
