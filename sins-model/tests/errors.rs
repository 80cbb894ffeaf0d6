//! Every error variant of `sins_model::Error`, produced by the input that should produce it.

use nalgebra::{Matrix3, Vector3};
use sins_model::io::csv::parse_increments_csv;
use sins_model::io::psins::{parse_psins_imu, read_psins_imu};
use sins_model::noise::{GaussMarkov, ImuNoise, NoiseSpec};
use sins_model::{Error, ImuModel, PulseQuantizer, TriadModel};

const HEADER: &str = "time,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n";

#[test]
fn non_finite() {
    let err = TriadModel::new(
        Vector3::new(1.0, f64::NAN, 1.0),
        Matrix3::zeros(),
        Vector3::zeros(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::NonFinite {
                what: "scale factor",
                index: 1,
                ..
            }
        ),
        "{err:?}"
    );
    let err = TriadModel::ideal()
        .with_bias(Vector3::new(0.0, 0.0, f64::INFINITY))
        .unwrap_err();
    assert!(matches!(
        err,
        Error::NonFinite {
            what: "bias",
            index: 2,
            ..
        }
    ));
    let mut e = Matrix3::zeros();
    e[(2, 0)] = f64::NAN;
    let err = TriadModel::new(Vector3::repeat(1.0), e, Vector3::zeros()).unwrap_err();
    // Row-major index of (2, 0) is 6.
    assert!(
        matches!(
            err,
            Error::NonFinite {
                what: "misalignment",
                index: 6,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn non_positive_scale() {
    let err = TriadModel::new(
        Vector3::new(1.0, 1.0, 0.0),
        Matrix3::zeros(),
        Vector3::zeros(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::NonPositiveScale { axis: 2, value } if value == 0.0));
    let err = TriadModel::from_k(
        &Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0)),
        Vector3::zeros(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::NonPositiveScale { axis: 0, .. }));
}

#[test]
fn non_zero_misalignment_diagonal() {
    let err = TriadModel::new(
        Vector3::repeat(1.0),
        Matrix3::identity() * 1e-6,
        Vector3::zeros(),
    )
    .unwrap_err();
    assert!(matches!(
        err,
        Error::NonZeroMisalignmentDiagonal { axis: 0, .. }
    ));
}

#[test]
fn absurd_magnitudes_are_out_of_range() {
    // A scale of 1e103 would compensate everything to zero; 1e200 overflowed to NaN unflagged.
    for s in [1e103, 1e200, 1e-30] {
        let err = TriadModel::new(
            Vector3::new(1.0, s, 1.0),
            Matrix3::zeros(),
            Vector3::zeros(),
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                Error::OutOfRange {
                    what: "scale factor",
                    index: 1,
                    ..
                }
            ),
            "{s}: {err}"
        );
    }
    let e = Matrix3::new(0.0, 0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        TriadModel::new(Vector3::repeat(1.0), e, Vector3::zeros()),
        Err(Error::OutOfRange {
            what: "misalignment [rad]",
            ..
        })
    ));
    assert!(matches!(
        TriadModel::ideal().with_bias(Vector3::new(0.0, 0.0, 2e3)),
        Err(Error::OutOfRange {
            what: "bias (output units)",
            index: 2,
            ..
        })
    ));
    let err = TriadModel::ideal()
        .with_bias(Vector3::new(0.0, 0.0, 2e3))
        .unwrap_err();
    assert!(err.to_string().contains("outside"), "{err}");
}

#[test]
fn ill_conditioned() {
    // I + E singular (within the misalignment limit): every row sums to zero.
    let h = -0.5;
    let e = Matrix3::new(0.0, h, h, h, 0.0, h, h, h, 0.0);
    let err = TriadModel::new(Vector3::repeat(1.0), e, Vector3::zeros()).unwrap_err();
    assert!(matches!(err, Error::IllConditioned { .. }), "{err:?}");
    // Nearly singular: condition above the limit but finite.
    let h2 = -0.5 + 1e-9;
    let e = Matrix3::new(0.0, h2, h2, h2, 0.0, h2, h2, h2, 0.0);
    match TriadModel::new(Vector3::repeat(1.0), e, Vector3::zeros()) {
        Err(Error::IllConditioned { condition, limit }) => {
            assert!(condition > limit && condition.is_finite())
        }
        other => panic!("{other:?}"),
    }
    // Scale factors 1e7 apart also exceed the stated limit.
    let err = TriadModel::new(
        Vector3::new(1.0, 1e7, 1.0),
        Matrix3::zeros(),
        Vector3::zeros(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::IllConditioned { .. }));
    assert!(
        TriadModel::new(
            Vector3::new(1.0, 1e5, 1.0),
            Matrix3::zeros(),
            Vector3::zeros()
        )
        .is_ok()
    );
}

#[test]
fn unsupported_schema_version() {
    let json = ImuModel::ideal()
        .to_json()
        .replace("\"schema_version\": 1", "\"schema_version\": 2");
    assert!(matches!(
        ImuModel::from_json(&json),
        Err(Error::UnsupportedSchemaVersion { found: 2, .. })
    ));
}

#[test]
fn invalid_parameter() {
    let err = PulseQuantizer::new(Vector3::new(1e-6, 0.0, 1e-6)).unwrap_err();
    assert!(matches!(
        err,
        Error::InvalidParameter {
            name: "pulse weight",
            ..
        }
    ));
    let err = ImuNoise::new(&NoiseSpec::white(-0.001, 5.0), 1).unwrap_err();
    assert!(matches!(
        err,
        Error::InvalidParameter {
            name: "gyro ARW",
            ..
        }
    ));
    let spec = NoiseSpec {
        gyro_bias_instability_deg_per_h: GaussMarkov {
            sigma: 0.003,
            correlation_time_s: 0.0,
        },
        ..NoiseSpec::default()
    };
    let err = ImuNoise::new(&spec, 1).unwrap_err();
    assert!(matches!(
        err,
        Error::InvalidParameter {
            name: "gyro bias instability correlation time",
            ..
        }
    ));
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
        ImuModel::from_json("{not json"),
        Err(Error::Json(_))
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
        sins_model::io::csv::read_increments_csv("/nonexistent.csv"),
        Err(Error::Io { .. })
    ));
}

#[test]
fn parse_names_the_line() {
    let csv = format!("{HEADER}0.01,0,0,0,0,0,0.098\n0.02,0,zero,0,0,0,0.098\n");
    match parse_increments_csv(csv.as_bytes(), "bad.csv").unwrap_err() {
        Error::Parse {
            source_name,
            line,
            message,
        } => {
            assert_eq!((source_name.as_str(), line), ("bad.csv", 3));
            assert!(message.contains("dtheta_y"), "{message}");
        }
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
