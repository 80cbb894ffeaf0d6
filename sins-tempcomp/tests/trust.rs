//! The compensator's flags say what they document, on every path, and node tables refuse what
//! they cannot represent instead of merging or nulling it silently.

mod common;

use common::*;
use nalgebra::Vector3;
use sins_model::reference::ThermalTruth;
use sins_model::{
    Celsius, CompensationFlags as F, Compensator, IncrementSample, SensorTemperature,
    TemperatureNode,
};
use sins_tempcomp::{
    BiasWeight, CloseNodes, Error, FULL_LAYOUT, ModelSpec, NodeTable, OutOfRange, PAPER_LAYOUT,
    ParameterSet, PolynomialFit, ThermalCompensator,
};

fn sample(gyro: f64, temperature: SensorTemperature, interval_ns: i64) -> IncrementSample {
    IncrementSample::new(
        interval_ns.max(1),
        interval_ns,
        Vector3::new(gyro, 1e-7, 2e-7),
        Vector3::new(1e-5, -2e-5, 0.098),
        temperature,
    )
}

#[test]
fn wild_extrapolation_is_flagged_invalid_and_nan() {
    let table = truth_table();
    let mut c = ModelSpec::PiecewiseLinear
        .compensator(&table, OutOfRange::Extrapolate)
        .unwrap();
    // At 1e6 °C the extrapolated accelerometer scale factor is negative: that is no sensor.
    let out = c.compensate(&sample(
        1e-6,
        SensorTemperature::Imu(Celsius(1e6)),
        10_000_000,
    ));
    assert!(out.flags.contains(F::INVALID_PARAMETERS), "{:?}", out.flags);
    assert!(out.flags.contains(F::TEMPERATURE_OUT_OF_RANGE));
    assert!(out.sample.accel.iter().all(|v| v.is_nan()));
}

#[test]
fn infinite_temperatures_give_nan_as_documented() {
    let table = truth_table();
    for policy in [
        OutOfRange::Clamp,
        OutOfRange::Extrapolate,
        OutOfRange::default(),
    ] {
        let mut c = ModelSpec::PiecewiseLinear
            .compensator(&table, policy)
            .unwrap();
        for t in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let out = c.compensate(&sample(
                1e-6,
                SensorTemperature::Imu(Celsius(t)),
                10_000_000,
            ));
            assert_eq!(out.flags, F::NON_FINITE_TEMPERATURE, "{t}: {:?}", out.flags);
            assert!(out.flags.output_invalid());
            assert!(
                out.sample
                    .gyro
                    .iter()
                    .chain(out.sample.accel.iter())
                    .all(|v| v.is_nan()),
                "{t}: {:?}",
                out.sample
            );
        }
    }
}

#[test]
fn absurd_intervals_are_flagged() {
    let table = truth_table();
    let mut c = ModelSpec::PiecewiseLinear
        .compensator(&table, OutOfRange::default())
        .unwrap();
    let at = SensorTemperature::Imu(Celsius(25.0));
    for interval in [0, -10_000_000, i64::MAX] {
        let out = c.compensate(&sample(1e-6, at, interval));
        assert!(
            out.flags.contains(F::BAD_INTERVAL),
            "{interval}: {:?}",
            out.flags
        );
    }
    assert!(c.compensate(&sample(1e-6, at, 10_000_000)).flags.is_empty());
}

