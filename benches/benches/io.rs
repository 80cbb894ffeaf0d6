//! Reading increments and writing trajectories, per sample, beside the navigation step.
//!
//! Group `io/csv` (throughput in samples): `read_naive` (line by line, a `String` and a `Vec` of
//! fields per line, `str::parse`), `read` (the sins-model reader: one pass over the bytes, no
//! per-line allocation, gap detection), `write_naive` (`write!` with `{:?}` per float) and
//! `write_trajectory` (the sins-nav writer: shortest round-trip floats, exact times). Inputs: 10⁴
//! samples of the docs/experiment.md §6.4 vehicle route at 100 Hz, in memory.

use std::hint::black_box;
use std::io::{BufRead, Write};
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sins_io::{Convention, TrajectoryRow, write_trajectory};
use sins_io::{CsvGaps, parse_increments_csv_bytes, write_increments_csv};
use sins_nav::{Earth, MotionProfile, TrajectoryGenerator};

fn bench(c: &mut Criterion) {
    let profile = MotionProfile::vehicle_route(10.0, 200.0);
    let generated: Vec<_> = TrajectoryGenerator::new(&profile, Earth::wgs84(), 100.0)
        .unwrap()
        .take(10_000)
        .collect();
    let samples: Vec<_> = generated.iter().map(|g| g.imu).collect();
    let rows: Vec<TrajectoryRow> = generated
        .iter()
        .map(|g| TrajectoryRow {
            time_ns: g.truth.time_ns(),
            state: g.truth,
        })
        .collect();
    let mut csv = Vec::new();
    write_increments_csv(&mut csv, &samples, false).unwrap();
    let n = samples.len();
    let mut group = c.benchmark_group("io/csv");
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("read_naive", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(n);
            for line in black_box(csv.as_slice()).lines().skip(1) {
                let line = line.unwrap();
                let fields: Vec<&str> = line.split(',').collect();
                let v: Vec<f64> = fields[1..].iter().map(|f| f.parse().unwrap()).collect();
                out.push((fields[0].parse::<f64>().unwrap(), v));
            }
            black_box(out);
        })
    });
    group.bench_function("read", |b| {
        b.iter(|| {
            black_box(
                parse_increments_csv_bytes(black_box(&csv), "bench", CsvGaps::Refuse).unwrap(),
            )
        })
    });
    let mut out = Vec::with_capacity(csv.len() * 2);
    group.bench_function("write_naive", |b| {
        b.iter(|| {
            out.clear();
            for r in &rows {
                let s = &r.state;
                writeln!(
                    out,
                    "{},{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
                    r.time_ns as f64 * 1e-9,
                    s.lat_rad(),
                    s.lon_rad(),
                    s.height_m(),
                    s.vel_east_mps(),
                    s.vel_north_mps(),
                    s.vel_up_mps(),
                    s.euler().heading_rad
                )
                .unwrap();
            }
            black_box(&out);
        })
    });
    group.bench_function("write_trajectory", |b| {
        b.iter(|| {
            out.clear();
            write_trajectory(&mut out, black_box(&rows), Convention::Ned).unwrap();
            black_box(&out);
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
