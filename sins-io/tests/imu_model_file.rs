//! The IMU model file and the serde forms of the parameter types: round trips bit for bit,
//! and the errors of bad JSON.

use proptest::prelude::*;
use sins_io::Error;
use sins_model::proptest_support::imu_model;
use sins_model::{Celsius, EulerAngles, ImuModel, SensorTemperature, TriadModel};

fn bits(m: &ImuModel) -> Vec<u64> {
    m.params().iter().map(|x| x.to_bits()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn imu_model_round_trips_exactly(m in imu_model()) {
        let json = sins_io::imu_model_json(&m);
        let back = sins_io::parse_imu_model(&json, "model.json").unwrap();
        prop_assert_eq!(bits(&back), bits(&m));
        // Also through plain serde (as when embedded in another document).
        let back: ImuModel = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        prop_assert_eq!(bits(&back), bits(&m));
        let t: TriadModel = serde_json::from_str(&serde_json::to_string(&m.gyro).unwrap()).unwrap();
        prop_assert_eq!(t, m.gyro);
    }

    #[test]
    fn small_types_round_trip(r in -1e3..1e3f64, p in -1.5..1.5f64, h in -3.2..3.2f64, t in -60.0..90.0f64) {
        let e = EulerAngles::new(r, p, h);
        let back: EulerAngles = serde_json::from_str(&serde_json::to_string(&e).unwrap()).unwrap();
        prop_assert_eq!(back, e);
        let s = SensorTemperature::PerSensor { gyro: [Celsius(t), Celsius(t + 0.1), Celsius(t * 3.0)], accel: [Celsius(-t); 3] };
        let back: SensorTemperature = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        prop_assert_eq!(back, s);
    }
}

#[test]
fn saved_model_has_a_schema_version() {
    let json = sins_io::imu_model_json(&ImuModel::ideal());
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["schema_version"], 1);
    assert_eq!(v["gyro"]["misalignment"][0].as_array().unwrap().len(), 3);
}

#[test]
fn unknown_schema_version_is_refused() {
    let json = sins_io::imu_model_json(&ImuModel::ideal())
        .replace("\"schema_version\": 1", "\"schema_version\": 7");
    match sins_io::parse_imu_model(&json, "model.json") {
        Err(Error::InFile { path, source }) if path == "model.json" => assert!(
            matches!(
                *source,
                Error::Model(sins_model::Error::UnsupportedSchemaVersion {
                    found: 7,
                    supported: 1,
                })
            ),
            "{source:?}"
        ),
        other => panic!("expected UnsupportedSchemaVersion, got {other:?}"),
    }
    // Through plain serde the same condition is an error whose message says so.
    let err = serde_json::from_str::<ImuModel>(&json).unwrap_err();
    assert!(err.to_string().contains("schema version 7"), "{err}");
}

#[test]
fn missing_field_is_refused_by_name() {
    let json = r#"{"schema_version": 1, "gyro": {"scale": [1,1,1], "misalignment": [[0,0,0],[0,0,0],[0,0,0]]},
                   "accel": {"scale": [1,1,1], "misalignment": [[0,0,0],[0,0,0],[0,0,0]], "bias": [0,0,0]}}"#;
    match sins_io::parse_imu_model(json, "model.json") {
        Err(e @ Error::Parse { .. }) => {
            let text = e.to_string();
            assert!(text.starts_with("model.json:"), "{text}");
            assert!(text.contains("missing field `bias`"), "{text}");
        }
        other => panic!("expected a JSON error, got {other:?}"),
    }
    let no_version = r#"{"gyro": {}, "accel": {}}"#;
    assert!(matches!(
        sins_io::parse_imu_model(no_version, "model.json"),
        Err(Error::Parse { .. })
    ));
}

#[test]
fn invalid_values_in_json_are_refused() {
    let json = sins_io::imu_model_json(&ImuModel::ideal());
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let mut bad = v.clone();
    bad["accel"]["scale"][1] = serde_json::json!(-1.0);
    let err = sins_io::parse_imu_model(&bad.to_string(), "model.json").unwrap_err();
    assert!(
        err.to_string()
            .contains("scale factor of axis 1 must be positive"),
        "{err}"
    );
    let mut bad = v;
    bad["gyro"]["extra"] = serde_json::json!(0);
    assert!(
        sins_io::parse_imu_model(&bad.to_string(), "model.json").is_err(),
        "unknown fields are refused"
    );
}