/// Compensates the same samples on the per-sample path (fast layout), the general path (every
/// parameter tabulated) and the batch path; returns each path's flags.
fn flags_on_every_path(samples: &[IncrementSample]) -> [Vec<F>; 3] {
    let truth = ThermalTruth::new(2.0);
    let nodes: Vec<TemperatureNode> = NODES_C
        .iter()
        .map(|&t| TemperatureNode::new(Celsius(t), truth.model_at(t).unwrap()))
        .collect();
    let paper = NodeTable::new(&nodes, ParameterSet::PAPER, CloseNodes::Refuse).unwrap();
    let full = NodeTable::new(&nodes, ParameterSet::ALL, CloseNodes::Refuse).unwrap();
    let mut fast = ModelSpec::PiecewiseLinear
        .compensator(&paper, OutOfRange::Extrapolate)
        .unwrap();
    let mut general = ThermalCompensator::new(
        ModelSpec::PiecewiseLinear
            .build(&full, &FULL_LAYOUT)
            .unwrap(),
        OutOfRange::Extrapolate,
    )
    .unwrap();
    let per_sample: Vec<F> = samples.iter().map(|s| fast.compensate(s).flags).collect();
    let general: Vec<F> = samples
        .iter()
        .map(|s| general.compensate(s).flags)
        .collect();
    let n = samples.len();
    let col = |f: &dyn Fn(&IncrementSample) -> f64| -> Vec<f64> { samples.iter().map(f).collect() };
    let (gx, gy, gz) = (col(&|s| s.gyro.x), col(&|s| s.gyro.y), col(&|s| s.gyro.z));
    let (ax, ay, az) = (
        col(&|s| s.accel.x),
        col(&|s| s.accel.y),
        col(&|s| s.accel.z),
    );
    let t = col(&|s| s.temperature.mean().map_or(f64::NAN, |t| t.0));
    let w = col(&|s| s.interval_s());
    let mut out: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; n]);
    let mut batch = vec![F::empty(); n];
    let mut c = ModelSpec::PiecewiseLinear
        .compensator(&paper, OutOfRange::Extrapolate)
        .unwrap();
    run_batch(
        &mut c,
        [&gx, &gy, &gz],
        [&ax, &ay, &az],
        &t,
        BiasWeight::PerSample(&w),
        &mut out,
        &mut batch,
    )
    .unwrap();
    [per_sample, general, batch]
}

#[test]
fn every_path_raises_the_same_flags_for_the_same_input() {
    let at = |t: f64| SensorTemperature::Imu(Celsius(t));
    let mut samples = Vec::new();
    for (gyro, temperature, interval) in [
        (1e-6, at(25.0), 10_000_000),
        (f64::NAN, at(25.0), 10_000_000),
        (f64::INFINITY, at(25.0), 10_000_000),
        (1e-6, at(f64::NAN), 10_000_000),
        (1e-6, at(f64::INFINITY), 10_000_000),
        (1e-6, at(-50.0), 10_000_000),
        (1e-6, at(80.0), 10_000_000),
        (1e-6, at(1e6), 10_000_000),
        (1e-6, at(25.0), 0),
        (1e-6, at(25.0), -5),
        (1e-6, at(25.0), 7_200_000_000_000),
    ] {
        // Several of each, so that the batch sees blocks and single samples alike.
        for _ in 0..3 {
            samples.push(sample(gyro, temperature, interval));
        }
    }
    let [per_sample, general, batch] = flags_on_every_path(&samples);
    for (k, s) in samples.iter().enumerate() {
        assert_eq!(per_sample[k], general[k], "sample {k} {s:?}");
        assert_eq!(per_sample[k], batch[k], "sample {k} {s:?}");
    }
    // And they say what happened.
    assert!(per_sample[3].contains(F::NON_FINITE_INPUT));
    assert!(per_sample[21].contains(F::INVALID_PARAMETERS));
    assert!(per_sample[24].contains(F::BAD_INTERVAL) && per_sample[30].contains(F::BAD_INTERVAL));
}

#[test]
fn batch_bias_weights_that_are_not_intervals_are_flagged() {
    let table = truth_table();
    let mut c = ModelSpec::PiecewiseLinear
        .compensator(&table, OutOfRange::default())
        .unwrap();
    let x = vec![1e-6; 4];
    let t = vec![25.0; 4];
    let w = vec![0.01, f64::NAN, f64::INFINITY, -0.01];
    let mut out: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; 4]);
    let mut flags = vec![F::empty(); 4];
    run_batch(
        &mut c,
        [&x, &x, &x],
        [&x, &x, &x],
        &t,
        BiasWeight::PerSample(&w),
        &mut out,
        &mut flags,
    )
    .unwrap();
    assert!(flags[0].is_empty());
    for f in &flags[1..] {
        assert!(f.contains(F::BAD_INTERVAL), "{f:?}");
    }
}

