//! The real-time compensator: conformance, docs/temperature.md §3.5 arithmetic against the true model,
//! per-sensor temperatures, the general path, and the batch paths (f64 bit-identical, f32 within a
//! stated tolerance).

mod common;

use common::*;
use nalgebra::Vector3;
use proptest::prelude::*;
use sins_model::TemperatureNode;
use sins_model::proptest_support::{check_compensator, increment_sample};
use sins_model::reference::ThermalTruth;
use sins_model::{
    Celsius, CompensationFlags as F, Compensator, IncrementSample, SensorModel, SensorTemperature,
};
use sins_tempcomp::{
    AnyModel, Arithmetic, BatchInput, BatchLoops, BatchOutput, BiasWeight, FULL_LAYOUT,
    FUSED_DIFFERENCE_ULPS, ModelSpec, OutOfRange, PAPER_LAYOUT, ParameterSet, Real,
    ThermalCompensator,
};

fn compensator(spec: ModelSpec) -> ThermalCompensator<AnyModel<9>, 9> {
    let table = truth_table();
    ThermalCompensator::new(
        spec.build(&table, &PAPER_LAYOUT).unwrap(),
        OutOfRange::default(),
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn every_model_is_a_conforming_compensator(s in increment_sample(), t in -10.0..50.0f64, k in 0usize..5) {
        let mut c = compensator(ModelSpec::ALL[k]);
        let s = s.with_temperature(SensorTemperature::Imu(Celsius(t)));
        check_compensator(&mut c, &s).map_err(TestCaseError::fail)?;
    }
}

#[test]
fn at_the_nodes_pwl_compensation_inverts_the_true_sensor() {
    let truth = ThermalTruth::new(2.0);
    let mut c = compensator(ModelSpec::PiecewiseLinear);
    for &t in &NODES_C {
        let ideal = IncrementSample::new(
            10_000_000,
            10_000_000,
            Vector3::new(1.2e-3, -3.1e-4, 1.7e-3),
            Vector3::new(0.02, -0.01, 0.098),
            SensorTemperature::Imu(Celsius(t)),
        );
        let out = c.compensate(&truth.forward(&ideal));
        // Only the constant parameters (S_g, E, M are the node means = the truth here) and the
        // tabulated ones (exact at nodes) enter: the result is the true increment to rounding.
        assert!(out.flags.is_empty(), "{:?}", out.flags);
        assert!(
            (out.sample.gyro - ideal.gyro).norm() < 1e-17,
            "{t}: {:e}",
            (out.sample.gyro - ideal.gyro).norm()
        );
        assert!((out.sample.accel - ideal.accel).norm() < 1e-16, "{t}");
    }
    // Rates too: the bias enters without the interval.
    let ideal = sins_model::RateSample::new(
        10_000_000,
        10_000_000,
        Vector3::new(0.1, 0.0, 0.0),
        Vector3::new(0.0, 0.0, 9.8),
        SensorTemperature::Imu(Celsius(17.0)),
    );
    let out = c.compensate(&truth.forward(&ideal));
    assert!((out.sample.accel - ideal.accel).norm() < 1e-14);
}

#[test]
fn bad_samples_are_flagged_never_silently_wrong() {
    let mut c = compensator(ModelSpec::PiecewiseLinear);
    let s = IncrementSample::new(
        10,
        10_000_000,
        Vector3::repeat(1e-5),
        Vector3::new(0.0, 0.0, 0.098),
        SensorTemperature::Unknown,
    );
    let out = c.compensate(&s);
    assert!(out.flags.contains(F::MISSING_TEMPERATURE) && !out.sample.is_finite());
    let s = s.with_temperature(SensorTemperature::Imu(Celsius(f64::NAN)));
    let out = c.compensate(&s);
    assert!(out.flags.contains(F::NON_FINITE_TEMPERATURE) && !out.sample.is_finite());
    let s = s.with_temperature(SensorTemperature::Imu(Celsius(70.0)));
    let out = c.compensate(&s);
    assert!(
        out.flags
            .contains(F::TEMPERATURE_OUT_OF_RANGE | F::EXTRAPOLATION_LIMIT_REACHED)
            && out.sample.is_finite()
    );
    let mut s = s.with_temperature(SensorTemperature::Imu(Celsius(20.0)));
    s.interval_ns = 0;
    assert!(c.compensate(&s).flags.contains(F::BAD_INTERVAL));
}

#[test]
fn per_sensor_temperatures_use_each_sensors_own_temperature() {
    let table = truth_table();
    let spec = ModelSpec::PiecewiseLinear;
    let mut c = compensator(spec);
    let gyro_t = [Celsius(10.0), Celsius(20.0), Celsius(30.0)];
    let accel_t = [Celsius(25.0), Celsius(35.0), Celsius(45.0)];
    let s = IncrementSample::new(
        10,
        10_000_000,
        Vector3::new(1e-3, 2e-3, 3e-3),
        Vector3::new(0.01, 0.02, 0.098),
        SensorTemperature::PerSensor {
            gyro: gyro_t,
            accel: accel_t,
        },
    );
    let out = c.compensate(&s);
    // Direct check of the pre-mix quantities: b_g,i at gyro i's temperature, b_a,i and S_a,i at
    // accelerometer i's.
    let kg = c.model();
    let mut v = [0.0; 9];
    let mut cursor = Default::default();
    let mut expected_ug = [0.0; 3];
    let mut expected_ua = [0.0; 3];
    for i in 0..3 {
        sins_tempcomp::TemperatureModel::evaluate(kg, &mut cursor, gyro_t[i].0, &mut v);
        expected_ug[i] = s.gyro[i] - v[i] * s.interval_s();
        sins_tempcomp::TemperatureModel::evaluate(kg, &mut cursor, accel_t[i].0, &mut v);
        expected_ua[i] = (s.accel[i] - v[3 + i] * s.interval_s()) / v[6 + i];
    }
    let m = table.node_model(0).unwrap();
    let ug = m.gyro.k() * out.sample.gyro;
    let ua = (nalgebra::Matrix3::identity() + m.accel.misalignment()) * out.sample.accel;
    for i in 0..3 {
        assert!((ug[i] - expected_ug[i]).abs() < 1e-18, "gyro {i}");
        // The kernel shares one division among the three 1/S_a (a few ulps, as a division).
        assert!(
            (ua[i] - expected_ua[i]).abs() <= 8.0 * f64::EPSILON * expected_ua[i].abs(),
            "accel {i}"
        );
    }
    assert!(out.flags.is_empty());
}

#[test]
fn general_path_tabulating_everything_agrees_with_the_fast_path_on_paper_data() {
    // With every parameter tabulated but only the paper's varying (the others constant), the
    // general path must give what the fast path gives, to rounding.
    let table = truth_table();
    let full_table = {
        let truth = ThermalTruth::new(2.0);
        let nodes: Vec<_> = NODES_C
            .iter()
            .map(|&t| TemperatureNode::new(Celsius(t), truth.model_at(t).unwrap()))
            .collect();
        sins_tempcomp::NodeTable::new(&nodes, ParameterSet::ALL, sins_tempcomp::CloseNodes::Merge)
            .unwrap()
    };
    let fast_model = ModelSpec::PiecewiseLinear
        .build(&table, &PAPER_LAYOUT)
        .unwrap();
    let mut fast = ThermalCompensator::new(fast_model, OutOfRange::default()).unwrap();
    let general_model = ModelSpec::PiecewiseLinear
        .build(&full_table, &FULL_LAYOUT)
        .unwrap();
    let mut general = ThermalCompensator::new(general_model, OutOfRange::default()).unwrap();
    assert!(fast.is_fast_path() && !general.is_fast_path());
    for t in [-13.0, 0.0, 25.5, 52.0, 55.0] {
        let s = IncrementSample::new(
            10,
            10_000_000,
            Vector3::new(1e-3, -2e-3, 3e-3),
            Vector3::new(0.01, 0.02, 0.098),
            SensorTemperature::Imu(Celsius(t)),
        );
        let (a, b) = (fast.compensate(&s), general.compensate(&s));
        assert!(
            (a.sample.gyro - b.sample.gyro).norm() < 1e-17
                && (a.sample.accel - b.sample.accel).norm() < 1e-16,
            "{t}"
        );
        assert_eq!(a.flags, b.flags);
    }
}

/// A deterministic workload at 100 Hz with realistic increments: a slow crossing of the 17 °C
/// node, hovering at the 32 °C node within ±0.03 °C (blocks straddling a node), a warm-up, and a
/// spike out of the table every 1000 samples.
struct Workload {
    g: [Vec<f64>; 3],
    a: [Vec<f64>; 3],
    t: Vec<f64>,
}

impl Workload {
    /// Sample `k` for the per-sample path: 10 ms increments.
    fn sample(&self, k: usize) -> IncrementSample {
        IncrementSample::new(
            (k as i64 + 1) * 10_000_000,
            10_000_000,
            Vector3::new(self.g[0][k], self.g[1][k], self.g[2][k]),
            Vector3::new(self.a[0][k], self.a[1][k], self.a[2][k]),
            SensorTemperature::Imu(Celsius(self.t[k])),
        )
    }
}

fn workload(n: usize) -> Workload {
    let mut rng = Rng(12345);
    let mut w = Workload {
        g: Default::default(),
        a: Default::default(),
        t: Vec::with_capacity(n),
    };
    for k in 0..n {
        let time = k as f64 * 0.01;
        let base = match k * 10 / n {
            0..=2 => 16.5 + 1.5 * k as f64 / (0.3 * n as f64),
            3..=5 => 32.0 + (rng.next() - 0.5) * 0.06,
            _ => 20.0 + 12.0 * (1.0 - (-time / 1200.0).exp()) + (rng.next() - 0.5) * 0.01,
        };
        w.t.push(base + if k % 1000 == 0 { 35.0 } else { 0.0 });
        for i in 0..3 {
            w.g[i].push((rng.next() - 0.5) * 2e-3);
            w.a[i].push((rng.next() - 0.5) * 0.02 + if i == 2 { 0.098 } else { 0.0 });
        }
    }
    w
}

/// Every model, both arithmetics, and both shapes of the fused loops forced (the automatic one
/// is one of them on any machine).
fn every_configuration() -> impl Iterator<Item = (ModelSpec, Arithmetic, BatchLoops)> {
    ModelSpec::ALL.into_iter().flat_map(|s| {
        [Arithmetic::Separate, Arithmetic::Fused]
            .into_iter()
            .flat_map(move |a| {
                [BatchLoops::SplitTriad, BatchLoops::WholeTriad]
                    .into_iter()
                    .map(move |l| (s, a, l))
            })
    })
}

#[test]
fn batch_f64_is_bit_identical_to_the_per_sample_path_for_every_model() {
    let n = 10_000;
    let w = workload(n);
    // This machine's arithmetic, and each one forced: the two paths share it.
    assert_eq!(
        compensator(ModelSpec::PiecewiseLinear).arithmetic(),
        Arithmetic::detect()
    );
    for (spec, arithmetic, loops) in every_configuration() {
        let mut batch = compensator(spec)
            .with_arithmetic(arithmetic)
            .with_batch_loops(loops);
        let mut single = compensator(spec).with_arithmetic(arithmetic);
        let mut out: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; n]);
        let mut flags = vec![F::empty(); n];
        let input = BatchInput {
            gyro: [&w.g[0], &w.g[1], &w.g[2]],
            accel: [&w.a[0], &w.a[1], &w.a[2]],
            temperature_c: &w.t,
            bias_weight: BiasWeight::Constant(0.01),
        };
        let [o0, o1, o2, o3, o4, o5] = &mut out;
        let mut output = BatchOutput {
            gyro: [o0, o1, o2],
            accel: [o3, o4, o5],
            flags: &mut flags,
        };
        let union = batch.compensate_batch(&input, &mut output).unwrap();
        assert!(
            union.contains(F::TEMPERATURE_OUT_OF_RANGE),
            "the workload leaves the table now and then"
        );
        for k in 0..n {
            let s = w.sample(k);
            let r = single.compensate(&s);
            for i in 0..3 {
                assert_eq!(
                    r.sample.gyro[i].to_bits(),
                    out[i][k].to_bits(),
                    "{} {arithmetic:?} {loops:?} sample {k} gyro {i}",
                    spec.name()
                );
                assert_eq!(
                    r.sample.accel[i].to_bits(),
                    out[3 + i][k].to_bits(),
                    "{} {arithmetic:?} {loops:?} sample {k} accel {i}",
                    spec.name()
                );
            }
            assert_eq!(r.flags, flags[k]);
        }
    }
}

