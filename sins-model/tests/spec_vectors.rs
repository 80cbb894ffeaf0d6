//! docs/calibration.md §2.10 and §3.6: the worked example's true model, its mean outputs, and compensation.

use nalgebra::Vector3;
use sins_model::TriadModel;
use sins_model::earth::{EARTH_RATE, GravityModel, normal_gravity};
use sins_model::reference::example_imu as spec_model;
use sins_model::reference::{EXAMPLE_ACCEL_MEANS as ACCEL_MEANS, EXAMPLE_GYRO_MEANS as GYRO_MEANS};
use sins_model::units::{DEG, DEG_PER_H, PPM};

const UP_AXES: [[f64; 3]; 4] = [
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];

fn w_and_g() -> (f64, f64) {
    let lat = 40.0 * DEG;
    let w = 10.0 * DEG + EARTH_RATE * lat.sin();
    (w, normal_gravity(GravityModel::Somigliana, lat, 0.0))
}

#[test]
fn site_constants_match_spec() {
    let (w, g) = w_and_g();
    // the notes quote w to 14 significant digits and g unrounded.
    assert!((w - 0.17457979801208).abs() < 1e-14, "w = {w}");
    assert!((g - 9.801696862780561).abs() < 1e-14, "g = {g}");
}

#[test]
fn forward_model_reproduces_the_mean_output_tables() {
    let m = spec_model();
    let (w, g) = w_and_g();
    for (k, u) in UP_AXES.iter().enumerate() {
        let u = Vector3::from(*u);
        let gm = m.gyro.measure_rate(&(u * w));
        let am = m.accel.measure_rate(&(u * g));
        for i in 0..3 {
            // The table has 13 significant digits: relative 1e-12 of the largest component.
            assert!(
                (gm[i] - GYRO_MEANS[k][i]).abs() <= 1e-12 * w,
                "gyro dir {k} axis {i}: {} vs {}",
                gm[i],
                GYRO_MEANS[k][i]
            );
            assert!(
                (am[i] - ACCEL_MEANS[k][i]).abs() <= 1e-12 * g,
                "accel dir {k} axis {i}"
            );
        }
    }
}

/// docs/temperature.md §3.6: compensating the mean outputs returns `w u_m` and `g u_m`.
#[test]
fn compensation_returns_the_true_inputs() {
    let m = spec_model();
    let (w, g) = w_and_g();
    for (k, u) in UP_AXES.iter().enumerate() {
        let u = Vector3::from(*u);
        // Full-precision outputs: exact to rounding (<= 1e-15 relative).
        let back_g = m.gyro.compensate_rate(&m.gyro.measure_rate(&(u * w)));
        let back_a = m.accel.compensate_rate(&m.accel.measure_rate(&(u * g)));
        assert!(
            (back_g - u * w).norm() <= 1e-15 * w,
            "gyro dir {k}: {:e}",
            (back_g - u * w).norm() / w
        );
        assert!(
            (back_a - u * g).norm() <= 1e-15 * g,
            "accel dir {k}: {:e}",
            (back_a - u * g).norm() / g
        );
        // From the 13-digit table values: as exact as the table's rounding allows.
        let back_g = m.gyro.compensate_rate(&Vector3::from(GYRO_MEANS[k]));
        let back_a = m.accel.compensate_rate(&Vector3::from(ACCEL_MEANS[k]));
        assert!((back_g - u * w).norm() <= 1e-12 * w);
        assert!((back_a - u * g).norm() <= 1e-12 * g);
    }
}

#[test]
fn increment_form_integrates_the_bias() {
    let m = spec_model();
    let dt = 0.01;
    let dtheta = Vector3::new(1e-3, -2e-3, 3e-3);
    let out = m.gyro.measure_increment(&dtheta, dt);
    assert_eq!(out, m.gyro.k() * dtheta + m.gyro.bias() * dt);
    let back = m.gyro.compensate_increment(&out, dt);
    assert!((back - dtheta).norm() <= 1e-16 * dtheta.norm() * 4.0);
}

#[test]
fn decomposition_of_k_is_exact() {
    let m = spec_model();
    let t = TriadModel::from_k(m.accel.k(), *m.accel.bias()).unwrap();
    assert_eq!(t.scale(), m.accel.scale());
    for (i, j) in sins_model::OFF_DIAGONAL {
        // K_ij = S_i E_ij, then E_ij = K_ij / S_i: one rounding each way.
        let e = m.accel.misalignment()[(i, j)];
        assert!((t.misalignment()[(i, j)] - e).abs() <= 2.0 * f64::EPSILON * e.abs());
    }
    assert_eq!(t.params()[9..], m.accel.params()[9..]);
    let p = m.gyro.params();
    assert_eq!(TriadModel::from_params(&p).unwrap(), m.gyro);
    assert!(
        (m.gyro.input_referred_bias().x - 0.010 * DEG_PER_H / (1.0 + 20.0 * PPM)).abs() < 1e-22
    );
}
