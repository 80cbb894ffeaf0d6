//! The real-time chain allocates nothing: compensate (piecewise-linear table) + navigate
//! (two-sample and one-sample) over 1e5 raw samples, pushed one by one and in blocks, with gaps, NaN samples and missing
//! temperatures on the way, under a counting global allocator; and the streaming aligner too.
//!
//! Own `main` (`harness = false`): the allocator counts the whole process, and libtest's threads
//! allocate now and then.

use std::alloc::System;

use sins_model::frames::Rfu;
use sins_model::reference::ThermalTruth;
use sins_model::{
    BodySample, Celsius, EnuRfu, IncrementSample, SensorModel, SensorTemperature, TemperatureNode,
};
use sins_nav::{
    Algorithm, AlignmentTiming, CompensatedNavigator, Config, Earth, MotionProfile, Navigator,
    Position, StaticAligner, StaticAlignerConfig, Strapdown, TrajectoryGenerator, VerticalChannel,
};
use sins_tempcomp::{CloseNodes, ModelSpec, NodeTable, OutOfRange, ParameterSet};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn main() {
    let truth = ThermalTruth::new(2.0);
    let nodes: Vec<TemperatureNode> = [-13.0, 2.0, 17.0, 32.0, 42.0, 52.0]
        .iter()
        .map(|&t| TemperatureNode::new(Celsius(t), truth.model_at(t).unwrap()))
        .collect();
    let table = NodeTable::new(&nodes, ParameterSet::PAPER, CloseNodes::Refuse).unwrap();
    let profile = MotionProfile::vehicle_route(100.0, 900.0);
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), 100.0).unwrap();
    let start = generator.initial_state();
    let raw: Vec<BodySample<Rfu>> = generator
        .take(100_000)
        .enumerate()
        .filter(|(k, _)| k % 9_973 != 17) // dropped samples
        .map(|(k, g)| {
            let temperature = if k % 5_003 < 20 {
                SensorTemperature::Unknown
            } else {
                SensorTemperature::Imu(Celsius(25.0 + 1e-4 * k as f64))
            };
            let mut s: IncrementSample = truth.forward(&g.imu.with_temperature(temperature));
            if k % 7_919 == 3 {
                s.gyro.x = f64::NAN;
            }
            BodySample::new(s)
        })
        .collect();
    // Everything that may allocate happens before the measured region.
    let mut chains: Vec<_> = [Algorithm::TwoSample, Algorithm::OneSample]
        .into_iter()
        .map(|algorithm| {
            let mut config = Config::at_rate(100.0);
            config.algorithm = algorithm;
            config.vertical = VerticalChannel::Hold { height_m: 0.0 };
            let compensator = ModelSpec::PiecewiseLinear
                .compensator(&table, OutOfRange::default())
                .unwrap();
            CompensatedNavigator::new(
                compensator,
                Navigator::<EnuRfu>::new(Strapdown::new(config, start).unwrap()),
            )
        })
        .collect();
    let here = Position::new(start.lat_rad(), start.lon_rad(), 0.0).unwrap();
    let mut aligner = StaticAligner::new(
        &StaticAlignerConfig::new(
            here,
            AlignmentTiming {
                rate_hz: 100.0,
                coarse_s: 30.0,
                fine_s: 30.0,
            },
        )
        .unwrap(),
    )
    .unwrap();
    // The same chains again, fed in blocks.
    let mut block_chains = chains.clone();
    let mut steps = vec![sins_nav::ChainStep::default(); raw.len()];
    let mut advanced = 0usize;
    let mut flagged = 0usize;

    let region = Region::new(GLOBAL);
    for chain in chains.iter_mut() {
        for s in &raw {
            let step = chain.push(s);
            advanced += step.advanced() as usize;
            flagged += !step.is_clean() as usize;
        }
    }
    for chain in block_chains.iter_mut() {
        for (raw, steps) in raw.chunks(1_000).zip(steps.chunks_mut(1_000)) {
            chain.push_block(raw, steps).expect("one step per sample");
        }
        advanced += steps.iter().filter(|s| s.advanced()).count();
        flagged += steps.iter().filter(|s| !s.is_clean()).count();
    }
    for s in raw.iter().take(6_200) {
        aligner.push(s).ok();
    }
    let alignment = aligner.finish();
    let change = region.change();

    assert!(alignment.is_ok(), "{alignment:?}");
    assert!(advanced > 280_000 && flagged > 100, "{advanced} {flagged}");
    for (one, block) in chains.iter().zip(&block_chains) {
        assert_eq!(one.state(), block.state());
    }
    assert_eq!(
        change.allocations, 0,
        "allocations on the real-time chain: {change:?}"
    );
    assert_eq!(change.reallocations, 0);
    println!(
        "chain_no_alloc: zero allocations over 2 × 2 × {} raw samples (compensate + navigate, sample by sample and in blocks, {flagged} flagged) and a streaming alignment",
        raw.len()
    );
}
