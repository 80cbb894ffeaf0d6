//! Every error variant of `sins_tempcomp::Error`, produced by the input that should produce it,
//! and the JSON node table written by sins-calib.

mod common;

use common::*;
use sins_model::reference::ThermalTruth;
use sins_model::{Celsius, TemperatureNode};
use sins_tempcomp::{
    BiasWeight, CloseNodes, Error, MAX_NODES, NodeTable, OutOfRange, PAPER_LAYOUT, ParameterSet,
    PolynomialFit, RangeGuard, RbfNetwork, ThermalCompensator,
};

fn nodes(temps: &[f64]) -> Vec<TemperatureNode> {
    let truth = ThermalTruth::new(2.0);
    temps
        .iter()
        .map(|&t| TemperatureNode::new(Celsius(t), truth.model_at(t.clamp(-40.0, 80.0)).unwrap()))
        .collect()
}

#[test]
fn too_few_nodes() {
    let err = NodeTable::new(&nodes(&[20.0]), ParameterSet::PAPER, CloseNodes::Merge).unwrap_err();
    assert!(matches!(
        err,
        Error::TooFewNodes {
            needed: 2,
            found: 1,
            ..
        }
    ));
    // Two nodes 0.2 °C apart merge into one: too few again.
    let err = NodeTable::new(
        &nodes(&[20.0, 20.2]),
        ParameterSet::PAPER,
        CloseNodes::Merge,
    )
    .unwrap_err();
    assert!(matches!(err, Error::TooFewNodes { found: 1, .. }));
}

#[test]
fn too_many_nodes() {
    let temps: Vec<f64> = (0..=MAX_NODES).map(|k| k as f64).collect();
    assert!(matches!(
        NodeTable::new(&nodes(&temps), ParameterSet::PAPER, CloseNodes::Merge),
        Err(Error::TooManyNodes { .. })
    ));
}

#[test]
fn non_finite_temperature() {
    let mut n = nodes(&[0.0, 10.0, 20.0]);
    n[1].temperature = Celsius(f64::NAN);
    assert!(matches!(
        NodeTable::new(&n, ParameterSet::PAPER, CloseNodes::Merge),
        Err(Error::NonFiniteTemperature { index: 1, .. })
    ));
}

#[test]
fn nodes_too_close_are_refused_or_merged() {
    let n = nodes(&[0.0, 10.0, 10.3, 20.0]);
    let err = NodeTable::new(&n, ParameterSet::PAPER, CloseNodes::Refuse).unwrap_err();
    assert!(
        matches!(err, Error::NodesTooClose { first_c, second_c, .. } if first_c == 10.0 && second_c == 10.3)
    );
    let merged = NodeTable::new(&n, ParameterSet::PAPER, CloseNodes::Merge).unwrap();
    assert_eq!(merged.len(), 3);
    assert!((merged.temperatures_c()[1] - 10.15).abs() < 1e-12);
    // Unsorted input is sorted.
    let t = NodeTable::new(
        &nodes(&[40.0, -10.0, 20.0]),
        ParameterSet::PAPER,
        CloseNodes::Refuse,
    )
    .unwrap();
    assert_eq!(t.temperatures_c(), &[-10.0, 20.0, 40.0]);
}

#[test]
fn invalid_margin() {
    assert!(matches!(
        RangeGuard::<f64>::new(OutOfRange::ExtrapolateLimited { margin_c: -1.0 }, 0.0, 1.0),
        Err(Error::InvalidMargin { .. })
    ));
    let table = truth_table();
    let model = sins_tempcomp::PiecewiseLinear::new(&table, &PAPER_LAYOUT).unwrap();
    let policy = OutOfRange::ExtrapolateLimited { margin_c: f64::NAN };
    assert!(matches!(
        ThermalCompensator::new(model, policy),
        Err(Error::InvalidMargin { .. })
    ));
}

#[test]
fn invalid_degree() {
    let table = truth_table();
    assert!(matches!(
        PolynomialFit::new(&table, &PAPER_LAYOUT, 5),
        Err(Error::InvalidDegree {
            degree: 5,
            needed: 7,
            nodes: 6
        })
    ));
    assert!(PolynomialFit::new(&table, &PAPER_LAYOUT, 4).is_ok());
}

#[test]
fn invalid_rbf() {
    let table = truth_table();
    assert!(matches!(
        RbfNetwork::with(&table, &PAPER_LAYOUT, 0.0, 1e-6),
        Err(Error::InvalidRbf { what: "width", .. })
    ));
    assert!(matches!(
        RbfNetwork::with(&table, &PAPER_LAYOUT, 10.0, -1.0),
        Err(Error::InvalidRbf { what: "ridge", .. })
    ));
}

#[test]
fn singular_fit() {
    // Gaussians far narrower than the spacing, no ridge: still solvable (Φ ≈ I). A width so
    // large that Φ is all ones with no ridge is singular.
    let table = truth_table();
    assert!(RbfNetwork::with(&table, &PAPER_LAYOUT, 1e-3, 0.0).is_ok());
    assert!(matches!(
        RbfNetwork::with(&table, &PAPER_LAYOUT, 1e12, 0.0),
        Err(Error::SingularFit { what: "RBF" })
    ));
}

#[test]
fn length_mismatch() {
    let table = truth_table();
    let model = sins_tempcomp::PiecewiseLinear::new(&table, &PAPER_LAYOUT).unwrap();
    let mut c = ThermalCompensator::new(model, OutOfRange::default()).unwrap();
    let x = vec![0.0; 4];
    let mut o: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; 4]);
    let mut flags = vec![Default::default(); 3];
    let err = run_batch(
        &mut c,
        [&x, &x, &x],
        [&x, &x, &x],
        &x,
        BiasWeight::PerSample(&x),
        &mut o,
        &mut flags,
    )
    .unwrap_err();
    assert!(matches!(
        err,
        Error::LengthMismatch {
            what: "flags",
            found: 3,
            expected: 4
        }
    ));
}

#[test]
fn model_errors() {
    let err: Error = sins_model::Error::NonFinite {
        what: "x",
        index: 0,
        value: f64::NAN,
    }
    .into();
    assert!(matches!(err, Error::Model(_)));
}
