//! The GNSS/INS filter refuses what it cannot use with a typed error, and gates what looks
//! wrong: every error variant of the filter produced, a gated fix counted and left unapplied,
//! invalid settings refused.

mod sim;

use sim::*;
use sins_model::frames::Rfu;
use sins_model::{BodySample, Mechanization};
use sins_nav::filter::{ErrorProcess, FilterConfig, GnssIns, GnssVelocity};
use sins_nav::{Config, Error, VerticalChannel};

fn filter_after(seconds: usize) -> (GnssIns, Scenario) {
    let scenario = Scenario::route(60.0, 60.0, 100.0);
    let mut filter =
        GnssIns::new(Config::at_rate(100.0), scenario.start, matched_config()).unwrap();
    for g in scenario.samples.iter().take(seconds * 100) {
        filter.push(&BodySample::<Rfu>::new(g.imu));
    }
    (filter, scenario)
}

#[test]
fn unusable_fixes_are_typed_errors() {
    let (mut filter, scenario) = filter_after(30);
    let plan = GnssPlan {
        noisy: false,
        ..GnssPlan::standard()
    };
    let mut rng = Rng::new(0);
    let good = plan.fix(
        scenario.truth_at(30_000_000_000),
        &Default::default(),
        &mut rng,
    );
    let p_before = *filter.covariance();
    // Ahead of the filter: validated and held (docs/filter.md §8.18.1), nothing applied yet.
    let mut ahead = good;
    ahead.time_ns += 50_000_000;
    let held = filter.push_gnss(&ahead).unwrap();
    assert!(held.held && !held.accepted && held.time_ns == 30_050_000_000);
    assert_eq!(filter.held_fixes(), 1);
    // A bad fix ahead is refused at once, not held.
    let mut bad_ahead = ahead;
    bad_ahead.lat_rad = f64::NAN;
    assert!(matches!(
        filter.push_gnss(&bad_ahead),
        Err(Error::InvalidMeasurement { .. })
    ));
    assert_eq!(filter.held_fixes(), 1);
    // Older than the recent states.
    let old = plan.fix(
        scenario.truth_at(20_000_000_000),
        &Default::default(),
        &mut rng,
    );
    assert!(matches!(
        filter.push_gnss(&old),
        Err(Error::MeasurementTooOld { .. })
    ));
    // NaN, infinite, non-positive sigmas, the pole.
    for edit in [
        |e: &mut sins_nav::filter::GnssEpoch| e.lat_rad = f64::NAN,
        |e: &mut sins_nav::filter::GnssEpoch| e.height_m = f64::INFINITY,
        |e: &mut sins_nav::filter::GnssEpoch| e.sigma_enu_m[1] = 0.0,
        |e: &mut sins_nav::filter::GnssEpoch| e.sigma_enu_m[2] = -1.0,
        |e: &mut sins_nav::filter::GnssEpoch| e.sigma_enu_m[0] = f64::NAN,
        |e: &mut sins_nav::filter::GnssEpoch| e.lat_rad = 89.9f64.to_radians(),
        |e: &mut sins_nav::filter::GnssEpoch| {
            e.velocity = Some(GnssVelocity {
                enu_mps: [0.0, f64::NAN, 0.0],
                sigma_enu_mps: [0.1; 3],
                cross_covariance_m2ps2: [0.0; 3],
            })
        },
        |e: &mut sins_nav::filter::GnssEpoch| {
            e.velocity = Some(GnssVelocity {
                enu_mps: [0.0; 3],
                sigma_enu_mps: [0.1, 0.1, 0.0],
                cross_covariance_m2ps2: [0.0; 3],
            })
        },
        // Cross-covariances: not finite, or beyond what the sigmas allow (|c| > σa σb).
        |e: &mut sins_nav::filter::GnssEpoch| e.cross_covariance_m2[0] = f64::NAN,
        |e: &mut sins_nav::filter::GnssEpoch| {
            e.cross_covariance_m2 = [1.01 * e.sigma_enu_m[0] * e.sigma_enu_m[1], 0.0, 0.0]
        },
        |e: &mut sins_nav::filter::GnssEpoch| {
            e.velocity = Some(GnssVelocity {
                enu_mps: [0.0; 3],
                sigma_enu_mps: [0.1; 3],
                cross_covariance_m2ps2: [0.0, 0.011, 0.0],
            })
        },
    ] {
        let mut bad = good;
        edit(&mut bad);
        let r = filter.push_gnss(&bad);
        assert!(
            matches!(r, Err(Error::InvalidMeasurement { .. })),
            "{bad:?} gave {r:?}"
        );
    }
    assert!(matches!(
        filter.push_zero_velocity(0.0),
        Err(Error::InvalidMeasurement { .. })
    ));
    assert!(matches!(
        filter.push_non_holonomic(0.1, f64::NAN),
        Err(Error::InvalidMeasurement { .. })
    ));
    // Nothing above changed the filter (except propagating its covariance to now).
    assert_eq!(
        filter.statistics().applied + filter.statistics().rejected,
        0
    );
    assert!(filter.covariance()[(0, 0)] >= p_before[(0, 0)]);
    // The good fix is applied.
    assert!(filter.push_gnss(&good).unwrap().accepted);
}

