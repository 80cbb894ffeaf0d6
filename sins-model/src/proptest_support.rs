//! proptest strategies bounded to physical magnitudes, and the conformance suites of the traits
//! (feature `proptest-support`).
//!
//! The magnitudes are those of navigation- to tactical-grade IMUs, not arbitrary `f64`s:
//!
//! | quantity | range |
//! |---|---|
//! | scale factor `S` | 1 ± 1e-3 |
//! | misalignment `E_ij` | ± 1e-3 rad (≈ 206″) |
//! | gyro bias | ± 1e-4 rad/s (≈ 20 deg/h) |
//! | accelerometer bias | ± 1e-2 m/s² (≈ 1 mg) |
//! | angular rate | ± 7 rad/s (≈ 400 deg/s) |
//! | specific force | ± 50 m/s² (≈ 5 g) |

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use proptest::prelude::*;

use crate::euler::EulerAngles;
use crate::imu_model::ImuModel;
use crate::rotation::normalized;
use crate::sample::{IncrementSample, RateSample, SensorTemperature};
use crate::traits::{Compensator, SensorModel};
use crate::triad::TriadModel;
use crate::{Celsius, CompensationFlags};

/// A vector with each component in `[-bound, bound]`.
pub fn vector3(bound: f64) -> impl Strategy<Value = Vector3<f64>> {
    [-bound..=bound, -bound..=bound, -bound..=bound].prop_map(Vector3::from)
}

/// A rotation from four components drawn in a cube and normalised: every attitude is reachable,
/// including angles near 180° (the distribution is not uniform on SO(3), which a test does not need).
pub fn rotation() -> impl Strategy<Value = UnitQuaternion<f64>> {
    [-1.0..=1.0f64, -1.0..=1.0, -1.0..=1.0, -1.0..=1.0]
        .prop_filter("not too close to zero", |q| {
            q.iter().map(|x| x * x).sum::<f64>() > 1e-3
        })
        .prop_map(|[w, x, y, z]| normalized(w, x, y, z))
}

/// Heading, pitch and roll with pitch kept 1e-3 rad away from ±90° (where the angles are not
/// unique).
pub fn euler_angles() -> impl Strategy<Value = EulerAngles> {
    use core::f64::consts::{FRAC_PI_2, PI};
    (
        -PI + 1e-9..PI,
        -FRAC_PI_2 + 1e-3..FRAC_PI_2 - 1e-3,
        -PI + 1e-9..PI,
    )
        .prop_map(|(roll, pitch, heading)| EulerAngles::new(roll, pitch, heading))
}

/// A triad with `S = 1 ± 1e-3`, `|E_ij| ≤ 1e-3` rad and `|b_i| ≤ bias_bound`.
pub fn triad_model(bias_bound: f64) -> impl Strategy<Value = TriadModel> {
    (
        vector3(1e-3),
        prop::array::uniform6(-1e-3..=1e-3f64),
        vector3(bias_bound),
    )
        .prop_map(|(ds, e, b)| {
            let m = Matrix3::new(0.0, e[0], e[1], e[2], 0.0, e[3], e[4], e[5], 0.0);
            TriadModel::new(Vector3::repeat(1.0) + ds, m, b)
                .expect("bounded parameters are always valid")
        })
}

/// An IMU with gyro bias up to 1e-4 rad/s and accelerometer bias up to 1e-2 m/s².
pub fn imu_model() -> impl Strategy<Value = ImuModel> {
    (triad_model(1e-4), triad_model(1e-2)).prop_map(|(gyro, accel)| ImuModel::new(gyro, accel))
}

/// An increment sample at 100-1000 Hz with rates up to 7 rad/s and specific force up to 50 m/s²,
/// and an IMU temperature in -40…80 °C.
pub fn increment_sample() -> impl Strategy<Value = IncrementSample> {
    (
        1_000_000i64..=10_000_000,
        vector3(7.0),
        vector3(50.0),
        -40.0..80.0f64,
    )
        .prop_map(|(dt_ns, w, f, t)| {
            let dt = dt_ns as f64 * 1e-9;
            IncrementSample::new(
                dt_ns,
                dt_ns,
                w * dt,
                f * dt,
                SensorTemperature::Imu(Celsius(t)),
            )
        })
}

