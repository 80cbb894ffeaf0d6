//! The PSINS reader on the real lasergyro log, and the increments CSV.

use nalgebra::Vector3;
use sins_model::io::csv::{
    format_ns_as_seconds, parse_increments_csv, parse_seconds_to_ns, write_increments_csv,
};
use sins_model::io::psins::read_psins_imu;
use sins_model::units::{ARCSEC, DEG};
use sins_model::{Celsius, IncrementSample, SensorTemperature};

const LASERGYRO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/lasergyro/lasergyro.imu"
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
    for ns in [0, 1, 10_000_000, 1_847_180_000_000, -7] {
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
