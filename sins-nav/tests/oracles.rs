//! docs/navigation.md §4.9 oracles O1 to O7 (O8 and the generator are in `trajectory.rs`).

mod common;

use common::*;
use nalgebra::Vector3;
use sins_model::frames::Vector;
use sins_model::units::{ARCMIN, ARCSEC, DEG_PER_H, MICRO_G};
use sins_model::{EnuRfu, EulerAngles, IncrementSample};
use sins_nav::{Algorithm, Earth, NavState, VerticalChannel, coarse_analytic};

const TIMES: [f64; 4] = [900.0, 1800.0, 2700.0, 3600.0];

fn level() -> NavState {
    static_truth(EulerAngles::default())
}

fn hold() -> VerticalChannel {
    VerticalChannel::Hold { height_m: 0.0 }
}

/// O1: a stationary perfect IMU stays put for an hour with the free vertical channel.
#[test]
fn o1_stationary_perfect_imu() {
    let truth = static_truth(EulerAngles::from_degrees(-3.0, 2.0, 30.0));
    for algorithm in [Algorithm::TwoSample, Algorithm::OneSample] {
        let e = run_static(
            Earth::wgs84(),
            &truth,
            truth,
            algorithm,
            VerticalChannel::Free,
            100.0,
            Vector3::zeros(),
            Vector3::zeros(),
            &[3600.0],
        )[0];
        let v = Vector3::from(e.velocity_enu_mps).norm();
        let att = Vector3::from(e.attitude_enu_rad).norm();
        eprintln!(
            "O1 {algorithm:?}: horizontal {:.2e} m, |v| {v:.2e} m/s, dh {:.2e} m, attitude {:.2e}″",
            e.horizontal_m(),
            e.up_m,
            att / ARCSEC
        );
        assert!(
            e.horizontal_m() < 0.01 && v < 1e-5 && e.up_m.abs() < 0.01 && att < 1e-3 * ARCSEC,
            "{e:?}"
        );
    }
}

fn check_table(name: &str, got: &[f64], expected: &[f64; 4], tol_m: f64) {
    for (k, (g, e)) in got.iter().zip(expected).enumerate() {
        assert!(
            (g - e).abs() <= tol_m,
            "{name} at {} s: {g:.3} m vs {e:.2} m",
            TIMES[k]
        );
    }
}

/// O2: Schuler oscillation from an initial north velocity error of 0.1 m/s.
#[test]
fn o2_schuler_from_a_north_velocity_error() {
    let truth = level();
    let start = truth
        .with_velocity::<EnuRfu>(Vector::new(0.0, 0.1, 0.0))
        .unwrap();
    let north = |earth: Earth| -> Vec<f64> {
        run_static(
            earth,
            &truth,
            start,
            Algorithm::TwoSample,
            hold(),
            100.0,
            Vector3::zeros(),
            Vector3::zeros(),
            &TIMES,
        )
        .iter()
        .map(|e| e.north_m)
        .collect()
    };
    let reference = [72.41, 63.47, -16.79, -78.20];
    let got = north(Earth::wgs84().non_rotating());
    eprintln!("O2 non-rotating: {got:.3?}");
    check_table("O2", &got, &reference, 0.1);
    // Earth rate on: within 2% of the Schuler amplitude of the prediction.
    let g = Earth::wgs84().gravity_magnitude(truth.lat_rad(), 0.0);
    let ws = (g / sins_model::earth::meridian_radius(truth.lat_rad())).sqrt();
    let amplitude = 0.1 / ws;
    let got = north(Earth::wgs84());
    eprintln!("O2 rotating: {got:.3?}");
    for (t, n) in TIMES.iter().zip(&got) {
        let predicted = amplitude * (ws * t).sin();
        assert!(
            (n - predicted).abs() <= 0.02 * amplitude,
            "{t}: {n} vs {predicted}"
        );
    }
}

/// O3: a north accelerometer bias of 50 µg.
#[test]
fn o3_north_accelerometer_bias() {
    let truth = level();
    let e = run_static(
        Earth::wgs84().non_rotating(),
        &truth,
        truth,
        Algorithm::TwoSample,
        hold(),
        100.0,
        Vector3::zeros(),
        Vector3::new(0.0, 50.0 * MICRO_G, 0.0),
        &TIMES,
    );
    let got: Vec<f64> = e.iter().map(|e| e.north_m).collect();
    eprintln!("O3: {got:.3?}");
    check_table("O3", &got, &[178.78, 514.27, 629.56, 395.10], 0.1);
}