/// Bad samples inside blocks whose temperatures are all inside the nodes (the batch's fused
/// loop, not the general chunks that out-of-range temperatures send a block to): a NaN and an
/// infinite input, two finite inputs of a triad whose sum overflows, inputs at the edge of the range, and
/// bias weights that are not intervals. Every output and flag as on the per-sample path, for every
/// model and both arithmetics.
#[test]
fn bad_samples_inside_the_fused_path_are_flagged_as_on_the_per_sample_path() {
    // A run in cache (each shape of the loops) and one from memory (longer than 4096 samples).
    bad_samples_inside_the_fused_path(3_000);
    bad_samples_inside_the_fused_path(9_000);
}

fn bad_samples_inside_the_fused_path(n: usize) {
    let mut w = workload(n);
    for t in &mut w.t {
        *t = t.clamp(NODES_C[0], NODES_C[NODES_C.len() - 1]);
    }
    let mut weights = vec![0.01; n];
    w.g[0][100] = f64::NAN;
    w.a[1][777] = f64::NEG_INFINITY;
    (w.g[1][1200], w.g[2][1200]) = (1.5e308, 1.5e308);
    w.a[0][1900] = -1.7e308;
    w.g[2][1901] = f64::MAX;
    weights[2500] = 0.0;
    weights[2600] = f64::NAN;
    weights[2999] = 7200.0;
    let faulty = [100, 777, 1200, 1900, 1901, 2500, 2600, 2999];
    for (spec, arithmetic, loops) in every_configuration() {
        let mut batch = compensator(spec)
            .with_arithmetic(arithmetic)
            .with_batch_loops(loops);
        let mut single = compensator(spec).with_arithmetic(arithmetic);
        let mut out: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; n]);
        let mut flags = vec![F::from_bits(0xff); n];
        let union = run_batch(
            &mut batch,
            [&w.g[0], &w.g[1], &w.g[2]],
            [&w.a[0], &w.a[1], &w.a[2]],
            &w.t,
            BiasWeight::PerSample(&weights),
            &mut out,
            &mut flags,
        )
        .unwrap();
        let name = format!("{} {loops:?} n={n}", spec.name());
        assert!(
            union.contains(F::NON_FINITE_INPUT | F::BAD_INTERVAL),
            "{name} {arithmetic:?}: {union:?}"
        );
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for k in 0..n {
            // The per-sample path's weight is the sample's 10 ms interval: samples with another
            // weight are checked for their flag, the others bit for bit.
            let r = single.compensate(&w.sample(k));
            if weights[k] == 0.01 {
                for i in 0..3 {
                    assert!(
                        same(r.sample.gyro[i], out[i][k]),
                        "{name} {arithmetic:?} sample {k} gyro {i}"
                    );
                    assert!(
                        same(r.sample.accel[i], out[3 + i][k]),
                        "{name} {arithmetic:?} sample {k} accel {i}"
                    );
                }
                assert_eq!(r.flags, flags[k], "{name} {arithmetic:?} sample {k}");
            } else {
                assert!(
                    flags[k].contains(F::BAD_INTERVAL),
                    "{name} {arithmetic:?} sample {k}: {:?} (weight {} s)",
                    flags[k],
                    weights[k]
                );
            }
            if !faulty.contains(&k) {
                assert!(
                    flags[k].is_empty(),
                    "{name} {arithmetic:?} sample {k}: {:?}",
                    flags[k]
                );
            }
        }
        for k in [100, 777, 1200] {
            assert!(flags[k].contains(F::NON_FINITE_INPUT), "{name} sample {k}");
        }
    }
}

