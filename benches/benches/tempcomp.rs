//! Temperature compensation on the real-time path (issue: sins-tempcomp benches).
//!
//! Group `tempcomp/<model>/<samples>`, each with:
//! * `naive`: binary search per sample, interpolation, nalgebra `K_a` built and inverted per
//!   sample (the same for every model: it is the plain PWL baseline);
//! * `per_sample`: `ThermalCompensator::compensate` through the `Compensator` trait (cached
//!   segment, precomputed inverses);
//! * `batch_f64`, `batch_f32`: the structure-of-arrays batch entry point;
//! * `streaming_floor`: read every input, write every output, no arithmetic.
//!
//! Throughput is in samples, so every figure reads as a ratio to `naive` and to the floor.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use sins_benches::baseline::NaiveCompensator;
use sins_benches::workload::Workload;
use sins_model::TemperatureNode;
use sins_model::reference::ThermalTruth;
use sins_model::{Celsius, CompensationFlags, Compensator, IncrementSample, SensorTemperature};
use sins_tempcomp::{
    BatchInput, BatchOutput, BiasWeight, ChunkKernel, CloseNodes, LinearFit, NodeTable, OutOfRange,
    PAPER_LAYOUT, ParameterSet, Pchip, PiecewiseLinear, PolynomialFit, RbfNetwork,
    ThermalCompensator,
};

fn table() -> NodeTable {
    let truth = ThermalTruth::new(2.0);
    let nodes: Vec<TemperatureNode> = [-13.0, 2.0, 17.0, 32.0, 42.0, 52.0]
        .iter()
        .map(|&t| TemperatureNode::new(Celsius(t), truth.model_at(t).unwrap()))
        .collect();
    NodeTable::new(&nodes, ParameterSet::PAPER, CloseNodes::Merge).unwrap()
}

