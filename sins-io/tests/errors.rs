//! Every error variant of `sins_io::Error` that a reader produces, from the input that should
//! produce it (the node table's and the calibration session's are in their own files).

use sins_io::{
    Error, imu_model_json, parse_imu_model, parse_increments_csv, parse_psins_imu, read_psins_imu,
};
use sins_model::ImuModel;

const HEADER: &str = "time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n";

#[test]
fn unsupported_schema_version() {
    let json = imu_model_json(&ImuModel::ideal())
        .replace("\"schema_version\": 1", "\"schema_version\": 2");
    let err = parse_imu_model(&json, "imu.json").unwrap_err();
    match &err {
        Error::InFile { path, source } => {
            assert_eq!(path, "imu.json");
            assert!(matches!(
                **source,
                Error::Model(sins_model::Error::UnsupportedSchemaVersion { found: 2, .. })
            ));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn too_short() {
    let err = parse_increments_csv(
        format!("{HEADER}0.01,0,0,0,0,0,0.098\n").as_bytes(),
        "one.csv",
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::TooShort {
                needed: 2,
                found: 1,
                ..
            }
        ),
        "{err:?}"
    );
    let err = parse_increments_csv("".as_bytes(), "empty.csv").unwrap_err();
    assert!(matches!(err, Error::TooShort { .. }));
    let header_only = "0 0 0 0 0 0\n34 108 380 0 10 9.78\n0.1 0.1 0.1 125 125 125\n";
    let err = parse_psins_imu(header_only.as_bytes(), "h.imu").unwrap_err();
    assert!(matches!(
        err,
        Error::TooShort {
            what: "PSINS samples",
            ..
        }
    ));
    let err = parse_psins_imu("% only a comment\n".as_bytes(), "c.imu").unwrap_err();
    assert!(matches!(
        err,
        Error::TooShort {
            what: "PSINS header rows",
            found: 0,
            ..
        }
    ));
}

#[test]
fn json() {
    assert!(matches!(
        parse_imu_model("{not json", "bad.json"),
        Err(Error::Parse { line: 1, .. })
    ));
}

#[test]
fn io() {
    let err = read_psins_imu("/nonexistent/dir/log.imu").unwrap_err();
    match err {
        Error::Io { path, .. } => assert!(path.contains("/nonexistent/dir/log.imu")),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        sins_io::read_increments_csv("/nonexistent.csv"),
        Err(Error::Io { .. })
    ));
}

#[test]
fn parse_names_the_line() {
    let csv = format!("{HEADER}0.01,0,0,0,0,0,0.098\n0.02,0,zero,0,0,0,0.098\n");
    match parse_increments_csv(csv.as_bytes(), "bad.csv").unwrap_err() {
        e @ Error::Parse { .. } => {
            let text = e.to_string();
            let Error::Parse {
                source_name,
                line,
                column,
                field,
                message,
            } = e
            else {
                unreachable!()
            };
            assert_eq!((source_name.as_str(), line), ("bad.csv", 3));
            assert_eq!((column, field.as_deref()), (Some(3), Some("dtheta_y")));
            assert!(message.contains("\"zero\""), "{message}");
            assert_eq!(
                text,
                "bad.csv:3: field `dtheta_y` (column 3): \"zero\" is not a finite number"
            );
        }
        other => panic!("{other:?}"),
    }
    // A JSON error carries the line and the column of the character.
    match parse_imu_model("{\n  \"schema_version\": 1,\n  \"gyro\": 7\n}", "m.json").unwrap_err() {
        Error::Parse {
            line,
            column,
            field,
            ..
        } => assert!(
            line == 3 && column.is_some() && field.is_none(),
            "{line} {column:?}"
        ),
        other => panic!("{other:?}"),
    }
    let csv = format!("{HEADER}0.01,0,0,0,0,0\n");
    assert!(matches!(
        parse_increments_csv(csv.as_bytes(), "x").unwrap_err(),
        Error::Parse { line: 2, .. }
    ));
    let csv = format!("{HEADER}0.01,0,0,0,0,0,NaN\n0.02,0,0,0,0,0,0\n");
    assert!(matches!(
        parse_increments_csv(csv.as_bytes(), "x").unwrap_err(),
        Error::Parse { line: 2, .. }
    ));
    let bad_header = "t,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n";
    assert!(matches!(
        parse_increments_csv(bad_header.as_bytes(), "x").unwrap_err(),
        Error::Parse { line: 1, .. }
    ));
    let typo = "time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z,temprature_c\n";
    assert!(matches!(
        parse_increments_csv(typo.as_bytes(), "x").unwrap_err(),
        Error::Parse { line: 1, .. }
    ));
    let psins =
        "0 0 0 0 0 0\n34 108 380 0 10 9.78\n0.1 0.1 0.1 125 125 125\n1 2 3 4 5 6\n1 2 3.5 4 5 6\n";
    assert!(matches!(
        parse_psins_imu(psins.as_bytes(), "p").unwrap_err(),
        Error::Parse { line: 5, .. }
    ));
    let psins = "0 0 0 0 0 0\n34 108 380 0 0 9.78\n0.1 0.1 0.1 125 125 125\n1 2 3 4 5 6\n";
    assert!(matches!(
        parse_psins_imu(psins.as_bytes(), "p").unwrap_err(),
        Error::Parse { line: 3, .. }
    ));
    let psins = "0 0 0 0 0\n";
    assert!(matches!(
        parse_psins_imu(psins.as_bytes(), "p").unwrap_err(),
        Error::Parse { line: 1, .. }
    ));
}

#[test]
fn non_increasing_time() {
    let csv = format!("{HEADER}0.01,0,0,0,0,0,0.098\n0.02,0,0,0,0,0,0.098\n0.02,0,0,0,0,0,0.098\n");
    match parse_increments_csv(csv.as_bytes(), "t.csv").unwrap_err() {
        Error::NonIncreasingTime {
            line,
            previous_ns,
            time_ns,
            ..
        } => {
            assert_eq!((line, previous_ns, time_ns), (4, 20_000_000, 20_000_000));
        }
        other => panic!("{other:?}"),
    }
    let backwards = format!("{HEADER}0.03,0,0,0,0,0,0\n0.02,0,0,0,0,0,0\n");
    assert!(matches!(
        parse_increments_csv(backwards.as_bytes(), "t").unwrap_err(),
        Error::NonIncreasingTime { line: 3, .. }
    ));
}