/// A constant weight that is not an interval, over in-range blocks (the fused loop, where the
/// outputs stay finite and only the block's weight test can raise the flag): every sample is
/// flagged; a good one flags none.
#[test]
fn a_constant_bias_weight_that_is_not_an_interval_is_flagged_on_every_sample() {
    let table = truth_table();
    let n = 600;
    let x = vec![1e-6; n];
    let t = vec![25.0; n];
    for (w, bad) in [(0.01, false), (0.0, true), (-0.01, true), (7200.0, true)] {
        let mut c = ModelSpec::PiecewiseLinear
            .compensator(&table, OutOfRange::default())
            .unwrap();
        let mut out: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; n]);
        let mut flags = vec![F::from_bits(0xff); n];
        let union = run_batch(
            &mut c,
            [&x, &x, &x],
            [&x, &x, &x],
            &t,
            BiasWeight::Constant(w),
            &mut out,
            &mut flags,
        )
        .unwrap();
        assert!(out.iter().flatten().all(|v| v.is_finite()), "weight {w}");
        assert_eq!(
            union.contains(F::BAD_INTERVAL),
            bad,
            "weight {w}: {union:?}"
        );
        for (k, f) in flags.iter().enumerate() {
            let expected = if bad { F::BAD_INTERVAL } else { F::empty() };
            assert_eq!(*f, expected, "weight {w} sample {k}");
        }
    }
}

#[test]
fn node_tables_refuse_what_they_cannot_represent() {
    let truth = ThermalTruth::new(2.0);
    let node = |t: f64| TemperatureNode::new(Celsius(t), truth.model_at(25.0).unwrap());
    // A node at 1e308 °C (which used to turn into null in the JSON).
    let err = NodeTable::new(
        &[node(0.0), node(1e308)],
        ParameterSet::PAPER,
        CloseNodes::Merge,
    )
    .unwrap_err();
    assert!(
        matches!(err, Error::TemperatureOutOfRange { index: 1, .. }),
        "{err}"
    );
    assert!(matches!(
        NodeTable::new(
            &[node(-300.0), node(20.0)],
            ParameterSet::PAPER,
            CloseNodes::Merge
        ),
        Err(Error::TemperatureOutOfRange { index: 0, .. })
    ));
    // A chain 0, 0.45, …, 4.95 °C: each close to the next but spanning 5 °C, refused.
    let chain: Vec<TemperatureNode> = (0..12).map(|k| node(0.45 * k as f64)).collect();
    let err = NodeTable::new(&chain, ParameterSet::PAPER, CloseNodes::Merge).unwrap_err();
    assert!(
        matches!(err, Error::AmbiguousMerge { count: 12, .. }),
        "{err}"
    );
    // A duplicate within the spacing is merged, and counted.
    let table = NodeTable::new(
        &[node(10.0), node(10.2), node(20.0)],
        ParameterSet::PAPER,
        CloseNodes::Merge,
    )
    .unwrap();
    assert_eq!((table.len(), table.merged()), (2, 1));
    assert_eq!(table.temperatures_c()[0], 10.1);
    // Indices beyond the table: `None` and an error, not a panic.
    assert!(table.params(20).is_none() && table.params(1).is_some());
    assert!(matches!(
        table.node_model(99),
        Err(Error::NodeIndex { index: 99, len: 2 })
    ));
    assert!(matches!(table.without(7), Err(Error::NodeIndex { .. })));
    // A polynomial degree that overflows is refused, not a panic.
    assert!(matches!(
        PolynomialFit::new(&truth_table(), &PAPER_LAYOUT, usize::MAX),
        Err(Error::InvalidDegree { .. })
    ));
}
