//! The GNSS-to-IMU time offset (docs/filter.md §8.21): a fixed offset moves every fix exactly;
//! the estimated offset is unobservable at rest (its sigma stays at the prior), observable in
//! motion (it converges to the truth within its sigma), and removes the position error an
//! unmodelled offset leaves; the smoother carries it; bad settings are refused.

mod sim;

use sim::*;
use sins_model::frames::Rfu;
use sins_model::{BodySample, Mechanization};
use sins_nav::filter::{FilterConfig, GnssIns, StateBlock, navigation_error};
use sins_nav::{Config, Error};

/// The true offset: a fix tagged `t` is valid at IMU time `t + TRUE_OFFSET_S`.
const TRUE_OFFSET_S: f64 = 0.1;
const TRUE_OFFSET_NS: i64 = 100_000_000;

struct Outcome {
    /// (time s, estimate s, sigma s) at every fix.
    track: Vec<(f64, f64, f64)>,
    /// RMS horizontal position error from a minute into the drive \[m\].
    rms_horizontal_m: f64,
    /// RMS ground speed over the same fixes \[m/s\].
    rms_speed_mps: f64,
    rejected: u64,
    filter: GnssIns,
}

/// The route (60 s parked, then 600 s of driving with turns) at 100 Hz with 1 Hz fixes whose
/// tags lag their validity by [`TRUE_OFFSET_S`].
fn drive(config: FilterConfig, smooth: bool) -> Outcome {
    drive_with(config, smooth, &GnssPlan::standard())
}

fn drive_with(config: FilterConfig, smooth: bool, gnss: &GnssPlan) -> Outcome {
    let scenario = Scenario::route(60.0, 600.0, 100.0);
    let mut filter = GnssIns::new(Config::at_rate(100.0), scenario.start, config).unwrap();
    if smooth {
        filter.enable_smoothing(2000).unwrap();
    }
    let mut rng = Rng::new(21);
    let mut sim = ImuSimulator::new(ImuTruth::draw(&mut Rng::new(22)), 22);
    let (mut track, mut sum2, mut speed2, mut n) = (Vec::new(), 0.0, 0.0, 0usize);
    for g in &scenario.samples {
        filter.push(&BodySample::<Rfu>::new(sim.corrupt(&g.imu)));
        let now = filter.state().time_ns();
        if now % 1_000_000_000 == 0 && now == g.imu.time_ns {
            let rate = g.imu.gyro / g.imu.interval_s();
            let mut fix = gnss.fix(&g.truth, &rate, &mut rng);
            fix.time_ns -= TRUE_OFFSET_NS;
            filter.push_gnss(&fix).unwrap();
            track.push((
                now as f64 * 1e-9,
                filter.gnss_time_offset_s(),
                filter.gnss_time_offset_sigma_s(),
            ));
            if now > 120_000_000_000 {
                let (dr, _, _) = navigation_error(filter.state(), &g.truth);
                sum2 += dr.x.powi(2) + dr.y.powi(2);
                speed2 += g.truth.ground_speed_mps().powi(2);
                n += 1;
            }
        }
    }
    Outcome {
        track,
        rms_horizontal_m: (sum2 / n as f64).sqrt(),
        rms_speed_mps: (speed2 / n as f64).sqrt(),
        rejected: filter.statistics().kinds.iter().map(|k| k.rejected).sum(),
        filter,
    }
}

fn estimating(prior_s: f64) -> FilterConfig {
    let mut config = matched_config();
    config.states = config.states.with(StateBlock::TimeOffset, true);
    config.initial.time_offset_s = prior_s;
    config
}

#[test]
fn the_offset_is_unobservable_at_rest_and_observable_in_motion() {
    let prior = 0.2;
    let out = drive(estimating(prior), false);
    let at = |t: f64| *out.track.iter().find(|e| e.0 >= t).unwrap();
    let parked = at(59.0);
    let (_, end, sigma) = *out.track.last().unwrap();
    eprintln!(
        "time offset: truth {TRUE_OFFSET_S} s; parked at 59 s: estimate {:.4} s ± {:.4} s; \
         after 10 s of driving {:.4} ± {:.4} s; end {end:.5} ± {sigma:.5} s; RMS horizontal {:.3} m, {} rejected",
        parked.1,
        parked.2,
        at(70.0).1,
        at(70.0).2,
        out.rms_horizontal_m,
        out.rejected,
    );
    // At rest the fix does not depend on when it was taken: nothing is learned, to the bit
    // (the offset's column is left out, and it has no dynamics and no noise).
    assert_eq!((parked.1, parked.2), (0.0, prior), "{parked:?}");
    // In motion it is: the estimate converges to the truth within three sigma, the sigma to
    // milliseconds. Not to a fraction of one: on a straight road at constant speed the offset
    // is an along-track shift no different from a position error; speed changes and turns
    // separate the two.
    assert!((end - TRUE_OFFSET_S).abs() < 3.0 * sigma, "{end} ± {sigma}");
    assert!(sigma < 0.05 * prior, "{sigma}");
    assert!(at(70.0).2 < 0.5 * prior);
}

#[test]
fn gnss_velocity_observes_the_offset_through_the_acceleration() {
    let mut gnss = GnssPlan::standard();
    gnss.velocity_sigma_ned = Some([0.02, 0.02, 0.04]);
    let with_velocity = drive_with(estimating(0.2), false, &gnss);
    let position_only = drive(estimating(0.2), false);
    let (_, end, sigma) = *with_velocity.track.last().unwrap();
    eprintln!(
        "with GNSS velocity: offset {end:.5} ± {sigma:.5} s (position only ± {:.5} s), RMS horizontal {:.3} m, {} rejected",
        position_only.track.last().unwrap().2,
        with_velocity.rms_horizontal_m,
        with_velocity.rejected
    );
    assert!((end - TRUE_OFFSET_S).abs() < 3.0 * sigma, "{end} ± {sigma}");
    assert!(sigma < position_only.track.last().unwrap().2);
    assert_eq!(with_velocity.rejected, 0);
}

