//! Bad input gets a clear error or an honest report, never a silently wrong sample: the readers
//! under the cases of the trust audit, and lossless, never-panicking file formats.

use nalgebra::Vector3;
use proptest::prelude::*;
use sins_io::{
    CsvGaps, IrregularityKind, parse_increments_csv, parse_increments_csv_bytes,
    write_increments_csv,
};
use sins_io::{Error, parse_psins_imu};
use sins_model::{Celsius, ImuModel, IncrementSample, SensorTemperature};

fn csv_rows(n: usize, dt_ns: i64, skip: &[usize]) -> String {
    let mut text = String::from("time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n");
    for k in 0..n {
        if skip.contains(&k) {
            continue;
        }
        let t = sins_io::format_ns_as_seconds(k as i64 * dt_ns);
        text.push_str(&format!("{t},1e-6,2e-6,3e-6,0.0,0.0,0.098\n"));
    }
    text
}

#[test]
fn a_dropped_row_is_refused_with_its_line_or_reported_when_accepted() {
    // Row 500 of 1000 missing: line 502 (header = line 1, row k = line k + 2) follows the gap.
    let text = csv_rows(1000, 10_000_000, &[500]);
    let err = parse_increments_csv(text.as_bytes(), "run.csv").unwrap_err();
    match &err {
        Error::Parse { line, message, .. } => {
            assert_eq!(*line, 502, "{err}");
            assert!(message.contains("gap"), "{err}");
        }
        other => panic!("{other}"),
    }
    assert!(err.to_string().starts_with("run.csv:502:"), "{err}");
    let read = parse_increments_csv_bytes(text.as_bytes(), "run.csv", CsvGaps::Accept).unwrap();
    assert_eq!(read.nominal_interval_ns, 10_000_000);
    assert_eq!(read.irregularities.len(), 1);
    let g = read.irregularities[0];
    assert_eq!(g.line, 502);
    assert_eq!(
        g.kind,
        IrregularityKind::Gap {
            missing_ns: 10_000_000,
            missing_rows: 1
        }
    );
    // The row after the gap keeps the nominal interval: its increment covers 10 ms, not 20 ms.
    let s = read
        .samples
        .iter()
        .find(|s| s.time_ns == 5_010_000_000)
        .unwrap();
    assert_eq!(s.interval_ns, 10_000_000);
    // Ten rows missing at once: "about 10 rows".
    let text = csv_rows(1000, 10_000_000, &(300..310).collect::<Vec<_>>());
    let err = parse_increments_csv(text.as_bytes(), "run.csv").unwrap_err();
    assert!(err.to_string().contains("about 10 row(s) missing"), "{err}");
}

#[test]
fn irregular_steps_and_duplicates() {
    let mut text = csv_rows(100, 10_000_000, &[]);
    text = text.replace("0.500000000,", "0.503000000,"); // a 13 ms step then a 7 ms one
    let err = parse_increments_csv(text.as_bytes(), "x").unwrap_err();
    assert!(err.to_string().contains("irregular"), "{err}");
    let read = parse_increments_csv_bytes(text.as_bytes(), "x", CsvGaps::Accept).unwrap();
    assert_eq!(read.irregularities.len(), 2);
    assert!(
        read.irregularities
            .iter()
            .all(|i| i.kind == IrregularityKind::Irregular)
    );
    // Jitter within 25 % is no irregularity.
    let jitter = csv_rows(100, 10_000_000, &[]).replace("0.500000000,", "0.501000000,");
    assert!(parse_increments_csv(jitter.as_bytes(), "x").is_ok());
    // A repeated time stamp is refused, naming both.
    let dup = csv_rows(100, 10_000_000, &[]).replace("0.510000000,", "0.500000000,");
    match parse_increments_csv(dup.as_bytes(), "dup.csv").unwrap_err() {
        Error::NonIncreasingTime {
            line,
            previous_ns,
            time_ns,
            ..
        } => assert_eq!((line, previous_ns, time_ns), (53, 500_000_000, 500_000_000)),
        other => panic!("{other}"),
    }
}