#[test]
fn a_wild_fix_is_gated_counted_and_not_applied() {
    let (mut filter, scenario) = filter_after(30);
    let plan = GnssPlan {
        noisy: false,
        ..GnssPlan::standard()
    };
    let mut rng = Rng::new(0);
    let mut wild = plan.fix(
        scenario.truth_at(30_000_000_000),
        &Default::default(),
        &mut rng,
    );
    wild.lat_rad += 100.0 / 6.4e6; // 100 m north
    let state = *filter.state();
    let report = filter.push_gnss(&wild).unwrap();
    assert!(!report.accepted && report.nis > report.gate);
    assert_eq!(filter.statistics().rejected, 1);
    assert_eq!(*filter.state(), state);
    eprintln!(
        "100 m jump: NIS {:.0} against the 5-sigma gate {:.2}",
        report.nis, report.gate
    );
    // Without a gate it would be applied.
    let mut config = matched_config();
    config.gating_sigma = None;
    let mut open = GnssIns::new(Config::at_rate(100.0), scenario.start, config).unwrap();
    for g in scenario.samples.iter().take(3000) {
        open.push(&BodySample::<Rfu>::new(g.imu));
    }
    assert!(open.push_gnss(&wild).unwrap().accepted);
}

#[test]
fn invalid_settings_are_refused() {
    let start = Scenario::route(1.0, 1.0, 100.0).start;
    let mut held = Config::at_rate(100.0);
    held.vertical = VerticalChannel::Hold { height_m: 0.0 };
    assert!(matches!(
        GnssIns::new(held, start, FilterConfig::default()),
        Err(Error::InvalidParameter {
            what: "vertical channel",
            ..
        })
    ));
    type Edit = fn(&mut FilterConfig);
    let cases: [(&str, Edit); 6] = [
        ("gyro angle random walk", |c| c.imu.gyro_arw = -1.0),
        ("gyro bias process", |c| {
            c.imu.gyro_bias = ErrorProcess::GaussMarkov {
                sigma: 1.0,
                correlation_time_s: 0.0,
            }
        }),
        ("initial position sigma", |c| {
            c.initial.position_enu_m[0] = 0.0
        }),
        ("gating sigma", |c| c.gating_sigma = Some(f64::NAN)),
        ("covariance interval", |c| c.covariance_interval_ns = 0),
        ("lever arm y", |c| c.lever_arm_rfu_m.y = 1e9),
    ];
    for (what, edit) in cases {
        let mut config = FilterConfig::default();
        edit(&mut config);
        let r = GnssIns::new(Config::at_rate(100.0), start, config);
        assert!(
            matches!(&r, Err(Error::InvalidParameter { what: w, .. }) if *w == what),
            "{what}: {:?}",
            r.err()
        );
    }
}

#[test]
fn a_gap_too_long_restarts_the_error_and_the_fixes_recover() {
    let scenario = Scenario::route(60.0, 240.0, 100.0);
    let mut filter =
        GnssIns::new(Config::at_rate(100.0), scenario.start, matched_config()).unwrap();
    let plan = GnssPlan::standard();
    let mut rng = Rng::new(1);
    let mut sigma_after_gap = 0.0;
    let mut next_fix_ns = 1_000_000_000;
    for (k, g) in scenario.samples.iter().enumerate() {
        // 10 s of samples lost at 150 s (the navigator bridges at most 2 s).
        if (15_000..16_000).contains(&k) {
            continue;
        }
        let step = filter.push(&BodySample::<Rfu>::new(g.imu));
        if step.flags.contains(sins_model::NavFlags::GAP_TOO_LONG) {
            sigma_after_gap = filter.sigmas().position_enu_m.y;
            next_fix_ns = (g.imu.time_ns / 1_000_000_000 + 1) * 1_000_000_000;
        }
        // After the restart the updates fall between whole seconds: the fixes are applied at
        // their own time from the recent states.
        let now = filter.state().time_ns();
        while next_fix_ns <= now {
            let truth = scenario.truth_at(next_fix_ns);
            filter
                .push_gnss(&plan.fix(truth, &Default::default(), &mut rng))
                .unwrap();
            next_fix_ns += 1_000_000_000;
        }
    }
    let last = scenario.samples.last().unwrap().truth;
    let (dr, _, _) = sins_nav::filter::navigation_error(filter.state(), &last);
    eprintln!(
        "10 s gap at 15 m/s: position sigma after it {sigma_after_gap:.1} m; error 150 s later {:.3} m",
        dr.norm()
    );
    assert_eq!(filter.statistics().restarts, 1);
    assert!(sigma_after_gap > 100.0);
    assert!(dr.norm() < 0.5);
}

