//! Linear covariance analysis against the single-channel oracles of docs/navigation.md §4.9
//! (docs/budget.md §9.1): an initial north velocity error (O2), a north accelerometer bias (O3),
//! an east gyro bias (O4) and an initial tilt (O5), each alone at rest, propagated as columns and
//! as a covariance; and against a simulated navigator on the vehicle route.

use nalgebra::Vector3;
use sins_model::frames::Rfu;
use sins_model::units::{ARCSEC, DEG_PER_H, MICRO_G};
use sins_model::{BodySample, Mechanization};
use sins_nav::analysis::{
    AnalysisPoint, ErrorPropagation, NavMatrix, NavVector, SensorInput, SensorUncertainty,
    linear_covariance_analysis,
};
use sins_nav::filter::navigation_error;
use sins_nav::{Config, Earth, MotionProfile, Strapdown, TrajectoryGenerator, VerticalChannel};

const TIMES: [f64; 4] = [900.0, 1800.0, 2700.0, 3600.0];

fn parked(earth: Earth) -> (sins_nav::NavState, Vec<AnalysisPoint>) {
    let mut g = TrajectoryGenerator::new(&MotionProfile::parked(3600.0), earth, 10.0).unwrap();
    let start = g.initial_state();
    let samples: Vec<_> = g.collect();
    (start, AnalysisPoint::from_generated(&samples))
}

/// North position error at the oracle times for one source (initial error or constant input).
fn response(earth: Earth, x0: NavVector, u: SensorInput) -> [f64; 4] {
    let (start, points) = parked(earth);
    let p = ErrorPropagation::new(&start, &points, &earth, true).unwrap();
    let mut cols = [x0];
    let mut out = [0.0; 4];
    p.propagate_columns(
        &mut cols,
        |_, _| u,
        |k, c| {
            let t = (p.step_end_ns(k) - p.start_ns()) as f64 * 1e-9;
            if let Some(i) = TIMES.iter().position(|&x| (x - t).abs() < 1e-6) {
                out[i] = c[0][1];
            }
        },
    );
    out
}

fn check(name: &str, got: &[f64; 4], reference: &[f64; 4]) {
    let amplitude = reference.iter().fold(0.0f64, |a, r| a.max(r.abs()));
    eprintln!("{name}: {got:.3?} (oracle {reference:?})");
    for (g, r) in got.iter().zip(reference) {
        // 1% of each value, and never tighter than 0.1% of the channel's amplitude (a value
        // near a zero crossing).
        assert!(
            (g - r).abs() <= (0.01 * r.abs()).max(1e-3 * amplitude),
            "{name}: {g} against {r}"
        );
    }
}

#[test]
fn single_errors_at_rest_reproduce_the_oracles() {
    let still = Earth::wgs84().non_rotating();
    let mut x = NavVector::zeros();
    x[4] = 0.1; // δv_N
    check(
        "O2 δv_N = 0.1 m/s",
        &response(still, x, SensorInput::zeros()),
        &[72.41, 63.47, -16.79, -78.20],
    );
    let mut u = SensorInput::zeros();
    u[4] = 50.0 * MICRO_G; // body y = north at heading 0
    check(
        "O3 ∇_N = 50 µg",
        &response(still, NavVector::zeros(), u),
        &[178.78, 514.27, 629.56, 395.10],
    );
    let mut u = SensorInput::zeros();
    u[0] = 0.01 * DEG_PER_H; // body x = east
    check(
        "O4 ε_E = 0.01 °/h",
        &response(still, NavVector::zeros(), u),
        &[-54.24, -359.41, -884.54, -1351.53],
    );
    let mut x = NavVector::zeros();
    x[6] = 10.0 * ARCSEC;
    check(
        "O5 φ_E = 10″",
        &response(still, x, SensorInput::zeros()),
        &[173.26, 498.39, 610.13, 382.91],
    );
    check(
        "O5 φ_E = 10″, rotating Earth",
        &response(Earth::wgs84(), x, SensorInput::zeros()),
        &[173.04, 495.75, 601.96, 370.55],
    );
}

