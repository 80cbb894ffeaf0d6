//! The RTKLIB `.pos` reader on the real walk's solution file (written by RTKLIB demo5, shipped
//! in sins-nav/tests/data/walk0827 with its licence) and on hostile files: every refusal names
//! the line and the field.

use sins_io::{
    Error, QualityPolicy, RtklibOptions, TimeBase, TimeSystem, parse_rtklib_pos, read_rtklib_pos,
};
use sins_model::units::DEG;

const WALK: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../sins-nav/tests/data/walk0827/gnss_1730_sf.pos"
);

/// The real file's header, for the synthetic files.
const HEADER: &str = "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n";

fn parse(text: &str) -> sins_io::Result<sins_io::RtklibPos> {
    parse_rtklib_pos(text.as_bytes(), "t.pos", &RtklibOptions::default())
}

#[test]
fn the_real_walk_is_read_exactly() {
    let pos = read_rtklib_pos(WALK, &RtklibOptions::default()).unwrap();
    assert_eq!(pos.time_system, TimeSystem::Gpst);
    assert_eq!(pos.quality_counts[1], 349);
    assert_eq!(pos.quality_counts[2], 187);
    assert_eq!(pos.used, 536);
    assert!(pos.with_velocity && pos.with_cross_covariance);
    assert_eq!(pos.first_week, 2381);
    let e = &pos.file.epochs[0];
    // 2025/08/28 17:30:39.749 GPST is Thursday of week 2381: 4 d 17 h 30 min 39.749 s.
    assert_eq!(e.time_ns, 408_639_749_000_000);
    assert_eq!(e.lat_rad, 40.0966916 * DEG);
    assert_eq!(e.lon_rad, -105.1471665 * DEG);
    assert_eq!(e.height_m, 1601.435);
    // RTKLIB's north, east, up columns into east, north, up.
    assert_eq!(e.sigma_enu_m, [0.0098995, 0.0098995, 0.01]);
    let v = e.velocity.unwrap();
    assert_eq!(v.enu_mps, [-0.002, 0.001, 0.027]);
    assert_eq!(v.sigma_enu_mps, [0.0494975; 3]);
    // 4 Hz, strictly increasing, each epoch with its line (the header is line 1).
    assert_eq!(pos.file.lines[0], 2);
    for w in pos.file.epochs.windows(2) {
        assert_eq!(w[1].time_ns - w[0].time_ns, 250_000_000);
    }
    // The float solutions (the second half) have their sigmas scaled by 2.
    let last = pos.file.epochs.last().unwrap();
    assert_eq!(
        last.sigma_enu_m,
        [2.0 * 0.0098995, 2.0 * 0.0098995, 2.0 * 0.01]
    );
    assert_eq!(last.velocity.unwrap().sigma_enu_mps, [2.0 * 0.0586899; 3]);
    assert!(
        pos.summary().contains("349 fix, 187 float"),
        "{}",
        pos.summary()
    );

    let fixed = read_rtklib_pos(
        WALK,
        &RtklibOptions {
            quality: QualityPolicy::Fixed,
            ..RtklibOptions::default()
        },
    )
    .unwrap();
    assert_eq!(fixed.used, 349);
    assert_eq!(fixed.file.epochs.len(), 349);
    // The same epochs, at the same lines, as the fixed ones of the default reading.
    let mut k = 0;
    for (line, epoch) in fixed.file.lines.iter().zip(&fixed.file.epochs) {
        while pos.file.lines[k] != *line {
            k += 1;
        }
        assert!(*epoch == pos.file.epochs[k], "line {line}");
    }
}

