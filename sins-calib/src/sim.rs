//! The turntable simulator (feature `sim`): exact increments at any sample rate.
//!
//! Each sample's true angle and velocity increments are the exact integrals of docs/calibration.md §2.3 over the
//! sample ([`RotorIntegrals`], closed form, no quadrature error), including the error sources of
//! docs/calibration.md §2.9 that are set in [`SimulationConfig`] and [`RunTruth`]: base tilt, fixture placement
//! error per run, accelerometer lever arms, and any window length (an excess angle is just a
//! longer run). They then pass through any [`SensorModel`] (which may read the sample's
//! temperature), then the seeded noise of `sins-model`, then optional pulse quantization with the
//! remainder carried. Everything defaults to zero.

use nalgebra::Vector3;
use sins_model::noise::{ImuNoise, NoiseSpec};
use sins_model::units::ns_to_s;
use sins_model::{IncrementSample, PulseQuantizer, SensorModel, SensorTemperature};

use crate::error::{Error, Result};
use crate::run::Run;
use crate::site::Site;
use crate::turntable::{BodyInputs, LeverArms, RotorIntegrals, TableGeometry};

/// What is simulated for every run of a session.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationConfig {
    /// Sample rate \[Hz\]; the interval is rounded to whole nanoseconds.
    pub sample_rate_hz: f64,
    /// Sensor noise (white, bias instability, random walks).
    pub noise: NoiseSpec,
    /// Gyro pulse weight \[rad\], when the output is quantized.
    pub gyro_quantum_rad: Option<Vector3<f64>>,
    /// Accelerometer pulse weight \[m/s\], when the output is quantized.
    pub accel_quantum_mps: Option<Vector3<f64>>,
    /// The true table base tilt.
    pub table: TableGeometry,
    /// The true accelerometer lever arms.
    pub lever_arms: LeverArms,
}

impl Default for SimulationConfig {
    /// 100 Hz, noise-free, unquantized, level table, no lever arms.
    fn default() -> Self {
        Self {
            sample_rate_hz: 100.0,
            noise: NoiseSpec::default(),
            gyro_quantum_rad: None,
            accel_quantum_mps: None,
            table: TableGeometry::level(),
            lever_arms: LeverArms::zero(),
        }
    }
}

/// What is true of one run beyond its nominal description.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunTruth {
    /// The cube's placement error for this run, a rotation vector in body axes \[rad\]
    /// (docs/calibration.md §2.9.6).
    pub placement_error_rad: Vector3<f64>,
    /// The sensor temperature during the run, passed to the sensor model with every sample.
    pub temperature: SensorTemperature,
}

/// The sample interval of a rate, in whole nanoseconds.
pub fn sample_interval_ns(sample_rate_hz: f64) -> Result<i64> {
    let ns = (1e9 / sample_rate_hz).round();
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0 && ns >= 1.0) {
        return Err(Error::InvalidRun {
            label: "simulation".into(),
            reason: format!("sample rate {sample_rate_hz} Hz is not usable"),
        });
    }
    Ok(ns as i64)
}

/// Simulates one run: `round(T/Δt)` samples ending at `Δt, 2Δt, …` (time 0 is the window start).
/// `seed` fixes the noise; use a different seed per run (for example [`derive_seed`]).
pub fn simulate_run<M: SensorModel>(
    run: &Run,
    site: &Site,
    model: &M,
    config: &SimulationConfig,
    truth: &RunTruth,
    seed: u64,
) -> Result<Vec<IncrementSample>> {
    let dt_ns = sample_interval_ns(config.sample_rate_hz)?;
    let dt = ns_to_s(dt_ns);
    let n = (run.duration_s / dt).round() as usize;
    let c_t_b = run
        .orientation
        .with_placement_error(&truth.placement_error_rad)
        .c_t_b();
    let mut noise = ImuNoise::new(&config.noise, seed)?;
    let mut gyro_q = config
        .gyro_quantum_rad
        .map(PulseQuantizer::new)
        .transpose()?;
    let mut accel_q = config
        .accel_quantum_mps
        .map(PulseQuantizer::new)
        .transpose()?;
    let lever = !config.lever_arms.is_zero();
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let start_ns = k as i64 * dt_ns;
        let theta_s = run.start_angle_rad + run.table_rate_rad_s * ns_to_s(start_ns);
        let rotor = RotorIntegrals::new(theta_s, run.table_rate_rad_s, dt);
        let inputs = BodyInputs::integrate(&rotor, &c_t_b, site, &config.table, &config.lever_arms);
        let truth_sample = IncrementSample::new(
            start_ns + dt_ns,
            dt_ns,
            inputs.angular,
            inputs.specific_force,
            truth.temperature,
        );
        let mut measured = model.forward(&truth_sample);
        if lever {
            // Each accelerometer senses the specific force at its own position.
            for i in 0..3 {
                let at_sensor =
                    truth_sample.with_values(inputs.angular, inputs.specific_force_per_sensor[i]);
                measured.accel[i] = model.forward(&at_sensor).accel[i];
            }
        }
        noise.add_to(&mut measured);
        if let Some(q) = gyro_q.as_mut() {
            measured.gyro = q.quantize(&measured.gyro).1;
        }
        if let Some(q) = accel_q.as_mut() {
            measured.accel = q.quantize(&measured.accel).1;
        }
        out.push(measured);
    }
    Ok(out)
}

/// A per-run seed from a session seed and a run index (SplitMix64), so that runs draw
/// independent noise and a session is reproducible from one number.
pub fn derive_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed
        ^ stream
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
