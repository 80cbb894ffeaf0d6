//! Gaps and bad samples never wedge the navigator: dropped samples (1, 10, 100), a NaN sample and
//! an absurd one on the docs/experiment.md §6.4 vehicle route, in both algorithms, against the same run with every
//! sample; and each flag of the policy on its own.

use nalgebra::Vector3;
use sins_model::frames::{Rfu, Vector};
use sins_model::{BodySample, EnuRfu, IncrementSample, Mechanization, NavFlags, NavStep};
use sins_nav::{
    Algorithm, Config, Earth, GeneratedSample, MotionProfile, NavErrors, NavState, Strapdown,
    TrajectoryGenerator, VerticalChannel,
};

const RATE_HZ: f64 = 100.0;

fn route() -> (NavState, Vec<GeneratedSample>) {
    let profile = MotionProfile::vehicle_route(300.0, 3600.0);
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), RATE_HZ).unwrap();
    (generator.initial_state(), generator.collect())
}

fn navigator(start: NavState, algorithm: Algorithm) -> Strapdown {
    let mut config = Config::at_rate(RATE_HZ);
    config.algorithm = algorithm;
    config.vertical = VerticalChannel::Hold { height_m: 0.0 };
    Strapdown::new(config, start).unwrap()
}

/// Navigates the route with `edit` applied to each sample (`None` drops it); returns the final
/// error against the truth and every step that was not clean.
fn run(
    start: NavState,
    samples: &[GeneratedSample],
    algorithm: Algorithm,
    edit: impl Fn(usize, &IncrementSample) -> Option<IncrementSample>,
) -> (NavErrors, Vec<(usize, NavStep)>) {
    let mut nav = navigator(start, algorithm);
    let mut flagged = Vec::new();
    for (k, g) in samples.iter().enumerate() {
        if let Some(s) = edit(k, &g.imu) {
            let step = nav.push(&BodySample::<Rfu>::new(s));
            if !step.is_clean() {
                flagged.push((k, step));
            }
        }
    }
    let truth = samples.last().unwrap().truth;
    // The last sample may be the first of a pair: compare at the navigator's time.
    let truth = samples
        .iter()
        .rev()
        .find(|g| g.truth.time_ns() == nav.state().time_ns())
        .map_or(truth, |g| g.truth);
    (NavErrors::between(nav.state(), &truth, 3900.0), flagged)
}

#[test]
fn dropped_and_bad_samples_on_the_3600_s_route() {
    let (start, samples) = route();
    // The first turn: 300 s parked, 32 s accelerating, 570 s straight, then 32 s turning.
    let in_turn = (910.0 * RATE_HZ) as usize;
    let cruising = (2000.0 * RATE_HZ) as usize;
    let accelerating = (310.0 * RATE_HZ) as usize;
    for algorithm in [Algorithm::TwoSample, Algorithm::OneSample] {
        let (clean, flagged) = run(start, &samples, algorithm, |_, s| Some(*s));
        assert!(flagged.is_empty());
        eprintln!(
            "{algorithm:?}: every sample: horizontal error {:.4} m after 3600 s",
            clean.horizontal_m()
        );
        let cases: [(&str, usize, usize, f64); 6] = [
            ("1 dropped, turning", in_turn, 1, 0.005),
            ("1 dropped, accelerating", accelerating, 1, 0.005),
            ("10 dropped, turning", in_turn, 10, 0.05),
            ("10 dropped, cruising", cruising, 10, 0.005),
            ("100 dropped, cruising", cruising, 100, 0.005),
            ("100 dropped, turning", in_turn, 100, 0.5),
        ];
        for (name, first, count, limit_m) in cases {
            let (e, flagged) = run(start, &samples, algorithm, |k, s| {
                (!(first..first + count).contains(&k)).then_some(*s)
            });
            let added = (e.north_m - clean.north_m).hypot(e.east_m - clean.east_m);
            eprintln!(
                "{algorithm:?}: {name}: the gap adds {added:.4} m of horizontal error after 3600 s"
            );
            // One step reports the bridged gap; every later sample is clean (no wedge).
            assert_eq!(flagged.len(), 1, "{name}: {flagged:?}");
            let (k, step) = flagged[0];
            assert_eq!(k, first + count);
            assert_eq!(step.flags, NavFlags::GAP_BRIDGED);
            assert_eq!(step.bridged_ns, count as i64 * 10_000_000);
            assert!(added < limit_m, "{name}: {added} m");
        }
        // A NaN sample and an absurd one are replaced by held rates; the rest is clean.
        for (name, bad) in [
            ("NaN", Vector3::new(f64::NAN, 0.0, 0.0)),
            ("1e308", Vector3::new(1e308, 0.0, 0.0)),
        ] {
            let (e, flagged) = run(start, &samples, algorithm, |k, s| {
                Some(if k == in_turn {
                    s.with_values(bad, s.accel)
                } else {
                    *s
                })
            });
            let added = (e.north_m - clean.north_m).hypot(e.east_m - clean.east_m);
            eprintln!("{algorithm:?}: a {name} sample in the turn adds {added:.4} m");
            assert_eq!(flagged.len(), 1, "{name}: {flagged:?}");
            assert!(flagged[0].1.flags.contains(NavFlags::SAMPLE_REPLACED));
            assert!(added < 0.005, "{name}: {added} m");
        }
    }
}

fn rest_sample(k: i64, interval_ns: i64) -> IncrementSample {
    let earth = Earth::wgs84();
    let lat = 0.7;
    let dt = interval_ns as f64 * 1e-9;
    IncrementSample::new(
        k * 10_000_000,
        interval_ns,
        earth.earth_rate_enu(lat) * dt,
        Vector3::new(0.0, 0.0, earth.gravity_magnitude(lat, 0.0)) * dt,
        Default::default(),
    )
}

