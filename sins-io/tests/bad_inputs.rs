//! The library entry points of the command lines under bad input: an impossible latitude, NaN
//! attitude angles, a bad initial-conditions file, and the CSV round trip (the command lines
//! themselves are tested in `sins-cli`).

use sins_io::InitialConditions;
use sins_io::write_increments_csv;
use sins_nav::{Earth, Error, MotionProfile, TrajectoryGenerator, coarse_inertial};

#[test]
fn alignment_at_an_impossible_latitude_is_refused() {
    let mut generator =
        TrajectoryGenerator::new(&MotionProfile::parked(100.0), Earth::wgs84(), 100.0).unwrap();
    let _ = generator.initial_state();
    let samples: Vec<_> = generator.map(|g| g.imu).collect();
    for lat in [f64::NAN, 2.0, f64::INFINITY] {
        let err = coarse_inertial(&samples, lat, 0.0, &Earth::wgs84()).unwrap_err();
        assert!(
            matches!(
                err,
                Error::InvalidParameter {
                    what: "latitude",
                    ..
                }
            ),
            "{lat}: {err}"
        );
    }
    // NaN attitude angles are refused.
    for e in [
        sins_model::EulerAngles::new(f64::NAN, 0.0, 0.0),
        sins_model::EulerAngles::new(0.0, 0.0, f64::INFINITY),
    ] {
        assert!(matches!(
            sins_nav::NavState::from_euler::<sins_model::EnuRfu>(
                0,
                0.7,
                2.0,
                0.0,
                sins_model::frames::Vector::zeros(),
                e
            ),
            Err(Error::InvalidParameter { .. })
        ));
    }
    // The initial-conditions reader names the file on a bad value.
    let err = InitialConditions::from_json("{\"time_s\": \"x\"}", "INIT.json").unwrap_err();
    assert!(err.to_string().starts_with("INIT.json:1:"), "{err}");
    // A CSV made of the generator's samples round-trips to the same bits.
    let mut csv = Vec::new();
    write_increments_csv(&mut csv, &samples, false).unwrap();
    let back = sins_io::parse_increments_csv(csv.as_slice(), "mem").unwrap();
    for (a, b) in samples.iter().zip(&back.samples).skip(1) {
        assert_eq!(a.gyro, b.gyro);
        assert_eq!(a.accel, b.accel);
    }
}
