//! The pieces of the real-time chain that live in sins-model: body-frame samples and their exact
//! conversion, the residual-error correction and its composition, the inverse adapter.

use nalgebra::Vector3;
use proptest::prelude::*;
use sins_model::frames::{Frd, Rfu};
use sins_model::proptest_support::{triad_model, vector3};
use sins_model::{
    BodySample, Celsius, Compensator, Corrected, ImuModel, IncrementSample, Inverse, SensorModel,
    SensorTemperature, TriadModel,
};

fn sample(gyro: Vector3<f64>, accel: Vector3<f64>) -> IncrementSample {
    IncrementSample::new(
        10_000_000,
        10_000_000,
        gyro,
        accel,
        SensorTemperature::Unknown,
    )
}

proptest! {
    #[test]
    fn rfu_frd_conversion_is_exact_and_involutive(g in vector3(7.0), a in vector3(50.0)) {
        let rfu = BodySample::<Rfu>::new(sample(g, a));
        let frd = rfu.to_frd();
        // Forward = RFU y, right = RFU x, down = −RFU z.
        prop_assert_eq!(frd.sample().gyro, Vector3::new(g.y, g.x, -g.z));
        prop_assert_eq!(frd.sample().accel, Vector3::new(a.y, a.x, -a.z));
        prop_assert_eq!(frd.to_rfu(), rfu);
        prop_assert_eq!(rfu.to_frame::<Rfu>(), rfu);
        // By value: moved as it is into the same axes, rebuilt into others.
        prop_assert_eq!(rfu.into_frame::<Rfu>(), rfu);
        prop_assert_eq!(rfu.into_frame::<Frd>(), frd);
        prop_assert_eq!(frd.into_frame::<Rfu>(), rfu);
        let per_sensor = rfu.map(|s| s.with_temperature(SensorTemperature::PerSensor {
            gyro: [Celsius(1.0), Celsius(2.0), Celsius(3.0)],
            accel: [Celsius(4.0), Celsius(5.0), Celsius(6.0)],
        }));
        prop_assert_eq!(per_sensor.into_frame::<Frd>(), per_sensor.to_frame::<Frd>());
    }

    #[test]
    fn composed_triads_are_the_models_applied_in_turn(
        outer in triad_model(1e-4), inner in triad_model(1e-4), x in vector3(7.0)
    ) {
        let both = outer.compose(&inner).unwrap();
        let direct = outer.measure_rate(&inner.measure_rate(&x));
        prop_assert!((both.measure_rate(&x) - direct).norm() <= 1e-14 * (1.0 + direct.norm()));
    }

    #[test]
    fn a_refined_correction_equals_the_two_in_turn(
        first in triad_model(1e-4), second in triad_model(1e-4), g in vector3(1e-2), a in vector3(0.5)
    ) {
        let raw = sample(g, a);
        let one = ImuModel::new(first, first);
        let two = ImuModel::new(second, second);
        let mut refined = Corrected::new(ImuModel::ideal(), one);
        refined.refine(&two).unwrap();
        let in_turn = two.inverse(&one.inverse(&raw));
        let out = refined.compensate(&raw).sample;
        prop_assert!((out.gyro - in_turn.gyro).norm() <= 1e-15 * (1.0 + in_turn.gyro.norm()));
        prop_assert!((out.accel - in_turn.accel).norm() <= 1e-15 * (1.0 + in_turn.accel.norm()));
    }
}

#[test]
fn per_sensor_temperatures_follow_their_axes() {
    let t = |c: f64| Celsius(c);
    let raw = sample(Vector3::new(1.0, 2.0, 3.0), Vector3::zeros()).with_temperature(
        SensorTemperature::PerSensor {
            gyro: [t(1.0), t(2.0), t(3.0)],
            accel: [t(4.0), t(5.0), t(6.0)],
        },
    );
    let frd = BodySample::<Rfu>::new(raw).to_frame::<Frd>();
    // The FRD x (forward) sensor is the RFU y sensor.
    assert_eq!(
        frd.sample().temperature,
        SensorTemperature::PerSensor {
            gyro: [t(2.0), t(1.0), t(3.0)],
            accel: [t(5.0), t(4.0), t(6.0)],
        }
    );
}