/// O4: an east gyro bias of +0.01 °/h.
#[test]
fn o4_east_gyro_bias() {
    let truth = level();
    let eps = Vector3::new(0.01 * DEG_PER_H, 0.0, 0.0);
    let e = run_static(
        Earth::wgs84().non_rotating(),
        &truth,
        truth,
        Algorithm::TwoSample,
        hold(),
        100.0,
        eps,
        Vector3::zeros(),
        &TIMES,
    );
    let got: Vec<f64> = e.iter().map(|e| e.north_m).collect();
    eprintln!("O4 non-rotating: {got:.3?}");
    check_table("O4", &got, &[-54.24, -359.41, -884.54, -1351.53], 0.1);
    // With Earth rate, within 1.2% of the prediction −R_M ε_E (t − sin(ω_s t)/ω_s).
    let rm = sins_model::earth::meridian_radius(truth.lat_rad());
    let ws = (Earth::wgs84().gravity_magnitude(truth.lat_rad(), 0.0) / rm).sqrt();
    let e = run_static(
        Earth::wgs84(),
        &truth,
        truth,
        Algorithm::TwoSample,
        hold(),
        100.0,
        eps,
        Vector3::zeros(),
        &TIMES,
    );
    for (t, e) in TIMES.iter().zip(&e) {
        let predicted = -rm * eps.x * (t - (ws * t).sin() / ws);
        assert!(
            (e.north_m - predicted).abs() <= 0.012 * predicted.abs(),
            "{t}: {} vs {predicted}",
            e.north_m
        );
    }
}

/// O5: an initial tilt φ_E = +10″.
#[test]
fn o5_initial_tilt() {
    let truth = level();
    let start = with_attitude_error(&truth, Vector3::new(10.0 * ARCSEC, 0.0, 0.0));
    let run = |earth: Earth| -> Vec<f64> {
        run_static(
            earth,
            &truth,
            start,
            Algorithm::TwoSample,
            hold(),
            100.0,
            Vector3::zeros(),
            Vector3::zeros(),
            &TIMES,
        )
        .iter()
        .map(|e| e.north_m)
        .collect()
    };
    let got = run(Earth::wgs84().non_rotating());
    eprintln!("O5 non-rotating: {got:.3?}");
    check_table("O5", &got, &[173.26, 498.39, 610.13, 382.91], 0.05);
    let got = run(Earth::wgs84());
    eprintln!("O5 rotating: {got:.3?}");
    check_table("O5 rotating", &got, &[173.04, 495.75, 601.96, 370.55], 0.1);
}

/// O6: analytic coarse alignment errors from constant sensor errors.
#[test]
fn o6_alignment_errors() {
    let truth = static_truth(EulerAngles::from_degrees(-2.0, 1.0, 30.0));
    let earth = Earth::wgs84();
    let lat = truth.lat_rad();
    let g = earth.gravity_magnitude(lat, 0.0);
    let align = |eps_e: f64, nabla_e: f64| -> Vector3<f64> {
        let c_n_b = truth.attitude_enu().dcm().transpose();
        let dt = 0.01;
        let w = c_n_b * (earth.earth_rate_enu(lat) + Vector3::new(eps_e, 0.0, 0.0)) * dt;
        let f = c_n_b * Vector3::new(nabla_e, 0.0, g) * dt;
        let samples: Vec<IncrementSample> = (1..=30_000)
            .map(|k| IncrementSample::new(k * 10_000_000, 10_000_000, w, f, Default::default()))
            .collect();
        let a = coarse_analytic(&samples).unwrap();
        let est = truth.with_attitude::<EnuRfu>(a.attitude::<EnuRfu>());
        Vector3::from(sins_nav::NavErrors::between(&est, &truth, 300.0).attitude_enu_rad)
    };
    let phi = align(0.01 * DEG_PER_H, 50.0 * MICRO_G);
    let eps = 0.01 * DEG_PER_H;
    let wie = sins_model::earth::EARTH_RATE;
    let predicted_u = -eps / (wie * lat.cos()) + 50.0 * MICRO_G * lat.tan() / g;
    let predicted_n = 50.0 * MICRO_G / g;
    eprintln!(
        "O6: φ_U = {:.5}′ (reference −2.8393′), φ_N = {:.4}″ (reference 10.318″)",
        phi.z / ARCMIN,
        phi.y / ARCSEC
    );
    assert!(
        (phi.z / predicted_u - 1.0).abs() < 1e-3 && (phi.z / ARCMIN + 2.8393).abs() < 2.8393e-3
    );
    assert!(
        (phi.y / predicted_n - 1.0).abs() < 1e-3 && (phi.y / ARCSEC - 10.318).abs() < 10.318e-3
    );
    let phi = align(0.01 * DEG_PER_H, 0.0);
    eprintln!(
        "O6: ε_E alone: |δψ| = {:.4}′ (reference 2.984′)",
        phi.z.abs() / ARCMIN
    );
    assert!((phi.z.abs() / ARCMIN - 2.984).abs() < 2.984e-3);
}

