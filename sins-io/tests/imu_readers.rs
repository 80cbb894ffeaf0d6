//! The PSINS reader on the real lasergyro log, and the increments CSV.

use nalgebra::Vector3;
use sins_io::read_psins_imu;
use sins_io::{
    format_ns_as_seconds, parse_increments_csv, parse_seconds_to_ns, write_increments_csv,
};
use sins_model::units::{ARCSEC, DEG};
use sins_model::{Celsius, IncrementSample, SensorTemperature};

const LASERGYRO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../sins-model/tests/data/lasergyro/lasergyro.imu"
);

#[test]
fn lasergyro_log_reads_as_documented() {
    let log = read_psins_imu(LASERGYRO).unwrap();
    assert_eq!(log.samples.len(), 184_718);
    assert_eq!(log.counts.len(), 184_718);
    assert_eq!(log.header.interval_ns, 10_000_000, "100 Hz");
    let h = &log.header;
    assert!(
        (h.lat_rad / DEG - 34.246048).abs() < 1e-12 && (h.lon_rad / DEG - 108.909664).abs() < 1e-12
    );
    assert_eq!((h.height_m, h.gravity_mps2), (380.0, 9.780327));
    assert!(
        (h.initial_attitude.heading_rad / DEG - 90.6).abs() < 1e-12,
        "heading = -PSINS yaw"
    );
    // Time stamps: sample k ends at t0 + k * 10 ms, exactly.
    assert_eq!(log.samples[0].time_ns, 10_000_000);
    assert_eq!(log.samples[184_717].time_ns, 1_847_180_000_000);
    assert!(
        log.samples
            .windows(2)
            .all(|w| w[1].time_ns - w[0].time_ns == 10_000_000)
    );
    // Decoding: first row "0 0 2 0 0 80".
    assert_eq!(log.counts[0], [0, 0, 2, 0, 0, 80]);
    assert_eq!(
        log.samples[0].gyro,
        Vector3::new(0.0, 0.0, 2.0 * 0.1 * ARCSEC)
    );
    assert!((log.samples[0].accel.z - 80.0 * 125.0e-6 * 9.780327).abs() < 1e-15);
    // The mean specific force over the first 300 s (RFU axes) is local gravity.
    let n = 30_000;
    let f: Vector3<f64> = log.samples[..n]
        .iter()
        .map(|s| s.accel)
        .sum::<Vector3<f64>>()
        / 300.0;
    assert!((f.norm() - 9.7955).abs() < 1e-3, "|f| = {}", f.norm());
    assert!(f.z > 9.79, "z is up in RFU");
}

#[test]
fn seconds_parse_exactly() {
    assert_eq!(parse_seconds_to_ns("0.01"), Some(10_000_000));
    assert_eq!(parse_seconds_to_ns("12"), Some(12_000_000_000));
    assert_eq!(parse_seconds_to_ns("-1.5"), Some(-1_500_000_000));
    assert_eq!(parse_seconds_to_ns(".25"), Some(250_000_000));
    assert_eq!(
        parse_seconds_to_ns("3600.000000001"),
        Some(3_600_000_000_001)
    );
    assert_eq!(
        parse_seconds_to_ns("0.0000000015"),
        Some(2),
        "rounded at the 10th decimal"
    );
    assert_eq!(parse_seconds_to_ns("1e-2"), Some(10_000_000));
    assert_eq!(parse_seconds_to_ns("nan"), None);
    assert_eq!(parse_seconds_to_ns(""), None);
    assert_eq!(parse_seconds_to_ns("1.2.3"), None);
    assert_eq!(format_ns_as_seconds(-1_500_000_000), "-1.500000000");
    // The written shape and its neighbours (the fast path and the general one agree).
    assert_eq!(parse_seconds_to_ns("0.000000001"), Some(1));
    assert_eq!(parse_seconds_to_ns("123.456789012"), Some(123_456_789_012));
    assert_eq!(parse_seconds_to_ns("123.4567890125"), Some(123_456_789_013));
    assert_eq!(parse_seconds_to_ns("123.45678901"), Some(123_456_789_010));
    assert_eq!(parse_seconds_to_ns("12a.456789012"), None);
    assert_eq!(parse_seconds_to_ns("123.4567890x2"), None);
    assert_eq!(parse_seconds_to_ns("123.45678901x"), None);
    assert_eq!(
        parse_seconds_to_ns("999999999999999999.999999999"),
        None,
        "beyond i64 nanoseconds"
    );
    assert_eq!(parse_seconds_to_ns("9223372036.854775807"), Some(i64::MAX));
    for ns in [
        0,
        1,
        10_000_000,
        1_847_180_000_000,
        -7,
        i64::MAX,
        i64::MIN + 1,
    ] {
        assert_eq!(parse_seconds_to_ns(&format_ns_as_seconds(ns)), Some(ns));
    }
}

