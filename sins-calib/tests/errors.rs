//! Every error variant of `sins_calib::Error`, produced by the input that should produce it.

mod common;

use common::*;
use nalgebra::{Matrix3, Vector3};
use sins_calib::{
    Error, Observation, Orientation, Plan, PointMeans, Run, RunMeans, Site, SolveOptions, Triad,
    UpAxis, WindowSelection, calibrate, fit_triad, means_from_increments,
};
use sins_calib::{RunTruth, SimulationConfig, simulate_run};
use sins_model::reference::example_imu;
use sins_model::{IncrementSample, SensorTemperature};

fn samples(revolutions: f64) -> Vec<IncrementSample> {
    let run = Run::rotating(UpAxis::PlusZ, RATE, revolutions).unwrap();
    simulate_run(
        &run,
        &site(),
        &example_imu(),
        &SimulationConfig::default(),
        &RunTruth::default(),
        0,
    )
    .unwrap()
}

#[test]
fn invalid_site() {
    assert!(matches!(
        Site::from_degrees(91.0, 0.0),
        Err(Error::InvalidSite {
            what: "latitude",
            ..
        })
    ));
    assert!(matches!(
        Site::new(0.7, f64::NAN),
        Err(Error::InvalidSite { what: "height", .. })
    ));
    assert!(matches!(
        Site::with_gravity(0.7, 0.0, 0.0),
        Err(Error::InvalidSite {
            what: "gravity",
            ..
        })
    ));
}

#[test]
fn invalid_run() {
    assert!(matches!(
        Run::rotating(UpAxis::PlusX, 0.0, 1.0),
        Err(Error::InvalidRun { .. })
    ));
    assert!(matches!(
        Run::static_at(UpAxis::PlusX, 0.0, -1.0),
        Err(Error::InvalidRun { .. })
    ));
    assert!(matches!(
        Run::static_at(UpAxis::PlusX, f64::NAN, 10.0),
        Err(Error::InvalidRun { .. })
    ));
    let s = samples(1.5);
    let err = means_from_increments(
        "r",
        &s,
        WindowSelection::WholeRevolutions {
            table_rate_rad_s: 0.0,
        },
    )
    .unwrap_err();
    assert!(matches!(err, Error::InvalidRun { .. }));
    let err = means_from_increments(
        "r",
        &s,
        WindowSelection::WholeRevolutionsByAngle {
            start_angle_rad: 0.0,
            angles_rad: &[0.0; 3],
        },
    )
    .unwrap_err();
    assert!(matches!(err, Error::InvalidRun { .. }));
    assert!(matches!(
        sins_calib::KnownAngleRun::full_turn(3, 1.0, 5.0),
        Err(Error::InvalidRun { .. })
    ));
    let mut obs = observation();
    obs.duration_s = 0.0;
    assert!(matches!(
        fit_triad(Triad::Gyro, &[obs], None),
        Err(Error::InvalidRun { .. })
    ));
}

#[test]
fn not_a_rotation() {
    let reflection = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
    assert!(matches!(
        Orientation::from_c_b_t(reflection),
        Err(Error::NotARotation { .. })
    ));
    assert!(matches!(
        Orientation::from_c_b_t(Matrix3::identity() * 1.001),
        Err(Error::NotARotation { .. })
    ));
    assert!(Orientation::from_c_b_t(UpAxis::MinusY.c_b_t()).is_ok());
}

#[test]
fn no_samples() {
    assert!(matches!(
        means_from_increments("empty", &[], WindowSelection::All),
        Err(Error::NoSamples { .. })
    ));
}

#[test]
fn non_finite_sample() {
    let mut s = samples(1.2);
    s[100].gyro.y = f64::NAN;
    let err = means_from_increments("nan", &s, WindowSelection::All).unwrap_err();
    assert!(
        matches!(
            err,
            Error::NonFiniteSample {
                index: 100,
                what: "angle increment",
                ..
            }
        ),
        "{err:?}"
    );
    let mut s = samples(1.2);
    s[7].accel.z = f64::INFINITY;
    assert!(matches!(
        means_from_increments("inf", &s, WindowSelection::All),
        Err(Error::NonFiniteSample { index: 7, .. })
    ));
    let mut s = samples(1.2);
    for x in &mut s {
        x.temperature = SensorTemperature::Imu(sins_model::Celsius(20.0));
    }
    s[3].temperature = SensorTemperature::Imu(sins_model::Celsius(f64::NAN));
    assert!(matches!(
        means_from_increments("t", &s, WindowSelection::All),
        Err(Error::NonFiniteSample {
            what: "temperature",
            ..
        })
    ));
    let mut obs = observation();
    obs.gyro.as_mut().unwrap().output.x = f64::NAN;
    assert!(matches!(
        fit_triad(Triad::Gyro, &[obs], None),
        Err(Error::NonFiniteSample { .. })
    ));
}

