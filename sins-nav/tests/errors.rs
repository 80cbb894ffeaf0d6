//! Every error variant of `sins_nav::Error`, from the input that should produce it (the
//! filter's are in `filter_errors.rs`).

use sins_model::frames::Vector;
use sins_model::{EnuRfu, IncrementSample, NedFrd};
use sins_nav::{
    Config, Earth, Error, MotionProfile, NavState, Strapdown, TrajectoryGenerator, VerticalChannel,
    coarse_analytic, coarse_inertial,
};

fn state() -> NavState {
    NavState::from_euler::<EnuRfu>(0, 0.7, 2.0, 0.0, Vector::zeros(), Default::default()).unwrap()
}

#[test]
fn invalid_parameter() {
    let err = NavState::from_euler::<EnuRfu>(0, 1.6, 0.0, 0.0, Vector::zeros(), Default::default())
        .unwrap_err();
    assert!(matches!(
        err,
        Error::InvalidParameter {
            what: "latitude",
            ..
        }
    ));
    let err =
        NavState::from_euler::<NedFrd>(0, 0.5, 0.0, f64::NAN, Vector::zeros(), Default::default())
            .unwrap_err();
    assert!(matches!(
        err,
        Error::InvalidParameter { what: "height", .. }
    ));
    let mut config = Config::at_rate(100.0);
    config.nominal_interval_ns = 0;
    assert!(matches!(
        Strapdown::new(config, state()),
        Err(Error::InvalidParameter {
            what: "nominal interval",
            ..
        })
    ));
    let mut config = Config::at_rate(100.0);
    config.vertical = VerticalChannel::Damped {
        time_constant_s: 0.0,
    };
    assert!(matches!(
        Strapdown::new(config, state()),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        TrajectoryGenerator::new(&MotionProfile::parked(10.0), Earth::wgs84(), 0.0),
        Err(Error::InvalidParameter {
            what: "sample rate",
            ..
        })
    ));
    let bad = MotionProfile {
        segments: vec![sins_nav::Segment::Turn {
            angle_rad: 0.1,
            rate_rad_s: 0.1,
            ramp_s: 5.0,
        }],
        ..MotionProfile::parked(1.0)
    };
    assert!(matches!(
        TrajectoryGenerator::new(&bad, Earth::wgs84(), 100.0),
        Err(Error::InvalidParameter {
            what: "turn ramp",
            ..
        })
    ));
}

#[test]
fn too_few_samples_and_unobservable() {
    let s = IncrementSample::new(
        10_000_000,
        10_000_000,
        nalgebra::Vector3::zeros(),
        nalgebra::Vector3::new(0.0, 0.0, 0.098),
        Default::default(),
    );
    assert!(matches!(
        coarse_analytic(&[s]),
        Err(Error::TooFewSamples { .. })
    ));
    // No Earth rate seen across gravity: heading is unobservable.
    let samples: Vec<_> = (1..=100)
        .map(|k| {
            IncrementSample::new(
                k * 10_000_000,
                10_000_000,
                s.gyro,
                s.accel,
                Default::default(),
            )
        })
        .collect();
    assert!(matches!(
        coarse_analytic(&samples),
        Err(Error::Unobservable { .. })
    ));
    assert!(matches!(
        coarse_inertial(&samples, 0.7, 0.0, &Earth::wgs84().non_rotating()),
        Err(Error::Unobservable { .. })
    ));
}

#[test]
fn aligners_refuse_bad_samples_and_motion() {
    use sins_model::BodySample;
    use sins_model::frames::Rfu;
    use sins_nav::{AnalyticAligner, MotionLimits};
    let earth = Earth::wgs84();
    let lat: f64 = 0.7;
    let w = earth.earth_rate_enu(lat) * 0.01;
    let f = nalgebra::Vector3::new(0.0, 0.0, earth.gravity_magnitude(lat, 0.0)) * 0.01;
    let sample =
        |k: i64| IncrementSample::new(k * 10_000_000, 10_000_000, w, f, Default::default());
    let mut a = AnalyticAligner::new(300, MotionLimits::default()).unwrap();
    a.push(&BodySample::<Rfu>::new(sample(1))).unwrap();
    assert!(matches!(
        a.push(&BodySample::<Rfu>::new(sample(1))),
        Err(Error::NonIncreasingTime { .. })
    ));
    let nan = sample(2).with_values(nalgebra::Vector3::repeat(f64::NAN), f);
    assert!(matches!(
        a.push(&BodySample::<Rfu>::new(nan)),
        Err(Error::NonFiniteIncrement { .. })
    ));
    let mut zero_interval = sample(2);
    zero_interval.interval_ns = 0;
    assert!(matches!(
        a.push(&BodySample::<Rfu>::new(zero_interval)),
        Err(Error::BadInterval { .. })
    ));
    // The refused samples left the aligner as it was: the window still completes.
    for k in 2..=300 {
        a.push(&BodySample::<Rfu>::new(sample(k))).unwrap();
    }
    assert!(a.finish().is_ok());
    // A vehicle accelerating at 0.5 m/s² for one second in three is not at rest.
    let moving: Vec<IncrementSample> = (1..=3000)
        .map(|k| {
            let push = if (k / 100) % 3 == 0 { 0.005 } else { 0.0 };
            IncrementSample::new(
                k * 10_000_000,
                10_000_000,
                w,
                f + nalgebra::Vector3::new(0.0, push, 0.0),
                Default::default(),
            )
        })
        .collect();
    assert!(matches!(
        coarse_analytic(&moving),
        Err(Error::MotionDetected { .. })
    ));
    assert!(matches!(
        coarse_inertial(&moving, lat, 0.0, &earth),
        Err(Error::MotionDetected { .. })
    ));
}

#[test]
fn model_errors_pass_through() {
    let err: Error = sins_model::Error::NonFinite {
        what: "x",
        index: 0,
        value: f64::NAN,
    }
    .into();
    assert!(matches!(err, Error::Model(_)));
    assert!(err.to_string().contains("not finite"));
}

#[test]
fn length_mismatch() {
    use sins_model::{BodySample, ImuModel, frames::Rfu};
    use sins_nav::{ChainStep, CompensatedNavigator, Navigator};
    let nav = Navigator::<EnuRfu>::new(Strapdown::new(Config::at_rate(100.0), state()).unwrap());
    let mut chain = CompensatedNavigator::new(ImuModel::ideal(), nav);
    let raw = [BodySample::<Rfu>::default(); 3];
    let mut steps = [ChainStep::default(); 2];
    let err = chain.push_block(&raw, &mut steps).unwrap_err();
    assert!(matches!(
        err,
        Error::LengthMismatch {
            what: "chain steps",
            found: 2,
            expected: 3
        }
    ));
    assert!(err.to_string().contains("2 entries for 3 samples"), "{err}");
}