/// O7: classical coning, attitude only (non-rotating Earth, no specific force, height held):
/// the navigator's drift along −x for the two-sample and the one-sample algorithm, and the
/// uncorrected algorithms of the reference table for comparison.
#[test]
fn o7_classical_coning() {
    use sins_model::frames::{Rfu, Rotation};
    use sins_model::rotation::{quat_from_rotation_vector, quat_wxyz, rotation_vector_from_quat};
    use sins_model::{BodySample, Mechanization};
    use sins_nav::{Config, Strapdown};
    let alpha = 1f64.to_radians();
    let wc = 2.0 * std::f64::consts::PI * 2.0;
    let h = 0.01;
    let duration = 20.0;
    let truth_q = |t: f64| {
        quat_wxyz(
            (alpha / 2.0).cos(),
            0.0,
            (alpha / 2.0).sin() * (wc * t).cos(),
            (alpha / 2.0).sin() * (wc * t).sin(),
        )
    };
    let increment = |t: f64| {
        let a = 2.0 * alpha.sin() * (wc * h / 2.0).sin();
        Vector3::new(
            -2.0 * wc * h * (alpha / 2.0).sin().powi(2),
            -a * (wc * (t + h / 2.0)).sin(),
            a * (wc * (t + h / 2.0)).cos(),
        )
    };
    let n = (duration / h).round() as i64;
    let drift_of = |q: nalgebra::UnitQuaternion<f64>| {
        -rotation_vector_from_quat(&(truth_q(duration).inverse() * q)).x / duration
    };
    let navigator = |algorithm: Algorithm| -> f64 {
        let mut config = Config::at_rate(1.0 / h);
        config.earth = Earth::wgs84().non_rotating();
        config.algorithm = algorithm;
        config.vertical = hold();
        let start = level().with_attitude::<EnuRfu>(Rotation::from_quaternion(truth_q(0.0)));
        let mut nav = Strapdown::new(config, start).unwrap();
        // The sample before the start, for the one-sample corrections.
        nav.seed_previous(&BodySample::<Rfu>::new(IncrementSample::new(
            0,
            10_000_000,
            increment(-h),
            Vector3::zeros(),
            Default::default(),
        )));
        for k in 0..n {
            let s = IncrementSample::new(
                (k + 1) * 10_000_000,
                10_000_000,
                increment(k as f64 * h),
                Vector3::zeros(),
                Default::default(),
            );
            assert!(nav.push(&BodySample::<Rfu>::new(s)).is_clean());
        }
        drift_of(*nav.state().attitude_enu().quaternion())
    };
    let uncorrected = |per_update: i64| -> f64 {
        let mut q = truth_q(0.0);
        for k in (0..n).step_by(per_update as usize) {
            let phi: Vector3<f64> = (0..per_update).map(|j| increment((k + j) as f64 * h)).sum();
            q *= quat_from_rotation_vector(&phi);
        }
        drift_of(q)
    };
    let base = alpha * alpha * wc;
    let cases = [
        (
            "two-sample",
            navigator(Algorithm::TwoSample),
            base * (wc * 2.0 * h).powi(4) / 960.0,
            Some(1.587e-8),
        ),
        (
            "one-sample + previous",
            navigator(Algorithm::OneSample),
            base * (wc * h).powi(4) / 60.0,
            None,
        ),
        (
            "1-sample, no correction",
            uncorrected(1),
            base * (wc * h).powi(2) / 12.0,
            Some(5.032e-6),
        ),
        (
            "2 samples summed, no correction",
            uncorrected(2),
            base * (wc * 2.0 * h).powi(2) / 12.0,
            Some(2.008e-5),
        ),
    ];
    for (name, drift, formula, spec) in cases {
        eprintln!(
            "O7 {name}: drift {drift:.4e} rad/s, formula {formula:.4e}, reference measured {spec:?}"
        );
        assert!(
            (drift / formula - 1.0).abs() < 0.02,
            "{name}: {drift:e} vs {formula:e}"
        );
        if let Some(m) = spec {
            assert!(
                (drift / m - 1.0).abs() < 0.02,
                "{name}: {drift:e} vs reference {m:e}"
            );
        }
    }
}
