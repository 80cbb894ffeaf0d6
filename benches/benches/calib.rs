//! Calibration (issue: benches suite): a solve and the mean of a 900 s run.
//!
//! * `calib/solve`: the four-direction solve by the weighted least squares (faer SVD with
//!   refinement, covariance and residuals), by the closed form (8), and by the naive normal
//!   equations (`XWXᵀ` built and inverted explicitly with nalgebra, per sensor row).
//! * `calib/run_mean`: the mean outputs of a 900 s run at 100 Hz (90 000 samples): the
//!   validated, compensated, whole-revolution mean of `sins-calib` against a plain iterator sum.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Matrix4, Vector3, Vector4};
use sins_calib::{
    InputModel, LeverArms, Observation, Plan, RunMeans, Site, SolveOptions, TableGeometry,
    WindowSelection, calibrate, closed_form_four_direction, means_from_increments,
};
use sins_calib::{RunTruth, SimulationConfig, simulate_run};
use sins_model::noise::NoiseSpec;
use sins_model::reference::example_imu;
use sins_model::units::DEG;

fn bench(c: &mut Criterion) {
    let site = Site::from_degrees(40.0, 0.0).unwrap();
    let truth = example_imu();
    let plan = Plan::four_direction(10.0 * DEG, 25.0).unwrap();
    let means: Vec<RunMeans> = plan
        .runs
        .iter()
        .map(|p| {
            let x = p.run.mean_inputs(
                &site,
                &TableGeometry::level(),
                &LeverArms::zero(),
                InputModel::Exact,
            );
            RunMeans::new(
                truth.gyro.measure_rate(&x.angular),
                truth.accel.measure_rate(&x.specific_force),
                p.run.duration_s,
            )
        })
        .collect();
    let obs: Vec<Observation> = plan
        .runs
        .iter()
        .zip(&means)
        .map(|(p, m)| {
            Observation::from_run(
                &p.run,
                m,
                &site,
                &TableGeometry::level(),
                &LeverArms::zero(),
                InputModel::Exact,
            )
        })
        .collect();
    let w = 10.0 * DEG + site.earth_rate_up();
    let g = site.gravity_mps2;
    let gm: [Vector3<f64>; 4] = core::array::from_fn(|m| means[m].gyro());
    let am: [Vector3<f64>; 4] = core::array::from_fn(|m| means[m].accel());

    let mut group = c.benchmark_group("calib/solve");
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    group.throughput(Throughput::Elements(1));
    group.bench_function("naive_normal_equations", |b| {
        b.iter(|| {
            // Per triad and row: (X W Xᵀ)⁻¹ X W y, with the inverse formed explicitly.
            let mut out = [Vector4::zeros(); 6];
            for (t, part) in [true, false].iter().enumerate() {
                let mut n = Matrix4::zeros();
                let mut rhs = [Vector4::zeros(); 3];
                for o in black_box(&obs) {
                    let p = if *part {
                        o.gyro.as_ref().unwrap()
                    } else {
                        o.accel.as_ref().unwrap()
                    };
                    let x = p.input_per_sensor[0];
                    let xv = Vector4::new(x.x, x.y, x.z, 1.0);
                    n += xv * xv.transpose() * o.duration_s;
                    for row in 0..3 {
                        rhs[row] += xv * (p.output[row] * o.duration_s);
                    }
                }
                let inv = n.try_inverse().unwrap();
                for row in 0..3 {
                    out[3 * t + row] = inv * rhs[row];
                }
            }
            black_box(out)
        })
    });
    group.bench_function("least_squares", |b| {
        b.iter(|| black_box(calibrate(black_box(&obs), &SolveOptions::default()).unwrap()))
    });
    group.bench_function("closed_form", |b| {
        b.iter(|| {
            black_box(closed_form_four_direction(black_box(&gm), black_box(&am), w, g).unwrap())
        })
    });
    group.finish();

    let run = plan.runs[2].run;
    let config = SimulationConfig {
        noise: NoiseSpec::white(0.002, 5.0),
        ..SimulationConfig::default()
    };
    let samples = simulate_run(&run, &site, &truth, &config, &RunTruth::default(), 1).unwrap();
    let mut group = c.benchmark_group("calib/run_mean");
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    group.throughput(Throughput::Elements(samples.len() as u64));
    group.bench_function("naive_sum", |b| {
        b.iter(|| {
            let s = black_box(&samples);
            let g: Vector3<f64> = s.iter().map(|x| x.gyro).sum();
            let a: Vector3<f64> = s.iter().map(|x| x.accel).sum();
            black_box((g / 900.0, a / 900.0))
        })
    });
    group.bench_function("means_from_increments", |b| {
        b.iter(|| {
            black_box(
                means_from_increments(
                    "run",
                    black_box(&samples),
                    WindowSelection::WholeRevolutions {
                        table_rate_rad_s: run.table_rate_rad_s,
                    },
                )
                .unwrap(),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
