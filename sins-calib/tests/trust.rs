//! The calibration never turns bad data into a silently wrong node: a dropped row in a turntable
//! CSV, overlapping sections, impossible node temperatures; and no input makes it panic.

mod common;

use common::*;
use proptest::prelude::*;
use sins_calib::{CalibrationWarning, Error, LeverArms, Plan, TableGeometry};
use sins_calib::{RunTruth, SimulationConfig, simulate_run};
use sins_io::SessionFile;
use sins_io::write_increments_csv;
use sins_model::reference::example_imu;
use sins_model::{Celsius, IncrementSample, SensorTemperature};

/// A session directory: the four-direction plan with means inline, except the +z run as an
/// increments CSV from which `drop` removes rows.
fn session_with_csv(tag: &str, drop: &[usize], accept_gaps: bool) -> std::path::PathBuf {
    let (site, truth) = (site(), example_imu());
    let plan = Plan::four_direction(RATE, 25.0).unwrap();
    let dir = std::env::temp_dir().join(format!("sins-calib-trust-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut runs = Vec::new();
    for (r, p) in plan.runs.iter().enumerate() {
        if r == 2 {
            let mut spec = serde_json::json!({"up_axis": "+z", "table_rate_deg_s": 10.0, "increments_csv": "z.csv"});
            if accept_gaps {
                spec["accept_gaps"] = serde_json::json!(true);
            }
            runs.push(spec);
            continue;
        }
        let m = analytic_means(
            &truth,
            &p.run,
            &site,
            &TableGeometry::level(),
            &LeverArms::zero(),
        );
        runs.push(serde_json::json!({
            "up_axis": p.run.orientation.up_axis().unwrap().label(),
            "table_rate_deg_s": 10.0,
            "duration_s": m.duration_s,
            "gyro_mean_rad_s": m.gyro_mean_rad_s,
            "accel_mean_mps2": m.accel_mean_mps2,
        }));
    }
    let z = &plan.runs[2].run;
    let long = z
        .with_duration(z.duration_s + 0.01)
        .unwrap()
        .with_start_angle(-RATE * 0.01);
    let run_truth = RunTruth {
        temperature: SensorTemperature::Imu(Celsius(33.0)),
        ..RunTruth::default()
    };
    let samples: Vec<IncrementSample> = simulate_run(
        &long,
        &site,
        &truth,
        &SimulationConfig::default(),
        &run_truth,
        0,
    )
    .unwrap()
    .into_iter()
    .enumerate()
    .filter(|(k, _)| !drop.contains(k))
    .map(|(_, s)| s)
    .collect();
    let mut file = std::fs::File::create(dir.join("z.csv")).unwrap();
    write_increments_csv(&mut file, &samples, true).unwrap();
    let session = serde_json::json!({
        "site": {"latitude_deg": 40.0, "height_m": 0.0},
        "points": [{"temperature_c": 33.0, "runs": runs}],
    });
    std::fs::write(dir.join("session.json"), session.to_string()).unwrap();
    dir
}

#[test]
fn a_dropped_row_in_a_turntable_csv_is_never_calibrated_silently() {
    // Row 45 000 of 90 000 missing from the +z run.
    let clean_dir = session_with_csv("clean", &[], false);
    let clean = SessionFile::read(&clean_dir.join("session.json"))
        .unwrap()
        .calibrate(&clean_dir)
        .unwrap();
    let dir = session_with_csv("dropped", &[45_000], false);
    let err = SessionFile::read(&dir.join("session.json"))
        .unwrap()
        .calibrate(&dir)
        .unwrap_err();
    let message = err.to_string();
    assert!(
        message.contains("z.csv:45002:") && message.contains("gap"),
        "{message}"
    );
    // Accepted explicitly: the node carries a warning, and the estimate barely moves.
    let dir = session_with_csv("accepted", &[45_000], true);
    let table = SessionFile::read(&dir.join("session.json"))
        .unwrap()
        .calibrate(&dir)
        .unwrap();
    let warnings = &table.nodes[0].report.warnings;
    assert!(
        warnings
            .iter()
            .any(|w| matches!(w, CalibrationWarning::Gaps { gaps: 1, .. })),
        "{warnings:?}"
    );
    let db = (table.nodes[0].node.model.gyro.bias() - clean.nodes[0].node.model.gyro.bias()).norm()
        / sins_model::units::DEG_PER_H;
    eprintln!("gyro bias moved by {db:.2e} deg/h with the gap accepted");
    assert!(db < 1e-3, "{db} deg/h");
    for d in [clean_dir, dir] {
        std::fs::remove_dir_all(d).ok();
    }
}

#[test]
fn overlapping_ferraris_sections_are_refused() {
    let csv = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/ferraris/example_ferraris_session.csv"
    ))
    .unwrap();
    let sections = r#"{"x_p":{"start":540,"end":1700},"x_a":{"start":1620,"end":2361},"y_p":{"start":2814,"end":3298},"y_a":{"start":3740,"end":4152},"z_p":{"start":4522,"end":4975},"z_a":{"start":5376,"end":5983},"x_rot":{"start":6770,"end":7093},"y_rot":{"start":8081,"end":8405},"z_rot":{"start":9205,"end":9512}}"#;
    let err = sins_io::parse_ferraris_session(&csv, sections, "ferraris.csv", 102.4).unwrap_err();
    assert!(
        matches!(&err, sins_io::Error::Calibration(Error::InvalidRun { reason, .. }) if reason.contains("overlap")),
        "{err}"
    );
    let ok = sins_io::parse_ferraris_session(
        &csv,
        &sections.replace("1700", "1271"),
        "ferraris.csv",
        102.4,
    );
    assert!(ok.is_ok());
    assert!(matches!(
        sins_io::parse_ferraris_session(&csv, &sections.replace("1700", "1271"), "f", f64::NAN),
        Err(sins_io::Error::Calibration(Error::InvalidRun { .. }))
    ));
}