#[test]
fn batch_f32_is_within_its_stated_tolerance() {
    let n = 10_000;
    let w = workload(n);
    let table = truth_table();
    for spec in ModelSpec::ALL {
        let model64 = spec.build(&table, &PAPER_LAYOUT).unwrap();
        let mut c64 = ThermalCompensator::new(model64, OutOfRange::default()).unwrap();
        let mut c32 =
            ThermalCompensator::new(model64.cast::<f32>(), OutOfRange::default()).unwrap();
        let f32v = |v: &Vec<f64>| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
        let (g32, a32, t32) = (
            w.g.each_ref().map(f32v),
            w.a.each_ref().map(f32v),
            f32v(&w.t),
        );
        let mut out64: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; n]);
        let mut out32: [Vec<f32>; 6] = core::array::from_fn(|_| vec![0.0; n]);
        let (mut f64s, mut f32s) = (vec![F::empty(); n], vec![F::empty(); n]);
        {
            let input = BatchInput {
                gyro: [&w.g[0], &w.g[1], &w.g[2]],
                accel: [&w.a[0], &w.a[1], &w.a[2]],
                temperature_c: &w.t,
                bias_weight: BiasWeight::Constant(0.01),
            };
            let [o0, o1, o2, o3, o4, o5] = &mut out64;
            c64.compensate_batch(
                &input,
                &mut BatchOutput {
                    gyro: [o0, o1, o2],
                    accel: [o3, o4, o5],
                    flags: &mut f64s,
                },
            )
            .unwrap();
        }
        {
            let input = BatchInput {
                gyro: [&g32[0], &g32[1], &g32[2]],
                accel: [&a32[0], &a32[1], &a32[2]],
                temperature_c: &t32,
                bias_weight: BiasWeight::Constant(0.01f32),
            };
            let [o0, o1, o2, o3, o4, o5] = &mut out32;
            c32.compensate_batch(
                &input,
                &mut BatchOutput {
                    gyro: [o0, o1, o2],
                    accel: [o3, o4, o5],
                    flags: &mut f32s,
                },
            )
            .unwrap();
        }
        // Stated tolerance: 4 ulp of f32 (4 × 1.19e-7 relative) of the increment magnitude of the
        // triad, i.e. what rounding the inputs, parameters and matrices to f32 costs.
        for k in 0..n {
            let scale_g = (0..3).map(|i| w.g[i][k].abs()).fold(0.0, f64::max);
            let scale_a = (0..3).map(|i| w.a[i][k].abs()).fold(0.0, f64::max);
            for i in 0..3 {
                let eg = (out32[i][k] as f64 - out64[i][k]).abs();
                let ea = (out32[3 + i][k] as f64 - out64[3 + i][k]).abs();
                assert!(
                    eg <= 4.0 * f32::EPSILON as f64 * scale_g,
                    "{} sample {k} gyro {i}: {eg:e} of {scale_g:e}",
                    spec.name()
                );
                assert!(
                    ea <= 4.0 * f32::EPSILON as f64 * scale_a,
                    "{} sample {k} accel {i}: {ea:e} of {scale_a:e}",
                    spec.name()
                );
            }
            assert_eq!(f64s[k], f32s[k]);
        }
    }
}

