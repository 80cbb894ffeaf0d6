//! Property tests of the error model and the conformance suites of its traits.

use proptest::prelude::*;
use sins_model::proptest_support::{
    check_compensator, check_sensor_model, imu_model, increment_sample, vector3,
};
use sins_model::{ImuModel, SensorModel};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Compensation inverts the forward model to a relative 1e-12 (in practice a few ulps).
    #[test]
    fn compensation_inverts_forward(model in imu_model(), s in increment_sample()) {
        check_sensor_model(&model, &s, 1e-12).map_err(TestCaseError::fail)?;
        // The same holds for the triads directly, rates and increments.
        let w = s.to_rates().gyro;
        let back = model.gyro.compensate_rate(&model.gyro.measure_rate(&w));
        prop_assert!((back - w).norm() <= 1e-12 * w.norm());
    }

    /// A much tighter bound than the contract, as a regression guard: the round trip loses at most
    /// a few ulps of the larger of the input and the bias.
    #[test]
    fn round_trip_is_a_few_ulps(model in imu_model(), w in vector3(7.0)) {
        let back = model.gyro.compensate_rate(&model.gyro.measure_rate(&w));
        let scale = w.norm() + model.gyro.bias().norm();
        prop_assert!((back - w).norm() <= 16.0 * f64::EPSILON * scale);
    }

    #[test]
    fn imu_model_is_a_conforming_compensator(mut model in imu_model(), s in increment_sample()) {
        check_compensator(&mut model, &s).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn forward_matches_triads(model in imu_model(), s in increment_sample()) {
        let raw = model.forward(&s);
        let dt = s.interval_s();
        prop_assert_eq!(raw.gyro, model.gyro.measure_increment(&s.gyro, dt));
        prop_assert_eq!(raw.accel, model.accel.measure_increment(&s.accel, dt));
        let rates = model.forward(&s.to_rates());
        prop_assert_eq!(rates.gyro, model.gyro.measure_rate(&s.to_rates().gyro));
    }
}

#[test]
fn ideal_model_is_identity() {
    let m = ImuModel::ideal();
    let s = sins_model::IncrementSample::new(
        10,
        10,
        nalgebra::Vector3::new(1.0, 2.0, 3.0),
        nalgebra::Vector3::new(4.0, 5.0, 6.0),
        sins_model::SensorTemperature::Unknown,
    );
    assert_eq!(m.forward(&s), s);
    assert_eq!(m.inverse(&s), s);
}
