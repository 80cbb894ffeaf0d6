//! Seeded sensor noise for simulation (feature `sim`).
//!
//! | term | parameter | per-sample effect on an increment over `Δt` |
//! |---|---|---|
//! | angle random walk | `gyro_arw_deg_per_sqrt_h` | `σ_Δθ = ARW √Δt` (ARW in rad/√s) |
//! | velocity random walk | `accel_vrw_ug_per_sqrt_hz` | `σ_Δv = VRW √Δt` (VRW in (m/s²)/√Hz) |
//! | bias instability | [`GaussMarkov`] `sigma`, `correlation_time_s` | `b ← φ b + σ √(1-φ²) n`, `φ = e^{-Δt/τ}`; adds `b Δt` |
//! | gyro rate random walk | `gyro_rrw_deg_per_h_per_sqrt_h` | `b ← b + K √Δt n`; adds `b Δt` |
//! | accel bias random walk | `accel_bias_rw_ug_per_sqrt_h` | `b ← b + K √Δt n`; adds `b Δt` |
//!
//! Each term draws from its own ChaCha8 stream derived from the seed, so switching one term on or
//! off never changes the numbers of another (common random numbers, docs/experiment.md §6.6), and a given seed
//! always reproduces the same sequence. The bias processes are held constant over each sample
//! and added as `b Δt`; they start at zero (random walk) or at a draw from their stationary
//! distribution (Gauss-Markov). For rate samples the white terms are `density / √Δt`.

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::sample::{ImuSample, Increments, SampleKind};
use crate::units::{DEG_PER_H, DEG_PER_SQRT_H, MICRO_G};

/// A first-order Gauss-Markov process: stationary standard deviation and correlation time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GaussMarkov {
    /// Stationary standard deviation, in the unit named by the field that holds it.
    pub sigma: f64,
    /// Correlation time τ \[s\], > 0 when `sigma > 0`.
    pub correlation_time_s: f64,
}

/// The noise terms of an IMU, in the customary units of their names. All default to zero.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NoiseSpec {
    /// Gyro angle random walk [deg/√h].
    pub gyro_arw_deg_per_sqrt_h: f64,
    /// Accelerometer velocity random walk [µg/√Hz].
    pub accel_vrw_ug_per_sqrt_hz: f64,
    /// Gyro bias instability, `sigma` in deg/h.
    pub gyro_bias_instability_deg_per_h: GaussMarkov,
    /// Accelerometer bias instability, `sigma` in µg.
    pub accel_bias_instability_ug: GaussMarkov,
    /// Gyro rate random walk [deg/h/√h].
    pub gyro_rrw_deg_per_h_per_sqrt_h: f64,
    /// Accelerometer bias random walk [µg/√h].
    pub accel_bias_rw_ug_per_sqrt_h: f64,
}

impl NoiseSpec {
    /// White noise only: ARW [deg/√h] and VRW [µg/√Hz].
    pub fn white(gyro_arw_deg_per_sqrt_h: f64, accel_vrw_ug_per_sqrt_hz: f64) -> Self {
        Self {
            gyro_arw_deg_per_sqrt_h,
            accel_vrw_ug_per_sqrt_hz,
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<()> {
        let non_negative = [
            ("gyro ARW", self.gyro_arw_deg_per_sqrt_h),
            ("accelerometer VRW", self.accel_vrw_ug_per_sqrt_hz),
            (
                "gyro bias instability sigma",
                self.gyro_bias_instability_deg_per_h.sigma,
            ),
            (
                "accelerometer bias instability sigma",
                self.accel_bias_instability_ug.sigma,
            ),
            ("gyro rate random walk", self.gyro_rrw_deg_per_h_per_sqrt_h),
            (
                "accelerometer bias random walk",
                self.accel_bias_rw_ug_per_sqrt_h,
            ),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and >= 0",
                });
            }
        }
        for (name, gm) in [
            (
                "gyro bias instability correlation time",
                self.gyro_bias_instability_deg_per_h,
            ),
            (
                "accelerometer bias instability correlation time",
                self.accel_bias_instability_ug,
            ),
        ] {
            if gm.sigma > 0.0 && !(gm.correlation_time_s.is_finite() && gm.correlation_time_s > 0.0)
            {
                return Err(Error::InvalidParameter {
                    name,
                    value: gm.correlation_time_s,
                    reason: "must be finite and > 0 when sigma > 0",
                });
            }
        }
        Ok(())
    }
}

/// One noise stream: its own generator so that streams are independent of each other.
#[derive(Clone, Debug)]
struct Stream(ChaCha8Rng);

impl Stream {
    fn new(seed: u64, stream: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Self(rng)
    }
    fn normal3(&mut self) -> Vector3<f64> {
        let n = |r: &mut ChaCha8Rng| -> f64 { StandardNormal.sample(r) };
        Vector3::new(n(&mut self.0), n(&mut self.0), n(&mut self.0))
    }
}

