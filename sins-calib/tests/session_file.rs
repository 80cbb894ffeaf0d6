//! The `calibrate` example's session format, end to end: means given inline and an increments CSV.

mod common;

use common::*;
use sins_calib::{LeverArms, Plan, TableGeometry};
use sins_calib::{RunTruth, SimulationConfig, simulate_run};
use sins_io::SessionFile;
use sins_io::write_increments_csv;
use sins_model::reference::example_imu;
use sins_model::{Celsius, SensorTemperature};

#[test]
fn session_file_calibrates_points_from_means_and_from_csv() {
    let (site, truth) = (site(), example_imu());
    let plan = Plan::four_direction(RATE, 25.0).unwrap();
    let dir = std::env::temp_dir().join(format!("sins-calib-session-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Point 1: means inline. Point 2: the +z run as a CSV with a temperature column.
    let mut runs = Vec::new();
    for p in &plan.runs {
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
    // One extra sample: the CSV's first row only marks the start.
    let long = z
        .with_duration(z.duration_s + 0.01)
        .unwrap()
        .with_start_angle(-RATE * 0.01);
    let truth_run = RunTruth {
        temperature: SensorTemperature::Imu(Celsius(33.0)),
        ..RunTruth::default()
    };
    let samples = simulate_run(
        &long,
        &site,
        &truth,
        &SimulationConfig::default(),
        &truth_run,
        0,
    )
    .unwrap();
    let mut file = std::fs::File::create(dir.join("z.csv")).unwrap();
    write_increments_csv(&mut file, &samples, true).unwrap();
    let mut runs2 = runs.clone();
    runs2[2] =
        serde_json::json!({"up_axis": "+z", "table_rate_deg_s": 10.0, "increments_csv": "z.csv"});
    let session = serde_json::json!({
        "site": {"latitude_deg": 40.0, "height_m": 0.0},
        "points": [
            {"temperature_c": 32.0, "runs": runs},
            {"temperature_c": 33.0, "runs": runs2},
        ]
    });
    let path = dir.join("session.json");
    std::fs::write(&path, serde_json::to_string_pretty(&session).unwrap()).unwrap();
    let table = SessionFile::read(&path).unwrap().calibrate(&dir).unwrap();
    assert_eq!(table.nodes.len(), 2);
    assert_eq!(table.nodes[0].node.temperature.0, 32.0);
    assert!((table.nodes[1].node.temperature.0 - 33.0).abs() < 1e-12);
    for node in &table.nodes {
        let m = node.node.model;
        let [sg, eg, bg, sa, ea, ba] = max_errors(&m, &truth);
        assert!(
            sg < 1e-11 && eg < 1e-12 && bg < 1e-13 && sa < 1e-11 && ea < 1e-12 && ba < 1e-11,
            "{:?}",
            max_errors(&m, &truth)
        );
    }
    // The output has the documented layout, and reads back to the same table, bit for bit.
    let v: serde_json::Value = serde_json::from_str(&sins_io::node_table_json(&table)).unwrap();
    assert_eq!(v["schema_version"], 1);
    assert_eq!(
        sins_io::parse_calibration_table(&sins_io::node_table_json(&table), "node table").unwrap(),
        table
    );
    for key in ["temperature_c", "gyro", "accel", "report"] {
        assert!(v["nodes"][1].get(key).is_some(), "missing {key}");
    }
    assert_eq!(
        v["nodes"][0]["accel"]["misalignment"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    // Bad sessions are errors.
    let err =
        SessionFile::from_json(r#"{"site": {"latitude_deg": 40}, "points": []}"#).unwrap_err();
    assert!(err.to_string().contains("height_m"), "{err}");
    let mut bad = session.clone();
    bad["points"][0]["runs"][0]["up_axis"] = serde_json::json!("up");
    assert!(SessionFile::from_json(&bad.to_string()).is_err());
    let mut bad = session;
    bad["points"][0]["runs"][0]
        .as_object_mut()
        .unwrap()
        .remove("duration_s");
    let err = SessionFile::from_json(&bad.to_string())
        .unwrap()
        .calibrate(&dir)
        .unwrap_err();
    assert!(err.to_string().contains("duration_s"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