#[test]
fn batch_refuses_mismatched_lengths() {
    let mut c = compensator(ModelSpec::PiecewiseLinear);
    let x = vec![0.0; 10];
    let short = vec![0.0; 9];
    let mut o: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; 10]);
    let mut flags = vec![F::empty(); 10];
    let err = run_batch(
        &mut c,
        [&x, &x, &short],
        [&x, &x, &x],
        &x,
        BiasWeight::Constant(0.01),
        &mut o,
        &mut flags,
    )
    .unwrap_err();
    assert!(matches!(
        err,
        sins_tempcomp::Error::LengthMismatch {
            what: "gyro z",
            found: 9,
            expected: 10
        }
    ));
}

/// Compensates the workload in batch with `arithmetic`, in `F`.
fn batch_in<Fl: Real>(
    spec: ModelSpec,
    arithmetic: Arithmetic,
    w: &Workload,
) -> ([Vec<Fl>; 6], ThermalCompensator<AnyModel<9, Fl>, 9>) {
    let model = spec
        .build(&truth_table(), &PAPER_LAYOUT)
        .unwrap()
        .cast::<Fl>();
    let mut c = ThermalCompensator::new(model, OutOfRange::default())
        .unwrap()
        .with_arithmetic(arithmetic);
    let n = w.t.len();
    let cast = |v: &Vec<f64>| v.iter().map(|&x| Fl::from_f64(x)).collect::<Vec<Fl>>();
    let (g, a, t) = (
        w.g.each_ref().map(cast),
        w.a.each_ref().map(cast),
        cast(&w.t),
    );
    let mut out: [Vec<Fl>; 6] = core::array::from_fn(|_| vec![Fl::ZERO; n]);
    let mut flags = vec![F::empty(); n];
    let [o0, o1, o2, o3, o4, o5] = &mut out;
    c.compensate_batch(
        &BatchInput {
            gyro: [&g[0], &g[1], &g[2]],
            accel: [&a[0], &a[1], &a[2]],
            temperature_c: &t,
            bias_weight: BiasWeight::Constant(Fl::from_f64(0.01)),
        },
        &mut BatchOutput {
            gyro: [o0, o1, o2],
            accel: [o3, o4, o5],
            flags: &mut flags,
        },
    )
    .unwrap();
    (out, c)
}