/// A seeded generator of IMU noise following a [`NoiseSpec`].
#[derive(Clone, Debug)]
pub struct ImuNoise {
    arw: f64,
    vrw: f64,
    gyro_gm_sigma: f64,
    gyro_gm_tau: f64,
    accel_gm_sigma: f64,
    accel_gm_tau: f64,
    gyro_rrw: f64,
    accel_rw: f64,
    white_gyro: Stream,
    white_accel: Stream,
    gm_gyro: Stream,
    gm_accel: Stream,
    rw_gyro: Stream,
    rw_accel: Stream,
    gyro_gm: Vector3<f64>,
    accel_gm: Vector3<f64>,
    gyro_rw: Vector3<f64>,
    accel_rw_state: Vector3<f64>,
}

impl ImuNoise {
    /// A generator for `spec`, reproducible from `seed`.
    pub fn new(spec: &NoiseSpec, seed: u64) -> Result<Self> {
        spec.validate()?;
        let mut gm_gyro = Stream::new(seed, 2);
        let mut gm_accel = Stream::new(seed, 3);
        let gyro_gm_sigma = spec.gyro_bias_instability_deg_per_h.sigma * DEG_PER_H;
        let accel_gm_sigma = spec.accel_bias_instability_ug.sigma * MICRO_G;
        let gyro_gm = gm_gyro.normal3() * gyro_gm_sigma;
        let accel_gm = gm_accel.normal3() * accel_gm_sigma;
        Ok(Self {
            arw: spec.gyro_arw_deg_per_sqrt_h * DEG_PER_SQRT_H,
            vrw: spec.accel_vrw_ug_per_sqrt_hz * MICRO_G,
            gyro_gm_sigma,
            gyro_gm_tau: spec.gyro_bias_instability_deg_per_h.correlation_time_s,
            accel_gm_sigma,
            accel_gm_tau: spec.accel_bias_instability_ug.correlation_time_s,
            // deg/h/√h -> rad/s/√s: one √h is 60 √s.
            gyro_rrw: spec.gyro_rrw_deg_per_h_per_sqrt_h * DEG_PER_H / 60.0,
            accel_rw: spec.accel_bias_rw_ug_per_sqrt_h * MICRO_G / 60.0,
            white_gyro: Stream::new(seed, 0),
            white_accel: Stream::new(seed, 1),
            gm_gyro,
            gm_accel,
            rw_gyro: Stream::new(seed, 4),
            rw_accel: Stream::new(seed, 5),
            gyro_gm,
            accel_gm,
            gyro_rw: Vector3::zeros(),
            accel_rw_state: Vector3::zeros(),
        })
    }

    /// The noise of one sample of kind `K` over `dt_s`: for increments `(Δθ noise \[rad\], Δv noise
    /// [m/s])`, for rates `(rate noise [rad/s], specific-force noise [m/s²])`.
    pub fn sample_noise<K: SampleKind>(&mut self, dt_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (white_g, white_a, bias_g, bias_a) = self.step(dt_s);
        // Increments carry b Δt and density × √Δt (weight Δt); rates carry b and density / √Δt
        // (weight 1).
        let w = K::bias_weight(dt_s);
        let white_scale = w / dt_s.sqrt();
        (
            white_g * (self.arw * white_scale) + bias_g * w,
            white_a * (self.vrw * white_scale) + bias_a * w,
        )
    }

    /// The noise of one increment sample over `dt_s`: `(Δθ noise \[rad\], Δv noise [m/s])`.
    pub fn increment_noise(&mut self, dt_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        self.sample_noise::<Increments>(dt_s)
    }

    /// Adds noise to a sample in place, using its interval.
    pub fn add_to<K: SampleKind>(&mut self, sample: &mut ImuSample<K>) {
        let (g, a) = self.sample_noise::<K>(sample.interval_s());
        sample.gyro += g;
        sample.accel += a;
    }

    /// Draws the white parts and advances the bias processes; returns the biases that hold over
    /// this sample.
    fn step(&mut self, dt_s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let white_g = self.white_gyro.normal3();
        let white_a = self.white_accel.normal3();
        let bias_g = self.gyro_gm + self.gyro_rw;
        let bias_a = self.accel_gm + self.accel_rw_state;
        if self.gyro_gm_sigma > 0.0 {
            let phi = (-dt_s / self.gyro_gm_tau).exp();
            self.gyro_gm = self.gyro_gm * phi
                + self.gm_gyro.normal3() * (self.gyro_gm_sigma * (1.0 - phi * phi).sqrt());
        }
        if self.accel_gm_sigma > 0.0 {
            let phi = (-dt_s / self.accel_gm_tau).exp();
            self.accel_gm = self.accel_gm * phi
                + self.gm_accel.normal3() * (self.accel_gm_sigma * (1.0 - phi * phi).sqrt());
        }
        if self.gyro_rrw > 0.0 {
            self.gyro_rw += self.rw_gyro.normal3() * (self.gyro_rrw * dt_s.sqrt());
        }
        if self.accel_rw > 0.0 {
            self.accel_rw_state += self.rw_accel.normal3() * (self.accel_rw * dt_s.sqrt());
        }
        (white_g, white_a, bias_g, bias_a)
    }
}
