//! The GNSS/INS filter on faulty data (docs/filter.md §8.11–§8.17): each fault a POS meets in
//! real logs, simulated on the 1800 s vehicle route (60 s parked, then driving with two 90°
//! turns) with a tactical IMU drawn from the filter's model and 1 Hz GNSS (0.05 m, 0.1 m), and
//! what the filter must do with it: come back to the clean run's accuracy after a stated settling
//! time, with sigmas that cover the error, and say what it did (resets, rejections,
//! down-weightings). The clean run has the same noise draws as the faulty one, so the two are
//! compared window by window.

mod sim;

use nalgebra::Vector3;
use sim::faults::*;
use sim::*;
use sins_model::units::{DEG, DEG_PER_H};
use sins_nav::MotionProfile;
use sins_nav::filter::{
    Consistency, ErrorProcess, FilterConfig, ResetReason, StatisticKind, VehicleMounting,
};

const END_S: f64 = 1800.0;

fn route() -> Scenario {
    Scenario::route(60.0, 1740.0, 100.0)
}

fn run_with(
    scenario: &Scenario,
    seed: u64,
    config: FilterConfig,
    gnss: &GnssPlan,
    faults: &Faults,
    options: &FaultOptions,
) -> FaultRun {
    let mut rng = Rng::new(1000 + seed);
    run_faulty(
        scenario,
        ImuTruth::draw(&mut rng),
        config,
        gnss,
        faults,
        seed,
        options,
    )
}

/// The first 30 s window start after `from_s` from which every window's RMS horizontal error is
/// at most three times the clean run's (floored at 5 cm / 3).
fn settled(run: &FaultRun, clean: &FaultRun, from_s: f64) -> Option<f64> {
    let mut at = None;
    let mut t = from_s;
    while t + 30.0 <= END_S {
        let limit = 3.0 * clean.rms_horizontal(t, t + 30.0).max(0.05 / 3.0);
        if run.rms_horizontal(t, t + 30.0) <= limit {
            at.get_or_insert(t);
        } else {
            at = None;
        }
        t += 30.0;
    }
    at
}

/// Settling time after `fault_s`, RMS ratio after it, share beyond 3 sigma after it; printed.
fn judge(what: &str, run: &FaultRun, clean: &FaultRun, fault_s: f64) -> (f64, f64, f64) {
    assert!(!run.failure, "{what}: the covariance failed");
    let s = settled(run, clean, fault_s).unwrap_or(f64::INFINITY);
    let from = s.min(END_S - 60.0);
    let ratio = run.rms_horizontal(from, END_S) / clean.rms_horizontal(from, END_S);
    let beyond = run.beyond_3_sigma(from, END_S);
    eprintln!(
        "{what}: settled {:.0} s after the fault; RMS after it {:.3} m (clean {:.3} m, ratio {ratio:.2}); beyond 3 sigma {:.2}% of the seconds; resets {:?}; rejected {}, down-weighted {}",
        s - fault_s,
        run.rms_horizontal(from, END_S),
        clean.rms_horizontal(from, END_S),
        100.0 * beyond,
        run.resets
            .iter()
            .map(|r| format!(
                "{:.0} s {:?} (heading {:.1}°)",
                r.time_ns as f64 * 1e-9,
                r.reason,
                r.heading_change_rad / DEG
            ))
            .collect::<Vec<_>>(),
        run.statistics.rejected,
        run.statistics
            .kind(StatisticKind::GnssPosition)
            .downweighted,
    );
    (s - fault_s, ratio, beyond)
}

fn has(run: &FaultRun, f: impl Fn(&ResetReason) -> bool) -> bool {
    run.resets.iter().any(|r| f(&r.reason))
}