/// The largest difference between the fused and the separate arithmetic over the workload, in
/// unit roundoffs of each component's magnitude scale (docs/temperature.md §3.5.2), and whether
/// any component differs at all.
fn fused_difference<Fl: Real>(spec: ModelSpec, w: &Workload, unit_roundoff: f64) -> (f64, bool) {
    let (separate, mut c) = batch_in::<Fl>(spec, Arithmetic::Separate, w);
    let (fused, _) = batch_in::<Fl>(spec, Arithmetic::Fused, w);
    let (mut worst, mut differs) = (0.0f64, false);
    for k in 0..w.t.len() {
        let (v, _) = c.parameters_at(Fl::from_f64(w.t[k]));
        let v = v.map(|x| x.to_f64());
        // Σ_j |K⁻¹_ij| (|ΔN_j| + |b_j Δt|) / S_j with |K⁻¹_ij| ≤ 1.01 (misalignments and scale
        // errors of the truth table are below 1e-3): an upper bound of the magnitude scale.
        let gyro: f64 = (0..3).map(|j| w.g[j][k].abs() + (v[j] * 0.01).abs()).sum();
        let accel: f64 = (0..3)
            .map(|j| (w.a[j][k].abs() + (v[3 + j] * 0.01).abs()) / v[6 + j])
            .sum();
        for i in 0..6 {
            let (a, b) = (separate[i][k].to_f64(), fused[i][k].to_f64());
            if !(a.is_finite() && b.is_finite()) {
                assert_eq!(
                    a.is_nan(),
                    b.is_nan(),
                    "{} sample {k} component {i}",
                    spec.name()
                );
                continue;
            }
            differs |= a != b;
            let scale = 1.01 * if i < 3 { gyro } else { accel };
            worst = worst.max((a - b).abs() / (unit_roundoff * scale));
        }
    }
    (worst, differs)
}

#[test]
fn fused_and_separate_arithmetic_differ_within_the_documented_bound() {
    let w = workload(10_000);
    for spec in ModelSpec::ALL {
        let (worst64, differs64) = fused_difference::<f64>(spec, &w, f64::EPSILON / 2.0);
        let (worst32, differs32) = fused_difference::<f32>(spec, &w, f32::EPSILON as f64 / 2.0);
        println!(
            "{}: largest fused - separate difference {worst64:.2} u (f64), {worst32:.2} u (f32), bound {FUSED_DIFFERENCE_ULPS} u",
            spec.name()
        );
        assert!(
            differs64 && differs32,
            "{}: the fused kernel fuses",
            spec.name()
        );
        assert!(
            worst64 <= FUSED_DIFFERENCE_ULPS,
            "{}: {worst64} u",
            spec.name()
        );
        assert!(
            worst32 <= FUSED_DIFFERENCE_ULPS,
            "{}: {worst32} u",
            spec.name()
        );
    }
}

/// The batch with the caller's scratch and the batch that makes its own only when a chunk needs
/// it (the general layout needs it for every block, the paper's layout for the blocks the spikes
/// out of the table send to the general chunks) give the same bits and flags.
#[test]
fn the_callers_scratch_and_the_batchs_own_give_the_same_bits() {
    let n = 4_000;
    let w = workload(n);
    let truth = ThermalTruth::new(2.0);
    let nodes: Vec<_> = NODES_C
        .iter()
        .map(|&t| TemperatureNode::new(Celsius(t), truth.model_at(t).unwrap()))
        .collect();
    let full_table =
        sins_tempcomp::NodeTable::new(&nodes, ParameterSet::ALL, sins_tempcomp::CloseNodes::Merge)
            .unwrap();
    let general = || {
        ThermalCompensator::new(
            ModelSpec::PiecewiseLinear
                .build(&full_table, &FULL_LAYOUT)
                .unwrap(),
            OutOfRange::default(),
        )
        .unwrap()
    };
    let paper = || compensator(ModelSpec::PiecewiseLinear);
    for (name, a, b) in [
        (
            "general",
            run(&mut general(), &w, true),
            run(&mut general(), &w, false),
        ),
        (
            "paper",
            run(&mut paper(), &w, true),
            run(&mut paper(), &w, false),
        ),
    ] {
        assert!(
            a.2.contains(F::TEMPERATURE_OUT_OF_RANGE),
            "{name}: the spikes"
        );
        assert_eq!(a.1, b.1, "{name}: flags");
        assert_eq!(a.2, b.2, "{name}: union");
        for i in 0..6 {
            for k in 0..n {
                assert_eq!(a.0[i][k].to_bits(), b.0[i][k].to_bits(), "{name} {i} {k}");
            }
        }
    }
}

