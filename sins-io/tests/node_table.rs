//! The node-table file: written by the calibration, read back by the calibration and by the
//! compensation to the bit; bad files refused with the file, the line or the version named.

use sins_io::{
    Error, node_table_json, parse_calibration_table, parse_node_table, read_calibration_table,
    read_node_table,
};
use sins_model::reference::ThermalTruth;
use sins_model::{Celsius, ImuModel, TemperatureNode};
use sins_tempcomp::{CloseNodes, NodeTable, ParameterSet};

const NODES_C: [f64; 6] = [-13.0, 2.0, 17.0, 32.0, 42.0, 52.0];

fn truth_table() -> NodeTable {
    let truth = ThermalTruth::new(2.0);
    let nodes: Vec<TemperatureNode> = NODES_C
        .iter()
        .map(|&t| TemperatureNode::new(Celsius(t), truth.model_at(t).unwrap()))
        .collect();
    NodeTable::new(&nodes, ParameterSet::PAPER, CloseNodes::Merge).unwrap()
}

fn shipped() -> std::path::PathBuf {
    std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../sins-tempcomp/examples/data/nodes.json"
    ))
}

#[test]
fn a_calibration_table_round_trips_to_the_byte() {
    let text = std::fs::read_to_string(shipped()).unwrap();
    let table = read_calibration_table(shipped()).unwrap();
    assert_eq!(table.nodes.len(), 6);
    // Written again, the same bytes (the shipped file ends with a newline).
    assert_eq!(node_table_json(&table) + "\n", text);
    let back = parse_calibration_table(&node_table_json(&table), "mem").unwrap();
    assert_eq!(back, table);
    // The compensation reads the same file: the same nodes, to the bit.
    let compensation = read_node_table(shipped(), ParameterSet::ALL, CloseNodes::Refuse).unwrap();
    for (k, node) in table.nodes.iter().enumerate() {
        assert_eq!(compensation.temperatures_c()[k], node.node.temperature.0);
        assert_eq!(
            compensation.node_model(k).unwrap(),
            node.node.model,
            "node {k}"
        );
    }
}

#[test]
fn a_table_from_sins_calib_loads_and_other_versions_are_refused() {
    let truth = ThermalTruth::new(2.0);
    let node = |t: f64| {
        let m: ImuModel = truth.model_at(t).unwrap();
        serde_json::json!({"temperature_c": t, "gyro": m.gyro, "accel": m.accel, "report": {"method": "four-direction", "anything": 1}})
    };
    let json = serde_json::json!({"schema_version": 1, "nodes": NODES_C.iter().rev().map(|&t| node(t)).collect::<Vec<_>>()})
        .to_string();
    let table = parse_node_table(&json, "mem", ParameterSet::PAPER, CloseNodes::Refuse).unwrap();
    assert_eq!(table.temperatures_c(), &NODES_C);
    assert_eq!(table, truth_table());
    // Another schema version is refused, naming both versions.
    let other = json.replace("\"schema_version\":1", "\"schema_version\":2");
    let err = parse_node_table(&other, "mem", ParameterSet::PAPER, CloseNodes::Refuse).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Model(sins_model::Error::UnsupportedSchemaVersion {
                found: 2,
                supported: 1
            })
        ),
        "{err:?}"
    );
    // From a file: every error names it.
    let dir = std::env::temp_dir().join(format!("sins-io-table-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("nodes.json");
    std::fs::write(&path, &json).unwrap();
    assert_eq!(
        read_node_table(&path, ParameterSet::PAPER, CloseNodes::Refuse).unwrap(),
        table
    );
    std::fs::write(&path, &other).unwrap();
    let err = read_node_table(&path, ParameterSet::PAPER, CloseNodes::Refuse).unwrap_err();
    assert!(
        matches!(err, Error::InFile { .. }) && err.to_string().contains("nodes.json"),
        "{err}"
    );
    let err = read_node_table(
        dir.join("absent.json"),
        ParameterSet::PAPER,
        CloseNodes::Refuse,
    )
    .unwrap_err();
    assert!(err.to_string().contains("absent.json"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
    assert!(matches!(
        parse_node_table(
            "{\"nodes\": 3}",
            "mem",
            ParameterSet::PAPER,
            CloseNodes::Merge
        ),
        Err(Error::Parse { .. })
    ));
}

#[test]
fn an_invalid_model_and_too_many_nodes_are_refused() {
    // A node whose mean scale factor is invalid cannot be built from valid ImuModels: the JSON
    // reader refuses it on its line.
    let json = r#"{"schema_version": 1, "nodes": [{"temperature_c": 0, "gyro": {"scale": [1, 1, -1], "misalignment": [[0,0,0],[0,0,0],[0,0,0]], "bias": [0,0,0]},
                              "accel": {"scale": [1, 1, 1], "misalignment": [[0,0,0],[0,0,0],[0,0,0]], "bias": [0,0,0]}}]}"#;
    let err = parse_node_table(json, "mem", ParameterSet::PAPER, CloseNodes::Merge).unwrap_err();
    assert!(matches!(err, Error::Parse { line: 1, .. }), "{err:?}");
    // Seventeen nodes: more than a compensator holds.
    let truth = ThermalTruth::new(2.0);
    let nodes: Vec<_> = (0..17)
        .map(|k| {
            let t = -20.0 + 4.0 * k as f64;
            let m = truth.model_at(t).unwrap();
            serde_json::json!({"temperature_c": t, "gyro": m.gyro, "accel": m.accel})
        })
        .collect();
    let json = serde_json::json!({"schema_version": 1, "nodes": nodes}).to_string();
    let err = parse_node_table(&json, "mem", ParameterSet::PAPER, CloseNodes::Merge).unwrap_err();
    assert!(
        matches!(
            err,
            Error::NodeTable(sins_tempcomp::Error::TooManyNodes { found: 17, .. })
        ),
        "{err:?}"
    );
    // A calibration table whose temperature is impossible: its own error, from the calibration.
    let err: Error = sins_calib::Error::MissingTemperature { index: 0 }.into();
    assert!(matches!(err, Error::Calibration(_)));
}
