//! Pulse quantization and seeded noise (feature `sim`).

use nalgebra::Vector3;
use sins_model::noise::{GaussMarkov, ImuNoise, NoiseSpec};
use sins_model::units::{ARCSEC, DEG_PER_H, DEG_PER_SQRT_H, MICRO_G};
use sins_model::{IncrementSample, PulseQuantizer, RateSample, SensorTemperature};

/// Neumaier-compensated running sum, so that the reference itself does not drift over 1e6 terms.
#[derive(Default, Clone, Copy)]
struct ExactSum {
    sum: f64,
    c: f64,
}
impl ExactSum {
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        self.c += if self.sum.abs() >= x.abs() {
            (self.sum - t) + x
        } else {
            (x - t) + self.sum
        };
        self.sum = t;
    }
    fn value(&self) -> f64 {
        self.sum + self.c
    }
}

#[test]
fn quantizer_cumulative_output_stays_within_one_pulse() {
    let q = Vector3::new(0.1 * ARCSEC, 0.1 * ARCSEC, 1.2e-6);
    let mut quant = PulseQuantizer::new(q).unwrap();
    let mut input = [ExactSum::default(); 3];
    let mut pulses = [0i64; 3];
    let mut worst = 0.0f64;
    for k in 0..1_000_000u64 {
        // A deterministic mix of slow and fast variation, a few pulses per sample on average.
        let t = k as f64 * 0.01;
        let inc = Vector3::new(
            (3.7 + 2.0 * (0.37 * t).sin()) * q.x,
            (-0.31 + 0.9 * (11.0 * t).cos()) * q.y,
            (0.1234567 + 1e-3 * (t * 1.3).sin()) * q.z,
        );
        let (counts, out) = quant.quantize(&inc);
        for axis in 0..3 {
            input[axis].add(inc[axis]);
            pulses[axis] += counts[axis];
            assert_eq!(out[axis], counts[axis] as f64 * q[axis]);
            let diff_pulses = (input[axis].value() - pulses[axis] as f64 * q[axis]) / q[axis];
            worst = worst.max(diff_pulses.abs());
        }
    }
    assert!(
        worst <= 0.5 + 1e-6,
        "cumulative difference reached {worst} pulses"
    );
    assert!(
        worst > 0.45,
        "the bound is attained, so the test can fail: {worst}"
    );
}

#[test]
fn noise_is_reproducible_from_its_seed() {
    let spec = NoiseSpec::white(0.002, 5.0);
    let mut a = ImuNoise::new(&spec, 42).unwrap();
    let mut b = ImuNoise::new(&spec, 42).unwrap();
    let mut c = ImuNoise::new(&spec, 43).unwrap();
    for _ in 0..1000 {
        let x = a.increment_noise(0.01);
        assert_eq!(x, b.increment_noise(0.01));
        assert_ne!(x, c.increment_noise(0.01));
    }
}

#[test]
fn enabling_a_bias_process_leaves_white_noise_unchanged() {
    let white = NoiseSpec::white(0.002, 5.0);
    let biased = NoiseSpec {
        gyro_bias_instability_deg_per_h: GaussMarkov {
            sigma: 0.01,
            correlation_time_s: 300.0,
        },
        gyro_rrw_deg_per_h_per_sqrt_h: 0.001,
        ..white
    };
    let mut a = ImuNoise::new(&white, 9).unwrap();
    let mut b = ImuNoise::new(&biased, 9).unwrap();
    for _ in 0..100 {
        let (ga, aa) = a.increment_noise(0.01);
        let (gb, ab) = b.increment_noise(0.01);
        assert_eq!(aa, ab, "accelerometer noise unaffected");
        // The gyro difference is exactly the bias term b Δt, tiny next to the white part.
        assert!((gb - ga).norm() < 0.05 * DEG_PER_H * 0.01 * 3.0);
    }
}

/// Sample standard deviation of one axis.
fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