#[test]
fn the_sigma_of_a_single_constant_error_is_the_magnitude_of_its_response() {
    let still = Earth::wgs84().non_rotating();
    let (start, points) = parked(still);
    let sensor = SensorUncertainty {
        accel_bias: Vector3::new(0.0, 50.0 * MICRO_G, 0.0),
        ..SensorUncertainty::default()
    };
    let sigmas = linear_covariance_analysis(
        &start,
        &points,
        &still,
        true,
        &NavMatrix::zeros(),
        &sensor,
        9000,
    )
    .unwrap();
    let got: Vec<f64> = sigmas.iter().map(|s| s.position_enu_m.y).collect();
    let mut u = SensorInput::zeros();
    u[4] = 50.0 * MICRO_G;
    let response = response(still, NavVector::zeros(), u);
    for (g, r) in got.iter().zip(&response) {
        assert!((g - r.abs()).abs() <= 1e-9 * r.abs(), "{g} against {r}");
    }
    // An initial covariance alone: the tilt of O5.
    let mut p0 = NavMatrix::zeros();
    p0[(6, 6)] = (10.0 * ARCSEC).powi(2);
    let sigmas = linear_covariance_analysis(
        &start,
        &points,
        &still,
        true,
        &p0,
        &SensorUncertainty::default(),
        9000,
    )
    .unwrap();
    let got: Vec<f64> = sigmas.iter().map(|s| s.position_enu_m.y).collect();
    check(
        "O5 as a sigma",
        &[got[0], got[1], got[2], got[3]],
        &[173.26, 498.39, 610.13, 382.91],
    );
}

#[test]
fn columns_predict_the_navigator_on_the_vehicle_route() {
    // Constant sensor errors on the route with turns: the linear prediction against the
    // mechanization fed the same errors.
    let earth = Earth::wgs84();
    let profile = MotionProfile::vehicle_route(60.0, 1800.0);
    let mut g100 = TrajectoryGenerator::new(&profile, earth, 100.0).unwrap();
    let start = g100.initial_state();
    let samples: Vec<_> = g100.collect();
    let bg = Vector3::new(0.01, -0.02, 0.03) * DEG_PER_H;
    let ba = Vector3::new(30.0, -20.0, 10.0) * MICRO_G;
    let mut config = Config::at_rate(100.0);
    config.vertical = VerticalChannel::Hold { height_m: 0.0 };
    let mut nav = Strapdown::new(config, start).unwrap();
    let mut errors = Vec::new();
    for s in &samples {
        let dt = s.imu.interval_s();
        let r = s
            .imu
            .with_values(s.imu.gyro + bg * dt, s.imu.accel + ba * dt);
        if nav.push(&BodySample::<Rfu>::new(r)).advanced && s.truth.time_ns() % 100_000_000_000 == 0
        {
            errors.push(navigation_error(nav.state(), &s.truth).0);
        }
    }
    let mut g10 = TrajectoryGenerator::new(&profile, earth, 10.0).unwrap();
    let _ = g10.initial_state();
    let points = AnalysisPoint::from_generated(&g10.collect::<Vec<_>>());
    let p = ErrorPropagation::new(&start, &points, &earth, true).unwrap();
    let mut u = SensorInput::zeros();
    u.fixed_rows_mut::<3>(0).copy_from(&bg);
    u.fixed_rows_mut::<3>(3).copy_from(&ba);
    let mut cols = [NavVector::zeros()];
    let mut predicted = Vec::new();
    p.propagate_columns(
        &mut cols,
        |_, _| u,
        |k, c| {
            if p.step_end_ns(k) % 100_000_000_000 == 0 {
                predicted.push(Vector3::new(c[0][0], c[0][1], c[0][2]));
            }
        },
    );
    let mut worst = 0.0f64;
    for (a, b) in errors.iter().zip(&predicted) {
        worst = worst.max((a - b).norm() / b.norm().max(1.0));
    }
    let (a, b) = (errors.last().unwrap(), predicted.last().unwrap());
    eprintln!(
        "route with turns, constant biases: navigator north {:.2} east {:.2} m, prediction north {:.2} east {:.2} m; worst relative difference {worst:.2e}",
        a.y, a.x, b.y, b.x
    );
    assert!(worst < 0.01);
}
