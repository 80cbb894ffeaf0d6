//! The generator and the navigator agree (SPEC O8): a 3600 s vehicle route with turns and
//! accelerations, perfect increments, height held.

use sins_model::frames::Vector;
use sins_model::{EnuRfu, IncrementSample, LocalLevel, NedFrd};
use sins_nav::{
    Algorithm, Config, Earth, ErrorTrack, Mechanization, MotionProfile, Navigator, Strapdown,
    TrajectoryGenerator, VerticalChannel,
};

/// Navigates the SPEC vehicle route (300 s parked + 3600 s driving) at `rate_hz`; returns the
/// error track.
fn route_errors(rate_hz: f64, algorithm: Algorithm) -> ErrorTrack {
    let earth = Earth::wgs84();
    let profile = MotionProfile::spec_vehicle(300.0, 3600.0);
    let mut generator = TrajectoryGenerator::new(&profile, earth, rate_hz).unwrap();
    let start = generator.initial_state();
    let mut config = Config::at_rate(rate_hz);
    config.algorithm = algorithm;
    config.vertical = VerticalChannel::Hold { height_m: 0.0 };
    let mut nav = Strapdown::new(config, start).unwrap();
    let mut track = ErrorTrack::new(60.0);
    for s in generator {
        if nav.push(&s.imu).unwrap() {
            track.push(nav.state(), &s.truth, s.truth.time_ns as f64 * 1e-9);
        }
    }
    track
}

#[test]
fn perfect_imu_on_the_vehicle_route() {
    let mut previous = f64::INFINITY;
    for rate in [25.0, 50.0, 100.0, 200.0] {
        let track = route_errors(rate, Algorithm::TwoSample);
        let e = track.last;
        eprintln!(
            "O8 {rate:>5} Hz two-sample: horizontal {:.4} m (max {:.4} m), north {:.4} m, east {:.4} m",
            e.horizontal_m(),
            track.worst.horizontal_m(),
            e.north_m,
            e.east_m
        );
        assert!(
            track.worst.horizontal_m() < previous,
            "the error shrinks as the rate rises"
        );
        previous = track.worst.horizontal_m();
        if rate >= 100.0 {
            assert!(
                track.worst.horizontal_m() < 0.5,
                "{rate} Hz: {} m",
                track.worst.horizontal_m()
            );
        }
        // SPEC O8: below 10 m at any of these rates (the reference reaches 7 m at 50 Hz).
        assert!(track.worst.horizontal_m() < 10.0);
    }
    let one = route_errors(100.0, Algorithm::OneSample);
    eprintln!(
        "O8 100 Hz one-sample: horizontal {:.4} m (max {:.4} m)",
        one.last.horizontal_m(),
        one.worst.horizontal_m()
    );
    assert!(one.worst.horizontal_m() < 0.5);
}

#[test]
fn the_same_data_in_either_convention_give_the_same_trajectory() {
    let earth = Earth::wgs84();
    let profile = MotionProfile::spec_vehicle(10.0, 400.0);
    let mut generator = TrajectoryGenerator::new(&profile, earth, 100.0).unwrap();
    let start = generator.initial_state();
    let mut config = Config::at_rate(100.0);
    config.vertical = VerticalChannel::Free;
    let mut enu: Navigator<EnuRfu> = Navigator::new(Strapdown::new(config, start).unwrap());
    let mut ned: Navigator<NedFrd> = Navigator::new(Strapdown::new(config, start).unwrap());
    for s in generator {
        enu.push(&s.imu).unwrap();
        // The same sample in FRD body axes.
        let frd = s.imu.with_values(
            NedFrd::vector_from_enu(&s.imu.gyro),
            NedFrd::vector_from_enu(&s.imu.accel),
        );
        ned.push(&frd).unwrap();
    }
    let (a, b) = (enu.state(), ned.state());
    let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(1e-300);
    assert!(rel(a.lat_rad, b.lat_rad) < 1e-9 && rel(a.lon_rad, b.lon_rad) < 1e-9);
    assert!((a.vel_enu_mps - b.vel_enu_mps).norm() <= 1e-9 * a.vel_enu_mps.norm());
    // In fact the permutation is exact, so the two runs are identical.
    assert_eq!(a, b);
    // Typed outputs agree after conversion.
    let v_ned: Vector<sins_model::frames::Ned> = ned.velocity();
    assert_eq!(v_ned.to_enu().into_raw(), enu.velocity().into_raw());
    let e1 = enu.attitude().euler();
    let e2 = ned.attitude().euler();
    assert!((e1.heading_rad - e2.heading_rad).abs() < 1e-12);
}

#[test]
fn bad_samples_are_refused_and_leave_the_state_valid() {
    let start = sins_nav::NavState::from_euler::<EnuRfu>(
        0,
        0.7,
        2.0,
        0.0,
        Vector::zeros(),
        Default::default(),
    )
    .unwrap();
    let mut nav = Strapdown::new(Config::at_rate(100.0), start).unwrap();
    let f = nalgebra::Vector3::new(0.0, 0.0, 0.098);
    let ok = IncrementSample::new(
        10_000_000,
        10_000_000,
        nalgebra::Vector3::zeros(),
        f,
        Default::default(),
    );
    nav.push(&ok).unwrap();
    let before = *nav.state();
    let cases = [
        (
            IncrementSample::new(
                10_000_000,
                10_000_000,
                nalgebra::Vector3::zeros(),
                f,
                Default::default(),
            ),
            "repeat",
        ),
        (
            IncrementSample::new(
                5_000_000,
                10_000_000,
                nalgebra::Vector3::zeros(),
                f,
                Default::default(),
            ),
            "backwards",
        ),
        (
            IncrementSample::new(
                60_000_000,
                10_000_000,
                nalgebra::Vector3::zeros(),
                f,
                Default::default(),
            ),
            "gap",
        ),
        (
            IncrementSample::new(
                20_000_000,
                10_000_000,
                nalgebra::Vector3::new(f64::NAN, 0.0, 0.0),
                f,
                Default::default(),
            ),
            "nan",
        ),
    ];
    for (s, name) in cases {
        let err = nav.push(&s).unwrap_err();
        match (name, &err) {
            ("repeat" | "backwards", sins_nav::Error::NonIncreasingTime { .. }) => {}
            (
                "gap",
                sins_nav::Error::BadInterval {
                    interval_ns: 50_000_000,
                    nominal_ns: 10_000_000,
                },
            ) => {}
            (
                "nan",
                sins_nav::Error::NonFiniteIncrement {
                    time_ns: 20_000_000,
                },
            ) => {}
            _ => panic!("{name}: {err:?}"),
        }
        assert_eq!(*nav.state(), before, "{name}: state unchanged");
    }
    // And the navigator carries on.
    let next = IncrementSample::new(
        20_000_000,
        10_000_000,
        nalgebra::Vector3::zeros(),
        f,
        Default::default(),
    );
    assert!(nav.push(&next).unwrap());
}
