//! The GNSS/INS filter allocates nothing per IMU sample, and the smoother's memory grows with
//! its epochs, not with the samples: a counting global allocator over the forward pass (with
//! and without smoothing), and the peak heap of one hour at 200 Hz with 1 Hz GNSS through the
//! forward filter, the smoother and the output pass (target: 100 MB).
//!
//! Own `main` (`harness = false`): the allocator counts the whole process.

mod sim;

use std::alloc::System;

use sim::*;
use sins_model::frames::Rfu;
use sins_model::{BodySample, IncrementSample, Mechanization};
use sins_nav::filter::{GnssEpoch, GnssIns};
use sins_nav::{Config, Earth, MotionProfile, TrajectoryGenerator};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// The process's peak resident set size \[bytes\] (`VmHWM`), on Linux.
fn peak_rss() -> Option<usize> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn forward_allocations(smooth: bool) -> usize {
    let scenario = Scenario::route(60.0, 840.0, 100.0);
    let mut sim = ImuSimulator::new(ImuTruth::draw(&mut Rng::new(4)), 4);
    let samples: Vec<BodySample<Rfu>> = scenario
        .samples
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let mut s = sim.corrupt(&g.imu);
            if k % 7919 == 5 {
                s.gyro.y = f64::NAN; // replaced by the navigator, counted
            }
            BodySample::new(s)
        })
        .filter(|s| s.sample().time_ns % 9_973_000_000 != 10_000_000) // a dropped sample
        .collect();
    let gnss = GnssPlan::standard();
    let mut rng = Rng::new(4);
    let fixes: Vec<GnssEpoch> = (1..900)
        .map(|s| {
            gnss.fix(
                scenario.truth_at(s * 1_000_000_000),
                &nalgebra::Vector3::zeros(),
                &mut rng,
            )
        })
        .collect();
    let mut filter =
        GnssIns::new(Config::at_rate(100.0), scenario.start, matched_config()).unwrap();
    if smooth {
        filter.enable_smoothing(2000).unwrap(); // 900 fixes + 900 constraints + outage epochs
    }
    let region = Region::new(GLOBAL);
    let mut next = 0;
    let mut applied = 0;
    for s in &samples {
        filter.push(s);
        while next < fixes.len() && fixes[next].time_ns <= filter.state().time_ns() {
            applied += filter.push_gnss(&fixes[next]).unwrap().accepted as usize;
            next += 1;
        }
        // The non-holonomic constraint at 10 Hz (1 Hz when smoothing: every measurement is a
        // smoother epoch of about 16 KB, reserved above).
        let nhc_interval = if smooth { 1_000_000_000 } else { 100_000_000 };
        if filter.state().time_ns() % nhc_interval == 500_000_000 % nhc_interval {
            let _ = filter.push_non_holonomic(0.1, 0.1);
        }
    }
    let change = region.change();
    let count = change.allocations + change.reallocations;
    assert!(applied > 800);
    count
}

/// Peak resident memory over one hour at 200 Hz (forward with smoothing, smoother, output
/// pass), the samples generated on the fly in both passes; and the smoother log's own size.
fn peak_memory_one_hour() -> (Option<usize>, usize, usize, f64) {
    let rate = 200.0;
    let profile = MotionProfile::vehicle_route(60.0, 3540.0);
    let samples = || {
        let mut sim = ImuSimulator::new(ImuTruth::draw(&mut Rng::new(8)), 8);
        TrajectoryGenerator::new(&profile, Earth::wgs84(), rate)
            .unwrap()
            .map(move |g| (sim.corrupt(&g.imu), g.truth))
    };
    let start = TrajectoryGenerator::new(&profile, Earth::wgs84(), rate)
        .unwrap()
        .initial_state();
    let t0 = std::time::Instant::now();
    let mut filter = GnssIns::new(Config::at_rate(rate), start, matched_config()).unwrap();
    filter.enable_smoothing(3700).unwrap();
    let gnss = GnssPlan::standard();
    let mut rng = Rng::new(8);
    for (s, truth) in samples() {
        filter.push(&BodySample::<Rfu>::new(s));
        let now = filter.state().time_ns();
        if now % 1_000_000_000 == 0 && now == s.time_ns {
            filter
                .push_gnss(&gnss.fix(&truth, &nalgebra::Vector3::zeros(), &mut rng))
                .unwrap();
        }
    }
    let log = filter.take_smoother_log().unwrap();
    let (epochs, log_bytes) = (log.len(), log.memory_bytes());
    let run = log.smooth().unwrap();
    let mut rows = 0usize;
    run.replay(
        samples().map(|(s, _): (IncrementSample, _)| BodySample::<Rfu>::new(s)),
        |_| rows += 1,
    )
    .unwrap();
    assert!(rows > 350_000);
    let seconds = t0.elapsed().as_secs_f64();
    (peak_rss(), epochs, log_bytes, seconds)
}

fn main() {
    // The memory figure first, while the process is small.
    let before = peak_rss();
    let (peak, epochs, log_bytes, seconds) = peak_memory_one_hour();
    println!(
        "one hour at 200 Hz with 1 Hz GNSS, forward + smoother + output pass: smoother log {:.1} MB over {epochs} epochs, process peak RSS {} (before: {}) ({seconds:.1} s including generating the data twice)",
        log_bytes as f64 / 1e6,
        peak.map_or("n/a".into(), |p| format!("{:.1} MB", p as f64 / 1e6)),
        before.map_or("n/a".into(), |p| format!("{:.1} MB", p as f64 / 1e6)),
    );
    assert!(log_bytes < 100_000_000);
    if let Some(p) = peak {
        assert!(p < 100_000_000, "peak RSS {p} bytes");
    }
    let plain = forward_allocations(false);
    let smoothing = forward_allocations(true);
    println!(
        "allocations during 900 s of forward filtering at 100 Hz (1 Hz GNSS, non-holonomic constraint, a NaN and a dropped sample): {plain} without smoothing, {smoothing} with smoothing (capacity reserved)"
    );
    assert_eq!(plain, 0);
    assert_eq!(smoothing, 0);
    println!("filter_alloc: ok");
}
