//! The GNSS/INS filter in single scenarios (docs/filter.md §8.9): exactness with perfect data,
//! a fix between two samples, the lever arm given, ignored and estimated, GNSS velocity with the
//! lever arm's rotation term, observability of injected sensor errors, a smoothed trajectory
//! without steps, the non-holonomic constraint in an outage, zero-velocity updates at rest.

mod sim;

use nalgebra::Vector3;
use sim::*;
use sins_model::frames::Rfu;
use sins_model::units::{DEG_PER_H, MICRO_G, PPM};
use sins_model::{BodySample, IncrementSample, Mechanization};
use sins_nav::filter::{GnssIns, StateBlock, navigation_error};
use sins_nav::{Config, Earth, MotionProfile, NavState, TrajectoryGenerator};

fn options(initial_error: bool, smooth: bool) -> RunOptions {
    RunOptions {
        initial_error,
        smooth,
        nhc: None,
    }
}

#[test]
fn perfect_imu_and_exact_gnss_stay_within_a_millimetre() {
    let scenario = Scenario::route(10.0, 790.0, 100.0);
    let mut gnss = GnssPlan::standard();
    gnss.noisy = false;
    let out = run(
        &scenario,
        ImuTruth::perfect(),
        matched_config(),
        &gnss,
        7,
        &options(false, true),
    );
    let forward = out.forward.iter().map(|x| x.1.norm()).fold(0.0, f64::max);
    let smoothed = out.smoothed.iter().map(|x| x.1.norm()).fold(0.0, f64::max);
    eprintln!(
        "perfect data, 800 s with a turn: max position error forward {forward:.2e} m, smoothed {smoothed:.2e} m"
    );
    assert!(forward < 1e-3 && smoothed < 1e-3);
}

/// The 1 kHz truth of a route and its 100 Hz increments (sums of ten exact 1 ms increments).
fn fine_route(drive_s: f64) -> (NavState, Vec<NavState>, Vec<IncrementSample>) {
    let profile = MotionProfile::vehicle_route(10.0, drive_s);
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), 1000.0).unwrap();
    let start = generator.initial_state();
    let fine: Vec<_> = generator.collect();
    let truth: Vec<NavState> = fine.iter().map(|g| g.truth).collect();
    let samples = fine
        .chunks_exact(10)
        .map(|c| {
            let last = c.last().unwrap().imu;
            let (dth, dv) = c
                .iter()
                .fold((Vector3::zeros(), Vector3::zeros()), |(a, b), g| {
                    (a + g.imu.gyro, b + g.imu.accel)
                });
            IncrementSample::new(last.time_ns, 10_000_000, dth, dv, last.temperature)
        })
        .collect();
    (start, truth, samples)
}

/// Runs perfect increments with exact fixes at whole seconds plus `offset_ns`, each labelled
/// with the time `offset_ns + label_shift_ns`; returns the largest position error.
fn run_offset(
    start: NavState,
    truth: &[NavState],
    samples: &[IncrementSample],
    offset_ns: i64,
    label_shift_ns: i64,
) -> f64 {
    let mut gnss = GnssPlan::standard();
    gnss.noisy = false;
    let mut rng = Rng::new(0);
    let mut filter = GnssIns::new(Config::at_rate(100.0), start, matched_config()).unwrap();
    let mut next = 1_000_000_000 + offset_ns;
    let mut worst = 0.0f64;
    for s in samples {
        let step = filter.push(&BodySample::<Rfu>::new(*s));
        let now = filter.state().time_ns();
        while next <= now && next - offset_ns + label_shift_ns <= now {
            let t = &truth[(next / 1_000_000) as usize - 1];
            let mut fix = gnss.fix(t, &Vector3::zeros(), &mut rng);
            fix.time_ns += label_shift_ns;
            filter.push_gnss(&fix).unwrap();
            next += 1_000_000_000;
        }
        if step.advanced {
            let t = &truth[(now / 1_000_000) as usize - 1];
            worst = worst.max(navigation_error(filter.state(), t).0.norm());
        }
    }
    worst
}

