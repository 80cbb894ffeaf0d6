//! The NMEA 0183 reader (docs/filter.md §8.27): the standard's published example sentences (their
//! checksums an independent oracle), dates, GST sigmas, the quality policy, the day rollover, and
//! every hostile line refused with its line and field.

use sins_io::{
    Error, NmeaOptions, QualityPolicy, RtklibOptions, TimeBase, default_sigmas_m, parse_nmea,
};
use sins_model::units::DEG;

/// The widely published example pair (GGA *47, RMC *6A): 1994-03-23 12:35:19 UTC.
const EXAMPLE: &str = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\n\
$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\n";

/// `$body*hh` with its checksum.
fn s(body: &str) -> String {
    let sum = body.bytes().fold(0u8, |a, b| a ^ b);
    format!("${body}*{sum:02X}\n")
}

fn options(quality: QualityPolicy, time_base: TimeBase) -> NmeaOptions {
    NmeaOptions {
        common: RtklibOptions {
            quality,
            time_base,
            ..RtklibOptions::default()
        },
        velocity: false,
    }
}

#[test]
fn the_standard_example_is_read() {
    let log = parse_nmea(
        EXAMPLE.as_bytes(),
        "e.nmea",
        &options(QualityPolicy::All, TimeBase::Unix),
    )
    .unwrap();
    let e = &log.file.epochs[0];
    assert_eq!(e.lat_rad, (48.0 + 7.038 / 60.0) * DEG);
    assert_eq!(e.lon_rad, (11.0 + 31.0 / 60.0) * DEG);
    // Ellipsoidal: altitude above the geoid plus the separation.
    assert_eq!(e.height_m, 545.4 + 46.9);
    // 1994-03-23 12:35:19 UTC as POSIX time (GPS − UTC was 9 s then, taken out again).
    assert_eq!(e.time_ns, 764_426_119_000_000_000);
    // GPS quality without GST: the documented defaults × the "other" scale.
    let (h, v) = default_sigmas_m(1).unwrap();
    assert_eq!(e.sigma_enu_m, [h, h, v]);
    assert_eq!((log.used, log.with_gst, log.quality_counts[1]), (1, 0, 1));
    assert!(log.summary().contains("1 used"));
    // The default policy keeps RTK solutions only: a GPS fix is left out, and said.
    let err = parse_nmea(EXAMPLE.as_bytes(), "e.nmea", &NmeaOptions::default()).unwrap_err();
    assert!(err.to_string().contains("quality policy"), "{err}");
    // GPS seconds since 1980 and the seconds of its week agree with the UTC reading + 9 s.
    let gps = parse_nmea(
        EXAMPLE.as_bytes(),
        "e.nmea",
        &options(QualityPolicy::All, TimeBase::Gps),
    )
    .unwrap();
    assert_eq!(
        gps.file.epochs[0].time_ns,
        764_426_119_000_000_000 - 315_964_800_000_000_000 + 9_000_000_000
    );
}

#[test]
fn gst_sigmas_rtk_qualities_velocity_and_the_next_day() {
    let mut text = s("GNRMC,235959.50,A,4000.0000000,N,11600.0000000,E,1.944,90.0,311225,,,R");
    text += &s("GNGGA,235959.50,4000.0000000,N,11600.0000000,E,4,20,0.6,10.0,M,-5.0,M,1.0,0001");
    text += &s("GNGST,235959.50,0.5,0.02,0.01,0.0,0.011,0.012,0.03");
    text += &s("GNGSA,A,3,01,02,03,,,,,,,,,,1.0,0.6,0.8");
    // After midnight, before the next RMC: the next day.
    text += &s("GNGGA,000000.00,4000.0000001,N,11600.0000000,E,5,20,0.6,10.0,M,-5.0,M,1.0,0001");
    let mut o = options(QualityPolicy::FixedFloat, TimeBase::Unix);
    o.velocity = true;
    let log = parse_nmea(text.as_bytes(), "r.nmea", &o).unwrap();
    assert_eq!(log.used, 2);
    assert_eq!(log.other_sentences, 1);
    let [a, b] = [&log.file.epochs[0], &log.file.epochs[1]];
    // GST: latitude, longitude, altitude sigmas -> north, east, up (fixed: no scale).
    assert_eq!(a.sigma_enu_m, [0.012, 0.011, 0.03]);
    assert_eq!(a.height_m, 5.0);
    // 2025-12-31 23:59:59.5 UTC, then 2026-01-01 00:00:00 UTC, half a second later.
    assert_eq!(a.time_ns, 1_767_225_599_500_000_000);
    assert_eq!(b.time_ns - a.time_ns, 500_000_000);
    // The float fix has the default sigmas × 2.
    let (h, v) = default_sigmas_m(5).unwrap();
    assert_eq!(b.sigma_enu_m, [2.0 * h, 2.0 * h, 2.0 * v]);
    // 1.944 kn due east.
    let vel = a.velocity.unwrap();
    assert!((vel.enu_mps[0] - 1.0).abs() < 1e-3 && vel.enu_mps[1].abs() < 1e-12);
    assert!(b.velocity.is_none());
    assert_eq!(log.with_gst, 1);
}

