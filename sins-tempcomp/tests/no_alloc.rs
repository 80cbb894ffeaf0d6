//! The real-time path allocates nothing: a counting global allocator over 1e5 compensated
//! samples, per sample and in batches, for every model.
//!
//! This test has its own `main` (`harness = false`): the allocator counts the whole process, and
//! libtest's own threads allocate now and then.

mod common;

use std::alloc::System;

use common::*;
use nalgebra::Vector3;
use sins_model::{Celsius, CompensationFlags, Compensator, IncrementSample, SensorTemperature};
use sins_tempcomp::{BiasWeight, ModelSpec, OutOfRange, PAPER_LAYOUT, ThermalCompensator};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn main() {
    zero_allocations_over_1e5_compensated_samples();
    println!(
        "no_alloc: zero allocations over 1e5 compensated samples per model, per sample and batched"
    );
}

fn zero_allocations_over_1e5_compensated_samples() {
    let table = truth_table();
    // Everything that may allocate happens before the measured region.
    let mut comps: Vec<_> = ModelSpec::ALL
        .iter()
        .map(|spec| {
            ThermalCompensator::new(
                spec.build(&table, &PAPER_LAYOUT).unwrap(),
                OutOfRange::default(),
            )
            .unwrap()
        })
        .collect();
    let n = 100_000;
    let temps: Vec<f64> = (0..n)
        .map(|k| 20.0 + 12.0 * (k as f64 / n as f64) + if k % 777 == 0 { 40.0 } else { 0.0 })
        .collect();
    let x: Vec<f64> = (0..n).map(|k| 1e-4 * ((k % 13) as f64 - 6.0)).collect();
    let mut out: [Vec<f64>; 6] = core::array::from_fn(|_| vec![0.0; n]);
    let mut flags = vec![CompensationFlags::empty(); n];
    let mut checksum = 0.0;

    let region = Region::new(GLOBAL);
    for c in comps.iter_mut() {
        for k in 0..n {
            let temperature = if k % 1000 == 1 {
                SensorTemperature::Unknown
            } else {
                SensorTemperature::Imu(Celsius(temps[k]))
            };
            let s = IncrementSample::new(
                k as i64 * 10_000_000,
                10_000_000,
                Vector3::new(x[k], -x[k], 2.0 * x[k]),
                Vector3::new(x[k], x[k], 0.098),
                temperature,
            );
            let r = c.compensate(&s);
            checksum += r.sample.gyro.x.abs().min(1.0);
        }
        let union = run_batch(
            c,
            [&x, &x, &x],
            [&x, &x, &x],
            &temps,
            BiasWeight::Constant(0.01),
            &mut out,
            &mut flags,
        )
        .unwrap();
        assert!(union.contains(CompensationFlags::TEMPERATURE_OUT_OF_RANGE));
    }
    let change = region.change();
    assert!(checksum > 0.0);
    assert_eq!(
        change.allocations, 0,
        "allocations on the real-time path: {change:?}"
    );
    assert_eq!(change.reallocations, 0);
}