#[test]
fn a_fix_between_two_samples_is_applied_at_its_own_time() {
    let (start, truth, samples) = fine_route(690.0);
    let on_sample = run_offset(start, &truth, &samples, 0, 0);
    let between = run_offset(start, &truth, &samples, 3_000_000, 0);
    // The control: the same fixes applied at the sample before them (3 ms early).
    let nearest = run_offset(start, &truth, &samples, 3_000_000, -3_000_000);
    eprintln!(
        "max position error: fixes on samples {on_sample:.2e} m, 3 ms after a sample {between:.2e} m, same fixes at the sample before {nearest:.3} m"
    );
    assert!(on_sample < 1e-3 && between < 1e-3);
    assert!((on_sample - between).abs() < 1e-3);
    assert!(nearest > 1e-2, "the control must show the 3 ms error");
}

fn lever_run(given: bool, estimate: bool) -> (RunOutput, Scenario, Vector3<f64>) {
    let scenario = Scenario::route(60.0, 840.0, 100.0);
    let lever = Vector3::new(0.0, 1.2, 0.9); // 1.5 m, forward and up (RFU)
    let mut gnss = GnssPlan::standard();
    gnss.lever_arm_rfu = lever;
    let mut config = matched_config();
    if given {
        config.lever_arm_rfu_m = lever;
    }
    if estimate {
        config.states = config.states.with(StateBlock::LeverArm, true);
        config.initial.lever_arm_rfu_m = [0.5; 3];
    }
    let mut rng = Rng::new(77);
    let imu = ImuTruth::draw(&mut rng);
    let out = run(&scenario, imu, config, &gnss, 77, &options(true, false));
    (out, scenario, lever)
}

#[test]
fn lever_arm_given_leaves_no_error_ignored_shows_it() {
    let (given, _, _) = lever_run(true, false);
    let (ignored, scenario, lever) = lever_run(false, false);
    let settled = |e: &&EpochErrors| e.time_s > 100.0;
    let n = given.epochs.iter().filter(settled).count() as f64;
    let mean = given
        .epochs
        .iter()
        .filter(settled)
        .fold(Vector3::zeros(), |a, e| a + e.dr / n);
    let rms_given = (given
        .epochs
        .iter()
        .filter(settled)
        .map(|e| e.dr.norm_squared())
        .sum::<f64>()
        / n)
        .sqrt();
    // Ignored: the filter puts the IMU at the antenna, so the error is C_b^n l.
    let (mut residual, mut shown) = (0.0, 0.0);
    for e in ignored.epochs.iter().filter(settled) {
        let truth = scenario.truth_at((e.time_s * 1e9).round() as i64);
        let cl = truth.attitude_enu().dcm() * lever;
        residual += (e.dr - cl).norm_squared() / n;
        shown += cl.norm_squared() / n;
    }
    eprintln!(
        "lever arm 1.5 m given: mean error E {:.4} N {:.4} U {:.4} m, RMS {rms_given:.4} m; ignored: RMS |C l| {:.3} m, RMS (error − C l) {:.4} m",
        mean.x,
        mean.y,
        mean.z,
        shown.sqrt(),
        residual.sqrt()
    );
    // Given: no systematic error (the mean is well inside the scatter).
    assert!(mean.norm() < 0.01 && mean.norm() < 0.5 * rms_given);
    // Ignored: the error is C l, to within 5% of the lever arm.
    assert!((shown.sqrt() - 1.5).abs() < 1e-9 && residual.sqrt() < 0.05 * 1.5);
}