/// The workload in batch, with the batch's own scratch or the caller's.
fn run<const P: usize>(
    c: &mut ThermalCompensator<AnyModel<P>, P>,
    w: &Workload,
    own: bool,
) -> ([Vec<f64>; 6], Vec<F>, F) {
    let n = w.t.len();
    let mut out: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; n]);
    let mut flags = vec![F::from_bits(0xff); n];
    let [o0, o1, o2, o3, o4, o5] = &mut out;
    let input = BatchInput {
        gyro: [&w.g[0], &w.g[1], &w.g[2]],
        accel: [&w.a[0], &w.a[1], &w.a[2]],
        temperature_c: &w.t,
        bias_weight: BiasWeight::Constant(0.01),
    };
    let mut output = BatchOutput {
        gyro: [o0, o1, o2],
        accel: [o3, o4, o5],
        flags: &mut flags,
    };
    let union = if own {
        c.compensate_batch(&input, &mut output)
    } else {
        let mut scratch = sins_tempcomp::BatchScratch::new();
        c.compensate_batch_with_scratch(&input, &mut output, &mut scratch)
    }
    .unwrap();
    (out, flags, union)
}

/// `valid_interval`: the node range closed at both ends, the piece half-open, a NaN in neither.
#[test]
fn the_valid_interval_is_the_closed_node_range_within_the_half_open_piece() {
    use sins_tempcomp::valid_interval;
    let inside = |(lo, hi): (f64, f64), t: f64| t >= lo && t < hi;
    // The top piece of a piecewise model is unbounded: the top node itself is inside.
    let top = valid_interval((-13.0, 52.0), 42.0, f64::INFINITY);
    assert!(inside(top, 52.0) && inside(top, 42.0));
    assert!(!inside(top, 52.0f64.next_up()) && !inside(top, 42.0f64.next_down()));
    // An interior piece ends before its upper node.
    let mid = valid_interval((-13.0, 52.0), 17.0, 32.0);
    assert!(inside(mid, 17.0) && !inside(mid, 32.0) && inside(mid, 32.0f64.next_down()));
    // The bottom piece is unbounded below: the bottom node is where the range starts.
    let bottom = valid_interval((-13.0, 52.0), f64::NEG_INFINITY, 2.0);
    assert!(inside(bottom, -13.0) && !inside(bottom, (-13.0f64).next_down()));
    for v in [top, mid, bottom] {
        assert!(!inside(v, f64::NAN));
    }
    // In f32 too.
    let top32 = valid_interval((-13.0f32, 52.0f32), 42.0, f32::INFINITY);
    assert!(52.0 >= top32.0 && 52.0 < top32.1 && 52.0f32.next_up() >= top32.1);
}

/// The proof that lets the fused loop divide by the accelerometer scale factors without a test
/// per sample: positive with a margin of half the value on every piece, false otherwise.
#[test]
fn a_scale_factor_is_proven_positive_only_with_its_margin() {
    use sins_tempcomp::{LocalPolynomial, MAX_DEGREE, UpperPiece};
    // Parameter 0: `c₀ + c₁ (T − 20)` on [10, 30).
    let poly = |c0: f64, c1: f64, valid: (f64, f64)| {
        let mut coefficients = [[0.0; MAX_DEGREE + 1]; 1];
        coefficients[0][0] = c0;
        coefficients[0][1] = c1;
        LocalPolynomial::<f64, 1> {
            center: 20.0,
            scale: 1.0,
            degree: 1,
            coefficients,
            upper: None,
            valid,
        }
    };
    let valid = (10.0, 30.0);
    // 1 ± 1e-4/°C: 0.999 to 1.001 over the interval, far above half of 1.
    assert!(poly(1.0, 1e-4, valid).positive_on_valid(0..1));
    // Exactly half at the far end passes; a little less does not.
    assert!(poly(1.0, 0.05, valid).positive_on_valid(0..1));
    assert!(!poly(1.0, 0.0500001, valid).positive_on_valid(0..1));
    // A scale factor that crosses zero inside the interval, a negative one, a NaN, an interval
    // that is not bounded, and a parameter that does not exist.
    assert!(!poly(1.0, 0.2, valid).positive_on_valid(0..1));
    assert!(!poly(-1.0, 0.0, valid).positive_on_valid(0..1));
    assert!(!poly(f64::NAN, 0.0, valid).positive_on_valid(0..1));
    assert!(!poly(1.0, f64::NAN, valid).positive_on_valid(0..1));
    assert!(!poly(1.0, 0.0, (f64::NEG_INFINITY, 30.0)).positive_on_valid(0..1));
    assert!(!poly(1.0, 0.0, (10.0, f64::NAN)).positive_on_valid(0..1));
    assert!(!poly(1.0, 0.0, valid).positive_on_valid(1..2));
    // The upper piece must pass too.
    let mut two = poly(1.0, 1e-4, valid);
    let mut upper = [[0.0; MAX_DEGREE + 1]; 1];
    upper[0][0] = 1.0;
    upper[0][1] = -0.2;
    two.upper = Some(UpperPiece {
        from: 25.0,
        center: 25.0,
        coefficients: upper,
    });
    assert!(!two.positive_on_valid(0..1));
    upper[0][1] = 1e-4;
    two.upper = Some(UpperPiece {
        from: 25.0,
        center: 25.0,
        coefficients: upper,
    });
    assert!(two.positive_on_valid(0..1));
    // Higher degrees: the bound adds |c_m| x̄^m (x̄ = 10 here).
    let mut cubic = poly(1.0, 0.0, valid);
    cubic.degree = 3;
    cubic.coefficients[0][3] = 4e-4; // 0.4 at x̄ = 10: passes
    assert!(cubic.positive_on_valid(0..1));
    cubic.coefficients[0][3] = -6e-4; // 0.6: does not
    assert!(!cubic.positive_on_valid(0..1));
}