#[test]
fn week_and_calendar_forms_and_the_time_systems_agree() {
    let calendar = format!(
        "{HEADER}2019/04/07 00:00:01.250   35.0 139.0 10.0 1 9 0.01 0.02 0.03 0.0 0.0 0.0 0.0 0.0\n"
    );
    let week =
        format!("{HEADER}2048 1.250   35.0 139.0 10.0 1 9 0.01 0.02 0.03 0.0 0.0 0.0 0.0 0.0\n");
    let utc = calendar.replacen("GPST", "UTC ", 1);
    let jst = format!(
        "{}2019/04/07 08:59:43.250   35.0 139.0 10.0 1 9 0.01 0.02 0.03 0.0 0.0 0.0 0.0 0.0\n",
        HEADER.replacen("GPST", "JST ", 1)
    );
    let gps = |text: &str| {
        parse_rtklib_pos(
            text.as_bytes(),
            "t.pos",
            &RtklibOptions {
                time_base: TimeBase::Gps,
                ..RtklibOptions::default()
            },
        )
        .unwrap()
        .file
        .epochs[0]
            .time_ns
    };
    let week_start = 2048 * 604_800 * 1_000_000_000_i64;
    assert_eq!(gps(&calendar), week_start + 1_250_000_000);
    assert_eq!(gps(&week), gps(&calendar));
    // UTC runs 18 s behind GPST in 2019; JST 9 h ahead of UTC.
    assert_eq!(gps(&utc), gps(&calendar) + 18_000_000_000);
    assert_eq!(gps(&jst), week_start + 1_250_000_000);
    assert_eq!(parse(&utc).unwrap().time_system, TimeSystem::Utc);
    // The seconds of the week, and POSIX UTC.
    assert_eq!(parse(&week).unwrap().file.epochs[0].time_ns, 1_250_000_000);
    let unix = parse_rtklib_pos(
        calendar.as_bytes(),
        "t.pos",
        &RtklibOptions {
            time_base: TimeBase::Unix,
            ..RtklibOptions::default()
        },
    )
    .unwrap();
    // 2019-04-07 00:00:01.25 GPST = 2019-04-06 23:59:43.25 UTC.
    assert_eq!(unix.file.epochs[0].time_ns, 1_554_595_183_250_000_000);
}

#[test]
fn the_cross_terms_are_signed_squares_scaled_with_the_sigmas() {
    // sdne 0.1 -> +0.01 m², sdeu -0.05 -> -0.0025 (up–east), sdun 0.02 -> +0.0004 (north–up).
    let text = format!(
        "{HEADER}2019/04/07 00:00:01.000 35.0 139.0 10.0 1 9 0.2 0.3 0.4 0.1 -0.05 0.02 0.0 0.0\n\
         2019/04/07 00:00:02.000 35.0 139.0 10.0 2 9 0.2 0.3 0.4 0.1 -0.05 0.02 0.0 0.0\n"
    );
    let pos = parse(&text).unwrap();
    let [a, b] = [&pos.file.epochs[0], &pos.file.epochs[1]];
    assert_eq!(a.sigma_enu_m, [0.3, 0.2, 0.4]);
    let expected = [0.1 * 0.1, 0.02 * 0.02, -(0.05 * 0.05)];
    assert_eq!(a.cross_covariance_m2, expected);
    // The float epoch: sigmas × 2, covariances × 4.
    assert_eq!(b.sigma_enu_m, [0.6, 0.4, 0.8]);
    assert_eq!(b.cross_covariance_m2, expected.map(|x| x * 4.0));
    assert!(a.velocity.is_none() && !pos.with_velocity);
}

#[test]
fn the_quality_policy_counts_what_it_leaves_out() {
    let row = |t: u32, q: u32| {
        format!(
            "2019/04/07 00:00:{t:02}.000 35.0 139.0 10.0 {q} 9 0.2 0.3 0.4 0.0 0.0 0.0 0.0 0.0\n"
        )
    };
    let text = format!(
        "{HEADER}{}{}{}{}",
        row(1, 1),
        row(2, 2),
        row(3, 5),
        row(4, 4)
    );
    let read = |quality| {
        parse_rtklib_pos(
            text.as_bytes(),
            "t.pos",
            &RtklibOptions {
                quality,
                ..RtklibOptions::default()
            },
        )
        .unwrap()
    };
    let fixed = read(QualityPolicy::Fixed);
    assert_eq!(
        (fixed.used, fixed.quality_counts),
        (1, [0, 1, 1, 0, 1, 1, 0, 0])
    );
    assert_eq!(read(QualityPolicy::FixedFloat).used, 2);
    let all = read(QualityPolicy::All);
    assert_eq!(all.used, 4);
    // The single and DGPS solutions have their sigmas × 5.
    assert_eq!(all.file.epochs[2].sigma_enu_m, [1.5, 1.0, 2.0]);
    assert_eq!(all.file.lines, vec![2, 3, 4, 5]);
    assert!(
        fixed.summary().contains("3 left out"),
        "{}",
        fixed.summary()
    );
    // Nothing left: an error that says why.
    let only_single = format!("{HEADER}{}", row(1, 5));
    let e = parse(&only_single).unwrap_err();
    assert!(e.to_string().contains("quality policy"), "{e}");
}