/// Every single fault: recovered within its settling time, the clean accuracy after it, sigmas
/// covering the error, and the mechanism that did it.
#[test]
fn each_fault_recovers_with_honest_sigmas() {
    let scenario = route();
    let gnss = GnssPlan::standard();
    let config = matched_config();
    let none = FaultOptions::default();
    let clean = run_with(&scenario, 1, config, &gnss, &Faults::default(), &none);
    assert!(clean.resets.is_empty() && clean.statistics.rejected == 0);
    let f = |faults: Faults| run_with(&scenario, 1, config, &gnss, &faults, &none);
    let sustained = |r: &ResetReason| matches!(r, ResetReason::SustainedRejection { .. });

    // (what, run, fault time, settling bound [s], expected mechanism)
    let first_fix = f(Faults {
        first_fix_offset: Some(Vector3::new(1.5, 0.0, 0.0)),
        ..Default::default()
    });
    let far = f(Faults {
        initial_position_offset: Vector3::new(700.0, -700.0, 20.0),
        ..Default::default()
    });
    let heading30 = f(Faults {
        initial_heading_offset_rad: 30.0 * DEG,
        ..Default::default()
    });
    let heading45 = f(Faults {
        initial_heading_offset_rad: -45.0 * DEG,
        ..Default::default()
    });
    let block = f(Faults {
        block: Some((300.0, 10.0, Vector3::new(30.0, 10.0, 0.0))),
        ..Default::default()
    });
    let outliers = f(Faults {
        outliers: Some((0.05, 30.0)),
        ..Default::default()
    });
    let bridged = f(Faults {
        imu_drop: Some((61.0, 1.5)),
        ..Default::default()
    });
    let long_gap = f(Faults {
        imu_drop: Some((500.0, 5.0)),
        ..Default::default()
    });
    let mut wide = config;
    wide.initial.attitude_rad[2] = 30.0 * DEG;
    let wide_heading = run_with(
        &scenario,
        1,
        wide,
        &gnss,
        &Faults {
            initial_heading_offset_rad: 25.0 * DEG,
            ..Default::default()
        },
        &none,
    );
    let mut optimistic = gnss.clone();
    optimistic.sigma_ned_m = [0.005, 0.005, 0.01];
    let optimistic = run_with(
        &scenario,
        1,
        config,
        &optimistic,
        &Faults {
            noise_over_reported: 10.0,
            ..Default::default()
        },
        &none,
    );
    let cases: [(&str, &FaultRun, f64, f64); 10] = [
        (
            "the first fix 1.5 m off (nominal sigma)",
            &first_fix,
            1.0,
            180.0,
        ),
        ("the start 1 km off", &far, 0.0, 90.0),
        (
            "the start heading 30° off (1° sigma)",
            &heading30,
            60.0,
            90.0,
        ),
        (
            "the start heading 45° off (1° sigma)",
            &heading45,
            60.0,
            90.0,
        ),
        ("a 10 s block of fixes 32 m off", &block, 300.0, 30.0),
        ("5% outliers of 10 to 30 m", &outliers, 0.0, 30.0),
        (
            "a bridged 1.5 s IMU gap as the vehicle starts",
            &bridged,
            61.0,
            30.0,
        ),
        ("a 5 s IMU gap (a restart)", &long_gap, 500.0, 30.0),
        (
            "the start heading 25° off with a 30° sigma",
            &wide_heading,
            60.0,
            120.0,
        ),
        (
            "the receiver's sigmas 10 times optimistic",
            &optimistic,
            0.0,
            60.0,
        ),
    ];
    for (what, run, at, bound) in cases {
        let (settle, ratio, beyond) = judge(what, run, &clean, at);
        assert!(
            settle <= bound,
            "{what}: settled {settle} s after the fault"
        );
        assert!(ratio < 1.5, "{what}: RMS ratio {ratio}");
        assert!(beyond < 0.01, "{what}: {beyond} beyond 3 sigma");
    }
    // The mechanisms.
    assert!(has(&first_fix, sustained) && has(&far, sustained));
    assert!(has(&heading30, sustained) && has(&heading45, sustained));
    assert!(block.resets.is_empty() && block.statistics.rejected >= 10);
    assert!(outliers.resets.is_empty() && outliers.statistics.rejected > 50);
    assert!(bridged.resets.is_empty() && bridged.statistics.bridged_gaps > 0);
    assert_eq!(long_gap.statistics.restarts, 1);
    assert!(has(&wide_heading, |r| *r == ResetReason::HeadingAlignment));
    assert!(wide_heading.heading_known_at_end && heading45.heading_known_at_end);
    let opt = optimistic.statistics.kind(StatisticKind::GnssPosition);
    assert!(
        matches!(opt.consistency(), Consistency::NoiseTooSmall { .. }),
        "{:?}",
        opt.consistency()
    );
    let clean_gnss = clean.statistics.kind(StatisticKind::GnssPosition);
    assert_eq!(clean_gnss.consistency(), Consistency::Consistent);
}