#[test]
fn lever_arm_is_estimated_within_its_sigma() {
    let lever = Vector3::new(0.0, 1.2, 0.9);
    let scenario = Scenario::route(60.0, 840.0, 100.0);
    let mut gnss = GnssPlan::standard();
    gnss.lever_arm_rfu = lever;
    let mut config = matched_config();
    config.states = config.states.with(StateBlock::LeverArm, true);
    config.initial.lever_arm_rfu_m = [0.5; 3];
    let mut filter = GnssIns::new(Config::at_rate(100.0), scenario.start, config).unwrap();
    let mut rng = Rng::new(5);
    let mut sim = ImuSimulator::new(ImuTruth::draw(&mut Rng::new(6)), 6);
    for g in &scenario.samples {
        filter.push(&BodySample::<Rfu>::new(sim.corrupt(&g.imu)));
        let now = filter.state().time_ns();
        if now % 1_000_000_000 == 0 && now == g.imu.time_ns {
            let rate = g.imu.gyro / g.imu.interval_s();
            filter
                .push_gnss(&gnss.fix(&g.truth, &rate, &mut rng))
                .unwrap();
        }
    }
    let est = filter.lever_arm_rfu_m();
    let p = filter.covariance();
    let o = StateBlock::LeverArm.offset();
    for i in 0..3 {
        let sigma = p[(o + i, o + i)].sqrt();
        eprintln!(
            "lever arm axis {i}: truth {:.3} m, estimate {:.3} m, sigma {:.3} m",
            lever[i], est[i], sigma
        );
        assert!((est[i] - lever[i]).abs() < 3.0 * sigma);
    }
    // The horizontal components are observable through the turn.
    assert!(p[(o, o)].sqrt() < 0.1 && p[(o + 1, o + 1)].sqrt() < 0.1);
}

#[test]
fn gnss_velocity_with_the_lever_arm_rotation_term_is_consistent() {
    let scenario = Scenario::route(60.0, 840.0, 100.0);
    let mut gnss = GnssPlan::standard();
    gnss.lever_arm_rfu = Vector3::new(0.0, 1.2, 0.9);
    gnss.velocity_sigma_ned = Some([0.02, 0.02, 0.04]);
    let mut config = matched_config();
    config.lever_arm_rfu_m = gnss.lever_arm_rfu;
    let mut rng = Rng::new(9);
    let imu = ImuTruth::draw(&mut rng);
    let out = run(&scenario, imu, config, &gnss, 9, &options(true, false));
    let nis = out.nis.iter().sum::<f64>() / out.nis.len() as f64;
    let n = out.nis.len() as f64;
    let (lo, hi) = (
        sins_nav::filter::chi_square::chi_square_quantile(6.0 * n, 0.005) / n,
        sins_nav::filter::chi_square::chi_square_quantile(6.0 * n, 0.995) / n,
    );
    let rms_v = (out.epochs.iter().map(|e| e.dv.norm_squared()).sum::<f64>()
        / out.epochs.len() as f64)
        .sqrt();
    eprintln!(
        "position+velocity fixes with a 1.5 m lever arm: mean NIS {nis:.3} over {n} epochs (band [{lo:.3}, {hi:.3}]), RMS velocity error {rms_v:.4} m/s"
    );
    assert!((lo..=hi).contains(&nis));
    assert_eq!(out.rejected, 0);
}

