//! One strapdown update (issue: sins-nav bench).
//!
//! Group `nav/update`: `naive` (the plain DCM update of `sins_benches::baseline`), `one_sample`
//! (one sample per update, corrections from the previous sample) and `two_sample` (two samples
//! per update). Throughput is in updates; inputs are 1000 samples of the SPEC vehicle route at
//! 100 Hz, replayed in a loop.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sins_benches::baseline::NaiveStrapdown;
use sins_model::IncrementSample;
use sins_nav::{
    Algorithm, Config, Earth, Mechanization, MotionProfile, Strapdown, TrajectoryGenerator,
    VerticalChannel,
};

fn bench(c: &mut Criterion) {
    let profile = MotionProfile::spec_vehicle(1.0, 60.0);
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), 100.0).unwrap();
    let start = generator.initial_state();
    let samples: Vec<IncrementSample> = generator.map(|s| s.imu).skip(1000).take(1000).collect();
    let n = samples.len();
    let make = |algorithm: Algorithm| {
        let mut config = Config::at_rate(100.0);
        config.algorithm = algorithm;
        config.vertical = VerticalChannel::Hold { height_m: 0.0 };
        Strapdown::new(
            config,
            sins_nav::NavState {
                time_ns: samples[0].time_ns - 10_000_000,
                ..start
            },
        )
        .unwrap()
    };
    let mut group = c.benchmark_group("nav/update");
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("naive", |b| {
        let mut nav = NaiveStrapdown {
            lat: start.lat_rad,
            lon: start.lon_rad,
            h: 0.0,
            v: start.vel_enu_mps,
            c: nalgebra::Rotation3::identity(),
        };
        b.iter(|| {
            for s in &samples {
                nav.update(black_box(&s.gyro), black_box(&s.accel), 0.01);
            }
            black_box(&nav);
        })
    });
    group.bench_function("one_sample", |b| {
        b.iter_batched_ref(
            || make(Algorithm::OneSample),
            |nav| {
                for s in &samples {
                    nav.push(black_box(s)).unwrap();
                }
                black_box(nav.state());
            },
            criterion::BatchSize::SmallInput,
        )
    });
    group.throughput(Throughput::Elements(n as u64 / 2));
    group.bench_function("two_sample", |b| {
        b.iter_batched_ref(
            || make(Algorithm::TwoSample),
            |nav| {
                for s in &samples {
                    nav.push(black_box(s)).unwrap();
                }
                black_box(nav.state());
            },
            criterion::BatchSize::SmallInput,
        )
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