#[test]
fn white_noise_densities_are_as_specified() {
    let (arw, vrw) = (0.002, 5.0);
    let mut noise = ImuNoise::new(&NoiseSpec::white(arw, vrw), 7).unwrap();
    let dt = 0.01;
    let n = 200_000;
    let (mut g, mut a) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let (dg, da) = noise.increment_noise(dt);
        g.push(dg.x);
        a.push(da.y);
    }
    // Standard error of a standard deviation estimate is 1/sqrt(2n) = 0.16%; allow 5 sigma.
    let expected_g = arw * DEG_PER_SQRT_H * dt.sqrt();
    let expected_a = vrw * MICRO_G * dt.sqrt();
    assert!((std_dev(&g) / expected_g - 1.0).abs() < 5.0 / (2.0 * n as f64).sqrt());
    assert!((std_dev(&a) / expected_a - 1.0).abs() < 5.0 / (2.0 * n as f64).sqrt());
    // Rate samples: density / sqrt(dt).
    let mut noise = ImuNoise::new(&NoiseSpec::white(arw, vrw), 7).unwrap();
    let mut r = RateSample::new(
        10_000_000,
        10_000_000,
        Vector3::zeros(),
        Vector3::zeros(),
        SensorTemperature::Unknown,
    );
    noise.add_to(&mut r);
    let mut noise2 = ImuNoise::new(&NoiseSpec::white(arw, vrw), 7).unwrap();
    let mut s = IncrementSample::new(
        10_000_000,
        10_000_000,
        Vector3::zeros(),
        Vector3::zeros(),
        SensorTemperature::Unknown,
    );
    noise2.add_to(&mut s);
    assert!(
        (r.gyro * dt - s.gyro).norm() < 1e-20,
        "same draw, rate = increment / dt"
    );
}

#[test]
fn gauss_markov_is_stationary_with_the_given_sigma() {
    let sigma = 0.01; // deg/h
    let tau = 1.0; // s
    let spec = NoiseSpec {
        gyro_bias_instability_deg_per_h: GaussMarkov {
            sigma,
            correlation_time_s: tau,
        },
        ..NoiseSpec::default()
    };
    let mut noise = ImuNoise::new(&spec, 3).unwrap();
    let dt = 0.1;
    // With no white noise, the increment is exactly b Δt: read b back.
    let b: Vec<f64> = (0..400_000)
        .map(|_| noise.increment_noise(dt).0.z / dt / DEG_PER_H)
        .collect();
    // Correlated samples: effective count ~ n dt / (2 tau) = 20000; allow 5 sigma of ~0.5%.
    assert!((std_dev(&b) / sigma - 1.0).abs() < 0.03, "{}", std_dev(&b));
    // Lag-one autocorrelation is exp(-dt/tau).
    let mean = b.iter().sum::<f64>() / b.len() as f64;
    let num: f64 = b.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum();
    let den: f64 = b.iter().map(|x| (x - mean).powi(2)).sum();
    assert!((num / den - (-dt / tau).exp()).abs() < 0.01);
}

#[test]
fn rate_random_walk_grows_as_sqrt_time() {
    let k = 0.01; // deg/h/sqrt(h)
    let spec = NoiseSpec {
        gyro_rrw_deg_per_h_per_sqrt_h: k,
        ..NoiseSpec::default()
    };
    let dt = 1.0;
    let steps = 3600; // one hour: the bias std after 1 h is k deg/h
    let runs = 2000;
    let mut finals = Vec::with_capacity(runs);
    for seed in 0..runs as u64 {
        let mut noise = ImuNoise::new(&spec, seed).unwrap();
        let mut last = 0.0;
        for _ in 0..=steps {
            last = noise.increment_noise(dt).0.x / dt / DEG_PER_H;
        }
        finals.push(last);
    }
    // 2000 runs: standard error of the std is 1.6%; allow 5 sigma.
    assert!(
        (std_dev(&finals) / k - 1.0).abs() < 0.08,
        "{}",
        std_dev(&finals)
    );
}