#[test]
fn injected_sensor_errors_are_recovered_within_three_sigma() {
    let scenario = Scenario::route(60.0, 1740.0, 100.0);
    let imu = ImuTruth {
        gyro_bias: Vector3::new(0.5, -0.5, 0.5) * DEG_PER_H,
        accel_bias: Vector3::new(200.0, -200.0, 200.0) * MICRO_G,
        gyro_scale: Vector3::new(200.0, -200.0, 200.0) * PPM,
        accel_scale: Vector3::new(-200.0, 200.0, 200.0) * PPM,
        gyro_gm: (0.0, f64::INFINITY),
        accel_gm: (0.0, f64::INFINITY),
        arw: ARW,
        vrw: VRW,
    };
    let out = run(
        &scenario,
        imu,
        matched_config(),
        &GnssPlan::standard(),
        11,
        &options(false, false),
    );
    let names = ["gyro bias", "accel bias", "gyro scale", "accel scale"];
    let units = [DEG_PER_H, MICRO_G, PPM, PPM];
    let t = [
        out.truth_end.gyro_bias_rfu_rad_s,
        out.truth_end.accel_bias_rfu_mps2,
        out.truth_end.gyro_scale_rfu,
        out.truth_end.accel_scale_rfu,
    ];
    let e = [
        out.estimate_end.gyro_bias_rfu_rad_s,
        out.estimate_end.accel_bias_rfu_mps2,
        out.estimate_end.gyro_scale_rfu,
        out.estimate_end.accel_scale_rfu,
    ];
    let s = [
        out.sigma_end.gyro_bias_rfu_rad_s,
        out.sigma_end.accel_bias_rfu_mps2,
        out.sigma_end.gyro_scale_rfu,
        out.sigma_end.accel_scale_rfu,
    ];
    for k in 0..4 {
        eprintln!(
            "{}: truth {:.3?} estimate {:.3?} sigma {:.3?} (°/h, µg, ppm)",
            names[k],
            (t[k] / units[k]).as_slice(),
            (e[k] / units[k]).as_slice(),
            (s[k] / units[k]).as_slice()
        );
        for i in 0..3 {
            assert!(
                (e[k][i] - t[k][i]).abs() <= 3.0 * s[k][i],
                "{} axis {i}",
                names[k]
            );
        }
    }
    // The horizontal biases are observable: their sigmas fall to half the prior or below (the
    // vertical accelerometer bias trades with height, the vertical gyro bias with heading).
    for i in 0..2 {
        assert!(out.sigma_end.accel_bias_rfu_mps2[i] < 0.51 * ACCEL_BIAS_SIGMA);
    }
    assert!(out.sigma_end.gyro_bias_rfu_rad_s[0] < 0.5 * GYRO_BIAS_SIGMA);
    assert!(out.sigma_end.gyro_bias_rfu_rad_s[1] < 0.5 * GYRO_BIAS_SIGMA);
}

#[test]
fn the_smoothed_trajectory_has_no_steps_at_fixes() {
    let scenario = Scenario::route(60.0, 540.0, 100.0);
    let mut rng = Rng::new(3);
    let imu = ImuTruth::draw(&mut rng);
    let out = run(
        &scenario,
        imu,
        matched_config(),
        &GnssPlan::standard(),
        3,
        &options(true, true),
    );
    let max_step = |e: &mut dyn Iterator<Item = Vector3<f64>>| {
        let mut prev: Option<Vector3<f64>> = None;
        let mut worst = 0.0f64;
        for x in e {
            if let Some(p) = prev {
                worst = worst.max((x - p).norm());
            }
            prev = Some(x);
        }
        worst
    };
    let f = max_step(&mut out.forward.iter().skip(500).map(|x| x.1));
    let s = max_step(&mut out.smoothed.iter().skip(500).map(|x| x.1));
    eprintln!(
        "largest change of the position error between two updates: forward {f:.4} m (at fixes), smoothed {s:.5} m"
    );
    assert!(s < 1e-3 && f > 10.0 * s);
}

#[test]
fn the_non_holonomic_constraint_bounds_an_outage() {
    let scenario = Scenario::route(60.0, 840.0, 100.0);
    let mut gnss = GnssPlan::standard();
    gnss.outages = vec![(700.0, 880.0)];
    let mut rng = Rng::new(21);
    let imu = ImuTruth::draw(&mut rng);
    let plain = run(
        &scenario,
        imu,
        matched_config(),
        &gnss,
        21,
        &options(true, false),
    );
    let nhc = run(
        &scenario,
        imu,
        matched_config(),
        &gnss,
        21,
        &RunOptions {
            initial_error: true,
            smooth: false,
            nhc: Some((0.05, 0.05)),
        },
    );
    let end = |r: &RunOutput| {
        let e = r.epochs.iter().rev().find(|e| e.in_outage).unwrap();
        (
            horizontal(&e.dr),
            (e.sigmas.position_enu_m.x.powi(2) + e.sigmas.position_enu_m.y.powi(2)).sqrt(),
        )
    };
    let (a, sa) = end(&plain);
    let (b, sb) = end(&nhc);
    eprintln!(
        "180 s outage: horizontal error at its end {a:.3} m (sigma {sa:.3}) without, {b:.3} m (sigma {sb:.3}) with the non-holonomic constraint"
    );
    assert!(sb < 0.5 * sa && b < 3.0 * sb);
}