/// The smoother across resets: the start 1 km off and the heading 30° off (each ends in a reset
/// after sustained rejections), and a 5 s IMU gap (a restart). Nothing crosses a reset backwards,
/// so before it the smoothed solution is the forward one; from the reset on every smoothed row
/// is within its own 3 sigma (+ 0.1 m) of the truth, the row at the reset's own time included
/// (it once carried the state before the reset with the sigmas after it).
#[test]
fn the_smoothed_solution_is_honest_from_each_reset_on() {
    let scenario = route();
    let gnss = GnssPlan::standard();
    let config = matched_config();
    let smooth = FaultOptions {
        smooth: true,
        ..Default::default()
    };
    for (what, faults) in [
        (
            "the start 1 km off",
            Faults {
                initial_position_offset: Vector3::new(700.0, -700.0, 20.0),
                ..Default::default()
            },
        ),
        (
            "the start heading 30° off",
            Faults {
                initial_heading_offset_rad: 30.0 * DEG,
                ..Default::default()
            },
        ),
        (
            "a 5 s IMU gap",
            Faults {
                imu_drop: Some((500.0, 5.0)),
                ..Default::default()
            },
        ),
    ] {
        let run = run_with(&scenario, 1, config, &gnss, &faults, &smooth);
        assert!(!run.failure, "{what}");
        let reset_s = run
            .resets
            .iter()
            .map(|r| r.time_ns as f64 * 1e-9)
            .fold(f64::NAN, f64::max);
        let from_s = if reset_s.is_nan() {
            assert!(
                run.statistics.restarts > 0,
                "{what}: neither reset nor restart"
            );
            505.0
        } else {
            reset_s
        };
        let after: Vec<_> = run.smoothed.iter().filter(|r| r.0 >= from_s).collect();
        assert!(after.len() > 10_000, "{what}: {} rows", after.len());
        let (mut worst, mut at) = (0.0_f64, 0.0);
        for &&(t, error, sigma) in &after {
            let ratio = error / (3.0 * sigma + 0.1);
            if ratio > worst {
                (worst, at) = (ratio, t);
            }
        }
        eprintln!(
            "{what}: resets {:?}; smoothed rows from the last: worst {worst:.2} of 3σ + 0.1 m (at {at:.2} s)",
            run.resets
                .iter()
                .map(|r| format!("{:.2} s {:?}", r.time_ns as f64 * 1e-9, r.reason))
                .collect::<Vec<_>>()
        );
        assert!(worst <= 1.0, "{what}: {worst} of 3σ + 0.1 m at {at} s");
    }
}

