//! The KF-GINS IMU text and the rates CSV (docs/navigation.md §4.11): exact round trips, the
//! trapezoid against rates linear in time, and hostile files refused with the line and field.

use sins_io::{CsvGaps, Error, parse_kf_gins_imu, parse_rates_dps_g};
use sins_model::units::{DEG, STANDARD_GRAVITY};

#[test]
fn kf_gins_rows_are_the_increments_they_say() {
    let text = "# time dtheta dv\n\
        456300.000 1e-5 -2e-5 3e-5 0.01 -0.02 -0.098\n\
        456300.005 1.5e-5 -2e-5 3e-5 0.011 -0.02 -0.098\n\n\
        456300.010 1.25e-5 -2e-5 3e-5 0.012 -0.02 -0.098\n";
    let s = parse_kf_gins_imu(text.as_bytes(), "k.txt", CsvGaps::Refuse)
        .unwrap()
        .samples;
    assert_eq!(s.len(), 3);
    assert_eq!(s[1].time_ns, 456_300_005_000_000);
    assert_eq!(s[1].interval_ns, 5_000_000);
    // The first row's interval is the next step (its increment is not integrated).
    assert_eq!(s[0].interval_ns, 5_000_000);
    assert_eq!(s[2].gyro.x, 1.25e-5);
    assert_eq!(s[2].accel.z, -0.098);
}

#[test]
fn the_trapezoid_is_exact_for_rates_linear_in_time() {
    // ω(t) = 2 + 4 t °/s about x, f(t) = 1 − t/2 g along z; steps of 10 ms, then one of 14 ms
    // (irregular: the row's own step).
    let times = [0.0, 0.01, 0.02, 0.034, 0.044, 0.054];
    let mut text =
        String::from("time,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_g,accel_y_g,accel_z_g\n");
    for t in times {
        text += &format!("{t},{},0,0,0,0,{}\n", 2.0 + 4.0 * t, 1.0 - 0.5 * t);
    }
    let s = parse_rates_dps_g(text.as_bytes(), "r.csv", CsvGaps::Accept)
        .unwrap()
        .samples;
    for k in 1..times.len() {
        let (a, b) = (times[k - 1], times[k]);
        let angle = (2.0 * (b - a) + 2.0 * (b * b - a * a)) * DEG;
        let dv = ((b - a) - 0.25 * (b * b - a * a)) * STANDARD_GRAVITY;
        assert!((s[k].gyro.x - angle).abs() <= 1e-15 * angle.abs(), "{k}");
        assert!((s[k].accel.z - dv).abs() <= 1e-14 * dv.abs(), "{k}");
        assert_eq!(s[k].interval_ns, ((b - a) * 1e9).round() as i64);
    }
}

#[test]
fn hostile_imu_text_is_refused_with_the_line_and_the_field() {
    let kf = |t: &str| parse_kf_gins_imu(t.as_bytes(), "k.txt", CsvGaps::Refuse).unwrap_err();
    let rates = |t: &str| parse_rates_dps_g(t.as_bytes(), "r.csv", CsvGaps::Refuse).unwrap_err();
    let header = "time,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_g,accel_y_g,accel_z_g\n";
    let cases: Vec<(Error, usize, Option<&str>, &str)> = vec![
        (
            kf("1 0 0 0 0 0\n2 0 0 0 0 0 0\n"),
            1,
            None,
            "6 fields, expected 7",
        ),
        (
            kf("1 0 0 0 0 0 0\n2 0 x 0 0 0 0\n"),
            2,
            Some("dtheta_y"),
            "not a number",
        ),
        (
            kf("1 0 0 0 0 0 0\n2 0 0 0 0 0 inf\n"),
            2,
            Some("dv_z"),
            "not finite",
        ),
        (
            kf("1 0 0 0 0 0 0\nt 0 0 0 0 0 0\n"),
            2,
            Some("time"),
            "not a time",
        ),
        (
            kf("2 0 0 0 0 0 0\n1 0 0 0 0 0 0\n"),
            2,
            None,
            "does not increase",
        ),
        (rates("time,gx\n"), 1, None, "expected `time,gyro_x_dps"),
        (
            rates(&format!("{header}0,0,0,0,0,0,1\n0.01,0,0,NaN,0,0,1\n")),
            3,
            Some("gyro_z_dps"),
            "not finite",
        ),
        (
            rates(&format!("{header}0,0,0,0,0,0,1\n0,0,0,0,0,0,1\n")),
            3,
            None,
            "does not increase",
        ),
        (rates(""), 1, None, "empty"),
    ];
    for (e, line, field, says) in cases {
        let (l, f) = match &e {
            Error::Parse { line, field, .. } => (*line, field.clone()),
            Error::NonIncreasingTime { line, .. } => (*line, None),
            other => panic!("{other:?}"),
        };
        assert_eq!((l, f.as_deref()), (line, field), "{e}");
        assert!(e.to_string().contains(says), "`{e}` lacks `{says}`");
    }
    assert!(matches!(kf("1 0 0 0 0 0 0\n"), Error::TooShort { .. }));
    // The time-step policy, at the file's own line (a comment and a blank line before it).
    let gap = "# c\n1 0 0 0 0 0 0\n\n1.01 0 0 0 0 0 0\n1.02 0 0 0 0 0 0\n1.03 0 0 0 0 0 0\n1.07 0 0 0 0 0 0\n1.08 0 0 0 0 0 0\n";
    let e = kf(gap);
    assert!(matches!(e, Error::Parse { line: 7, .. }), "{e}");
    let accepted = parse_kf_gins_imu(gap.as_bytes(), "k.txt", CsvGaps::Accept).unwrap();
    assert_eq!(accepted.irregularities.len(), 1);
    assert_eq!(accepted.irregularities[0].line, 7);
    assert!(matches!(
        rates(&format!("{header}0,0,0,0,0,0,1\n")),
        Error::TooShort { .. }
    ));
}

#[test]
fn after_an_accepted_gap_a_rate_row_covers_its_last_nominal_interval() {
    // 10 ms steps with two rows missing before 0.05 s: the row at 0.05 s integrates
    // [0.04, 0.05] on the line between the rates at 0.02 s and 0.05 s (the navigator bridges the
    // rest); ω(t) = 2 + 4 t °/s.
    let mut text =
        String::from("time,gyro_x_dps,gyro_y_dps,gyro_z_dps,accel_x_g,accel_y_g,accel_z_g\n");
    for t in [0.0, 0.01, 0.02, 0.05, 0.06] {
        text += &format!("{t},{},0,0,0,0,1\n", 2.0 + 4.0 * t);
    }
    let refused = parse_rates_dps_g(text.as_bytes(), "r.csv", CsvGaps::Refuse).unwrap_err();
    assert!(matches!(refused, Error::Parse { line: 5, .. }), "{refused}");
    let log = parse_rates_dps_g(text.as_bytes(), "r.csv", CsvGaps::Accept).unwrap();
    let row = &log.samples[3];
    assert_eq!(row.interval_ns, 10_000_000);
    let (a, b) = (0.04_f64, 0.05_f64);
    let angle = (2.0 * (b - a) + 2.0 * (b * b - a * a)) * DEG;
    assert!(
        (row.gyro.x - angle).abs() <= 1e-14 * angle,
        "{} vs {angle}",
        row.gyro.x
    );
    assert!((row.accel.z - STANDARD_GRAVITY * 0.01).abs() <= 1e-15);
}
