//! Honest uncertainty: the reported covariance matches the scatter of the estimates over a seeded
//! Monte Carlo of noisy four-direction sessions (ARW 0.002 °/√h, VRW 5 µg/√Hz, 900 s per
//! direction, 100 Hz).

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use sins_calib::SimulationConfig;
use sins_calib::{Plan, SolveOptions};
use sins_model::noise::NoiseSpec;
use sins_model::reference::example_imu;
use sins_model::units::{DEG_PER_H, DEG_PER_SQRT_H, MICRO_G, PPM};

const SESSIONS: u64 = 200;
const ARW: f64 = 0.002; // deg/√h
const VRW: f64 = 5.0; // µg/√Hz

/// Wilson–Hilferty approximation of the chi-square quantile with `k` degrees of freedom at the
/// standard-normal quantile `z` (accurate to 1e-4 relative for k in the thousands).
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

#[test]
fn normalized_estimation_error_is_consistent_with_the_reported_covariance() {
    let (site, truth) = (site(), example_imu());
    let plan = Plan::four_direction(RATE, 25.0).unwrap();
    let config = SimulationConfig {
        noise: NoiseSpec::white(ARW, VRW),
        ..SimulationConfig::default()
    };
    let options = SolveOptions {
        gyro_noise_density: Some(ARW * DEG_PER_SQRT_H),
        accel_noise_density: Some(VRW * MICRO_G),
    };
    let truth_params = DVector::from_row_slice(&truth.params());
    let session = |seed: u64| -> (f64, f64, f64) {
        let means = simulated_means(&plan, &site, &truth, &config, &[], seed);
        let cal = plan
            .solve(&means, &site, &nothing_known(), &options)
            .unwrap();
        let cov = cal.covariance().expect("noise densities given");
        let p = DMatrix::from_fn(24, 24, |i, j| cov[i][j]);
        let e = DVector::from_row_slice(&cal.model.params()) - &truth_params;
        let nees = (e.transpose()
            * p.cholesky()
                .expect("covariance is positive definite")
                .inverse()
            * &e)[(0, 0)];
        let sigma = cal.gyro.sigma().unwrap();
        (nees, sigma[9], sigma[0])
    };
    // Two workers; results are collected by seed, so the outcome is independent of scheduling.
    let results: Vec<(f64, f64, f64)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2u64)
            .map(|w| {
                s.spawn(move || {
                    (0..SESSIONS)
                        .filter(|k| k % 2 == w)
                        .map(|k| (k, session(1000 + k)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<(u64, (f64, f64, f64))> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect();
        all.sort_by_key(|(k, _)| *k);
        all.into_iter().map(|(_, r)| r).collect()
    });
    let mean_nees = results.iter().map(|r| r.0).sum::<f64>() / SESSIONS as f64;
    // The sum of N independent chi-square(24) variables is chi-square(24 N).
    let k = 24.0 * SESSIONS as f64;
    let (lo, hi) = (
        chi2_quantile(k, -2.5758) / SESSIONS as f64,
        chi2_quantile(k, 2.5758) / SESSIONS as f64,
    );
    eprintln!(
        "mean NEES over {SESSIONS} sessions: {mean_nees:.3} (99% interval {lo:.3} … {hi:.3}, expected 24)"
    );
    assert!(
        mean_nees > lo && mean_nees < hi,
        "mean NEES {mean_nees} outside [{lo}, {hi}]"
    );
    // docs/calibration.md §2.7: σ(G_b) = 0.0028 °/h and σ(K column x) = 0.14 ppm at ARW 0.002 °/√h, 900 s.
    let (_, sigma_bias, sigma_scale) = results[0];
    assert!(
        (sigma_bias / DEG_PER_H - 0.0028).abs() < 0.00005,
        "σ(G_b) = {} °/h",
        sigma_bias / DEG_PER_H
    );
    assert!(
        (sigma_scale / PPM - 0.14).abs() < 0.005,
        "σ(S_gx) = {} ppm",
        sigma_scale / PPM
    );
}