/// A model whose accelerometer x scale factor `1 + 0.2 (T − 20)` crosses zero at 15 °C, inside
/// the node range: not a sensor there. Every parameter is one polynomial over the nodes.
#[derive(Clone, Copy, Debug)]
struct Tilted {
    basis: sins_tempcomp::ModelBasis<9>,
}

impl Tilted {
    /// `(c₀, c₁)` of parameter `j` in `T − 20`.
    fn coefficients(j: usize) -> (f64, f64) {
        match j {
            6 => (1.0, 0.2),
            7 | 8 => (1.0, 1e-5),
            _ => (1e-6, 1e-8),
        }
    }
}

impl sins_tempcomp::TemperatureModel<9> for Tilted {
    type Scalar = f64;
    type Cursor = ();

    fn basis(&self) -> &sins_tempcomp::ModelBasis<9> {
        &self.basis
    }

    fn evaluate(&self, cursor: &mut (), t_c: f64, out: &mut [f64; 9]) {
        self.evaluate_with(cursor, t_c, out, Arithmetic::Separate);
    }

    fn evaluate_with(&self, _: &mut (), t_c: f64, out: &mut [f64; 9], arithmetic: Arithmetic) {
        for (j, o) in out.iter_mut().enumerate() {
            let (c0, c1) = Self::coefficients(j);
            *o = arithmetic.mul_add(c1, t_c - 20.0, c0);
        }
    }
}

impl sins_tempcomp::ChunkKernel<9> for Tilted {
    fn candidate_polynomial(
        &self,
        _: &mut (),
        _: f64,
        range_c: (f64, f64),
    ) -> Option<sins_tempcomp::LocalPolynomial<f64, 9>> {
        let mut coefficients = [[0.0; sins_tempcomp::MAX_DEGREE + 1]; 9];
        for (j, c) in coefficients.iter_mut().enumerate() {
            (c[0], c[1]) = Self::coefficients(j);
        }
        Some(sins_tempcomp::LocalPolynomial {
            center: 20.0,
            scale: 1.0,
            degree: 1,
            coefficients,
            upper: None,
            valid: sins_tempcomp::valid_interval(range_c, f64::NEG_INFINITY, f64::INFINITY),
        })
    }
}

/// The fused loop divides by the scale factors without a test per sample only where they are
/// proven positive: with a scale factor that is negative inside the nodes, the batch still flags
/// those samples and gives NaN, exactly as the per-sample path, never a finite wrong number.
#[test]
fn a_scale_factor_that_is_not_positive_inside_the_nodes_is_flagged_by_the_batch() {
    let n = 2_000;
    let mut w = workload(n);
    // 10 °C to 30 °C: the scale factor is negative below 15 °C.
    for (k, t) in w.t.iter_mut().enumerate() {
        *t = 10.0 + 20.0 * k as f64 / n as f64;
    }
    let basis = sins_tempcomp::ModelBasis::new(&truth_table(), &PAPER_LAYOUT);
    for arithmetic in [Arithmetic::Separate, Arithmetic::Fused] {
        for loops in [BatchLoops::SplitTriad, BatchLoops::WholeTriad] {
            let make = || {
                ThermalCompensator::new(Tilted { basis }, OutOfRange::Clamp)
                    .unwrap()
                    .with_arithmetic(arithmetic)
            };
            let (mut batch, mut single) = (make().with_batch_loops(loops), make());
            assert!(batch.is_fast_path());
            let mut out: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; n]);
            let mut flags = vec![F::empty(); n];
            let union = run_batch(
                &mut batch,
                [&w.g[0], &w.g[1], &w.g[2]],
                [&w.a[0], &w.a[1], &w.a[2]],
                &w.t,
                BiasWeight::Constant(0.01),
                &mut out,
                &mut flags,
            )
            .unwrap();
            assert_eq!(union, F::INVALID_PARAMETERS, "{arithmetic:?} {loops:?}");
            let mut invalid = 0;
            for k in 0..n {
                let r = single.compensate(&w.sample(k));
                assert_eq!(r.flags, flags[k], "{arithmetic:?} {loops:?} sample {k}");
                let negative = 1.0 + 0.2 * (w.t[k] - 20.0) <= 0.0;
                assert_eq!(
                    flags[k].contains(F::INVALID_PARAMETERS),
                    negative,
                    "sample {k} at {} °C",
                    w.t[k]
                );
                invalid += negative as usize;
                for i in 0..3 {
                    let (a, b) = (r.sample.accel[i], out[3 + i][k]);
                    assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()));
                    assert_eq!(b.is_nan(), negative, "sample {k} accel {i}");
                    assert_eq!(r.sample.gyro[i].to_bits(), out[i][k].to_bits());
                }
            }
            assert!(invalid > 400, "{invalid} samples below 15 °C");
        }
    }
}