#[test]
fn csv_round_trips_exactly() {
    let samples: Vec<IncrementSample> = (1..=50)
        .map(|k| {
            let x = k as f64;
            IncrementSample::new(
                k * 10_000_000 + (k % 3),
                10_000_000,
                Vector3::new(1.1e-6 * x, -std::f64::consts::PI * 1e-7, 1.0 / 3.0 * 1e-5),
                Vector3::new(0.1 / x, 2e-300, -0.098_066_5),
                SensorTemperature::Imu(Celsius(20.0 + 0.01 * x)),
            )
        })
        .collect();
    let mut buf = Vec::new();
    write_increments_csv(&mut buf, &samples, true).unwrap();
    let back = parse_increments_csv(buf.as_slice(), "mem").unwrap();
    assert!(back.first_interval_assumed);
    assert_eq!(back.samples.len(), samples.len());
    for (a, b) in samples.iter().zip(&back.samples) {
        assert_eq!(a.time_ns, b.time_ns);
        assert_eq!(a.gyro, b.gyro);
        assert_eq!(a.accel, b.accel);
        assert_eq!(a.temperature, b.temperature);
    }
    // Intervals come from differences of the integer time stamps.
    for k in 1..samples.len() {
        assert_eq!(
            back.samples[k].interval_ns,
            samples[k].time_ns - samples[k - 1].time_ns
        );
    }
    assert_eq!(back.samples[0].interval_ns, back.samples[1].interval_ns);
    // Without the temperature column the temperature is unknown.
    let mut buf = Vec::new();
    write_increments_csv(&mut buf, &samples, false).unwrap();
    let back = parse_increments_csv(buf.as_slice(), "mem").unwrap();
    assert_eq!(back.samples[3].temperature, SensorTemperature::Unknown);
    assert_eq!(back.samples[3].gyro, samples[3].gyro);
}

/// A log long enough to be parsed on two threads (more than 1 MB), with hand-written rows in
/// both halves: values must equal `str::parse` of each trimmed field, and an error in either half
/// must name its own line.
#[test]
fn long_csv_parses_field_by_field_and_names_lines_in_both_halves() {
    let rows = 12_000;
    let mut text = String::from("time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z,temperature_c\n");
    for k in 0..rows {
        let x = (k as f64 * 0.7318).sin();
        // Shortest round-trip floats, spaces around some fields, exponents, signs, integers.
        let fields = [
            format!("{}", 1.3e-7 * x),
            format!(" {:?}", -2.0 * x / 3.0 * 1e-5),
            format!("{:e} ", 5e-9 + x * 1e-12),
            format!("{}", (k % 7) as f64 - 3.0),
            format!("+{}", 0.049_008_484_313_902_805 + x * 1e-9),
            format!("{:?}", -x * 1e-300),
            format!("{}", 20.0 + x),
        ];
        // Some lines indented, some ending in CR LF, the last one without a newline.
        let indent = if k % 11 == 0 { "  " } else { "" };
        let end = match (k + 1 == rows, k % 7 == 0) {
            (true, _) => "",
            (false, true) => "\r\n",
            (false, false) => "\n",
        };
        let time = format!("{}.{:09}", k / 100, (k % 100) * 10_000_000);
        text.push_str(&format!("{indent}{time},{}{end}", fields.join(",")));
    }
    assert!(
        text.len() > 1 << 20,
        "the log must take the two-thread path"
    );
    let parsed = parse_increments_csv(text.as_bytes(), "long.csv").unwrap();
    assert_eq!(parsed.samples.len(), rows);
    for (line, sample) in text.lines().skip(1).zip(&parsed.samples) {
        let f: Vec<f64> = line
            .split(',')
            .skip(1)
            .map(|f| f.trim().parse().unwrap())
            .collect();
        assert_eq!(sample.gyro, Vector3::new(f[0], f[1], f[2]), "{line}");
        assert_eq!(sample.accel, Vector3::new(f[3], f[4], f[5]), "{line}");
        assert_eq!(sample.temperature, SensorTemperature::Imu(Celsius(f[6])));
        let time = line.split(',').next().unwrap().trim();
        assert_eq!(Some(sample.time_ns), parse_seconds_to_ns(time));
    }
    // Blank and blank-looking lines in the middle are skipped.
    let middle = text.match_indices('\n').nth(rows / 2).unwrap().0;
    let with_blanks = format!("{}\n\n   \r\n\t{}", &text[..middle], &text[middle..]);
    let again = parse_increments_csv(with_blanks.as_bytes(), "long.csv").unwrap();
    assert_eq!(again.samples, parsed.samples);
    // One bad row at a time, early (first half) and late (second half); the data row k is on
    // line k + 2.
    let lines: Vec<&str> = text.lines().collect();
    for k in [3, rows - 5] {
        for (bad, expected) in [
            (
                lines[k + 1].replacen(',', ",,", 1),
                "expected 8 comma-separated fields, found 9",
            ),
            (
                lines[k + 1].rsplit_once(',').unwrap().0.to_string(),
                "found 7",
            ),
            (
                with_field(lines[k + 1], 2, "NaN"),
                "field `dtheta_y` (column 3): \"NaN\" is not a finite number",
            ),
            (
                with_field(lines[k + 1], 6, "1e999"),
                "field `dv_z` (column 7): \"1e999\" is not a finite number",
            ),
            (
                with_field(lines[k + 1], 4, "0.1.2"),
                "field `dv_x` (column 5): \"0.1.2\" is not a finite number",
            ),
            (format!("x{}", lines[k + 1]), "time"),
        ] {
            let mut edited = lines.clone();
            edited[k + 1] = &bad;
            let joined = edited.join("\n");
            let error = parse_increments_csv(joined.as_bytes(), "long.csv")
                .unwrap_err()
                .to_string();
            assert!(
                error.starts_with(&format!("long.csv:{}: ", k + 2)) && error.contains(expected),
                "row {k}, {bad:.60}: {error}"
            );
        }
    }
}

/// `line` with its comma-separated field `index` replaced by `value`.
fn with_field(line: &str, index: usize, value: &str) -> String {
    let mut fields: Vec<&str> = line.split(',').collect();
    fields[index] = value;
    fields.join(",")
}