#[test]
fn an_estimated_offset_removes_the_error_an_ignored_one_leaves() {
    let ignored = drive(matched_config(), false);
    let estimated = drive(estimating(0.2), false);
    let mut known = matched_config();
    known.gnss_time.offset_s = TRUE_OFFSET_S;
    let known = drive(known, false);
    eprintln!(
        "RMS horizontal error with a 0.1 s offset: ignored {:.3} m ({} rejected), estimated {:.3} m ({}), \
         given {:.3} m ({})",
        ignored.rms_horizontal_m,
        ignored.rejected,
        estimated.rms_horizontal_m,
        estimated.rejected,
        known.rms_horizontal_m,
        known.rejected
    );
    // Ignored, the fixes are 0.1 s of travel (about 1 m) off: the solution follows them.
    assert!(ignored.rms_horizontal_m > 0.3);
    // Estimated, it is the solution with the offset given exactly plus at most the along-track
    // shift the estimate's own 3σ leaves at the run's RMS speed.
    let sigma = estimated.filter.gnss_time_offset_sigma_s();
    let bound = known
        .rms_horizontal_m
        .hypot(3.0 * sigma * estimated.rms_speed_mps);
    eprintln!(
        "bound {bound:.3} m (offset sigma {sigma:.4} s, RMS speed {:.1} m/s)",
        estimated.rms_speed_mps
    );
    assert!(estimated.rms_horizontal_m < bound);
    assert!(estimated.rms_horizontal_m < 0.05 * ignored.rms_horizontal_m);
    assert_eq!(known.filter.gnss_time_offset_sigma_s(), 0.0);
    assert_eq!(known.filter.gnss_time_offset_s(), TRUE_OFFSET_S);
}

#[test]
fn a_fixed_offset_moves_each_fix_to_its_validity_time() {
    let scenario = Scenario::route(5.0, 5.0, 100.0);
    let mut config = matched_config();
    config.gnss_time.offset_s = TRUE_OFFSET_S;
    let mut filter = GnssIns::new(Config::at_rate(100.0), scenario.start, config).unwrap();
    let mut rng = Rng::new(3);
    for g in &scenario.samples[..400] {
        filter.push(&BodySample::<Rfu>::new(g.imu));
    }
    let g = &scenario.samples[299];
    let mut fix = GnssPlan::standard().fix(&g.truth, &nalgebra::Vector3::zeros(), &mut rng);
    fix.time_ns -= TRUE_OFFSET_NS;
    let report = filter.push_gnss(&fix).unwrap();
    assert_eq!(report.time_ns, g.truth.time_ns());
    assert!(report.accepted);
    // A fix whose moved time is ahead of the filter is held, not refused.
    let ahead = sins_nav::filter::GnssEpoch {
        time_ns: filter.state().time_ns() - TRUE_OFFSET_NS + 10_000_000,
        ..fix
    };
    assert!(filter.push_gnss(&ahead).unwrap().held);
}

#[test]
fn the_smoother_carries_the_offset() {
    let mut out = drive(estimating(0.2), true);
    let run = out.filter.take_smoother_log().unwrap().smooth().unwrap();
    let epochs = run.epochs();
    let first_moving = epochs.iter().find(|e| e.time_ns >= 70_000_000_000).unwrap();
    let last = epochs.last().unwrap();
    eprintln!(
        "smoothed offset at 70 s: {:.5} ± {:.5} s (forward then {:.5} ± {:.5} s); at the end {:.5} ± {:.5} s",
        first_moving.gnss_time_offset_s,
        first_moving.gnss_time_offset_sigma_s,
        out.track[70].1,
        out.track[70].2,
        last.gnss_time_offset_s,
        last.gnss_time_offset_sigma_s
    );
    // A constant: the smoothed value early in the drive knows what the end knows.
    assert!(first_moving.gnss_time_offset_sigma_s < 1.01 * last.gnss_time_offset_sigma_s);
    assert!(
        (first_moving.gnss_time_offset_s - TRUE_OFFSET_S).abs()
            < 3.0 * first_moving.gnss_time_offset_sigma_s
    );
}

#[test]
fn bad_offset_settings_are_refused() {
    let scenario = Scenario::route(1.0, 0.0, 100.0);
    for (edit, what) in [
        (
            (|c: &mut FilterConfig| c.gnss_time.offset_s = f64::NAN) as fn(&mut FilterConfig),
            "GNSS time offset",
        ),
        (|c| c.gnss_time.offset_s = -11.0, "GNSS time offset"),
        (
            |c| c.gnss_time.random_walk_s_per_sqrt_s = -1.0,
            "GNSS time-offset random walk",
        ),
        (
            |c| c.gnss_time.random_walk_s_per_sqrt_s = 2.0,
            "GNSS time-offset random walk",
        ),
        (
            |c| {
                c.states = c.states.with(StateBlock::TimeOffset, true);
                c.initial.time_offset_s = 0.0;
            },
            "initial time-offset sigma",
        ),
        (
            |c| {
                c.states = c.states.with(StateBlock::TimeOffset, true);
                c.initial.time_offset_s = 20.0;
            },
            "initial time-offset sigma",
        ),
    ] {
        let mut config = matched_config();
        edit(&mut config);
        match GnssIns::new(Config::at_rate(100.0), scenario.start, config) {
            Err(Error::InvalidParameter { what: w, .. }) => assert_eq!(w, what),
            other => panic!("{what}: {other:?}"),
        }
    }
}
