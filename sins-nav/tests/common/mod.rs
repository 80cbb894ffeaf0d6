//! Shared helpers of the sins-nav tests.
#![allow(dead_code)]

use nalgebra::Vector3;
use sins_model::frames::Rfu;
use sins_model::frames::Vector;
use sins_model::rotation::quat_from_rotation_vector;
use sins_model::{BodySample, EnuRfu, EulerAngles, IncrementSample, Mechanization};
use sins_nav::{Algorithm, Config, Earth, NavErrors, NavState, Strapdown, VerticalChannel};

pub const LAT_DEG: f64 = 40.0;
pub const LON_DEG: f64 = 116.0;

/// A static true state at the docs/experiment.md §6.4 site with the given attitude.
pub fn static_truth(euler: EulerAngles) -> NavState {
    NavState::from_euler::<EnuRfu>(
        0,
        LAT_DEG.to_radians(),
        LON_DEG.to_radians(),
        0.0,
        Vector::zeros(),
        euler,
    )
    .unwrap()
}

/// Runs a static perfect-IMU scenario for `seconds` at `rate_hz`, with constant errors added in
/// the navigation frame (`gyro_n` rad/s, `accel_n` m/s²), from `start` (which may differ from
/// the truth), and returns the errors at the requested times [s].
#[allow(clippy::too_many_arguments)]
pub fn run_static(
    earth: Earth,
    truth: &NavState,
    start: NavState,
    algorithm: Algorithm,
    vertical: VerticalChannel,
    rate_hz: f64,
    gyro_n: Vector3<f64>,
    accel_n: Vector3<f64>,
    times_s: &[f64],
) -> Vec<NavErrors> {
    let lat = truth.lat_rad();
    let c_n_b = truth.attitude_enu().dcm().transpose();
    let dt_ns = (1e9 / rate_hz).round() as i64;
    let dt = dt_ns as f64 * 1e-9;
    let w = c_n_b * (earth.earth_rate_enu(lat) + gyro_n) * dt;
    let f = c_n_b
        * (Vector3::new(0.0, 0.0, earth.gravity_magnitude(lat, truth.height_m())) + accel_n)
        * dt;
    let mut config = Config::at_rate(rate_hz);
    config.earth = earth;
    config.algorithm = algorithm;
    config.vertical = vertical;
    let mut nav = Strapdown::new(config, start).unwrap();
    let mut out = Vec::new();
    let last = times_s.iter().cloned().fold(0.0, f64::max);
    let n = (last * rate_hz).round() as i64;
    let mut next = 0;
    for k in 1..=n {
        let step = nav.push(&BodySample::<Rfu>::new(IncrementSample::new(
            k * dt_ns,
            dt_ns,
            w,
            f,
            Default::default(),
        )));
        assert!(step.is_clean(), "{step:?}");
        let advanced = step.advanced;
        let t = k as f64 * dt;
        if advanced && next < times_s.len() && (t - times_s[next]).abs() < 0.5 * dt {
            let truth_now = truth.at_time(k * dt_ns);
            out.push(NavErrors::between(nav.state(), &truth_now, t));
            next += 1;
        }
    }
    assert_eq!(out.len(), times_s.len(), "every requested time was reached");
    out
}

/// The estimate `start` equal to `truth` with an attitude error φ (ENU): `q̂ = q(−φ) ⊗ q`.
pub fn with_attitude_error(truth: &NavState, phi: Vector3<f64>) -> NavState {
    let q = quat_from_rotation_vector(&(-phi)) * truth.attitude_enu().quaternion();
    truth.with_attitude::<EnuRfu>(sins_model::frames::Rotation::from_quaternion(q))
}