#[test]
fn impossible_node_temperatures_are_refused() {
    let model = example_imu();
    let node = |t: f64| {
        serde_json::json!({"temperature_c": t, "gyro": model.gyro, "accel": model.accel,
            "report": {"method": "four-direction", "runs": 4,
                "gyro": {"rank": 4, "condition_number": 1.0, "condition_weighted_normal": 1.0, "dof": 0, "residual_rms": [0.0, 0.0, 0.0], "residuals": []},
                "accel": {"rank": 4, "condition_number": 1.0, "condition_weighted_normal": 1.0, "dof": 0, "residual_rms": [0.0, 0.0, 0.0], "residuals": []},
                "warnings": []}})
    };
    let json = |t: f64| {
        serde_json::json!({"schema_version": 1, "nodes": [node(20.0), node(t)]}).to_string()
    };
    assert!(sins_io::parse_calibration_table(&json(30.0), "node table").is_ok());
    for t in [1e308, -500.0] {
        let err = sins_io::parse_calibration_table(&json(t), "node table").unwrap_err();
        assert!(
            err.to_string().contains("is not a temperature"),
            "{t}: {err}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Mutated session and Ferraris files: an error or a calibration, never a panic.
    #[test]
    fn the_calibration_entry_points_never_panic(
        flips in prop::collection::vec((0usize..4000, any::<u8>()), 1..6),
        cut in 0usize..4000,
    ) {
        let truth = example_imu();
        let site = site();
        let plan = Plan::four_direction(RATE, 25.0).unwrap();
        let runs: Vec<serde_json::Value> = plan.runs.iter().map(|p| {
            let m = analytic_means(&truth, &p.run, &site, &TableGeometry::level(), &LeverArms::zero());
            serde_json::json!({"up_axis": p.run.orientation.up_axis().unwrap().label(),
                "table_rate_deg_s": 10.0, "duration_s": m.duration_s,
                "gyro_mean_rad_s": m.gyro_mean_rad_s, "accel_mean_mps2": m.accel_mean_mps2})
        }).collect();
        let session = serde_json::json!({"site": {"latitude_deg": 40.0, "height_m": 0.0},
            "points": [{"temperature_c": 30.0, "runs": runs}]}).to_string();
        let mut bytes = session.into_bytes();
        for (i, b) in &flips {
            let n = bytes.len();
            bytes[*i % n] = *b;
        }
        bytes.truncate(cut.max(1).min(bytes.len()));
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(s) = SessionFile::from_json(&text) {
            let _ = s.calibrate(std::path::Path::new("/nonexistent"));
        }
        let _ = sins_io::parse_calibration_table(&text, "node table");
        let csv = "n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n0,1,2,3,4,5,6\n1,1,2,3,4,5,6\n";
        let mut csv = csv.as_bytes().to_vec();
        for (i, b) in &flips {
            let n = csv.len();
            csv[*i % n] = *b;
        }
        let sections = r#"{"x_p":{"start":0,"end":1},"x_a":{"start":1,"end":2},"y_p":{"start":0,"end":1},"y_a":{"start":0,"end":1},"z_p":{"start":0,"end":1},"z_a":{"start":0,"end":1},"x_rot":{"start":0,"end":1},"y_rot":{"start":0,"end":1},"z_rot":{"start":0,"end":1}}"#;
        if let Ok(f) = sins_io::parse_ferraris_session(&String::from_utf8_lossy(&csv), sections, "fuzz", 100.0) {
            let _ = f.calibrate(9.8);
        }
    }
}