#[test]
fn a_velocity_with_all_zero_sigmas_is_no_velocity() {
    let header = "%  GPST latitude(deg) longitude(deg) height(m) Q ns sdn(m) sde(m) sdu(m) sdne(m) sdeu(m) sdun(m) age(s) ratio vn(m/s) ve(m/s) vu(m/s) sdvn sdve sdvu sdvne sdveu sdvun\n";
    let text = format!(
        "{header}2019/04/07 00:00:01.000 35.0 139.0 10.0 1 9 0.2 0.3 0.4 0 0 0 0 0 1.0 2.0 3.0 0.1 0.2 0.3 0 0 0\n\
         2019/04/07 00:00:02.000 35.0 139.0 10.0 1 9 0.2 0.3 0.4 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
    );
    let pos = parse(&text).unwrap();
    let v = pos.file.epochs[0].velocity.unwrap();
    assert_eq!(v.enu_mps, [2.0, 1.0, 3.0]);
    assert_eq!(v.sigma_enu_mps, [0.2, 0.1, 0.3]);
    assert!(pos.file.epochs[1].velocity.is_none());
    assert_eq!(pos.without_velocity, 1);
    assert!(pos.summary().contains("1 epochs without velocity"));
}

/// The error, its line and its field (`None`: a whole-line error).
fn refused(text: &str) -> (usize, Option<String>, String) {
    match parse(text) {
        Err(Error::Parse {
            line,
            field,
            message,
            ..
        }) => (line, field, message),
        Err(Error::NonIncreasingTime { line, .. }) => (line, None, "backwards".into()),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn hostile_files_are_refused_with_the_line_and_the_field() {
    let good = "2019/04/07 00:00:01.000 35.0 139.0 10.0 1 9 0.2 0.3 0.4 0.0 0.0 0.0 0.0 0.0";
    let row = |edit: &dyn Fn(&mut Vec<String>)| {
        let mut f: Vec<String> = good.split(' ').map(str::to_string).collect();
        edit(&mut f);
        format!("{HEADER}{good}\n{}\n", f.join(" "))
    };
    // Re-dated one second later, so that only the edit is wrong.
    let later = |f: &mut Vec<String>| f[1] = "00:00:02.000".into();
    let cases: Vec<(String, usize, Option<&str>, &str)> = vec![
        (String::new(), 1, None, "no RTKLIB header"),
        (
            "2019/04/07 00:00:01.000 35 139 10 1\n".into(),
            1,
            None,
            "no RTKLIB header",
        ),
        (
            "%  GPST  x-ecef(m)  y-ecef(m)  z-ecef(m)   Q  ns\n2019/04/07 00:00:01 1 2 3 1 9\n"
                .into(),
            1,
            None,
            "latitude/longitude/height",
        ),
        (
            "%  GPST  latitude(d'\") longitude(d'\") height(m) Q ns\n".into(),
            1,
            None,
            "latitude/longitude/height",
        ),
        (HEADER.replacen("GPST", "TAI ", 1), 1, None, "time system"),
        (
            HEADER.replacen("sdu(m)", "xyz", 1),
            1,
            None,
            "missing column `sdu(m)`",
        ),
        (
            HEADER.replacen("sdeu(m)", "xyz", 1),
            1,
            None,
            "only some of the cross-covariance",
        ),
        (HEADER.to_string(), 1, None, "no solution rows"),
        (
            row(&|f| f.push("7".into())),
            3,
            None,
            "16 fields, expected 15",
        ),
        (
            row(&|f| {
                later(f);
                f[2] = "4O.0".into()
            }),
            3,
            Some("latitude(deg)"),
            "not a number",
        ),
        (
            row(&|f| {
                later(f);
                f[2] = "NaN".into()
            }),
            3,
            Some("latitude(deg)"),
            "not finite",
        ),
        (
            row(&|f| {
                later(f);
                f[2] = "89.9".into()
            }),
            3,
            Some("latitude(deg)"),
            "±89.5",
        ),
        (
            row(&|f| {
                later(f);
                f[3] = "360".into()
            }),
            3,
            Some("longitude(deg)"),
            "outside",
        ),
        (
            row(&|f| {
                later(f);
                f[5] = "8".into()
            }),
            3,
            Some("Q"),
            "from 1 to 7",
        ),
        (
            row(&|f| {
                later(f);
                f[5] = "1.5".into()
            }),
            3,
            Some("Q"),
            "from 1 to 7",
        ),
        (
            row(&|f| {
                later(f);
                f[7] = "0.0".into()
            }),
            3,
            Some("sdn(m)"),
            "a sigma",
        ),
        (
            row(&|f| {
                later(f);
                f[9] = "-1e8".into()
            }),
            3,
            Some("sdu(m)"),
            "a sigma",
        ),
        // |c_en| = 0.3² > σe σn = 0.06: not a covariance.
        (
            row(&|f| {
                later(f);
                f[10] = "0.3".into()
            }),
            3,
            Some("sdne(m)"),
            "positive-definite",
        ),
        (row(&|f| f[1] = "00:00:01.000".into()), 3, None, "backwards"),
        (row(&|f| f[1] = "00:00:00.500".into()), 3, None, "backwards"),
        (
            row(&|f| f[1] = "00:00:61".into()),
            3,
            Some("GPST"),
            "calendar",
        ),
        (
            row(&|f| f[0] = "2019/02/30".into()),
            3,
            Some("GPST"),
            "calendar",
        ),
        (
            row(&|f| {
                f[0] = "2048".into();
                f[1] = "604800".into()
            }),
            3,
            Some("GPST"),
            "week",
        ),
        (
            row(&|f| {
                f[0] = "20x8".into();
                f[1] = "5".into()
            }),
            3,
            Some("GPST"),
            "week",
        ),
    ];
    for (text, line, field, message) in cases {
        let (l, f, m) = refused(&text);
        assert_eq!((l, f.as_deref()), (line, field), "{m}\n{text}");
        assert!(m.contains(message), "`{m}` lacks `{message}`\n{text}");
    }
    // A week and seconds of week are GPS time only.
    let utc_week = format!(
        "{}2048 1.0 35.0 139.0 10.0 1 9 0.2 0.3 0.4 0.0 0.0 0.0 0.0 0.0\n",
        HEADER.replacen("GPST", "UTC ", 1)
    );
    assert!(refused(&utc_week).2.contains("GPS time"));
    // Not UTF-8: the line.
    let mut bytes = format!("{HEADER}{good}\n").into_bytes();
    bytes.extend_from_slice(b"\xff\n");
    let e = parse_rtklib_pos(&bytes, "t.pos", &RtklibOptions::default()).unwrap_err();
    assert!(e.to_string().contains("t.pos:3"), "{e}");
    // An unreadable file.
    let e = read_rtklib_pos("/nonexistent/x.pos", &RtklibOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
}

#[test]
fn absurd_options_are_refused() {
    for (float_sigma_scale, other_sigma_scale) in
        [(0.5, 5.0), (f64::NAN, 5.0), (2.0, f64::INFINITY)]
    {
        let e = parse_rtklib_pos(
            HEADER.as_bytes(),
            "t.pos",
            &RtklibOptions {
                float_sigma_scale,
                other_sigma_scale,
                ..RtklibOptions::default()
            },
        )
        .unwrap_err();
        assert!(matches!(e, Error::InvalidOption { .. }), "{e}");
    }
}