/// A lasting change of the IMU's rate (50 Hz, then 25 Hz) is one rate change, never a gap per
/// row: refused with its line and the flag that accepts it, or accepted with each row keeping
/// its own step; later gaps are judged against the new rate. Both readers agree.
#[test]
fn a_rate_change_is_one_change_not_a_gap_per_row() {
    let mut text = String::from("time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n");
    let mut t = 0i64;
    for k in 0..600 {
        // 50 Hz for 300 rows, then 25 Hz, with one row missing at 25 Hz (row 450).
        t += if k < 300 { 20_000_000 } else { 40_000_000 };
        if k == 450 {
            continue;
        }
        let ts = sins_io::format_ns_as_seconds(t);
        text.push_str(&format!("{ts},1e-6,2e-6,3e-6,0.0,0.0,0.098\n"));
    }
    let err = parse_increments_csv(text.as_bytes(), "rate.csv").unwrap_err();
    let message = err.to_string();
    // Row 300 (line 302) is the first 40 ms step.
    assert!(message.starts_with("rate.csv:302:"), "{message}");
    assert!(
        message.contains("changes from 0.020000000 s to 0.040000000 s")
            && message.contains("--accept-gaps"),
        "{message}"
    );
    let read = parse_increments_csv_bytes(text.as_bytes(), "rate.csv", CsvGaps::Accept).unwrap();
    assert_eq!(read.irregularities.len(), 2, "{:?}", read.irregularities);
    assert_eq!(
        read.irregularities[0].kind,
        IrregularityKind::RateChange {
            from_ns: 20_000_000,
            to_ns: 40_000_000
        }
    );
    // The missing row at 25 Hz is a gap of one 40 ms row, not an irregular step.
    assert_eq!(
        read.irregularities[1].kind,
        IrregularityKind::Gap {
            missing_ns: 40_000_000,
            missing_rows: 1
        }
    );
    // Every 25 Hz row covers its 40 ms: nothing is left to bridge but the missing row.
    assert!(
        read.samples[300..]
            .iter()
            .all(|s| s.interval_ns == 40_000_000)
    );
    // The streamed reader says the same.
    let path = std::env::temp_dir().join(format!("sins-rate-{}.csv", std::process::id()));
    std::fs::write(&path, &text).unwrap();
    let stream = sins_io::IncrementCsvStream::open(&path, CsvGaps::Accept).unwrap();
    assert_eq!(stream.irregularities(), read.irregularities.as_slice());
    let streamed: Vec<IncrementSample> = stream.samples().unwrap().map(|s| s.unwrap()).collect();
    assert_eq!(streamed, read.samples);
    let refused = sins_io::IncrementCsvStream::open(&path, CsvGaps::Refuse);
    assert!(refused.unwrap_err().to_string().contains(":302:"));
    std::fs::remove_file(&path).ok();
    // Jitter of a millisecond counter (6 to 9 ms steps) is never taken for a rate change.
    let mut jitter = String::from("time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n");
    let mut t = 0i64;
    for k in 0..2000u64 {
        t += [6, 6, 7, 6, 8, 6, 9, 6, 6, 8][(k * 7 % 10) as usize] * 1_000_000;
        let ts = sins_io::format_ns_as_seconds(t);
        jitter.push_str(&format!("{ts},1e-6,2e-6,3e-6,0.0,0.0,0.098\n"));
    }
    let read = parse_increments_csv_bytes(jitter.as_bytes(), "j.csv", CsvGaps::Accept).unwrap();
    assert!(
        read.irregularities
            .iter()
            .all(|i| i.kind == IrregularityKind::Irregular)
    );
}

#[test]
fn time_steps_that_overflow_are_refused() {
    let text = "time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n-9000000000,0,0,0,0,0,0\n9000000000,0,0,0,0,0,0\n";
    let err = parse_increments_csv(text.as_bytes(), "t.csv").unwrap_err();
    assert!(
        err.to_string().contains("t.csv:3: time step overflows"),
        "{err}"
    );
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let text = format!("\u{feff}{}", csv_rows(10, 10_000_000, &[]));
    assert_eq!(
        parse_increments_csv(text.as_bytes(), "bom.csv")
            .unwrap()
            .samples
            .len(),
        10
    );
}

#[test]
fn huge_fields_and_lines_are_refused_cheaply_and_echoed_briefly() {
    // A 2 MB field: the error quotes 40 characters of it.
    let mut text = String::from("time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n");
    text.push_str("0.01,");
    text.push_str(&"7".repeat(2_000_000));
    text.push_str("x,0,0,0,0,0\n0.02,0,0,0,0,0,0\n");
    let err = parse_increments_csv(text.as_bytes(), "big.csv").unwrap_err();
    let message = err.to_string();
    assert!(message.len() < 300, "{} bytes of error", message.len());
    assert!(message.contains("2000001 bytes"), "{message}");
    // 5 MB of commas on one line: a field-count error, no five million fields collected.
    let mut text = String::from("time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n0.01");
    text.push_str(&",".repeat(5_000_000));
    let err = parse_increments_csv(text.as_bytes(), "commas.csv").unwrap_err();
    assert!(
        err.to_string()
            .contains("expected 7 comma-separated fields, found 5000001"),
        "{err}"
    );
}