#[test]
fn time_gap() {
    let mut s = samples(1.2);
    s.remove(500); // a dropped sample
    let err = means_from_increments("gap", &s, WindowSelection::All).unwrap_err();
    assert!(matches!(err, Error::TimeGap { index: 500, .. }), "{err:?}");
    let mut s = samples(1.2);
    s.swap(10, 11); // time going backwards
    assert!(matches!(
        means_from_increments("order", &s, WindowSelection::All),
        Err(Error::TimeGap { index: 10, .. })
    ));
    let mut s = samples(1.2);
    s[0].interval_ns = 0;
    assert!(matches!(
        means_from_increments("zero", &s, WindowSelection::All),
        Err(Error::TimeGap { index: 0, .. })
    ));
}

#[test]
fn window_too_short() {
    let s = samples(0.9);
    let err = means_from_increments(
        "short",
        &s,
        WindowSelection::WholeRevolutions {
            table_rate_rad_s: RATE,
        },
    )
    .unwrap_err();
    match err {
        Error::WindowTooShort {
            revolutions,
            needed: 1,
            ..
        } => assert!((revolutions - 0.9).abs() < 1e-9),
        other => panic!("{other:?}"),
    }
    let angles: Vec<f64> = (1..=s.len()).map(|k| RATE * k as f64 * 0.01).collect();
    let err = means_from_increments(
        "short",
        &s,
        WindowSelection::WholeRevolutionsByAngle {
            start_angle_rad: 0.0,
            angles_rad: &angles,
        },
    )
    .unwrap_err();
    assert!(matches!(err, Error::WindowTooShort { .. }));
}

#[test]
fn rank_deficient() {
    // Two static faces cannot determine four unknowns per row.
    let site = site();
    let truth = example_imu();
    let obs: Vec<Observation> = [UpAxis::PlusX, UpAxis::MinusX]
        .iter()
        .map(|&u| {
            let run = Run::static_at(u, 0.0, 60.0).unwrap();
            Observation::from_run(
                &run,
                &analytic_means(
                    &truth,
                    &run,
                    &site,
                    &Default::default(),
                    &Default::default(),
                ),
                &site,
                &Default::default(),
                &Default::default(),
                Default::default(),
            )
        })
        .collect();
    let err = fit_triad(Triad::Accel, &obs, None).unwrap_err();
    assert!(
        matches!(
            err,
            Error::RankDeficient {
                triad: "accelerometer",
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn too_few_runs() {
    let obs = observation().gyro_only();
    assert!(matches!(
        fit_triad(Triad::Accel, &[obs], None),
        Err(Error::TooFewRuns { found: 0, .. })
    ));
    assert!(matches!(
        calibrate(&[], &SolveOptions::default()),
        Err(Error::TooFewRuns { .. })
    ));
}

#[test]
fn plan_mismatch() {
    let plan = Plan::four_direction(RATE, 25.0).unwrap();
    let err = plan
        .solve(&[], &site(), &nothing_known(), &SolveOptions::default())
        .unwrap_err();
    assert!(matches!(
        err,
        Error::PlanMismatch {
            expected: 4,
            found: 0,
            ..
        }
    ));
}

#[test]
fn missing_temperature() {
    let point = PointMeans {
        means: vec![RunMeans::new(Vector3::zeros(), Vector3::zeros(), 1.0)],
        temperature_c: None,
    };
    assert!(matches!(
        point.node_temperature(3),
        Err(Error::MissingTemperature { index: 3 })
    ));
}

#[test]
fn model() {
    // A fit whose K has a negative diagonal cannot become a TriadModel.
    let fit = sins_calib::TriadFit {
        k: Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0)),
        bias: Vector3::zeros(),
        rank: 4,
        condition_number: 1.0,
        condition_weighted_normal: 1.0,
        residuals: vec![],
        dof: 0,
        covariance: None,
        warnings: vec![],
    };
    assert!(matches!(
        fit.model(),
        Err(Error::Model(sins_model::Error::NonPositiveScale {
            axis: 1,
            ..
        }))
    ));
}

fn observation() -> Observation {
    let run = Run::rotating(UpAxis::PlusZ, RATE, 1.0).unwrap();
    let site = site();
    let means = analytic_means(
        &example_imu(),
        &run,
        &site,
        &Default::default(),
        &Default::default(),
    );
    Observation::from_run(
        &run,
        &means,
        &site,
        &Default::default(),
        &Default::default(),
        Default::default(),
    )
}