/// The fault Monte Carlo: 50 runs, each with random outliers at 5% of the epochs, one block of
/// wrong fixes and one initial-state error drawn from 1 m to 1 km and 1° to 45° of heading
/// (with the nominal initial sigmas).
#[test]
fn fault_monte_carlo() {
    let scenario = route();
    let gnss = GnssPlan::standard();
    let config = matched_config();
    const RUNS: u64 = 50;
    let work = |seeds: std::ops::Range<u64>| -> Vec<(FaultRun, FaultRun, f64, f64)> {
        seeds
            .map(|seed| {
                let mut draw = Rng::new(77_000 + seed);
                let position_m = 10f64.powf(3.0 * draw.uniform());
                let angle = draw.uniform() * std::f64::consts::TAU;
                let sign = if draw.uniform() < 0.5 { -1.0 } else { 1.0 };
                let heading = (1.0 + 44.0 * draw.uniform()) * DEG * sign;
                let block_s = 200.0 + 1300.0 * draw.uniform();
                let faults = Faults {
                    outliers: Some((0.05, 30.0)),
                    block: Some((block_s, 8.0, Vector3::new(25.0, -15.0, 5.0))),
                    initial_position_offset: Vector3::new(angle.cos(), angle.sin(), 0.0)
                        * position_m,
                    initial_heading_offset_rad: heading,
                    ..Default::default()
                };
                let none = FaultOptions::default();
                let clean = run_with(&scenario, seed, config, &gnss, &Faults::default(), &none);
                let faulty = run_with(&scenario, seed, config, &gnss, &faults, &none);
                (faulty, clean, block_s, position_m)
            })
            .collect()
    };
    let runs: Vec<_> = std::thread::scope(|s| {
        let second = s.spawn(|| work(RUNS / 2..RUNS));
        let mut all = work(0..RUNS / 2);
        all.extend(second.join().unwrap());
        all
    });
    let mut settle = Vec::new();
    let mut nees = [0.0; 3];
    let mut beyond = 0.0;
    let mut worst_ratio: f64 = 0.0;
    let mut nans = 0;
    for (k, (f, c, block_s, pos)) in runs.iter().enumerate() {
        assert!(!f.failure, "run {k}: the covariance failed");
        nans += f
            .epochs
            .iter()
            .filter(|e| !e.dr.iter().all(|v| v.is_finite()))
            .count();
        let start = settled(f, c, 0.0).unwrap_or(f64::INFINITY);
        let after_block = settled(f, c, *block_s).unwrap_or(f64::INFINITY) - block_s;
        settle.push(start.max(after_block));
        let from = start.max(block_s + after_block).min(END_S - 300.0);
        let ratio = f.rms_horizontal(from, END_S) / c.rms_horizontal(from, END_S);
        worst_ratio = worst_ratio.max(ratio);
        assert!(
            start.is_finite() && after_block.is_finite() && ratio < 3.0,
            "run {k} ({pos:.0} m off): settled {start} s, {after_block} s after the block, RMS ratio {ratio:.2}, resets {:?}",
            f.resets
        );
        let x = f.mean_nees(from, END_S);
        for i in 0..3 {
            nees[i] += x[i] / RUNS as f64;
        }
        beyond += f.beyond_3_sigma(from, END_S) / RUNS as f64;
    }
    settle.sort_by(f64::total_cmp);
    eprintln!(
        "fault Monte Carlo, {RUNS} runs: settling time median {:.0} s, 90% {:.0} s, worst {:.0} s; RMS after settling at most {worst_ratio:.2} times the clean run's; mean NEES after settling position {:.2}, velocity {:.2}, attitude {:.2}; share of seconds beyond 3 sigma {:.2}%",
        settle[settle.len() / 2],
        settle[settle.len() * 9 / 10],
        settle[settle.len() - 1],
        nees[0],
        nees[1],
        nees[2],
        100.0 * beyond
    );
    assert_eq!(nans, 0);
    // The time- and run-averaged NEES after settling inside the 99% band of 50 runs of 3 states
    // (docs/filter.md §8.5); the band is conservative for averages over time as well.
    let band = (
        sins_nav::filter::chi_square::chi_square_quantile(150.0, 0.005) / 50.0,
        sins_nav::filter::chi_square::chi_square_quantile(150.0, 0.995) / 50.0,
    );
    for (name, v) in ["position", "velocity", "attitude"].iter().zip(nees) {
        assert!(v > band.0 && v < band.1, "{name} NEES {v} outside {band:?}");
    }
    assert!(beyond < 0.01, "{beyond}");
    assert!(worst_ratio < 1.5, "{worst_ratio}");
}