#[test]
fn a_correction_applies_after_the_compensator() {
    let bias = Vector3::new(1e-6, -2e-6, 3e-6);
    let correction = ImuModel::new(
        TriadModel::ideal().with_bias(bias).unwrap(),
        TriadModel::ideal(),
    );
    let inner = ImuModel::new(
        TriadModel::ideal()
            .with_scale(Vector3::new(1.001, 1.0, 1.0))
            .unwrap(),
        TriadModel::ideal(),
    );
    let mut corrected = Corrected::new(inner, correction);
    let raw = sample(
        Vector3::new(1.001e-3, 0.0, 0.0),
        Vector3::new(0.0, 0.0, 0.098),
    );
    let out = corrected.compensate(&raw).sample;
    // inner: 1.001e-3 / 1.001 = 1e-3; correction: − b Δt.
    assert!((out.gyro - (Vector3::new(1e-3, 0.0, 0.0) - bias * 0.01)).norm() < 1e-18);
    assert_eq!(corrected.correction(), &correction);
    assert_eq!(corrected.into_inner(), inner);
    // The inverse adapter: a sensor model as a compensator, flagging non-finite input.
    let mut inverse = Inverse(inner);
    assert!(inverse.compensate(&raw).flags.is_empty());
    let nan = raw.with_values(Vector3::repeat(f64::NAN), raw.accel);
    assert!(
        inverse
            .compensate(&nan)
            .flags
            .contains(sins_model::CompensationFlags::NON_FINITE_INPUT)
    );
}

proptest! {
    /// A block is the samples one by one: the default (sample by sample) for a constant model and
    /// the corrected compensator's own (the inner block, then the correction), bit for bit,
    /// through body-frame samples; and only the shorter slice's worth is written.
    #[test]
    fn a_block_is_compensated_as_its_samples_one_by_one(
        inner in triad_model(1e-5),
        residual in triad_model(1e-6),
        gyro in proptest::collection::vec(vector3(1e-3), 1..40),
        accel in vector3(0.2),
        nan_at in 0usize..40,
    ) {
        let mut raw: Vec<BodySample<Rfu>> = gyro
            .iter()
            .map(|g| BodySample::new(sample(*g, accel)))
            .collect();
        if let Some(s) = raw.get_mut(nan_at) {
            *s = BodySample::new(sample(Vector3::repeat(f64::NAN), accel));
        }
        let model = ImuModel::new(inner, inner);
        let mut plain = model;
        let mut corrected = Corrected::new(model, ImuModel::new(residual, TriadModel::ideal()));
        let mut out = vec![sins_model::Compensated::default(); raw.len() + 1];
        let bits = |c: &sins_model::Compensated<sins_model::Increments>| {
            let (g, a) = (c.sample.gyro, c.sample.accel);
            // A NaN's sign and payload are not specified by the language: NaN is one value here.
            let bits = |v: f64| if v.is_nan() { None } else { Some(v.to_bits()) };
            ([g.x, g.y, g.z, a.x, a.y, a.z].map(bits), c.flags)
        };
        prop_assert_eq!(plain.compensate_block(&raw, &mut out), raw.len());
        for (s, o) in raw.iter().zip(&out) {
            prop_assert_eq!(bits(o), bits(&plain.compensate(s.sample())));
        }
        prop_assert_eq!(out[raw.len()], sins_model::Compensated::default());
        prop_assert_eq!(corrected.compensate_block(&raw, &mut out[..1]), 1);
        prop_assert_eq!(bits(&out[0]), bits(&corrected.compensate(raw[0].sample())));
        prop_assert_eq!(corrected.compensate_block(&raw, &mut out), raw.len());
        for (s, o) in raw.iter().zip(&out) {
            prop_assert_eq!(bits(o), bits(&corrected.compensate(s.sample())));
        }
    }
}