/// The workload's samples as a caller's block (array of structures), of kind `K`, with faults the
/// batch does not take or takes differently: missing and per-sensor temperatures (alone and for a
/// whole stage), NaN temperatures, NaN and overflowing inputs, and intervals that are zero,
/// negative or longer than an hour (for rates the bias weight is 1, so only the interval says
/// so).
fn faulty_block<K: sins_model::SampleKind>(w: &Workload) -> Vec<sins_model::ImuSample<K>> {
    let stage = sins_tempcomp::BLOCK_STAGE;
    (0..w.t.len())
        .map(|k| {
            let s = w.sample(k);
            let mut s = sins_model::ImuSample::<K>::new(
                s.time_ns,
                s.interval_ns,
                s.gyro,
                s.accel,
                s.temperature,
            );
            match k % 500 {
                7 => s.temperature = SensorTemperature::Unknown,
                11 => s.temperature = SensorTemperature::Imu(Celsius(f64::NAN)),
                13 => {
                    let c = Celsius(w.t[k]);
                    s.temperature = SensorTemperature::PerSensor {
                        gyro: [c, Celsius(w.t[k] + 1.0), c],
                        accel: [c; 3],
                    }
                }
                17 => s.gyro.y = f64::NAN,
                19 => s.accel = Vector3::new(f64::MAX, f64::MAX, 0.0),
                23 => s.interval_ns = 0,
                29 => s.interval_ns = -10_000_000,
                31 => s.interval_ns = 3_600_000_000_001,
                _ => {}
            }
            // A whole stage without an IMU temperature.
            if (3 * stage..4 * stage).contains(&k) {
                s.temperature = SensorTemperature::Unknown;
            }
            s
        })
        .collect()
}

/// `Compensator::compensate_block` through the batch is `compensate` sample by sample: every
/// bit of every output and every flag, for every model, arithmetic and loop shape, for
/// increments and rates, over blocks of awkward lengths.
#[test]
fn compensate_block_is_compensate_sample_by_sample_for_every_configuration() {
    let w = workload(3_000);
    for (spec, arithmetic, loops) in every_configuration() {
        block_matches::<sins_model::Increments>(&w, spec, arithmetic, loops);
        block_matches::<sins_model::Rates>(&w, spec, arithmetic, loops);
    }
}

fn block_matches<K: sins_model::SampleKind>(
    w: &Workload,
    spec: ModelSpec,
    arithmetic: Arithmetic,
    loops: BatchLoops,
) {
    let raw = faulty_block::<K>(w);
    let mut block = compensator(spec)
        .with_arithmetic(arithmetic)
        .with_batch_loops(loops);
    let mut single = compensator(spec).with_arithmetic(arithmetic);
    let mut out = vec![sins_model::Compensated::<K>::default(); raw.len()];
    let mut at = 0;
    for n in [1, 63, 64, 65, 700].into_iter().cycle() {
        let n = n.min(raw.len() - at);
        assert_eq!(
            block.compensate_block(&raw[at..at + n], &mut out[at..at + n]),
            n
        );
        at += n;
        if at == raw.len() {
            break;
        }
    }
    let mut seen = F::empty();
    for (k, (s, o)) in raw.iter().zip(&out).enumerate() {
        let r = single.compensate(s);
        let bits = |c: &sins_model::Compensated<K>| {
            let (g, a) = (c.sample.gyro, c.sample.accel);
            // A NaN's sign and payload are not specified by the language: NaN is one value here.
            [g.x, g.y, g.z, a.x, a.y, a.z]
                .map(|v| if v.is_nan() { None } else { Some(v.to_bits()) })
        };
        let context = || format!("{} {arithmetic:?} {loops:?} sample {k}", spec.name());
        assert_eq!(bits(o), bits(&r), "{}", context());
        assert_eq!(o.flags, r.flags, "{}", context());
        assert_eq!(
            (o.sample.time_ns, o.sample.interval_ns),
            (s.time_ns, s.interval_ns),
            "{}",
            context()
        );
        // Debug, so that a NaN reading compares equal to itself.
        assert_eq!(
            format!("{:?}", o.sample.temperature),
            format!("{:?}", s.temperature),
            "{}",
            context()
        );
        seen |= o.flags;
    }
    assert_eq!(
        seen,
        F::TEMPERATURE_OUT_OF_RANGE
            | F::EXTRAPOLATION_LIMIT_REACHED
            | F::NON_FINITE_TEMPERATURE
            | F::MISSING_TEMPERATURE
            | F::NON_FINITE_INPUT
            | F::BAD_INTERVAL,
        "the faults were there to be matched"
    );
}

/// A block and its output of different lengths: the shorter one's worth is compensated, the
/// rest of the output is left as it was, and the count says so.
#[test]
fn compensate_block_does_the_shorter_of_its_two_slices() {
    let w = workload(200);
    let raw = faulty_block::<sins_model::Increments>(&w);
    let mut comp = compensator(ModelSpec::PiecewiseLinear);
    let mut out = vec![sins_model::Compensated::default(); 150];
    // Debug, so that NaN outputs compare equal to themselves.
    let same = |a: &sins_model::Compensated<sins_model::Increments>,
                b: &sins_model::Compensated<sins_model::Increments>| {
        format!("{a:?}") == format!("{b:?}")
    };
    assert_eq!(comp.compensate_block(&raw, &mut out), 150);
    assert!(same(&out[149], &comp.compensate(&raw[149])));
    let mut out = vec![sins_model::Compensated::default(); 250];
    assert_eq!(comp.compensate_block(&raw, &mut out), 200);
    assert!(same(&out[199], &comp.compensate(&raw[199])));
    assert!(same(&out[100], &comp.compensate(&raw[100])));
    assert_eq!(out[200], sins_model::Compensated::default());
}
