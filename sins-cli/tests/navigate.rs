//! `sins navigate` and `sins align` behave as users expect: `--help`, unknown flags and bad values
//! (exit 2), errors in Display form naming the file and line (exit 1), no output left
//! half-written, a closed stdout ending quietly.

mod common;

use std::path::PathBuf;
use std::process::Stdio;

use common::{command, data, repo, run, scratch};

#[test]
fn navigate_arguments() {
    let r = run("navigate", &["--help"]);
    assert_eq!(r.status, 0);
    assert!(r.stdout.contains("--accept-gaps") && r.stdout.contains("TRAJ.csv"));
    for bad in [
        vec!["--bogus", "1"],
        vec!["--frame", "up", "--out", "x.csv", "--psins", "x.imu"],
        vec!["--imu", "a.csv", "--init", "i.json", "--frame", "enu"],
        vec!["--imu"],
    ] {
        let r = run("navigate", &bad);
        assert_eq!(r.status, 2, "{bad:?}: {}", r.stderr);
    }
}

/// `navigate --out` naming its own input is refused before anything is read, and the input
/// stays as it was; the message of a refused gap names the flag that accepts it.
#[test]
fn navigate_never_overwrites_its_input() {
    let dir = scratch("navigate-same");
    let imu = dir.join("imu.csv");
    std::fs::copy(data("drive.csv"), &imu).unwrap();
    let before = std::fs::read(&imu).unwrap();
    let init = data("drive_init.json");
    let (i, n) = (imu.to_str().unwrap(), init.to_str().unwrap());
    for out in [i, n] {
        let r = run(
            "navigate",
            &["--imu", i, "--init", n, "--frame", "enu", "--out", out],
        );
        assert_eq!(r.status, 1, "{}", r.stderr);
        assert!(
            r.stderr.contains("names the same file as the input"),
            "{}",
            r.stderr
        );
    }
    assert_eq!(std::fs::read(&imu).unwrap(), before);
    let csv = String::from_utf8(before).unwrap();
    let dropped: String = csv
        .lines()
        .enumerate()
        .filter(|(k, _)| *k != 2000)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    std::fs::write(&imu, dropped).unwrap();
    let out = dir.join("traj.csv");
    let r = run(
        "navigate",
        &[
            "--imu",
            i,
            "--init",
            n,
            "--frame",
            "enu",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(r.status, 1);
    assert!(r.stderr.contains("`--accept-gaps`"), "{}", r.stderr);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn navigate_runs_the_shipped_data_and_refuses_bad_files_without_output() {
    let dir = scratch("navigate");
    let out = dir.join("traj.csv");
    let (imu, init) = (data("drive.csv"), data("drive_init.json"));
    let r = run(
        "navigate",
        &[
            "--imu",
            imu.to_str().unwrap(),
            "--init",
            init.to_str().unwrap(),
            "--frame",
            "enu",
            "--vertical",
            "hold",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|f| f.parse().unwrap())
        .collect();
    assert_eq!(last.len(), 10);
    // Written with every digit: the latitude has more than the 10 decimals of old.
    assert!(
        text.lines()
            .last()
            .unwrap()
            .split(',')
            .nth(1)
            .unwrap()
            .len()
            > 14
    );
    // A CSV with a dropped row: exit 1, the file and line named, no new output.
    std::fs::remove_file(&out).unwrap();
    let csv = std::fs::read_to_string(&imu).unwrap();
    let dropped: String = csv
        .lines()
        .enumerate()
        .filter(|(k, _)| *k != 2000)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    let bad = dir.join("dropped.csv");
    std::fs::write(&bad, dropped).unwrap();
    let args = |imu: &PathBuf, extra: &[&str]| {
        let mut a = vec![
            "--imu".to_string(),
            imu.display().to_string(),
            "--init".into(),
            init.display().to_string(),
            "--frame".into(),
            "enu".into(),
            "--out".into(),
            out.display().to_string(),
        ];
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let a = args(&bad, &[]);
    let r = run(
        "navigate",
        &a.iter().map(|s| s.as_str()).collect::<Vec<_>>(),
    );
    assert_eq!(r.status, 1);
    assert!(
        r.stderr.contains("dropped.csv:2001:") && r.stderr.contains("gap"),
        "{}",
        r.stderr
    );
    assert!(!out.exists(), "no output on failure");
    // Accepted: bridged, reported, written; refused again with --strict.
    let a = args(&bad, &["--accept-gaps"]);
    let r = run(
        "navigate",
        &a.iter().map(|s| s.as_str()).collect::<Vec<_>>(),
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(r.stderr.contains("1 gap(s) bridged"), "{}", r.stderr);
    std::fs::remove_file(&out).unwrap();
    let a = args(&bad, &["--accept-gaps", "--strict"]);
    let r = run(
        "navigate",
        &a.iter().map(|s| s.as_str()).collect::<Vec<_>>(),
    );
    assert_eq!(r.status, 1);
    assert!(!out.exists());
    // An INIT.json with an unknown key: the file, the line and the key named.
    let bad_init = dir.join("init.json");
    std::fs::write(&bad_init, "{\"time_s\": 0,\n \"lat\": 40}").unwrap();
    let r = run(
        "navigate",
        &[
            "--imu",
            imu.to_str().unwrap(),
            "--init",
            bad_init.to_str().unwrap(),
            "--frame",
            "enu",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(r.status, 1);
    assert!(
        r.stderr.contains("init.json:2:") && r.stderr.contains("unknown field `lat`"),
        "{}",
        r.stderr
    );
    // An output directory that does not exist is refused before anything is read.
    let r = run(
        "navigate",
        &[
            "--imu",
            imu.to_str().unwrap(),
            "--init",
            init.to_str().unwrap(),
            "--frame",
            "enu",
            "--out",
            "/nonexistent/traj.csv",
        ],
    );
    assert_eq!(r.status, 1);
    assert!(
        r.stderr.contains("cannot write /nonexistent/traj.csv"),
        "{}",
        r.stderr
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_lasergyro_log_navigates_from_its_psins_form() {
    let dir = scratch("psins");
    let out = dir.join("traj.csv");
    let log = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../sins-model/tests/data/lasergyro/lasergyro.imu"
    );
    let r = run(
        "navigate",
        &[
            "--psins",
            log,
            "--frame",
            "enu",
            "--vertical",
            "hold",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(r.stderr.contains("92359 updates"), "{}", r.stderr);
    let r = run(
        "navigate",
        &[
            "--psins",
            log,
            "--frame",
            "ned",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(r.status, 1);
    assert!(r.stderr.contains("RFU"), "{}", r.stderr);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn align_arguments_and_a_closed_stdout() {
    assert_eq!(run("align", &["--help"]).status, 0);
    let r = run("align", &["--seconds", "abc"]);
    assert_eq!(r.status, 2);
    assert!(r.stderr.contains("invalid value 'abc'"), "{}", r.stderr);
    for (flag, bad) in [("--seconds", "0"), ("--seconds", "nan"), ("--start", "-1")] {
        let r = run("align", &["x.imu", &format!("{flag}={bad}")]);
        assert_eq!(r.status, 2, "{flag} {bad}: {}", r.stderr);
        assert!(r.stderr.contains(flag), "{}", r.stderr);
    }
    // The reader goes away after the first bytes: the program ends quietly, no panic.
    let log = repo("sins-model/tests/data/lasergyro/lasergyro.imu");
    let mut child = command("align")
        .arg(&log)
        .args(["--seconds", "60"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}