/// One group: every path for one model `M` (and its `f32` cast `M32`) at `n` samples.
fn group<M, M32>(c: &mut Criterion, name: &str, model: M, model32: M32, table: &NodeTable, n: usize)
where
    M: ChunkKernel<9, Scalar = f64>,
    M32: ChunkKernel<9, Scalar = f32>,
{
    let naive = NaiveCompensator::new(table);
    let w = Workload::new(n, 7, 600.0);
    let (g32, a32, t32) = w.to_f32();
    let mut comp = ThermalCompensator::new(model, OutOfRange::default()).unwrap();
    let mut comp32 = ThermalCompensator::new(model32, OutOfRange::default()).unwrap();
    let mut out: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; n]);
    let mut out32: [Vec<f32>; 6] = core::array::from_fn(|_| vec![0.0; n]);
    let mut flags = vec![CompensationFlags::empty(); n];
    let mut group = c.benchmark_group(format!("tempcomp/{name}/{n}"));
    group.throughput(Throughput::Elements(n as u64));
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(if n > 10_000 { 4 } else { 2 }));
    if n > 10_000 {
        group.sample_size(20);
    }
    group.bench_function("naive", |b| {
        b.iter(|| {
            for k in 0..n {
                let (g, a) = naive.compensate(
                    &Vector3::new(w.gyro[0][k], w.gyro[1][k], w.gyro[2][k]),
                    &Vector3::new(w.accel[0][k], w.accel[1][k], w.accel[2][k]),
                    w.temperature_c[k],
                    w.dt_s,
                );
                for i in 0..3 {
                    out[i][k] = g[i];
                    out[3 + i][k] = a[i];
                }
            }
            black_box(&mut out);
        })
    });
    group.bench_function("per_sample", |b| {
        b.iter(|| {
            for k in 0..n {
                let s = IncrementSample::new(
                    k as i64 * 10_000_000,
                    10_000_000,
                    Vector3::new(w.gyro[0][k], w.gyro[1][k], w.gyro[2][k]),
                    Vector3::new(w.accel[0][k], w.accel[1][k], w.accel[2][k]),
                    SensorTemperature::Imu(Celsius(w.temperature_c[k])),
                );
                let r = comp.compensate(black_box(&s));
                for i in 0..3 {
                    out[i][k] = r.sample.gyro[i];
                    out[3 + i][k] = r.sample.accel[i];
                }
                flags[k] = r.flags;
            }
            black_box((&mut out, &mut flags));
        })
    });
    group.bench_function("batch_f64", |b| {
        b.iter(|| {
            let input = BatchInput {
                gyro: [&w.gyro[0], &w.gyro[1], &w.gyro[2]],
                accel: [&w.accel[0], &w.accel[1], &w.accel[2]],
                temperature_c: &w.temperature_c,
                bias_weight: BiasWeight::Constant(w.dt_s),
            };
            let [o0, o1, o2, o3, o4, o5] = &mut out;
            let mut output = BatchOutput {
                gyro: [o0, o1, o2],
                accel: [o3, o4, o5],
                flags: &mut flags,
            };
            black_box(
                comp.compensate_batch(black_box(&input), &mut output)
                    .unwrap(),
            );
        })
    });
    group.bench_function("batch_f32", |b| {
        b.iter(|| {
            let input = BatchInput {
                gyro: [&g32[0], &g32[1], &g32[2]],
                accel: [&a32[0], &a32[1], &a32[2]],
                temperature_c: &t32,
                bias_weight: BiasWeight::Constant(w.dt_s as f32),
            };
            let [o0, o1, o2, o3, o4, o5] = &mut out32;
            let mut output = BatchOutput {
                gyro: [o0, o1, o2],
                accel: [o3, o4, o5],
                flags: &mut flags,
            };
            black_box(
                comp32
                    .compensate_batch(black_box(&input), &mut output)
                    .unwrap(),
            );
        })
    });
    group.bench_function("streaming_floor", |b| {
        b.iter(|| {
            // One pass that reads what the batch reads (six triad values and the temperature)
            // and writes what it writes (six values and a flag), with no arithmetic.
            let (t, g, a) = (black_box(&w.temperature_c[..n]), &w.gyro, &w.accel);
            let (g0, g1, g2, a0, a1, a2) = (
                &g[0][..n],
                &g[1][..n],
                &g[2][..n],
                &a[0][..n],
                &a[1][..n],
                &a[2][..n],
            );
            let [o0, o1, o2, o3, o4, o5] = &mut out;
            let (o0, o1, o2, o3, o4, o5) = (
                &mut o0[..n],
                &mut o1[..n],
                &mut o2[..n],
                &mut o3[..n],
                &mut o4[..n],
                &mut o5[..n],
            );
            let f = &mut flags[..n];
            for k in 0..n {
                o0[k] = g0[k];
                o1[k] = g1[k];
                o2[k] = g2[k];
                o3[k] = a0[k];
                o4[k] = a1[k];
                o5[k] = a2[k];
                f[k] = CompensationFlags::from_bits((t[k].to_bits() >> 63) as u8);
            }
            black_box((&mut out, &mut flags));
        })
    });
    group.finish();
}

fn bench(c: &mut Criterion) {
    let table = table();
    for n in [1_000usize, 1_000_000] {
        let pwl = PiecewiseLinear::new(&table, &PAPER_LAYOUT).unwrap();
        group(c, "pwl", pwl, pwl.cast::<f32>(), &table, n);
        let linear = LinearFit::new(&table, &PAPER_LAYOUT).unwrap();
        group(c, "linear", linear, linear.cast::<f32>(), &table, n);
        let poly = PolynomialFit::new(&table, &PAPER_LAYOUT, 3).unwrap();
        group(c, "poly", poly, poly.cast::<f32>(), &table, n);
        let rbf = RbfNetwork::new(&table, &PAPER_LAYOUT).unwrap();
        group(c, "rbf", rbf, rbf.cast::<f32>(), &table, n);
        let pchip = Pchip::new(&table, &PAPER_LAYOUT).unwrap();
        group(c, "pchip", pchip, pchip.cast::<f32>(), &table, n);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