/// A rate sample with the magnitudes of [`increment_sample`].
pub fn rate_sample() -> impl Strategy<Value = RateSample> {
    increment_sample().prop_map(|s| s.to_rates())
}

/// Conformance of a [`SensorModel`]: `inverse(forward(x)) = x` for increments and rates, with
/// the error bounded by `rel_tol` times the magnitude of the truth. Returns a description of the
/// first violation.
pub fn check_sensor_model<M: SensorModel>(
    model: &M,
    truth: &IncrementSample,
    rel_tol: f64,
) -> Result<(), String> {
    let back = model.inverse(&model.forward(truth));
    let scale_g = truth.gyro.norm().max(f64::MIN_POSITIVE);
    let scale_a = truth.accel.norm().max(f64::MIN_POSITIVE);
    let eg = (back.gyro - truth.gyro).norm() / scale_g;
    let ea = (back.accel - truth.accel).norm() / scale_a;
    if eg > rel_tol || ea > rel_tol {
        return Err(format!(
            "increment round trip: gyro rel err {eg:e}, accel rel err {ea:e} > {rel_tol:e}"
        ));
    }
    let rates = truth.to_rates();
    let back = model.inverse(&model.forward(&rates));
    let eg = (back.gyro - rates.gyro).norm() / rates.gyro.norm().max(f64::MIN_POSITIVE);
    let ea = (back.accel - rates.accel).norm() / rates.accel.norm().max(f64::MIN_POSITIVE);
    if eg > rel_tol || ea > rel_tol {
        return Err(format!(
            "rate round trip: gyro rel err {eg:e}, accel rel err {ea:e} > {rel_tol:e}"
        ));
    }
    if back.time_ns != rates.time_ns
        || back.interval_ns != rates.interval_ns
        || back.temperature != rates.temperature
    {
        return Err("time, interval or temperature not carried over".into());
    }
    Ok(())
}

/// Conformance of a [`Compensator`] on one finite sample `raw`:
/// * the output is finite and carries the raw sample's time, interval and temperature;
/// * a NaN gyro or accelerometer value sets [`CompensationFlags::NON_FINITE_INPUT`] and gives a
///   non-finite output (never a finite wrong number);
/// * a NaN temperature, when the sample has one and the compensator uses it, never gives a
///   finite output without a flag.
pub fn check_compensator<C: Compensator>(
    compensator: &mut C,
    raw: &IncrementSample,
) -> Result<(), String> {
    let out = compensator.compensate(raw);
    if out.flags.output_invalid() || !out.sample.is_finite() {
        return Err(format!(
            "finite input gave flags {:?} / output {:?}",
            out.flags, out.sample
        ));
    }
    if out.sample.time_ns != raw.time_ns
        || out.sample.interval_ns != raw.interval_ns
        || out.sample.temperature != raw.temperature
    {
        return Err("time, interval or temperature not carried over".into());
    }
    for axis in 0..6 {
        let mut bad = *raw;
        if axis < 3 {
            bad.gyro[axis] = f64::NAN;
        } else {
            bad.accel[axis - 3] = f64::NAN;
        }
        let out = compensator.compensate(&bad);
        if !out.flags.contains(CompensationFlags::NON_FINITE_INPUT) || out.sample.is_finite() {
            return Err(format!(
                "NaN in component {axis} gave flags {:?}, output finite: {}",
                out.flags,
                out.sample.is_finite()
            ));
        }
    }
    let mut bad = *raw;
    bad.temperature = SensorTemperature::Imu(Celsius(f64::NAN));
    let out = compensator.compensate(&bad);
    if out
        .flags
        .contains(CompensationFlags::NON_FINITE_TEMPERATURE)
    {
        if out.sample.is_finite() {
            return Err("a flagged NaN temperature still gave a finite output".into());
        }
    } else {
        // Not flagged: only acceptable if the compensator ignores the temperature altogether.
        let reference = compensator.compensate(raw).sample;
        if out.sample.gyro != reference.gyro || out.sample.accel != reference.accel {
            return Err("a NaN temperature changed the output without a flag".into());
        }
    }
    Ok(())
}