#[test]
fn hostile_lines_are_refused_with_the_line_and_the_field() {
    let rmc = s("GPRMC,120000,A,4807.038,N,01131.000,E,0.0,0.0,230394,,");
    let gga = |body: &str| format!("{rmc}{}", s(body));
    let good = "GPGGA,120001,4807.038,N,01131.000,E,4,08,0.9,545.4,M,46.9,M,,";
    let cases: Vec<(String, usize, Option<&str>, &str)> = vec![
        (format!("{rmc}GPGGA,1\n"), 2, None, "no leading `$`"),
        (
            format!("{rmc}$GPGGA,120001,4807.038,N\n"),
            2,
            None,
            "no checksum",
        ),
        (format!("{rmc}${good}*00\n"), 2, None, "checksum error"),
        (format!("{rmc}${good}*G1\n"), 2, None, "not a checksum"),
        (
            gga(&good.replace("4807.038", "48x7.038")),
            2,
            Some("latitude"),
            "not an angle",
        ),
        (
            gga(&good.replace("4807.038", "4867.038")),
            2,
            Some("latitude"),
            "minutes",
        ),
        (
            gga(&good.replace("4807.038", "8959.000")),
            2,
            Some("latitude"),
            "beyond",
        ),
        (
            gga(&good.replace(",N,", ",Q,")),
            2,
            Some("hemisphere"),
            "expected `N` or `S`",
        ),
        (
            gga(&good.replace("46.9,M,,", ",M,,")),
            2,
            Some("geoid separation"),
            "not a number",
        ),
        (
            gga(&good.replace(",4,08", ",9,08")),
            2,
            Some("quality"),
            "0 to 8",
        ),
        (
            gga(&good.replace("120001", "126001")),
            2,
            Some("time"),
            "not a time",
        ),
        (s(good), 1, None, "no date"),
        (
            format!("{rmc}{}{}", s(good), s(&good.replace("120001", "120000.5"))),
            3,
            None,
            "does not increase",
        ),
        (
            s("GPRMC,120000,A,4807.038,N,01131.000,E,0.0,0.0,320394,,"),
            1,
            Some("date"),
            "ddmmyy",
        ),
        (s("gpgga,1"), 1, Some("sentence"), "talker"),
        (String::new(), 1, None, "no GGA"),
    ];
    for (text, line, field, says) in cases {
        let e = parse_nmea(
            text.as_bytes(),
            "h.nmea",
            &options(QualityPolicy::All, TimeBase::Gps),
        )
        .unwrap_err();
        let (l, f) = match &e {
            Error::Parse { line, field, .. } => (*line, field.clone()),
            Error::NonIncreasingTime { line, .. } => (*line, None),
            other => panic!("{other:?}"),
        };
        assert_eq!((l, f.as_deref()), (line, field), "{e}\n{text}");
        assert!(e.to_string().contains(says), "`{e}` lacks `{says}`\n{text}");
    }
    // A fix quality 0 (no fix) has no position to read: counted, not refused.
    let text = gga("GPGGA,120001,,,,,0,00,,,M,,M,,");
    let e = parse_nmea(
        text.as_bytes(),
        "h.nmea",
        &options(QualityPolicy::All, TimeBase::Gps),
    )
    .unwrap_err();
    assert!(e.to_string().contains("[1, 0, 0, 0, 0, 0, 0, 0, 0]"), "{e}");
}