fn at_rest(lat: f64) -> NavState {
    NavState::from_euler::<EnuRfu>(0, lat, 2.0, 0.0, Vector::zeros(), Default::default()).unwrap()
}

fn push(nav: &mut Strapdown, s: IncrementSample) -> NavStep {
    nav.push(&BodySample::<Rfu>::new(s))
}

#[test]
fn each_flag_of_the_policy() {
    for algorithm in [Algorithm::TwoSample, Algorithm::OneSample] {
        let mut nav = navigator(at_rest(0.7), algorithm);
        assert!(push(&mut nav, rest_sample(1, 10_000_000)).is_clean());
        assert!(push(&mut nav, rest_sample(2, 10_000_000)).is_clean());
        let before = *nav.state();
        // A repeated or earlier time stamp: rejected, nothing changes, the next sample is fine.
        for k in [2, 1] {
            let step = push(&mut nav, rest_sample(k, 10_000_000));
            assert_eq!(step.flags, NavFlags::TIME_NOT_INCREASING);
            assert!(!step.advanced && step.flags.is_rejected());
            assert_eq!(*nav.state(), before);
        }
        assert!(push(&mut nav, rest_sample(3, 10_000_000)).is_clean());
        // A zero interval field: the sample is judged by the time stamps.
        let mut s = rest_sample(4, 10_000_000);
        s.interval_ns = 0;
        let step = push(&mut nav, s);
        assert_eq!(step.flags, NavFlags::BAD_INTERVAL);
        // A gap of 5 samples, bridged; then clean again.
        let step = push(&mut nav, rest_sample(10, 10_000_000));
        assert_eq!(step.flags, NavFlags::GAP_BRIDGED);
        assert_eq!(step.bridged_ns, 50_000_000);
        assert!(push(&mut nav, rest_sample(11, 10_000_000)).is_clean());
        // Absurd and non-finite increments: replaced.
        let s = rest_sample(12, 10_000_000);
        let step = push(
            &mut nav,
            s.with_values(Vector3::new(1e308, 0.0, 0.0), s.accel),
        );
        assert_eq!(
            step.flags,
            NavFlags::ABSURD_SAMPLE | NavFlags::SAMPLE_REPLACED
        );
        assert_eq!(step.bridged_ns, 10_000_000);
        let s = rest_sample(13, 10_000_000);
        let step = push(
            &mut nav,
            s.with_values(s.gyro, Vector3::repeat(f64::INFINITY)),
        );
        assert_eq!(
            step.flags,
            NavFlags::NON_FINITE_SAMPLE | NavFlags::SAMPLE_REPLACED
        );
        // A time jump of a million seconds is not bridged: the time base restarts, flagged.
        let step = push(&mut nav, rest_sample(100_000_000_014, 10_000_000));
        assert_eq!(step.flags, NavFlags::GAP_TOO_LONG);
        assert!(step.flags.state_lost());
        assert!(push(&mut nav, rest_sample(100_000_000_015, 10_000_000)).is_clean());
        assert!(push(&mut nav, rest_sample(100_000_000_016, 10_000_000)).is_clean());
        // Through all of it the state stayed at rest.
        let s = nav.state();
        assert!(s.ground_speed_mps() < 1e-6, "{algorithm:?}: {s:?}");
        assert!((s.lat_rad() - 0.7).abs() < 1e-12);
    }
}

#[test]
fn the_poles_are_refused_not_crossed() {
    use sins_nav::{Error, MAX_LATITUDE_RAD};
    // Starting at 89.99999999°: refused instead of reading 1.8 km/s after a minute.
    let err = NavState::from_euler::<EnuRfu>(
        0,
        89.999_999_99f64.to_radians(),
        0.0,
        0.0,
        Vector::zeros(),
        Default::default(),
    )
    .unwrap_err();
    assert!(matches!(
        err,
        Error::InvalidParameter {
            what: "latitude",
            ..
        }
    ));
    // Just inside the limit a parked IMU stays parked for 60 s.
    let lat = MAX_LATITUDE_RAD - 1e-6;
    let earth = Earth::wgs84();
    let mut nav = navigator(at_rest(lat), Algorithm::TwoSample);
    let (w, f) = (
        earth.earth_rate_enu(lat) * 0.01,
        Vector3::new(0.0, 0.0, earth.gravity_magnitude(lat, 0.0)) * 0.01,
    );
    for k in 1..=6000 {
        let step = push(
            &mut nav,
            IncrementSample::new(k * 10_000_000, 10_000_000, w, f, Default::default()),
        );
        assert!(step.is_clean());
    }
    assert!(nav.state().ground_speed_mps() < 1e-6, "{:?}", nav.state());
    // Driving north across the limit: the update that would cross it is refused.
    let start = NavState::from_euler::<EnuRfu>(
        0,
        MAX_LATITUDE_RAD - 2e-7,
        0.0,
        0.0,
        Vector::new(0.0, 100.0, 0.0),
        Default::default(),
    )
    .unwrap();
    let mut nav = navigator(start, Algorithm::OneSample);
    let mut refused = false;
    for k in 1..=200 {
        // Specific force of gravity only: the vehicle coasts north at 100 m/s.
        let step = push(
            &mut nav,
            IncrementSample::new(k * 10_000_000, 10_000_000, w, f, Default::default()),
        );
        if step.flags.contains(NavFlags::STATE_INVALID) {
            refused = true;
            assert!(step.flags.state_lost() && !step.advanced);
        }
        assert!(nav.state().lat_rad() <= MAX_LATITUDE_RAD);
    }
    assert!(refused, "the limit was reached and refused");
}
