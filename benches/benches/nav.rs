//! The navigation step and the whole real-time chain.
//!
//! * `nav/update`: `naive` (the plain DCM update of `sins_benches::baseline`), `one_sample`
//!   (one sample per update, corrections from the previous sample) and `two_sample` (two samples
//!   per update). Throughput in updates; inputs are 1000 samples of the docs/experiment.md §6.4 vehicle route at
//!   100 Hz, replayed in a loop.
//! * `nav/chain`: per raw sample, `compensate` (the PWL temperature compensator alone, sample
//!   by sample), `compensate_block` (the same through `Compensator::compensate_block`, in
//!   stages of `CHAIN_STAGE` samples: the batch path), `navigate` (the two-sample mechanization
//!   alone, on compensated samples), `by_hand` (compensate then navigate in one loop), `chain`
//!   ([`sins_nav::CompensatedNavigator::push`]: both in one push) and `chain_block`
//!   ([`sins_nav::CompensatedNavigator::push_block`] over the 1000 samples), so that the chain's
//!   overhead reads as `chain / (compensate + navigate)` and
//!   `chain_block / (compensate_block + navigate)`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use sins_benches::baseline::NaiveStrapdown;
use sins_model::frames::Rfu;
use sins_model::reference::ThermalTruth;
use sins_model::{
    BodySample, Celsius, Compensated, Compensator, EnuRfu, IncrementSample, Mechanization,
    SensorModel, SensorTemperature,
};
use sins_nav::{
    Algorithm, CHAIN_STAGE, ChainStep, CompensatedNavigator, Config, Earth, MotionProfile,
    NavState, Navigator, Strapdown, TrajectoryGenerator, VerticalChannel,
};
use sins_tempcomp::{CloseNodes, ModelSpec, NodeTable, OutOfRange, ParameterSet};

fn route() -> (NavState, Vec<IncrementSample>) {
    let profile = MotionProfile::vehicle_route(1.0, 60.0);
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), 100.0).unwrap();
    let start = generator.initial_state();
    let samples: Vec<IncrementSample> = generator.map(|s| s.imu).skip(1000).take(1000).collect();
    (start.at_time(samples[0].time_ns - 10_000_000), samples)
}

fn strapdown(start: NavState, algorithm: Algorithm) -> Strapdown {
    let mut config = Config::at_rate(100.0);
    config.algorithm = algorithm;
    config.vertical = VerticalChannel::Hold { height_m: 0.0 };
    Strapdown::new(config, start).unwrap()
}

fn update(c: &mut Criterion) {
    let (start, samples) = route();
    let samples: Vec<BodySample<Rfu>> = samples.into_iter().map(BodySample::new).collect();
    let n = samples.len();
    let mut group = c.benchmark_group("nav/update");
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("naive", |b| {
        let mut nav = NaiveStrapdown {
            lat: start.lat_rad(),
            lon: start.lon_rad(),
            h: 0.0,
            v: *start.velocity::<EnuRfu>().raw(),
            c: nalgebra::Rotation3::identity(),
        };
        b.iter(|| {
            for s in &samples {
                let s = s.sample();
                nav.update(black_box(&s.gyro), black_box(&s.accel), 0.01);
            }
            black_box(&nav);
        })
    });
    group.bench_function("one_sample", |b| {
        b.iter_batched_ref(
            || strapdown(start, Algorithm::OneSample),
            |nav| {
                for s in &samples {
                    black_box(nav.push(black_box(s)));
                }
                black_box(nav.state());
            },
            BatchSize::SmallInput,
        )
    });
    group.throughput(Throughput::Elements(n as u64 / 2));
    group.bench_function("two_sample", |b| {
        b.iter_batched_ref(
            || strapdown(start, Algorithm::TwoSample),
            |nav| {
                for s in &samples {
                    black_box(nav.push(black_box(s)));
                }
                black_box(nav.state());
            },
            BatchSize::SmallInput,
        )
    });
    group.finish();
}

fn chain(c: &mut Criterion) {
    let (start, ideal) = route();
    let truth = ThermalTruth::new(2.0);
    let nodes: Vec<_> = [-13.0, 2.0, 17.0, 32.0, 42.0, 52.0]
        .iter()
        .map(|&t| sins_model::TemperatureNode::new(Celsius(t), truth.model_at(t).unwrap()))
        .collect();
    let table = NodeTable::new(&nodes, ParameterSet::PAPER, CloseNodes::Refuse).unwrap();
    let compensator = ModelSpec::PiecewiseLinear
        .compensator(&table, OutOfRange::default())
        .unwrap();
    // Raw samples: the truth sensor at a slowly rising temperature.
    let raw: Vec<BodySample<Rfu>> = ideal
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let t = SensorTemperature::Imu(Celsius(25.0 + 1e-3 * k as f64));
            BodySample::new(truth.forward(&s.with_temperature(t)))
        })
        .collect();
    let compensated: Vec<BodySample<Rfu>> = {
        let mut comp = compensator.clone();
        raw.iter()
            .map(|s| BodySample::new(comp.compensate(s.sample()).sample))
            .collect()
    };
    let n = raw.len();
    let mut group = c.benchmark_group("nav/chain");
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("compensate", |b| {
        let mut comp = compensator.clone();
        b.iter(|| {
            for s in &raw {
                black_box(comp.compensate(black_box(s.sample())));
            }
        })
    });
    group.bench_function("navigate", |b| {
        b.iter_batched_ref(
            || strapdown(start, Algorithm::TwoSample),
            |nav| {
                for s in &compensated {
                    black_box(nav.push(black_box(s)));
                }
                black_box(nav.state());
            },
            BatchSize::SmallInput,
        )
    });
    group.bench_function("by_hand", |b| {
        b.iter_batched_ref(
            || (compensator.clone(), strapdown(start, Algorithm::TwoSample)),
            |(comp, nav)| {
                for s in &raw {
                    let c = comp.compensate(black_box(s.sample()));
                    black_box(nav.push(&BodySample::new(c.sample)));
                }
                black_box(nav.state());
            },
            BatchSize::SmallInput,
        )
    });
    group.bench_function("compensate_block", |b| {
        let mut comp = compensator.clone();
        let mut out = vec![Compensated::default(); CHAIN_STAGE];
        b.iter(|| {
            for raw in raw.chunks(CHAIN_STAGE) {
                comp.compensate_block(black_box(raw), &mut out[..raw.len()]);
                black_box(&out);
            }
        })
    });
    let new_chain = || {
        CompensatedNavigator::new(
            compensator.clone(),
            Navigator::<EnuRfu>::new(strapdown(start, Algorithm::TwoSample)),
        )
    };
    group.bench_function("chain", |b| {
        b.iter_batched_ref(
            new_chain,
            |chain| {
                for s in &raw {
                    black_box(chain.push(black_box(s)));
                }
                black_box(chain.state());
            },
            BatchSize::SmallInput,
        )
    });
    group.bench_function("chain_block", |b| {
        let mut steps = vec![ChainStep::default(); n];
        b.iter_batched_ref(
            new_chain,
            |chain| {
                chain.push_block(black_box(&raw), &mut steps).unwrap();
                black_box(&steps);
                black_box(chain.state());
            },
            BatchSize::SmallInput,
        )
    });
    group.finish();
}

criterion_group!(benches, update, chain);
criterion_main!(benches);
