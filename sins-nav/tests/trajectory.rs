//! The generator and the navigator agree (docs/navigation.md §4.9 O8): a 3600 s vehicle route with turns and
//! accelerations, perfect increments, height held.

use sins_model::frames::{Rfu, Vector};
use sins_model::{BodySample, EnuRfu, Mechanization, NedFrd};
use sins_nav::{
    Algorithm, Config, Earth, ErrorTrack, MotionProfile, Navigator, Strapdown, TrajectoryGenerator,
    VerticalChannel,
};

/// Navigates the docs/experiment.md §6.4 vehicle route (300 s parked + 3600 s driving) at `rate_hz`; returns the
/// error track.
fn route_errors(rate_hz: f64, algorithm: Algorithm) -> ErrorTrack {
    let earth = Earth::wgs84();
    let profile = MotionProfile::vehicle_route(300.0, 3600.0);
    let mut generator = TrajectoryGenerator::new(&profile, earth, rate_hz).unwrap();
    let start = generator.initial_state();
    let mut config = Config::at_rate(rate_hz);
    config.algorithm = algorithm;
    config.vertical = VerticalChannel::Hold { height_m: 0.0 };
    let mut nav = Strapdown::new(config, start).unwrap();
    let mut track = ErrorTrack::new(60.0);
    for s in generator {
        let step = nav.push(&BodySample::<Rfu>::new(s.imu));
        assert!(step.is_clean());
        if step.advanced {
            track.push(nav.state(), &s.truth, s.truth.time_ns() as f64 * 1e-9);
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
        // docs/navigation.md §4.9 O8: below 10 m at any of these rates (the reference reaches 7 m at 50 Hz).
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
    let profile = MotionProfile::vehicle_route(10.0, 400.0);
    let mut generator = TrajectoryGenerator::new(&profile, earth, 100.0).unwrap();
    let start = generator.initial_state();
    let mut config = Config::at_rate(100.0);
    config.vertical = VerticalChannel::Free;
    let mut enu: Navigator<EnuRfu> = Navigator::new(Strapdown::new(config, start).unwrap());
    let mut ned: Navigator<NedFrd> = Navigator::new(Strapdown::new(config, start).unwrap());
    for s in generator {
        let rfu = BodySample::<Rfu>::new(s.imu);
        assert!(enu.push(&rfu).is_clean());
        // The same sample in FRD body axes (the exact conversion).
        assert!(ned.push(&rfu.to_frd()).is_clean());
    }
    let (a, b) = (enu.state(), ned.state());
    let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(1e-300);
    assert!(rel(a.lat_rad(), b.lat_rad()) < 1e-9 && rel(a.lon_rad(), b.lon_rad()) < 1e-9);
    // In fact the permutation is exact, so the two runs are identical.
    assert_eq!(a, b);
    // Typed outputs agree after conversion.
    let v_ned: Vector<sins_model::frames::Ned> = ned.velocity();
    assert_eq!(v_ned.to_enu().into_raw(), enu.velocity().into_raw());
    let e1 = enu.attitude().euler();
    let e2 = ned.attitude().euler();
    assert!((e1.heading_rad - e2.heading_rad).abs() < 1e-12);
}