#[test]
fn zero_velocity_updates_at_rest_level_the_attitude() {
    let profile = MotionProfile::parked(300.0);
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), 100.0).unwrap();
    let truth0 = generator.initial_state();
    // Start 0.1° off in roll and pitch, 5 cm/s off in velocity.
    let start = NavState::from_euler::<sins_model::EnuRfu>(
        0,
        truth0.lat_rad(),
        truth0.lon_rad(),
        0.0,
        sins_model::frames::Vector::new(0.05, -0.05, 0.0),
        sins_model::EulerAngles::from_degrees(0.1, -0.1, 0.0),
    )
    .unwrap();
    let mut filter = GnssIns::new(Config::at_rate(100.0), start, matched_config()).unwrap();
    let mut sim = ImuSimulator::new(ImuTruth::draw(&mut Rng::new(2)), 2);
    let mut last = truth0;
    for g in generator {
        filter.push(&BodySample::<Rfu>::new(sim.corrupt(&g.imu)));
        if filter.state().time_ns() % 1_000_000_000 == 0
            && filter.state().time_ns() == g.imu.time_ns
        {
            assert!(filter.push_zero_velocity(0.01).unwrap().accepted);
        }
        last = g.truth;
    }
    let (_, dv, phi) = navigation_error(filter.state(), &last);
    let s = filter.sigmas();
    eprintln!(
        "300 s at rest with zero-velocity updates: velocity error {:.2e} m/s, tilt error {:.4}° {:.4}° (sigma {:.4}° {:.4}°)",
        dv.norm(),
        phi.x.to_degrees(),
        phi.y.to_degrees(),
        s.attitude_rad[0].to_degrees(),
        s.attitude_rad[1].to_degrees()
    );
    assert!(dv.norm() < 0.01);
    assert!(phi.x.abs() < 3.0 * s.attitude_rad[1] && phi.y.abs() < 3.0 * s.attitude_rad[0]);
    assert!(s.attitude_rad[0] < 0.02f64.to_radians());
}

#[test]
fn propagating_every_tenth_of_a_second_matches_propagating_every_sample() {
    let scenario = Scenario::route(60.0, 840.0, 100.0);
    let mut gnss = GnssPlan::standard();
    gnss.outages = vec![(650.0, 770.0)]; // over the first turn
    let imu = ImuTruth::draw(&mut Rng::new(12));
    let sparse = run(
        &scenario,
        imu,
        matched_config(),
        &gnss,
        12,
        &options(false, false),
    );
    let mut every = matched_config();
    every.covariance_interval_ns = 10_000_000;
    let dense = run(&scenario, imu, every, &gnss, 12, &options(false, false));
    let mut worst = 0.0f64;
    for (a, b) in sparse.epochs.iter().zip(&dense.epochs) {
        for k in 0..9 {
            let (x, y) = (a.p_nav[(k, k)].sqrt(), b.p_nav[(k, k)].sqrt());
            worst = worst.max((x - y).abs() / y);
        }
    }
    let (a, b) = (sparse.epochs.last().unwrap(), dense.epochs.last().unwrap());
    eprintln!(
        "covariance every 0.1 s against every sample: largest relative sigma difference {worst:.2e}; position error at the end {:.4} m against {:.4} m",
        a.dr.norm(),
        b.dr.norm()
    );
    assert!(worst < 0.01);
}
