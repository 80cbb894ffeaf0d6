//! RTKLIB's own output, made with Debian's `rnx2rtkp` from RTKLIB's test RINEX
//! (tests/data/rtklib_0759, its README has the commands): every time form and separator reads to
//! the same epochs, the full covariance is RTKLIB's, the ECEF form is refused with its line, and
//! RTKLIB's NMEA of the same solutions reads to the same positions and times.

use sins_io::{
    Error, NmeaOptions, QualityPolicy, RtklibOptions, TimeBase, TimeSystem, parse_rtklib_pos,
    read_nmea, read_rtklib_pos,
};
use sins_model::units::DEG;

fn path(file: &str) -> String {
    format!(
        "{}/tests/data/rtklib_0759/{file}",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn all(time_base: TimeBase) -> RtklibOptions {
    RtklibOptions {
        quality: QualityPolicy::All,
        time_base,
        ..RtklibOptions::default()
    }
}

#[test]
fn every_time_form_and_separator_reads_to_the_same_epochs() {
    let week = read_rtklib_pos(path("spp_gpst.pos"), &all(TimeBase::Gps)).unwrap();
    assert_eq!(week.used, 10);
    assert_eq!(week.quality_counts[5], 10);
    assert_eq!(week.first_week, 1316);
    // 2005/04/02 00:00:00 GPST is week 1316, 518400 s.
    let e = &week.file.epochs[0];
    assert_eq!(e.time_ns, (1316 * 604_800 + 518_400) * 1_000_000_000);
    assert_eq!(e.lat_rad, 35.160868346 * DEG);
    assert_eq!(e.lon_rad, 139.613825769 * DEG);
    assert_eq!(e.height_m, 83.8246);
    // Single solutions under `all`: sigmas × 5, covariances × 25; RTKLIB's cross terms are
    // signed square roots (sdne 1.7120, sdeu −5.1463, sdun −3.1490).
    assert_eq!(e.sigma_enu_m, [4.4367 * 5.0, 5.8171 * 5.0, 12.7659 * 5.0]);
    let c = e.cross_covariance_m2;
    assert_eq!(
        c,
        [
            1.7120 * 1.7120 * 5.0 * 5.0,
            -(3.1490 * 3.1490) * 5.0 * 5.0,
            -(5.1463 * 5.1463) * 5.0 * 5.0
        ]
    );
    for other in ["spp_gpst_calendar.pos", "spp_utc.pos", "spp_comma.pos"] {
        let read = read_rtklib_pos(path(other), &all(TimeBase::Gps)).unwrap();
        assert_eq!(read.file.epochs, week.file.epochs, "{other}");
    }
    let utc = read_rtklib_pos(path("spp_utc.pos"), &all(TimeBase::Gps)).unwrap();
    assert_eq!(utc.time_system, TimeSystem::Utc);
    // The default policy (fixed and float) keeps none of RTKLIB's single solutions, and says why.
    let e = read_rtklib_pos(path("spp_gpst.pos"), &RtklibOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("none of the 10 solutions passes"),
        "{e}"
    );
}

#[test]
fn the_ecef_form_is_refused_at_its_header() {
    let e = read_rtklib_pos(path("spp_ecef.pos"), &all(TimeBase::Gps)).unwrap_err();
    match &e {
        Error::Parse { line, message, .. } => {
            assert_eq!(*line, 8, "{e}");
            assert!(message.contains("out-solformat = llh"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    // And the same rows under a llh header with a wrong column count are refused by row.
    // (RTKLIB ends its lines with CR LF: the reader takes both.)
    let text: String = std::fs::read_to_string(path("spp_gpst.pos"))
        .unwrap()
        .lines()
        .map(|l| {
            if l.starts_with('%') {
                format!("{l}\n")
            } else {
                let f: Vec<&str> = l.split_whitespace().collect();
                format!("{}\n", f[..f.len() - 2].join(" "))
            }
        })
        .collect();
    let e = parse_rtklib_pos(text.as_bytes(), "cut.pos", &all(TimeBase::Gps)).unwrap_err();
    assert!(
        e.to_string().contains("cut.pos:9: 13 fields, expected 15"),
        "{e}"
    );
}

#[test]
fn rtklib_s_nmea_of_the_same_solutions_agrees() {
    let pos = read_rtklib_pos(path("spp_gpst.pos"), &all(TimeBase::Gps)).unwrap();
    let nmea = read_nmea(
        path("spp.nmea"),
        &NmeaOptions {
            common: all(TimeBase::Gps),
            velocity: false,
        },
    )
    .unwrap();
    assert_eq!(nmea.used, 10);
    assert_eq!(nmea.quality_counts[1], 10);
    for (a, b) in pos.file.epochs.iter().zip(&nmea.file.epochs) {
        // RTKLIB wrote the NMEA times in UTC: read back through the leap seconds, the same.
        assert_eq!(a.time_ns, b.time_ns);
        // 1e-7 minute of arc is 0.2 mm; the NMEA heights have three decimals each.
        let north = (a.lat_rad - b.lat_rad) * 6.37e6;
        let east = (a.lon_rad - b.lon_rad) * 6.37e6 * a.lat_rad.cos();
        assert!(north.hypot(east) < 5e-4, "{north} {east}");
        assert!(
            (a.height_m - b.height_m).abs() < 1.5e-3,
            "{} {}",
            a.height_m,
            b.height_m
        );
    }
}

/// RTKLIB's positions in and out to the last digit: every latitude and longitude of the two real
/// RTKLIB files, read into radians, comes back to the same degrees (the text RTKLIB wrote).
#[test]
fn positions_come_back_to_the_last_digit() {
    let walk = format!(
        "{}/../sins-nav/tests/data/walk0827/gnss_1730_sf.pos",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut checked = 0;
    for file in [walk, path("spp_gpst.pos")] {
        let read = read_rtklib_pos(&file, &all(TimeBase::Gps)).unwrap();
        let text = std::fs::read_to_string(&file).unwrap();
        let rows = text.lines().filter(|l| !l.starts_with('%'));
        for (row, e) in rows.zip(&read.file.epochs) {
            let f: Vec<&str> = row.split_whitespace().collect();
            for (written, rad) in [(f[2], e.lat_rad), (f[3], e.lon_rad)] {
                let back = rad / DEG;
                assert_eq!(back, written.parse::<f64>().unwrap(), "{written}");
                assert_eq!(
                    back.to_string().trim_end_matches('0'),
                    written.trim_end_matches('0')
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 2 * (536 + 10));
}
