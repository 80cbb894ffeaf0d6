//! The GNSS/INS filter over a whole drive: `nav/ekf`.
//!
//! Input: 1800 s of the docs/experiment.md §6.4 vehicle route at 200 Hz (360 000 samples) through a tactical
//! IMU's errors, with 1 Hz GNSS fixes, generated once. Per IMU sample:
//!
//! * `strapdown`: the mechanization alone (the floor);
//! * `forward_every_sample`: the filter with its covariance propagated at every sample (the usual
//!   implementation, KF-GINS's: `F`, `Φ` and `Φ P Φᵀ` per sample), the naive baseline;
//! * `forward`: the filter as configured by default (covariance every 0.1 s, `Φ` from running
//!   sums in between);
//! * `forward_smoother`: the forward pass recording smoother epochs, the backward pass and the
//!   output pass that re-runs the inertial solution and corrects every update (the whole
//!   post-processing).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use sins_model::frames::Rfu;
use sins_model::noise::{ImuNoise, NoiseSpec};
use sins_model::units::{DEG_PER_H, MICRO_G, PPM};
use sins_model::{BodySample, Mechanization};
use sins_nav::filter::{FilterConfig, GnssEpoch, GnssIns};
use sins_nav::{Config, Earth, MotionProfile, NavState, Strapdown, TrajectoryGenerator};

const RATE_HZ: f64 = 200.0;

struct Drive {
    start: NavState,
    samples: Vec<BodySample<Rfu>>,
    fixes: Vec<GnssEpoch>,
}

fn drive() -> Drive {
    let profile = MotionProfile::vehicle_route(60.0, 1740.0);
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), RATE_HZ).unwrap();
    let start = generator.initial_state();
    let mut noise = ImuNoise::new(&NoiseSpec::white(0.003, 5e-4 / MICRO_G), 1).unwrap();
    let (bg, ba) = (
        Vector3::new(0.5, -0.3, 0.4) * DEG_PER_H,
        Vector3::new(150.0, -100.0, 200.0) * MICRO_G,
    );
    let (sg, sa) = (Vector3::repeat(200.0 * PPM), Vector3::repeat(-150.0 * PPM));
    let one = Vector3::repeat(1.0);
    let mut samples = Vec::new();
    let mut fixes = Vec::new();
    for g in generator {
        let s = g.imu;
        let dt = s.interval_s();
        let mut r = s.with_values(
            (one + sg).component_mul(&s.gyro) + bg * dt,
            (one + sa).component_mul(&s.accel) + ba * dt,
        );
        noise.add_to(&mut r);
        samples.push(BodySample::new(r));
        if g.truth.time_ns() % 1_000_000_000 == 0 {
            fixes.push(GnssEpoch {
                time_ns: g.truth.time_ns(),
                lat_rad: g.truth.lat_rad(),
                lon_rad: g.truth.lon_rad(),
                height_m: g.truth.height_m(),
                sigma_enu_m: [0.05, 0.05, 0.1],
                cross_covariance_m2: [0.0; 3],
                velocity: None,
            });
        }
    }
    Drive {
        start,
        samples,
        fixes,
    }
}

fn forward(d: &Drive, config: FilterConfig, smooth: bool) -> GnssIns {
    let mut filter = GnssIns::new(Config::at_rate(RATE_HZ), d.start, config).unwrap();
    if smooth {
        filter.enable_smoothing(d.fixes.len() + 1900).unwrap();
    }
    let mut next = 0;
    for s in &d.samples {
        filter.push(black_box(s));
        while next < d.fixes.len() && d.fixes[next].time_ns <= filter.state().time_ns() {
            black_box(filter.push_gnss(&d.fixes[next]).unwrap());
            next += 1;
        }
    }
    filter
}

fn ekf(c: &mut Criterion) {
    let d = drive();
    let mut group = c.benchmark_group("nav/ekf");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(12));
    group.throughput(Throughput::Elements(d.samples.len() as u64));
    group.bench_function("strapdown", |b| {
        b.iter(|| {
            let mut nav = Strapdown::new(Config::at_rate(RATE_HZ), d.start).unwrap();
            for s in &d.samples {
                black_box(nav.push(black_box(s)));
            }
            black_box(*nav.state())
        })
    });
    let every_sample = FilterConfig {
        covariance_interval_ns: (1e9 / RATE_HZ) as i64,
        ..FilterConfig::default()
    };
    group.bench_function("forward_every_sample", |b| {
        b.iter(|| black_box(*forward(&d, every_sample, false).state()))
    });
    group.bench_function("forward", |b| {
        b.iter(|| black_box(*forward(&d, FilterConfig::default(), false).state()))
    });
    group.bench_function("forward_smoother", |b| {
        b.iter(|| {
            let mut filter = forward(&d, FilterConfig::default(), true);
            let run = filter.take_smoother_log().unwrap().smooth().unwrap();
            let mut last = None;
            run.replay(d.samples.iter().copied(), |row| last = Some(row.state))
                .unwrap();
            black_box(last)
        })
    });
    group.finish();
}

criterion_group!(benches, ekf);
criterion_main!(benches);