/// A drive across the antimeridian (and fixes written as `lon + 360`): the same centimetres as
/// anywhere else, the output longitude in `[-180, 180)`.
#[test]
fn the_antimeridian_is_crossed_at_the_same_accuracy() {
    let at = |lon_deg: f64| {
        let mut profile = MotionProfile::vehicle_route(60.0, 540.0);
        profile.lon_rad = lon_deg * DEG;
        profile.heading_rad = 90.0 * DEG;
        Scenario::from_profile(&profile, 100.0)
    };
    let east = at(179.99);
    let home = at(116.0);
    let gnss = GnssPlan::standard();
    let config = matched_config();
    let none = FaultOptions::default();
    let end = 600.0;
    let home_run = run_with(&home, 3, config, &gnss, &Faults::default(), &none);
    let crossing = run_with(&east, 3, config, &gnss, &Faults::default(), &none);
    let plus_360 = run_with(
        &east,
        3,
        config,
        &gnss,
        &Faults {
            lon_plus_360: true,
            ..Default::default()
        },
        &none,
    );
    // The route passes 180° about 60 s after it starts moving (at up to 15 m/s).
    let crossed = east.samples.iter().any(|g| g.truth.lon_rad() < 0.0);
    assert!(crossed, "the route must cross the antimeridian");
    let (a, b, c) = (
        home_run.rms_horizontal(100.0, end),
        crossing.rms_horizontal(100.0, end),
        plus_360.rms_horizontal(100.0, end),
    );
    eprintln!(
        "RMS horizontal 100–600 s: at 116° E {a:.4} m, across 180° {b:.4} m, with lon + 360 fixes {c:.4} m"
    );
    assert!(crossing.resets.is_empty() && plus_360.resets.is_empty());
    assert!(crossing.statistics.rejected == 0 && plus_360.statistics.rejected == 0);
    assert!(
        (b - a).abs() < 0.2 * a && (c - b).abs() < 1e-9 * b.max(1e-3),
        "{a} {b} {c}"
    );
}

