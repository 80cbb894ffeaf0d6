//! The `navigate` engine on a generated log in both conventions, and what it refuses.

use sins_io::{Convention, InitialConditions, ReplayOptions, replay, write_trajectory};
use sins_io::{parse_increments_csv, write_increments_csv};
use sins_model::earth::GravityModel;
use sins_model::{EnuRfu, IncrementSample, LocalLevel, NedFrd};
use sins_nav::{Algorithm, Earth, Error, MotionProfile, NavState, TrajectoryGenerator};

#[test]
fn replay_refuses_a_lost_state() {
    let init = InitialConditions {
        time_s: 0.0,
        lat_deg: 40.0,
        lon_deg: 116.0,
        h_m: 0.0,
        vel_mps: [0.0; 3],
        roll_deg: 0.0,
        pitch_deg: 0.0,
        heading_deg: 0.0,
    };
    let earth = Earth::wgs84();
    let lat = 40f64.to_radians();
    let w = earth.earth_rate_enu(lat) * 0.01;
    let f = nalgebra::Vector3::new(0.0, 0.0, earth.gravity_magnitude(lat, 0.0)) * 0.01;
    // Time stamps that jump by 1e6 s: not a gap the navigator bridges.
    let s: Vec<_> = (0..6i64)
        .map(|k| {
            let t = if k < 4 {
                k * 10_000_000
            } else {
                1_000_000_000_000_000 + k * 10_000_000
            };
            IncrementSample::new(t, 10_000_000, w, f, Default::default())
        })
        .collect();
    let opts = ReplayOptions {
        frame: Convention::Enu,
        gravity: GravityModel::Somigliana,
        hold_height: true,
        algorithm: Algorithm::TwoSample,
    };
    let err = replay(&s, &init, &opts).unwrap_err();
    assert!(
        matches!(err, sins_io::Error::Nav(Error::StateLost { time_ns, flags }) if time_ns == s[4].time_ns && flags.contains(sins_model::NavFlags::GAP_TOO_LONG)),
        "{err}"
    );
}

/// A generated drive written as a CSV in `C`'s body axes, replayed from files' contents.
fn replay_generated<C: LocalLevel>(
    frame: Convention,
    algorithm: Algorithm,
) -> (Vec<sins_io::TrajectoryRow>, Vec<NavState>) {
    let earth = Earth::wgs84();
    let profile = MotionProfile::vehicle_route(5.0, 120.0);
    let mut generator = TrajectoryGenerator::new(&profile, earth, 100.0).unwrap();
    let start = generator.initial_state();
    let generated: Vec<_> = generator.collect();
    // Row 0 is at the start time (its increment precedes the start and is not integrated).
    let mut samples = vec![IncrementSample::new(
        0,
        10_000_000,
        generated[0].imu.gyro,
        generated[0].imu.accel,
        Default::default(),
    )];
    samples.extend(generated.iter().map(|g| g.imu));
    let body: Vec<IncrementSample> = samples
        .iter()
        .map(|s| s.with_values(C::vector_from_enu(&s.gyro), C::vector_from_enu(&s.accel)))
        .collect();
    let mut csv = Vec::new();
    write_increments_csv(&mut csv, &body, false).unwrap();
    let read = parse_increments_csv(csv.as_slice(), "mem").unwrap();
    let v0 = *start.velocity::<C>().raw();
    let e = start.euler();
    let init = InitialConditions {
        time_s: 0.0,
        lat_deg: start.lat_rad().to_degrees(),
        lon_deg: start.lon_rad().to_degrees(),
        h_m: 0.0,
        vel_mps: v0.into(),
        roll_deg: e.roll_rad.to_degrees(),
        pitch_deg: e.pitch_rad.to_degrees(),
        heading_deg: e.heading_rad.to_degrees(),
    };
    let rows = replay(
        &read.samples,
        &init,
        &ReplayOptions {
            frame,
            gravity: GravityModel::Somigliana,
            hold_height: true,
            algorithm,
        },
    )
    .unwrap();
    assert_eq!((rows.bridged_gaps, rows.replaced_samples), (0, 0));
    (rows.rows, generated.iter().map(|g| g.truth).collect())
}

#[test]
fn navigate_engine_replays_a_log_in_both_conventions() {
    for algorithm in [Algorithm::TwoSample, Algorithm::OneSample] {
        let (ned, truth) = replay_generated::<NedFrd>(Convention::Ned, algorithm);
        let (enu, _) = replay_generated::<EnuRfu>(Convention::Enu, algorithm);
        assert_eq!(ned.len(), enu.len());
        for (a, b) in ned.iter().zip(&enu) {
            assert_eq!(
                a.state, b.state,
                "same data in either convention: same trajectory"
            );
        }
        let last = ned.last().unwrap();
        let t = truth.iter().find(|t| t.time_ns() == last.time_ns).unwrap();
        let e = sins_nav::NavErrors::between(&last.state, t, 120.0);
        assert!(
            e.horizontal_m() < 0.01,
            "{algorithm:?}: {} m",
            e.horizontal_m()
        );
        let mut out = Vec::new();
        write_trajectory(&mut out, &ned, Convention::Ned).unwrap();
        let text = String::from_utf8(out).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "time,lat_deg,lon_deg,h_m,v1_mps,v2_mps,v3_mps,roll_deg,pitch_deg,heading_deg"
        );
        let fields: Vec<f64> = lines
            .last()
            .unwrap()
            .split(',')
            .map(|f| f.parse().unwrap())
            .collect();
        assert_eq!(fields.len(), 10);
        assert!((0.0..360.0).contains(&fields[9]));
    }
    // A wrong initial time is refused.
    let init = InitialConditions {
        time_s: 5.0,
        lat_deg: 40.0,
        lon_deg: 116.0,
        h_m: 0.0,
        vel_mps: [0.0; 3],
        roll_deg: 0.0,
        pitch_deg: 0.0,
        heading_deg: 0.0,
    };
    let s: Vec<_> = (0..5)
        .map(|k| {
            IncrementSample::new(
                k * 10_000_000,
                10_000_000,
                Default::default(),
                Default::default(),
                Default::default(),
            )
        })
        .collect();
    let opts = ReplayOptions {
        frame: Convention::Enu,
        gravity: GravityModel::Somigliana,
        hold_height: false,
        algorithm: Algorithm::TwoSample,
    };
    assert!(matches!(
        replay(&s, &init, &opts),
        Err(sins_io::Error::Nav(Error::InvalidParameter {
            what: "initial time",
            ..
        }))
    ));
    assert!(matches!(
        replay(&s[..2], &init, &opts),
        Err(sins_io::Error::Nav(Error::TooFewSamples { .. }))
    ));
}
