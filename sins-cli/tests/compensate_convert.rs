//! `sins compensate` and `sins convert`: the outputs equal the library's to the bit, a PSINS log
//! converted and navigated equals the log navigated directly, and bad inputs are refused with
//! nothing written.

mod common;

use common::{data, repo, run, scratch};
use sins_io::{read_increments_csv, read_increments_csv_with};
use sins_model::Compensator;
use sins_tempcomp::{CloseNodes, ModelSpec, OutOfRange, ParameterSet};

fn s(p: &std::path::Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn compensate_equals_the_library_bit_for_bit() {
    let dir = scratch("compensate");
    let out = dir.join("imu.csv");
    let (raw, nodes) = (
        data("drive_raw.csv"),
        repo("sins-tempcomp/examples/data/nodes.json"),
    );
    let r = run(
        "compensate",
        &["--imu", s(&raw), "--nodes", s(&nodes), "--out", s(&out)],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    let written = read_increments_csv(&out).unwrap();
    let table =
        sins_io::read_node_table(&nodes, ParameterSet::PAPER, CloseNodes::default()).unwrap();
    let mut c = ModelSpec::PiecewiseLinear
        .compensator(&table, OutOfRange::default())
        .unwrap();
    let input = read_increments_csv(&raw).unwrap();
    assert_eq!(written.samples.len(), input.samples.len());
    for (w, raw) in written.samples.iter().zip(&input.samples) {
        let expected = c.compensate(raw).sample;
        assert_eq!(w.time_ns, expected.time_ns);
        assert_eq!(w.gyro, expected.gyro);
        assert_eq!(w.accel, expected.accel);
        assert_eq!(w.temperature.mean(), raw.temperature.mean());
    }
    // The compensation changed something (the raw log has the node table's errors).
    assert!(written.samples[10].accel != input.samples[10].accel);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn compensate_refuses_what_it_cannot_compensate() {
    let dir = scratch("compensate-bad");
    let out = dir.join("imu.csv");
    let nodes = repo("sins-tempcomp/examples/data/nodes.json");
    // No temperature column: no sample can be compensated; nothing is written.
    let no_temperature = data("drive.csv");
    let r = run(
        "compensate",
        &[
            "--imu",
            s(&no_temperature),
            "--nodes",
            s(&nodes),
            "--out",
            s(&out),
        ],
    );
    assert_eq!(r.status, 1, "{}", r.stderr);
    assert!(r.stderr.contains("cannot be compensated"), "{}", r.stderr);
    assert!(r.stderr.contains("MISSING_TEMPERATURE"), "{}", r.stderr);
    assert!(!out.exists());
    // A node table that is not one: the file named.
    let bad_nodes = dir.join("nodes.json");
    std::fs::write(&bad_nodes, "{\"schema_version\": 1, \"nodes\": [}").unwrap();
    let raw = data("drive_raw.csv");
    let r = run(
        "compensate",
        &["--imu", s(&raw), "--nodes", s(&bad_nodes), "--out", s(&out)],
    );
    assert_eq!(r.status, 1);
    assert!(r.stderr.contains(s(&bad_nodes)), "{}", r.stderr);
    assert!(!out.exists());
    // The output naming the input is refused before anything is read; bad arguments exit 2.
    let r = run(
        "compensate",
        &["--imu", s(&raw), "--nodes", s(&nodes), "--out", s(&raw)],
    );
    assert_eq!(r.status, 1);
    assert!(r.stderr.contains("names the same file as the input"));
    let r = run(
        "compensate",
        &[
            "--imu",
            s(&raw),
            "--nodes",
            s(&nodes),
            "--model",
            "spline",
            "--out",
            s(&out),
        ],
    );
    assert_eq!(r.status, 2);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_converted_psins_log_navigates_like_the_log_itself() {
    let dir = scratch("convert-psins");
    let log = repo("sins-model/tests/data/lasergyro/lasergyro.imu");
    let (csv, init) = (dir.join("log.csv"), dir.join("log.init.json"));
    let r = run("convert", &["--psins", s(&log), "--out", s(&csv)]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(init.exists(), "the INIT.json beside the CSV");
    let (direct, converted) = (dir.join("direct.csv"), dir.join("converted.csv"));
    let r = run(
        "navigate",
        &[
            "--psins",
            s(&log),
            "--frame",
            "enu",
            "--vertical",
            "hold",
            "--out",
            s(&direct),
        ],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    let r = run(
        "navigate",
        &[
            "--imu",
            s(&csv),
            "--init",
            s(&init),
            "--frame",
            "enu",
            "--vertical",
            "hold",
            "--out",
            s(&converted),
        ],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    let (a, b) = (
        std::fs::read_to_string(&direct).unwrap(),
        std::fs::read_to_string(&converted).unwrap(),
    );
    assert!(a.lines().count() > 10_000);
    assert_eq!(a, b, "the same trajectory to the last digit");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_csv_is_rewritten_exactly_and_gaps_are_refused_unless_accepted() {
    let dir = scratch("convert-csv");
    let input = data("drive_raw.csv");
    let out = dir.join("out.csv");
    let r = run("convert", &["--imu", s(&input), "--out", s(&out)]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let (a, b) = (
        read_increments_csv(&input).unwrap(),
        read_increments_csv(&out).unwrap(),
    );
    assert_eq!(a.samples, b.samples);
    // A dropped row: refused with its line, nothing written; accepted with --accept-gaps.
    let text = std::fs::read_to_string(&input).unwrap();
    let gapped: String = text
        .lines()
        .enumerate()
        .filter(|(k, _)| *k != 500)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    let gap = dir.join("gap.csv");
    std::fs::write(&gap, gapped).unwrap();
    let out2 = dir.join("out2.csv");
    let r = run("convert", &["--imu", s(&gap), "--out", s(&out2)]);
    assert_eq!(r.status, 1);
    assert!(r.stderr.contains(":501"), "{}", r.stderr);
    assert!(!out2.exists());
    let r = run(
        "convert",
        &["--imu", s(&gap), "--accept-gaps", "--out", s(&out2)],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(r.stderr.contains("accepted"), "{}", r.stderr);
    let back = read_increments_csv_with(&out2, sins_io::CsvGaps::Accept).unwrap();
    assert_eq!(back.samples.len(), a.samples.len() - 1);
    // Neither input given, or both: bad arguments.
    assert_eq!(run("convert", &["--out", s(&out2)]).status, 2);
    std::fs::remove_dir_all(&dir).ok();
}