#[test]
fn psins_headers_with_impossible_values_are_refused() {
    let header = |lat: &str, weights: &str| {
        format!("0 0 -90.6 0 0 0\n{lat} 108.9 380 0 10 9.780327\n{weights}\n0 0 2 0 0 80\n")
    };
    let ok = header("34.2", "0.1 0.1 0.1 125 125 125");
    assert!(parse_psins_imu(ok.as_bytes(), "ok.imu").is_ok());
    let err = parse_psins_imu(
        header("1000", "0.1 0.1 0.1 125 125 125").as_bytes(),
        "a.imu",
    )
    .unwrap_err();
    assert!(err.to_string().contains("latitude"), "{err}");
    let err = parse_psins_imu(
        header("34.2", "0.1 -0.1 0.1 125 125 125").as_bytes(),
        "b.imu",
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("gyro y pulse weight -0.1"),
        "{err}"
    );
    let err =
        parse_psins_imu(header("34.2", "0.1 0.1 0.1 125 125 0").as_bytes(), "c.imu").unwrap_err();
    assert!(err.to_string().contains("accelerometer z"), "{err}");
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
        Just(5e-324),
        Just(-0.0),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        -1.0..1.0f64,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Every float written reads back to the same bits.
    #[test]
    fn the_csv_round_trips_every_float(values in prop::collection::vec(prop::array::uniform7(any_f64()), 2..20)) {
        let samples: Vec<IncrementSample> = values
            .iter()
            .enumerate()
            .map(|(k, v)| {
                IncrementSample::new(
                    (k as i64 + 1) * 10_000_000,
                    10_000_000,
                    Vector3::new(v[0], v[1], v[2]),
                    Vector3::new(v[3], v[4], v[5]),
                    SensorTemperature::Imu(Celsius(v[6])),
                )
            })
            .collect();
        let mut out = Vec::new();
        write_increments_csv(&mut out, &samples, true).unwrap();
        let back = parse_increments_csv(out.as_slice(), "mem").unwrap();
        for (a, b) in samples.iter().zip(&back.samples) {
            prop_assert_eq!(a.time_ns, b.time_ns);
            for (x, y) in a.gyro.iter().chain(a.accel.iter()).zip(b.gyro.iter().chain(b.accel.iter())) {
                prop_assert_eq!(x.to_bits(), y.to_bits());
            }
            prop_assert_eq!(a.temperature.mean().unwrap().0.to_bits(), b.temperature.mean().unwrap().0.to_bits());
        }
    }

    /// Random bytes and mutations of a valid file: an `Err` or an `Ok`, never a panic.
    #[test]
    fn the_readers_never_panic(
        bytes in prop::collection::vec(any::<u8>(), 0..400),
        cut in 0usize..600,
        flip in prop::collection::vec((0usize..600, any::<u8>()), 0..8),
    ) {
        let _ = parse_increments_csv_bytes(&bytes, "fuzz", CsvGaps::Accept);
        let _ = parse_psins_imu(bytes.as_slice(), "fuzz");
        let _ = sins_io::parse_imu_model(&String::from_utf8_lossy(&bytes), "model.json");
        let mut valid = csv_rows(20, 10_000_000, &[]).into_bytes();
        for (i, b) in &flip {
            let n = valid.len();
            valid[*i % n] = *b;
        }
        valid.truncate(cut.min(valid.len()));
        let _ = parse_increments_csv_bytes(&valid, "fuzz", CsvGaps::Refuse);
        let _ = parse_increments_csv_bytes(&valid, "fuzz", CsvGaps::Accept);
        let mut psins = b"0 0 -90.6 0 0 0\n34.2 108.9 380 0 10 9.780327\n0.1 0.1 0.1 125 125 125\n0 0 2 0 0 80\n1 2 3 4 5 6\n".to_vec();
        for (i, b) in &flip {
            let n = psins.len();
            psins[*i % n] = *b;
        }
        let _ = parse_psins_imu(psins.as_slice(), "fuzz");
        let model = sins_io::imu_model_json(&ImuModel::ideal());
        let mut json = model.into_bytes();
        for (i, b) in &flip {
            let n = json.len();
            json[*i % n] = *b;
        }
        let _ = sins_io::parse_imu_model(&String::from_utf8_lossy(&json), "model.json");
    }
}