/// The non-holonomic constraint on a car whose IMU sits 5.35° yawed and 6.6° pitched: in the
/// IMU's axes it spoils the aided solution; in the vehicle's (given or estimated) it does not,
/// and it bounds an outage.
#[test]
fn the_non_holonomic_constraint_works_in_the_vehicle_axes() {
    let scenario = route();
    let mut gnss = GnssPlan::standard();
    gnss.outages = vec![(700.0, 820.0)];
    let config = matched_config();
    let mounting = VehicleMounting::from_degrees(0.0, -6.6, 5.35);
    let run = |nhc: Option<(Option<VehicleMounting>, f64, f64)>| {
        run_with(
            &scenario,
            5,
            config,
            &gnss,
            &Faults::default(),
            &FaultOptions {
                mounting: Some(mounting),
                nhc,
                zupt: None,
                smooth: false,
            },
        )
    };
    let without = run(None);
    let imu_axes = run(Some((None, 0.1, 0.1)));
    let vehicle_axes = run(Some((Some(mounting), 0.1, 0.1)));
    let aided = |r: &FaultRun| r.rms_horizontal(100.0, 700.0);
    let outage = |r: &FaultRun| r.rms_horizontal(700.0, 820.0);
    eprintln!(
        "NHC, IMU mounted (roll 0, pitch −6.6°, yaw 5.35°): aided RMS without {:.3} m, in the IMU's axes {:.3} m, in the vehicle's {:.3} m; 120 s outage RMS {:.2} / {:.2} / {:.2} m",
        aided(&without),
        aided(&imu_axes),
        aided(&vehicle_axes),
        outage(&without),
        outage(&imu_axes),
        outage(&vehicle_axes)
    );
    let nhc = |r: &FaultRun| *r.statistics.kind(StatisticKind::NonHolonomic);
    let (wrong, right) = (nhc(&imu_axes), nhc(&vehicle_axes));
    eprintln!(
        "NHC updates: in the IMU's axes {} applied, {} rejected (mean NIS {:.1}); in the vehicle's {} applied, {} rejected (mean NIS {:.2})",
        wrong.applied,
        wrong.rejected,
        wrong.mean_nis(),
        right.applied,
        right.rejected,
        right.mean_nis()
    );
    // In the IMU's axes the constraint contradicts the data (1.4 m/s of lateral velocity at
    // 15 m/s): the gate rejects most of it, and what passes is inconsistent.
    assert!(wrong.rejected > wrong.applied && wrong.mean_nis() > 4.0);
    // In the vehicle's axes it is consistent, and it bounds the outage.
    assert!(right.rejected * 100 < right.applied && right.mean_nis() < 3.0);
    assert!(aided(&vehicle_axes) < 1.2 * aided(&without));
    assert!(outage(&vehicle_axes) < 0.5 * outage(&without));
    // With a sigma the gate does not stop, the IMU's axes spoil the aided solution.
    let loose = run(Some((None, 2.0, 2.0)));
    eprintln!(
        "NHC in the IMU's axes with 2 m/s sigmas: aided RMS {:.3} m",
        aided(&loose)
    );
    assert!(aided(&loose) > 2.0 * aided(&without));
}

/// Zero-angular-rate updates at rest see a large gyro bias directly (the heading axis too,
/// which gravity does not level).
#[test]
fn zero_angular_rate_updates_estimate_a_large_gyro_bias_at_rest() {
    let scenario = Scenario::route(300.0, 0.0, 100.0);
    let mut gnss = GnssPlan::standard();
    gnss.noisy = true;
    let bias = Vector3::new(300.0, -500.0, 629.0) * DEG_PER_H;
    let mut config = matched_config();
    config.initial.gyro_bias_rfu = [1000.0 * DEG_PER_H; 3];
    config.imu.gyro_bias = ErrorProcess::RandomConstant;
    let mut rng = Rng::new(9);
    let mut imu = ImuTruth::draw(&mut rng);
    imu.gyro_bias = bias;
    imu.gyro_gm = (0.0, f64::INFINITY);
    let arw_per_sample = imu.arw / 0.01f64.sqrt();
    let r = run_faulty(
        &scenario,
        imu,
        config,
        &gnss,
        &Faults::default(),
        9,
        &FaultOptions {
            zupt: Some((0.01, arw_per_sample)),
            ..Default::default()
        },
    );
    let stats = r.statistics.kind(StatisticKind::ZeroAngularRate);
    let (est, sigma) = (
        r.estimate_end.gyro_bias_rfu_rad_s,
        r.sigma_end.gyro_bias_rfu_rad_s,
    );
    eprintln!(
        "ZARU over 300 s at rest: gyro bias {:?} °/h estimated {:?} ± {:?} °/h ({} updates, mean NIS {:.2})",
        (bias / DEG_PER_H).as_slice(),
        (est / DEG_PER_H).as_slice(),
        (sigma / DEG_PER_H).as_slice(),
        stats.applied,
        stats.mean_nis()
    );
    assert!(stats.applied >= 590 && stats.rejected == 0, "{stats:?}");
    for k in 0..3 {
        assert!((est[k] - bias[k]).abs() < 3.0 * sigma[k], "axis {k}");
        assert!(
            sigma[k] < 2.0 * DEG_PER_H,
            "axis {k}: sigma {}",
            sigma[k] / DEG_PER_H
        );
    }
}