/// Numerical safety (docs/filter.md §8.15): a Gauss-Markov correlation time far below the
/// covariance interval stays stable (exact discretisation); sigmas whose squares would overflow
/// are refused with their name; an invalid covariance is refused; a smoother reservation the
/// allocator cannot give is an error, not an abort.
#[test]
fn numerical_safety() {
    let scenario = Scenario::route(60.0, 540.0, 100.0);
    // τ = 0.01 s, a tenth of the covariance interval: the second-order expansion alone diverges
    // (|1 − T/τ + (T/τ)²/2| = 41 per step).
    let mut config = matched_config();
    config.imu.gyro_bias = ErrorProcess::GaussMarkov {
        sigma: 0.5 * sins_model::units::DEG_PER_H,
        correlation_time_s: 0.01,
    };
    config.imu.accel_bias = ErrorProcess::GaussMarkov {
        sigma: 200.0 * sins_model::units::MICRO_G,
        correlation_time_s: 0.01,
    };
    let mut filter = GnssIns::new(Config::at_rate(100.0), scenario.start, config).unwrap();
    let plan = GnssPlan::standard();
    let mut rng = Rng::new(4);
    let mut max_sigma: f64 = 0.0;
    for g in &scenario.samples {
        filter.push(&BodySample::<Rfu>::new(g.imu));
        let now = filter.state().time_ns();
        if now % 1_000_000_000 == 0 {
            let fix = plan.fix(scenario.truth_at(now), &Default::default(), &mut rng);
            let r = filter.push_gnss(&fix).unwrap();
            assert!(r.accepted);
            max_sigma = max_sigma.max(filter.sigmas().position_enu_m.norm());
        }
    }
    let bias_sigma = filter.sensor_sigmas().gyro_bias_rfu_rad_s;
    eprintln!(
        "tau = 0.01 s: largest position sigma {max_sigma:.3} m, gyro bias sigma {:.3} °/h (its stationary sigma 0.5)",
        bias_sigma.x / sins_model::units::DEG_PER_H
    );
    assert!(filter.failure().is_none() && max_sigma < 1.0);
    // The bias decorrelates within a step: its sigma is its stationary one.
    assert!((bias_sigma.x / (0.5 * sins_model::units::DEG_PER_H) - 1.0).abs() < 0.05);
    // Sigmas beyond the largest accepted are refused, named.
    let mut huge = matched_config();
    huge.initial.position_enu_m[0] = 1e200;
    let e = GnssIns::new(Config::at_rate(100.0), scenario.start, huge).unwrap_err();
    assert!(e.to_string().contains("initial position sigma"), "{e}");
    let mut gm = matched_config();
    gm.imu.accel_bias = ErrorProcess::GaussMarkov {
        sigma: 1e300,
        correlation_time_s: 10.0,
    };
    let e = GnssIns::new(Config::at_rate(100.0), scenario.start, gm).unwrap_err();
    assert!(e.to_string().contains("accelerometer bias process"), "{e}");
    let mut fix = plan.fix(
        scenario.truth_at(filter.state().time_ns()),
        &Default::default(),
        &mut rng,
    );
    fix.sigma_enu_m[0] = 1e200;
    assert!(matches!(
        filter.push_gnss(&fix),
        Err(Error::InvalidMeasurement {
            what: "GNSS sigma east",
            ..
        })
    ));
    assert!(matches!(
        filter.push_non_holonomic(1e300, 0.1),
        Err(Error::InvalidMeasurement { .. })
    ));
    // An invalid covariance is refused and changes nothing.
    let mut bad = *filter.covariance();
    bad[(4, 4)] = -1.0;
    let before = *filter.covariance();
    assert!(matches!(
        filter.set_covariance(&bad),
        Err(Error::CovarianceInvalid { state: 4, .. })
    ));
    bad[(4, 4)] = f64::NAN;
    assert!(filter.set_covariance(&bad).is_err());
    assert_eq!(*filter.covariance(), before);
    filter.set_covariance(&before).unwrap();
    // A smoother reservation no allocator gives.
    assert!(matches!(
        filter.enable_smoothing(usize::MAX),
        Err(Error::SmootherMemory { .. })
    ));
    // A smoother interval below the documented minimum.
    let mut short = matched_config();
    short.smoother_interval_ns = 1;
    let e = GnssIns::new(Config::at_rate(100.0), scenario.start, short).unwrap_err();
    assert!(e.to_string().contains("smoother interval"), "{e}");
}
