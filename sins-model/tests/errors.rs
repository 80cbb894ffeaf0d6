//! Every error variant of `sins_model::Error`, produced by the input that should produce it.

use nalgebra::{Matrix3, Vector3};
use sins_model::noise::{GaussMarkov, ImuNoise, NoiseSpec};
use sins_model::{Error, PulseQuantizer, TriadModel};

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
