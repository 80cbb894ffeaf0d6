//! The `sins integrate` command line (docs/filter.md §8.10): the shipped tactical drive, forward and
//! smoothed, against the truth it was made from; NED and ENU giving the same trajectory; every
//! float reading back to itself; and every kind of bad input refused with the file, the line and
//! the field named, exit status 1 and no output file.

mod common;
#[path = "../../sins-nav/tests/walk/mod.rs"]
mod walk;

use std::path::{Path, PathBuf};

use common::{data, run, scratch};
use sins_io::{read_increments_csv, write_increments_csv};
use sins_nav::{Earth, MotionProfile, TrajectoryGenerator};

fn integrate(args: &[&str]) -> common::Run {
    run("integrate", args)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The standard arguments with the given files.
fn args<'a>(
    imu: &'a Path,
    gnss: &'a Path,
    init: &'a Path,
    config: &'a Path,
    frame: &'a str,
    out: &'a Path,
) -> Vec<&'a str> {
    vec![
        "--imu",
        s(imu),
        "--gnss",
        s(gnss),
        "--init",
        s(init),
        "--config",
        s(config),
        "--frame",
        frame,
        "--out",
        s(out),
    ]
}

fn read_rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect()
}

#[test]
fn integrate_arguments() {
    let r = integrate(&["--help"]);
    assert_eq!(r.status, 0);
    for flag in [
        "--gnss",
        "--smooth",
        "--states",
        "STATES.csv",
        "CONFIG.json",
    ] {
        assert!(r.stdout.contains(flag), "{flag}");
    }
    for bad in [
        vec!["--bogus"],
        vec!["--imu", "a.csv"],
        vec![
            "--imu", "a", "--gnss", "b", "--init", "c", "--config", "d", "--frame", "up", "--out",
            "e",
        ],
    ] {
        assert_eq!(integrate(&bad).status, 2, "{bad:?}");
    }
}

#[test]
fn the_shipped_drive_forward_and_smoothed_against_its_truth() {
    let dir = scratch("drive");
    let (imu, gnss, init, config) = (
        data("drive_tactical.csv"),
        data("drive_gnss.csv"),
        data("drive_init.json"),
        data("drive_filter.json"),
    );
    let profile = MotionProfile::vehicle_route(120.0, 120.0);
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), 50.0).unwrap();
    let _ = generator.initial_state();
    let truth: Vec<_> = generator.map(|g| g.truth).collect();
    let mut errors = Vec::new();
    for smooth in [false, true] {
        let out = dir.join(format!("traj_{smooth}.csv"));
        let states = dir.join(format!("states_{smooth}.csv"));
        let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
        a.extend(["--states", s(&states)]);
        if smooth {
            a.push("--smooth");
        }
        let r = integrate(&a);
        assert_eq!(r.status, 0, "{}", r.stderr);
        assert!(r.stderr.contains("0 rejected"), "{}", r.stderr);
        let text = std::fs::read_to_string(&out).unwrap();
        let header = text.lines().next().unwrap();
        assert!(header.ends_with("sigma_roll_deg,sigma_pitch_deg,sigma_heading_deg"));
        // Every float is the shortest text of its value.
        let mut buffer = zmij::Buffer::new();
        for line in text.lines().skip(1).step_by(97) {
            for field in line.split(',').skip(1) {
                let v: f64 = field.parse().unwrap();
                assert_eq!(buffer.format(v), field);
            }
        }
        let rows = read_rows(&out);
        assert_eq!(rows.len(), 6000);
        let states_rows = read_rows(&states);
        assert_eq!(states_rows.len(), 210);
        assert_eq!(states_rows[0].len(), 25);
        // Horizontal error against the truth, inside the outage (170 s to 200 s) and overall,
        // and the rows inside their own 3 sigma.
        let (mut rms_all, mut rms_outage, mut n_all, mut n_outage, mut outside) =
            (0.0, 0.0, 0, 0, 0);
        for row in &rows {
            let k = (row[0] * 50.0).round() as usize - 1;
            let t = &truth[k];
            let q = Earth::wgs84().quantities(t.lat_rad(), 0.0, &Default::default());
            let dn = (row[1].to_radians() - t.lat_rad()) * q.r_m;
            let de = (row[2].to_radians() - t.lon_rad()) * q.r_n * t.lat_rad().cos();
            let e2 = dn * dn + de * de;
            if dn.abs() > 3.0 * row[11] || de.abs() > 3.0 * row[10] {
                outside += 1;
            }
            rms_all += e2;
            n_all += 1;
            if (170.0..200.0).contains(&row[0]) {
                rms_outage += e2;
                n_outage += 1;
            }
        }
        let (rms_all, rms_outage) = (
            (rms_all / n_all as f64).sqrt(),
            (rms_outage / n_outage as f64).sqrt(),
        );
        eprintln!(
            "shipped drive, {}: RMS horizontal error {rms_all:.3} m, in the 30 s outage {rms_outage:.3} m; rows beyond 3 sigma: {outside} of {n_all}",
            if smooth { "smoothed" } else { "forward" }
        );
        assert!(outside * 100 <= n_all, "{outside} of {n_all}");
        errors.push((rms_all, rms_outage));
    }
    assert!(errors[1].1 < errors[0].1 / 3.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn ned_and_enu_give_the_same_trajectory() {
    let dir = scratch("frames");
    // The same data in FRD axes: x and y swapped, z negated; the lever arm likewise.
    let enu = read_increments_csv(data("drive_tactical.csv")).unwrap();
    let p = |v: nalgebra::Vector3<f64>| nalgebra::Vector3::new(v.y, v.x, -v.z);
    let frd: Vec<_> = enu
        .samples
        .iter()
        .map(|s| s.with_values(p(s.gyro), p(s.accel)))
        .collect();
    let imu_frd = dir.join("imu_frd.csv");
    let mut f = std::fs::File::create(&imu_frd).unwrap();
    write_increments_csv(&mut f, &frd, false).unwrap();
    // The same FRD increments as a KF-GINS text file: `sins convert --kf-gins` gives the same CSV,
    // byte for byte.
    let kf = dir.join("imu.kfgins.txt");
    let mut text = String::from("% time dtheta(rad) dvel(m/s), FRD\n");
    for s in &frd {
        text += &format!(
            "{} {:?} {:?} {:?} {:?} {:?} {:?}\n",
            sins_io::format_ns_as_seconds(s.time_ns),
            s.gyro.x,
            s.gyro.y,
            s.gyro.z,
            s.accel.x,
            s.accel.y,
            s.accel.z
        );
    }
    std::fs::write(&kf, text).unwrap();
    let converted = dir.join("from_kf.csv");
    let r = common::run("convert", &["--kf-gins", s(&kf), "--out", s(&converted)]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(std::fs::read(&converted).unwrap() == std::fs::read(&imu_frd).unwrap());
    let config: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("drive_filter.json")).unwrap()).unwrap();
    let mut ned_config = config.clone();
    ned_config["lever_arm_m"] = serde_json::json!([1.2, 0.0, -0.9]);
    let config_ned = dir.join("filter_ned.json");
    std::fs::write(&config_ned, ned_config.to_string()).unwrap();
    let (out_enu, out_ned) = (dir.join("enu.csv"), dir.join("ned.csv"));
    let (gnss, init) = (data("drive_gnss.csv"), data("drive_init.json"));
    let r = integrate(&args(
        &data("drive_tactical.csv"),
        &gnss,
        &init,
        &data("drive_filter.json"),
        "enu",
        &out_enu,
    ));
    assert_eq!(r.status, 0, "{}", r.stderr);
    let r = integrate(&args(&imu_frd, &gnss, &init, &config_ned, "ned", &out_ned));
    assert_eq!(r.status, 0, "{}", r.stderr);
    let (a, b) = (read_rows(&out_enu), read_rows(&out_ned));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        // Position, attitude and every sigma identical; velocity permuted.
        for k in [0, 1, 2, 3, 7, 8, 9, 12, 15, 16, 17, 18] {
            assert_eq!(x[k], y[k], "column {k} at {}", x[0]);
        }
        assert_eq!((x[4], x[5], x[6]), (y[5], y[4], -y[6]));
        assert_eq!((x[10], x[11]), (y[11], y[10]));
    }
    // `--imu-format kf-gins` reads the FRD text directly, into either convention: the same
    // trajectories, byte for byte.
    for (frame, cfg, expected) in [
        ("enu", data("drive_filter.json"), &out_enu),
        ("ned", config_ned.clone(), &out_ned),
    ] {
        let out = dir.join(format!("kf_{frame}.csv"));
        let mut a = args(&kf, &gnss, &init, &cfg, frame, &out);
        a.extend(["--imu-format", "kf-gins"]);
        let r = integrate(&a);
        assert_eq!(r.status, 0, "{}", r.stderr);
        assert!(
            std::fs::read(&out).unwrap() == std::fs::read(expected).unwrap(),
            "{frame}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_inputs_name_the_file_line_and_field_and_leave_no_output() {
    let dir = scratch("bad");
    let out = dir.join("traj.csv");
    let (imu, init, config) = (
        data("drive_tactical.csv"),
        data("drive_init.json"),
        data("drive_filter.json"),
    );
    let good = std::fs::read_to_string(data("drive_gnss.csv")).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let with = |edit: &dyn Fn(&mut Vec<String>)| {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        edit(&mut l);
        l.join("\n") + "\n"
    };
    let cases: Vec<(&str, String, &str)> = vec![
        ("out of order", with(&|l| l.swap(5, 6)), ":7: time stamp"),
        (
            "duplicated",
            with(&|l| {
                let d = l[5].clone();
                l.insert(6, d)
            }),
            ":7: time stamp",
        ),
        (
            "NaN",
            with(&|l| l[3] = l[3].replacen(",0.05,", ",NaN,", 1)),
            ":4: field `sigma_n_m` (column 5): not finite",
        ),
        (
            "zero sigma",
            with(&|l| l[3] = l[3].replace(",0.1", ",0")),
            ":4: field `sigma_d_m` (column 7): a sigma must be > 0",
        ),
        (
            "negative sigma",
            with(&|l| l[8] = l[8].replacen(",0.05,", ",-0.05,", 1)),
            ":9: field `sigma_n_m` (column 5): a sigma must be > 0",
        ),
        (
            "a longitude beyond 360",
            with(&|l| l[4] = l[4].replacen(",116.", ",376.", 1)),
            ":5: field `lon_deg` (column 3): 376.",
        ),
        (
            "a sigma whose square overflows",
            with(&|l| l[3] = l[3].replacen(",0.05,", ",1e200,", 1)),
            ":4: field `sigma_n_m` (column 5): a sigma of 1e200 is beyond the largest accepted",
        ),
        (
            "missing column",
            with(&|l| l[0] = "time,lat_deg,lon_deg,h_m,sigma_n_m,sigma_e_m".into()),
            ":1: missing column `sigma_d_m`",
        ),
        (
            "extra column",
            with(&|l| l[0] = format!("{},extra", l[0])),
            ":1: column 8 is \"extra\", expected `vn_mps`",
        ),
        (
            "missing field",
            with(&|l| l[10] = l[10].rsplit_once(',').unwrap().0.to_string()),
            ":11: 6 fields, expected 7 (missing field `sigma_d_m`)",
        ),
        (
            "extra field",
            with(&|l| l[10] = format!("{},1", l[10])),
            ":11: 8 fields, expected 7 (extra fields)",
        ),
        (
            "not a number",
            with(&|l| l[2] = l[2].replacen(",40.", ",4O.", 1)),
            ":3: field `lat_deg` (column 2): not a number: \"4O.",
        ),
    ];
    for (what, text, expected) in &cases {
        let gnss = dir.join("gnss.csv");
        std::fs::write(&gnss, text).unwrap();
        let r = integrate(&args(&imu, &gnss, &init, &config, "enu", &out));
        assert_eq!(r.status, 1, "{what}: {}", r.stderr);
        assert!(
            r.stderr.contains("gnss.csv") && r.stderr.contains(expected),
            "{what}: {}",
            r.stderr
        );
        assert!(!out.exists(), "{what}: no output on failure");
    }
    // A malformed IMU row deep in the log (found while integrating: the log is read in passes),
    // and in the first data row, which precedes the start (not integrated, still read): the file
    // and line named, no output.
    let imu_text = std::fs::read_to_string(&imu).unwrap();
    let bad_imu_path = dir.join("imu.csv");
    let gnss_file = data("drive_gnss.csv");
    for bad_line in [3000, 2] {
        let bad_imu: String = imu_text
            .lines()
            .enumerate()
            .map(|(k, l)| {
                if k + 1 == bad_line {
                    l.replacen(',', ",abc,", 1) + "\n"
                } else {
                    format!("{l}\n")
                }
            })
            .collect();
        std::fs::write(&bad_imu_path, bad_imu).unwrap();
        for smooth in [false, true] {
            let mut a = args(&bad_imu_path, &gnss_file, &init, &config, "enu", &out);
            if smooth {
                a.push("--smooth");
            }
            let r = integrate(&a);
            assert_eq!(r.status, 1, "{}", r.stderr);
            assert!(
                r.stderr.contains(&format!("imu.csv:{bad_line}:")),
                "{}",
                r.stderr
            );
            assert!(!out.exists());
        }
    }
    // An unknown configuration key, named with its line.
    let bad_config = dir.join("config.json");
    std::fs::write(
        &bad_config,
        "{\"imu\": {\n \"arw_deg_per_sqrt_hr\": 0.003}}",
    )
    .unwrap();
    let r = integrate(&args(
        &imu,
        &data("drive_gnss.csv"),
        &init,
        &bad_config,
        "enu",
        &out,
    ));
    assert_eq!(r.status, 1);
    assert!(
        r.stderr.contains("config.json:2:")
            && r.stderr.contains("unknown field `arw_deg_per_sqrt_hr`"),
        "{}",
        r.stderr
    );
    // A configuration value out of range.
    std::fs::write(&bad_config, "{\"gating_sigma\": -1}").unwrap();
    let r = integrate(&args(
        &imu,
        &data("drive_gnss.csv"),
        &init,
        &bad_config,
        "enu",
        &out,
    ));
    assert_eq!(r.status, 1);
    assert!(r.stderr.contains("`gating_sigma` = -1"), "{}", r.stderr);
    assert!(!out.exists());
    // A minimal configuration: every key takes its default.
    std::fs::write(&bad_config, "{}").unwrap();
    let r = integrate(&args(
        &imu,
        &data("drive_gnss.csv"),
        &init,
        &bad_config,
        "enu",
        &out,
    ));
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(out.exists());
    let _ = r.stdout;
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn states_not_estimated_report_no_estimate_and_no_sigma() {
    let dir = scratch("frozen");
    let config = dir.join("config.json");
    std::fs::write(&config, "{\"estimate_scale_factors\": false}").unwrap();
    for smooth in [false, true] {
        let (out, states) = (dir.join("traj.csv"), dir.join("states.csv"));
        let (imu, gnss, init) = (
            data("drive_tactical.csv"),
            data("drive_gnss.csv"),
            data("drive_init.json"),
        );
        let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
        a.extend(["--states", s(&states)]);
        if smooth {
            a.push("--smooth");
        }
        let r = integrate(&a);
        assert_eq!(r.status, 0, "{}", r.stderr);
        for row in read_rows(&states) {
            // Scale factors (columns 7..13) and their sigmas (19..25) stay zero.
            for k in (7..13).chain(19..25) {
                assert_eq!(row[k], 0.0, "smooth {smooth}: column {k}");
            }
            // Biases are estimated, with a sigma.
            assert!(row[13] > 0.0 && row[16] > 0.0);
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Outputs never destroy inputs or each other, never replace a device, write through symbolic
/// links, and leave nothing behind when the run is interrupted (docs/filter.md §8.17).
#[test]
fn outputs_are_safe() {
    let dir = scratch("outputs");
    let (gnss, init, config) = (
        data("drive_gnss.csv"),
        data("drive_init.json"),
        data("drive_filter.json"),
    );
    let imu = dir.join("imu.csv");
    std::fs::copy(data("drive_tactical.csv"), &imu).unwrap();
    let original = std::fs::read(&imu).unwrap();
    // --out naming the IMU log, by its name, through another path, or as a hard link.
    let linked = dir.join("hard.csv");
    std::fs::hard_link(&imu, &linked).unwrap();
    let via = dir.join(".").join("imu.csv");
    for out in [imu.clone(), via, linked.clone()] {
        let r = integrate(&args(&imu, &gnss, &init, &config, "enu", &out));
        assert_eq!(r.status, 1, "{}", r.stderr);
        assert!(
            r.stderr
                .contains("--out names the same file as the input --imu"),
            "{}",
            r.stderr
        );
        assert_eq!(std::fs::read(&imu).unwrap(), original);
    }
    // --out and --states one file.
    let out = dir.join("traj.csv");
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--states", s(&out)]);
    let r = integrate(&a);
    assert_eq!(r.status, 1);
    assert!(
        r.stderr.contains("--states names the same file as --out"),
        "{}",
        r.stderr
    );
    assert!(!out.exists());
    // A device is never replaced.
    let r = integrate(&args(
        &imu,
        &gnss,
        &init,
        &config,
        "enu",
        Path::new("/dev/null"),
    ));
    assert_eq!(r.status, 1);
    assert!(r.stderr.contains("not a regular file"), "{}", r.stderr);
    // A symbolic link is written through: the link stays, its target gets the trajectory.
    let target = dir.join("target.csv");
    std::fs::write(&target, "old\n").unwrap();
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let r = integrate(&args(&imu, &gnss, &init, &config, "enu", &link));
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(&target)
            .unwrap()
            .starts_with("time,lat_deg")
    );
    // A link to the input is the input.
    let to_input = dir.join("to_input.csv");
    std::os::unix::fs::symlink(&imu, &to_input).unwrap();
    let r = integrate(&args(&imu, &gnss, &init, &config, "enu", &to_input));
    assert_eq!(r.status, 1);
    assert_eq!(std::fs::read(&imu).unwrap(), original);
    // Interrupted (SIGINT, then SIGTERM): no output, no partial file, status 130.
    for signal in ["-INT", "-TERM"] {
        let out = dir.join(format!("interrupted{signal}.csv"));
        let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
        a.push("--smooth");
        let mut child = common::command("integrate")
            .args(&a)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the partial file exists, then interrupt.
        let partial = || {
            std::fs::read_dir(&dir)
                .unwrap()
                .filter_map(|e| e.ok())
                .any(|e| e.file_name().to_string_lossy().contains(".partial"))
        };
        let started = std::time::Instant::now();
        while !partial() && started.elapsed().as_secs() < 20 {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        let done = child.try_wait().unwrap();
        if done.is_none() {
            std::process::Command::new("kill")
                .args([signal, &child.id().to_string()])
                .status()
                .unwrap();
            let status = child.wait().unwrap();
            assert_eq!(status.code(), Some(130), "{signal}");
            assert!(!out.exists(), "{signal}");
            assert!(!partial(), "{signal}: a partial file was left");
        } else {
            eprintln!("the run ended before it could be interrupted ({signal})");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The walk's fixes as the GNSS CSV (north/east/down sigmas and velocity).
fn walk_gnss_csv(w: &walk::Walk) -> String {
    let mut text = String::from(
        "time,lat_deg,lon_deg,h_m,sigma_n_m,sigma_e_m,sigma_d_m,vn_mps,ve_mps,vd_mps,sigma_vn_mps,sigma_ve_mps,sigma_vd_mps\n",
    );
    for e in &w.gnss.epochs {
        let v = e.velocity.unwrap();
        text.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            sins_io::format_ns_as_seconds(e.time_ns),
            e.lat_rad.to_degrees(),
            e.lon_rad.to_degrees(),
            e.height_m,
            e.sigma_enu_m[1],
            e.sigma_enu_m[0],
            e.sigma_enu_m[2],
            v.enu_mps[1],
            v.enu_mps[0],
            -v.enu_mps[2],
            v.sigma_enu_mps[1],
            v.sigma_enu_mps[0],
            v.sigma_enu_mps[2]
        ));
    }
    text
}

/// The walk's files in a scratch directory: `samples` as an increments CSV, the walk's filter
/// configuration and an empty INIT.json.
struct WalkFiles {
    dir: PathBuf,
    imu: PathBuf,
    config: PathBuf,
    init: PathBuf,
}

fn walk_files(tag: &str, samples: &[sins_model::IncrementSample]) -> WalkFiles {
    let dir = scratch(tag);
    let imu = dir.join("imu.csv");
    let file = std::fs::File::create(&imu).unwrap();
    write_increments_csv(std::io::BufWriter::new(file), samples, false).unwrap();
    let config = dir.join("config.json");
    std::fs::write(
        &config,
        serde_json::to_string(&walk::Walk::config()).unwrap(),
    )
    .unwrap();
    let init = dir.join("init.json");
    std::fs::write(&init, "{}").unwrap();
    WalkFiles {
        dir,
        imu,
        config,
        init,
    }
}

/// An INIT.json 1 km from the walk's first fix (700 m north, 700 m west), at rest.
fn far_init_json(w: &walk::Walk) -> String {
    let p0 = w.gnss.epochs[0];
    format!(
        "{{\"lat_deg\": {}, \"lon_deg\": {}, \"h_m\": {}, \"vel_mps\": [0, 0, 0]}}",
        p0.lat_rad.to_degrees() + 0.0063,
        p0.lon_rad.to_degrees() - 0.0082,
        p0.height_m
    )
}

/// Every fix of the walk from 30 s on against the nearest trajectory row (CSV columns: time,
/// latitude, longitude \[deg\], …, position sigmas from column 10): the largest horizontal
/// distance \[m\] and the largest ratio of it to the row's own `3σ + 0.5 m`.
fn worst_against_fixes(w: &walk::Walk, rows: &[Vec<f64>]) -> (f64, f64) {
    let p0 = w.gnss.epochs[0];
    let (mut worst, mut worst_ratio) = (0.0_f64, 0.0_f64);
    for e in w
        .gnss
        .epochs
        .iter()
        .filter(|e| e.time_ns > p0.time_ns + 30_000_000_000)
    {
        let t = e.time_ns as f64 * 1e-9;
        let k = rows.partition_point(|r| r[0] < t).min(rows.len() - 1);
        let dn = (rows[k][1].to_radians() - e.lat_rad) * 6.37e6;
        let de = (rows[k][2].to_radians() - e.lon_rad) * 6.37e6 * e.lat_rad.cos();
        let sigma_h = rows[k][10].hypot(rows[k][11]);
        worst = worst.max(dn.hypot(de));
        worst_ratio = worst_ratio.max(dn.hypot(de) / (3.0 * sigma_h + 0.5));
    }
    (worst, worst_ratio)
}

/// The command line on the real walk (tests/data/walk0827), started from an empty `INIT.json`,
/// and from one 1 km off: exit 0, the start, the alignment and the resets said on stderr, the
/// report written.
#[test]
fn the_real_walk_from_the_command_line() {
    let w = walk::Walk::load();
    let WalkFiles {
        dir,
        imu,
        config,
        init,
    } = walk_files("walk", &w.samples);
    let gnss = dir.join("gnss.csv");
    std::fs::write(&gnss, walk_gnss_csv(&w)).unwrap();
    let out = dir.join("traj.csv");
    let report = dir.join("report.json");
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--accept-gaps", "--report", s(&report)]);
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    for said in [
        "position from the GNSS fix",
        "levelled from",
        "heading aligned in motion",
        "more irregular time steps accepted",
        "at rest (zero-velocity",
    ] {
        assert!(r.stderr.contains(said), "{said}: {}", r.stderr);
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(json["start"]["heading_unknown"], true);
    assert_eq!(json["resets"][0]["reason"], "heading_alignment");
    assert_eq!(json["kinds"][0]["kind"], "gnss_position");
    assert_eq!(json["kinds"][0]["verdict"], "noise_too_small");
    assert_eq!(json["end"]["unconfirmed"], false);
    // Without --accept-gaps the millisecond counter's irregular steps are refused, the flag named.
    let r = integrate(&args(&imu, &gnss, &init, &config, "enu", &out));
    assert_eq!(r.status, 1);
    assert!(r.stderr.contains("`--accept-gaps`"), "{}", r.stderr);
    // INIT.json 1 km off: the run resets and says so.
    std::fs::write(&init, far_init_json(&w)).unwrap();
    let geojson = dir.join("walk.geojson");
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--accept-gaps", "--geojson", s(&geojson)]);
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(r.stderr.contains("position moved"), "{}", r.stderr);
    // The resets are on the map, each with its reason.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&geojson).unwrap()).unwrap();
    let resets: Vec<&serde_json::Value> = json["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["properties"]["kind"] == "reset")
        .collect();
    assert!(!resets.is_empty());
    assert!(
        resets
            .iter()
            .all(|f| f["properties"]["reason"].is_string() && f["geometry"]["type"] == "Point")
    );
    // The report's map marks the fixes the filter rejected (red points in figure 1).
    let report_dir = format!("{}/walk_report/", dir.display());
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--accept-gaps", "--report", &report_dir]);
    assert_eq!(integrate(&a).status, 0);
    let page = std::fs::read_to_string(dir.join("walk_report/index.html")).unwrap();
    let figure1 = page.split("<figure id=\"figure-2\"").next().unwrap();
    assert!(
        figure1.contains("<circle") && figure1.contains("fill=\"#D62728\""),
        "no rejected fix drawn on the map"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The real walk from its RTKLIB file with faults injected into that file or the start: a 60 s
/// outage while walking, a first fix 1 km off, an `INIT.json` 1 km off (and the receiver's own
/// 1 cm float sigmas throughout). Each run ends on the last fixes (recovered) with exit 0 and says
/// what it did; none ends far off.
#[test]
fn the_real_walk_from_rtklib_with_faults() {
    let w = walk::Walk::load();
    let WalkFiles {
        dir,
        imu,
        config,
        init: empty,
    } = walk_files("walk_rtklib_faults", &w.samples);
    let original = std::fs::read_to_string(common::repo(
        "sins-nav/tests/data/walk0827/gnss_1730_sf.pos",
    ))
    .unwrap();
    let far = dir.join("far.json");
    std::fs::write(&far, far_init_json(&w)).unwrap();
    // Rows 40 s to 100 s after the first fix removed; the first row's latitude moved 1 km.
    let data_rows: Vec<&str> = original.lines().filter(|l| !l.starts_with('%')).collect();
    let header: String = original
        .lines()
        .filter(|l| l.starts_with('%'))
        .map(|l| format!("{l}\n"))
        .collect();
    let outage: String = data_rows
        .iter()
        .enumerate()
        .filter(|(k, _)| !(160..400).contains(k))
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    let mut first_off: Vec<String> = data_rows.iter().map(|l| l.to_string()).collect();
    let f: Vec<&str> = data_rows[0].split_whitespace().collect();
    let moved = format!("{:.7}", f[2].parse::<f64>().unwrap() + 0.009);
    first_off[0] = data_rows[0].replacen(f[2], &moved, 1);
    let first_off: String = first_off.iter().map(|l| format!("{l}\n")).collect();
    let last = w.gnss.epochs.last().unwrap();
    for (name, body, init) in [
        ("outage", outage, &empty),
        ("first_fix_off", first_off, &empty),
        (
            "init_off",
            data_rows
                .iter()
                .map(|l| format!("{l}\n"))
                .collect::<String>(),
            &far,
        ),
    ] {
        let pos = dir.join(format!("{name}.pos"));
        std::fs::write(&pos, format!("{header}{body}")).unwrap();
        let out = dir.join(format!("{name}.csv"));
        let forward_out = dir.join(format!("{name}_forward.csv"));
        let mut a = args(&imu, &pos, init, &config, "enu", &forward_out);
        a.extend(["--accept-gaps", "--gnss-format", "rtklib"]);
        assert_eq!(integrate(&a).status, 0, "{name} forward");
        let mut a = args(&imu, &pos, init, &config, "enu", &out);
        a.extend(["--accept-gaps", "--gnss-format", "rtklib", "--smooth"]);
        let r = integrate(&a);
        assert_eq!(r.status, 0, "{name}: {}", r.stderr);
        let rows = read_rows(&out);
        let end = rows
            .iter()
            .rev()
            .find(|r| r[0] <= last.time_ns as f64 * 1e-9)
            .unwrap();
        let dn = (end[1].to_radians() - last.lat_rad) * 6.37e6;
        let de = (end[2].to_radians() - last.lon_rad) * 6.37e6 * last.lat_rad.cos();
        let error = dn.hypot(de);
        // And every fix of the original file from 30 s on (those removed too) against the
        // nearest row: off by no more than the solution's own 3σ (+ 0.5 m) anywhere, the
        // outage's coasting included; the smoothed rows never less honest than the forward
        // ones (the row at a reset's time once carried the state before the reset with the
        // sigmas after it: 144 m off with 2.7 cm sigmas).
        let (worst, worst_ratio) = worst_against_fixes(&w, &rows);
        let forward_rows = read_rows(&forward_out);
        let (forward_worst, forward_ratio) = worst_against_fixes(&w, &forward_rows);
        // While the forward heading is unknown (from the start, until the track aligns it) the
        // smoothed rows say so too: a uniform heading's sigma, not the decoupled state's ~0.01°.
        assert_eq!(forward_rows.len(), rows.len(), "{name}");
        let unknown: Vec<usize> = (0..rows.len())
            .filter(|&k| forward_rows[k][18] > 100.0)
            .collect();
        assert!(unknown.len() > 100, "{name}: {} rows", unknown.len());
        for &k in &unknown {
            assert!(
                rows[k][18] > 100.0 && rows[k][0] == forward_rows[k][0],
                "{name}: row {k} at {} s: smoothed heading sigma {}° while the heading is unknown",
                rows[k][0],
                rows[k][18]
            );
        }
        println!(
            "{name}: end {error:.3} m from the last fix; at most {worst:.2} m from a fix after 30 s, {worst_ratio:.2} of 3σ + 0.5 m (forward {forward_worst:.2} m, {forward_ratio:.2})"
        );
        assert!(
            worst_ratio <= forward_ratio * 1.02 + 0.02,
            "{name}: the smoothed rows are {worst_ratio} of their 3σ + 0.5 m off, the forward's {forward_ratio}"
        );
        // Beyond its 3σ the run must say so: the 60 s outage's coasting (the walk's datasheet
        // noise is too small for a hand) ends in a reset and a drift warning, and the smoother
        // names the jump it keeps.
        if worst_ratio > 1.0 {
            assert!(
                r.stderr.contains("reset to GNSS after a GNSS outage")
                    && r.stderr.contains("the drift over 1 GNSS outage(s) was")
                    && r.stderr
                        .contains("the smoothed solution does not bridge the reset"),
                "{name}: {worst} m from a fix, beyond 3σ, and not said\n{}",
                r.stderr
            );
        }
        assert!(
            error < 1.0,
            "{name}: the end is {error} m from the last fix\n{}",
            r.stderr
        );
        if name != "outage" {
            assert!(
                r.stderr.contains("reset") || r.stderr.contains("moved"),
                "{name}: {}",
                r.stderr
            );
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The real walk with 2.4 s (or 400 rows, 2.7 s) of IMU rows cut out while walking (a gap too
/// long to bridge): the
/// navigation restarts with the initial sigmas and resets to the next fix. The restart's heading
/// sigma is beyond the linear filter's reach, so the heading is handled as unknown (the INS held on
/// the fixes until the track aligns it) instead of linearised: before, the linearised 104° sigma
/// diverged into resets of 185 m and 213 m, 203 m off a fix with a 35 m sigma, ending unconfirmed
/// (exit 3); with the 400 rows, into resets of 156 m, 75 m and 40 m, 148 m off a fix (2.97 times
/// its 3σ + 0.5 m), at exit 0.
/// Forward and smoothed, every fix after 30 s within the rows' own 3σ + 0.5 m (the smoothed rows
/// of the unknown-heading stretch once claimed 3 cm while 1.4 m off).
#[test]
fn the_real_walk_with_an_imu_gap_while_walking() {
    let w = walk::Walk::load();
    let pos = common::repo("sins-nav/tests/data/walk0827/gnss_1730_sf.pos");
    let t0 = w.samples[7000].time_ns;
    let by_time: Vec<_> = w
        .samples
        .iter()
        .filter(|s| !(t0..t0 + 2_400_000_000).contains(&s.time_ns))
        .copied()
        .collect();
    let by_rows: Vec<_> = [&w.samples[..7000], &w.samples[7400..]].concat();
    for (cut, samples) in [("2.4 s", by_time), ("400 rows", by_rows)] {
        let WalkFiles {
            dir,
            imu,
            config,
            init: empty,
        } = walk_files("walk_imu_gap", &samples);
        for smooth in [false, true] {
            let out = dir.join(format!("traj_{smooth}.csv"));
            let mut a = args(&imu, &pos, &empty, &config, "enu", &out);
            a.extend(["--accept-gaps", "--gnss-format", "rtklib"]);
            if smooth {
                a.push("--smooth");
            }
            let r = integrate(&a);
            assert_eq!(r.status, 0, "{}", r.stderr);
            assert!(
                r.stderr.contains("IMU gap too long to bridge"),
                "{}",
                r.stderr
            );
            let (worst, worst_ratio) = worst_against_fixes(&w, &read_rows(&out));
            println!(
                "an IMU gap of {cut} while walking (smoothed: {smooth}): at most {worst:.2} m from a fix after 30 s, {worst_ratio:.2} of 3σ + 0.5 m"
            );
            assert!(worst < 3.0, "{worst} m from a fix\n{}", r.stderr);
            assert!(
                worst_ratio <= 1.0,
                "{worst_ratio} of 3σ + 0.5 m\n{}",
                r.stderr
            );
            assert!(
                !r.stderr.contains("agreeing fixes rejected"),
                "resets after sustained rejections: the restart diverged\n{}",
                r.stderr
            );
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// The shipped drive's fixes as an RTKLIB solution file (`drive_gnss.pos`, checked here to be
/// `drive_gnss.csv` written in RTKLIB's layout: GPST calendar times from the start of GPS week
/// 2048, the CSV's own digits, Q = 1): `--gnss-format rtklib --time-base gps-week` gives the
/// same trajectory, byte for byte, as the CSV. `SINS_WRITE_DATA=1` rewrites the file.
#[test]
fn the_drive_from_its_rtklib_copy_is_the_drive_from_its_csv() {
    let csv = std::fs::read_to_string(data("drive_gnss.csv")).unwrap();
    let mut pos = String::from(
        "% the fixes of drive_gnss.csv in RTKLIB's solution layout (sins-cli/tests/integrate.rs)\n\
         %  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n",
    );
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let ns = sins_io::parse_seconds_to_ns(f[0]).unwrap();
        let (s, frac_ms) = (ns / 1_000_000_000, (ns % 1_000_000_000) / 1_000_000);
        assert_eq!(
            ns % 1_000_000,
            0,
            "the drive's fixes are on whole milliseconds"
        );
        pos.push_str(&format!(
            "2019/04/07 {:02}:{:02}:{:02}.{frac_ms:03} {} {} {} 1 9 {} {} {} 0.0000 0.0000 0.0000 0.00 0.0\n",
            s / 3600,
            s / 60 % 60,
            s % 60,
            f[1],
            f[2],
            f[3],
            f[4],
            f[5],
            f[6]
        ));
    }
    let shipped = data("drive_gnss.pos");
    if std::env::var_os("SINS_WRITE_DATA").is_some() {
        std::fs::write(&shipped, &pos).unwrap();
    }
    assert_eq!(
        std::fs::read_to_string(&shipped).unwrap(),
        pos,
        "regenerate with SINS_WRITE_DATA=1"
    );
    let dir = scratch("drive_rtklib");
    let (imu, init, config) = (
        data("drive_tactical.csv"),
        data("drive_init.json"),
        data("drive_filter.json"),
    );
    let (from_csv, from_pos) = (dir.join("csv.csv"), dir.join("pos.csv"));
    let gnss_csv = data("drive_gnss.csv");
    let mut a = args(&imu, &gnss_csv, &init, &config, "enu", &from_csv);
    a.push("--smooth");
    assert_eq!(integrate(&a).status, 0);
    let mut a = args(&imu, &shipped, &init, &config, "enu", &from_pos);
    a.extend([
        "--smooth",
        "--gnss-format",
        "rtklib",
        "--time-base",
        "gps-week",
    ]);
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("210 RTKLIB epochs (210 fix; Gpst time), 210 used"),
        "{}",
        r.stderr
    );
    assert!(
        std::fs::read(&from_csv).unwrap() == std::fs::read(&from_pos).unwrap(),
        "the trajectories differ"
    );
    // Read as seconds since the GPS epoch instead, the fixes are decades after the IMU log:
    // none inside its span, a pure-inertial run under an integration's name: refused, nothing
    // written, the time base named.
    std::fs::remove_file(&from_pos).unwrap();
    let mut a = args(&imu, &shipped, &init, &config, "enu", &from_pos);
    a.extend(["--gnss-format", "rtklib", "--time-base", "gps"]);
    let r = integrate(&a);
    assert_eq!(r.status, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("none of its 210 GNSS fixes"),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("--time-base"), "{}", r.stderr);
    assert!(!from_pos.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// `--sbet` and `--smrmsg` on the shipped drive, smoothed, read back with an independent reader
/// (the `sbet` crate) and compared with the trajectory CSV of the same run, record for record:
/// the same times, positions, velocities (NED) and attitudes to the bit (the CSV's degrees are
/// the radians divided once), the sigmas in the smrmsg's axes and arc minutes, and derived
/// body rates that follow the heading.
#[test]
fn sbet_and_smrmsg_read_back_with_an_independent_reader() {
    let dir = scratch("sbet");
    let (imu, gnss, init, config) = (
        data("drive_tactical.csv"),
        data("drive_gnss.csv"),
        data("drive_init.json"),
        data("drive_filter.json"),
    );
    let (out, sbet, smrmsg) = (
        dir.join("traj.csv"),
        dir.join("t.sbet"),
        dir.join("t.smrmsg"),
    );
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--smooth", "--sbet", s(&sbet), "--smrmsg", s(&smrmsg)]);
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let rows = read_rows(&out);
    let points: Vec<sbet::Point> = sbet::Reader(std::fs::File::open(&sbet).unwrap())
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(
        std::fs::metadata(&sbet).unwrap().len(),
        136 * rows.len() as u64
    );
    assert_eq!(points.len(), rows.len());
    let deg = std::f64::consts::PI / 180.0;
    for (p, r) in points.iter().zip(&rows) {
        assert_eq!(p.time, r[0]);
        assert_eq!(p.latitude / deg, r[1]);
        assert_eq!(p.longitude / deg, r[2]);
        assert_eq!(p.altitude, r[3]);
        // ENU in the CSV, north/east/down in the SBET.
        assert_eq!(
            [p.x_velocity, p.y_velocity, p.z_velocity],
            [r[5], r[4], -r[6]]
        );
        assert_eq!([p.roll / deg, p.pitch / deg], [r[7], r[8]]);
        let dh = (p.yaw / deg - r[9]).rem_euclid(360.0);
        assert!(
            dh.min(360.0 - dh) < 1e-9,
            "heading {} vs {}",
            p.yaw / deg,
            r[9]
        );
        assert_eq!(p.wander_angle, 0.0);
    }
    // The derived body rate about the down axis follows the heading's rate (the drive stays
    // level within a few degrees), and is zero at rest (the first 120 s).
    let mut worst = 0.0_f64;
    for w in points.windows(2) {
        let dt = w[1].time - w[0].time;
        let mut dpsi = w[1].yaw - w[0].yaw;
        dpsi -= (dpsi / (2.0 * std::f64::consts::PI)).round() * 2.0 * std::f64::consts::PI;
        worst = worst.max((w[1].z_angular_rate - dpsi / dt).abs());
        if w[1].time < 119.0 {
            assert!(w[1].z_angular_rate.abs() < 1e-4 && w[1].x_acceleration.abs() < 1e-2);
        }
    }
    assert!(
        worst < 2e-3,
        "body z rate against the heading rate: {worst} rad/s"
    );
    let fastest = points
        .iter()
        .map(|p| p.z_angular_rate.abs())
        .fold(0.0, f64::max);
    assert!(
        fastest > 10.0 * worst,
        "the drive turns: {fastest} rad/s at most, {worst} rad/s off the heading rate"
    );
    // The smrmsg: time, N/E/D position, N/E/D velocity, roll/pitch/heading in arc minutes.
    let bytes = std::fs::read(&smrmsg).unwrap();
    assert_eq!(bytes.len(), 80 * rows.len());
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    for (m, r) in values.chunks_exact(10).zip(&rows) {
        assert_eq!(m[0], r[0]);
        assert_eq!([m[1], m[2], m[3]], [r[11], r[10], r[12]]);
        assert_eq!([m[4], m[5], m[6]], [r[14], r[13], r[15]]);
        for k in 0..3 {
            let arcmin = r[16 + k] * 60.0;
            assert!(
                (m[7 + k] - arcmin).abs() <= 1e-12 * arcmin,
                "{} vs {arcmin}",
                m[7 + k]
            );
        }
    }
    // An SBET output that names an input is refused before anything is read.
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--sbet", s(&gnss)]);
    assert_eq!(integrate(&a).status, 1);
    std::fs::remove_dir_all(&dir).ok();
}

/// `--events` on the shipped drive, smoothed: an event at a row's time with no lever arm is that
/// row; with a lever arm and a boresight it is the row moved by `C_b^n l` and turned by the
/// boresight (computed here from the row's own angles); an event between rows lies on the
/// interpolation between them (within the curvature bound); the event file's own columns are
/// carried; an event outside the solution is refused with its line and nothing is written.
#[test]
fn events_give_the_sensor_pose_at_their_times() {
    use nalgebra::{Rotation3, Vector3};
    let dir = scratch("events");
    let (imu, gnss, init, config) = (
        data("drive_tactical.csv"),
        data("drive_gnss.csv"),
        data("drive_init.json"),
        data("drive_filter.json"),
    );
    let out = dir.join("traj.csv");
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.push("--smooth");
    assert_eq!(integrate(&a).status, 0);
    let rows = read_rows(&out);
    // Events at rows 1000, 3000 (a turn) and between rows 3000 and 3001, each with a name.
    let mid = 0.5 * (rows[3000][0] + rows[3001][0]);
    let times = dir.join("times.csv");
    std::fs::write(
        &times,
        format!(
            "time,exposure\n{},a\n{},b\n{mid},c\n",
            rows[1000][0], rows[3000][0]
        ),
    )
    .unwrap();
    let poses = dir.join("poses.csv");
    let run_events = |extra: &[&str]| {
        let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
        a.extend(["--smooth", "--events", s(&times), "--events-out", s(&poses)]);
        a.extend(extra);
        let r = integrate(&a);
        assert_eq!(r.status, 0, "{}", r.stderr);
        let text = std::fs::read_to_string(&poses).unwrap();
        let header = text.lines().next().unwrap().to_string();
        let names: Vec<String> = text
            .lines()
            .skip(1)
            .map(|l| l.rsplit(',').next().unwrap().to_string())
            .collect();
        let values: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                f[..f.len() - 1]
                    .iter()
                    .map(|x| x.parse().unwrap())
                    .collect()
            })
            .collect();
        (header, names, values)
    };
    let (header, names, plain) = run_events(&[]);
    assert!(
        header.starts_with("time,lat_deg") && header.ends_with(",exposure"),
        "{header}"
    );
    assert_eq!(names, ["a", "b", "c"]);
    for (e, k) in [(&plain[0], 1000), (&plain[1], 3000)] {
        for c in 0..19 {
            let tol = 1e-9 * rows[k][c].abs().max(1.0);
            assert!(
                (e[c] - rows[k][c]).abs() <= tol,
                "column {c}: {} vs {}",
                e[c],
                rows[k][c]
            );
        }
    }
    // Between two rows 20 ms apart: the midpoint of the two within a·h²/8 (a few mm/s² here:
    // far below 1e-6 m), the velocity their mean.
    let (r0, r1, e) = (&rows[3000], &rows[3001], &plain[2]);
    let north_m = (e[1] - 0.5 * (r0[1] + r1[1])).to_radians() * 6.37e6;
    assert!(north_m.abs() < 1e-6, "{north_m}");
    for c in 4..7 {
        assert!((e[c] - 0.5 * (r0[c] + r1[c])).abs() < 1e-12, "velocity {c}");
    }
    // A lever arm (RFU with --frame enu: 1.5 m forward, 0.4 m left, 2 m up) and a boresight.
    let lever = [1.5, -0.4, -2.0];
    let (_, _, moved) = run_events(&[
        "--event-lever-arm",
        "-0.4,1.5,2",
        "--event-boresight",
        "2,-3,90",
    ]);
    let dcm = |r: &[f64]| {
        Rotation3::from_euler_angles(r[7].to_radians(), r[8].to_radians(), r[9].to_radians())
    };
    for (e, k) in [(&moved[0], 1000), (&moved[1], 3000)] {
        let r = &rows[k];
        let offset_ned = dcm(r) * Vector3::from(lever);
        let north = (e[1] - r[1]).to_radians() * 6_356_752.0;
        let east = (e[2] - r[2]).to_radians() * 6_378_137.0 * r[1].to_radians().cos();
        let down = r[3] - e[3];
        // (The radii here are round figures: 1e-3 relative.)
        let error = Vector3::new(north, east, down) - offset_ned;
        assert!(error.norm() < 2e-3 * offset_ned.norm(), "{error:?}");
        let boresight = Rotation3::from_euler_angles(
            2f64.to_radians(),
            (-3f64).to_radians(),
            90f64.to_radians(),
        );
        let expected = dcm(r) * boresight;
        let angle = (expected.inverse() * dcm(e)).angle();
        assert!(angle < 1e-9, "boresight off by {angle} rad");
    }
    // An event after the end: refused with its line, nothing written.
    std::fs::remove_file(&poses).unwrap();
    std::fs::write(&times, "time\n10\n1e6\n").unwrap();
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--events", s(&times), "--events-out", s(&poses)]);
    let r = integrate(&a);
    assert_eq!(r.status, 1, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("times.csv:3: the event at 1000000.000000000 s is outside"),
        "{}",
        r.stderr
    );
    assert!(!poses.exists());
    // --events without --events-out is a bad argument.
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--events", s(&times)]);
    assert_eq!(integrate(&a).status, 2);
    std::fs::remove_dir_all(&dir).ok();
}

/// `--kml` and `--geojson` on the shipped drive: the track one point a second on the rows of the
/// trajectory CSV (the same digits), the drive's 30 s outage (169 s to 200 s) marked, the fixes
/// listed; the KML holds the same track. Resets are marked on the real walk started 1 km off.
#[test]
fn maps_show_the_track_the_outage_and_the_resets() {
    let dir = scratch("maps");
    let (imu, gnss, init, config) = (
        data("drive_tactical.csv"),
        data("drive_gnss.csv"),
        data("drive_init.json"),
        data("drive_filter.json"),
    );
    let (out, kml, geojson) = (
        dir.join("traj.csv"),
        dir.join("t.kml"),
        dir.join("t.geojson"),
    );
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--smooth", "--kml", s(&kml), "--geojson", s(&geojson)]);
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: std::collections::HashMap<&str, Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0], f)
        })
        .collect();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&geojson).unwrap()).unwrap();
    let features = json["features"].as_array().unwrap();
    let kind = |k: &str| -> Vec<&serde_json::Value> {
        features
            .iter()
            .filter(|f| f["properties"]["kind"] == k)
            .collect()
    };
    let track = kind("trajectory");
    assert_eq!(track.len(), 1);
    let points = track[0]["geometry"]["coordinates"].as_array().unwrap();
    // 0.04 s to 240 s: one point a second and the last row.
    assert!((239..=242).contains(&points.len()), "{}", points.len());
    let outages = kind("outage");
    assert_eq!(outages.len(), 1);
    assert_eq!(outages[0]["properties"]["start_s"].as_f64(), Some(169.0));
    assert_eq!(outages[0]["properties"]["end_s"].as_f64(), Some(200.0));
    let during = outages[0]["geometry"]["coordinates"]
        .as_array()
        .unwrap()
        .len();
    assert!((30..=33).contains(&during), "{during}");
    assert_eq!(
        kind("gnss_fixes")[0]["geometry"]["coordinates"]
            .as_array()
            .unwrap()
            .len(),
        210
    );
    assert!(kind("reset").is_empty());
    // The track's points are rows of the CSV, digit for digit: find each by its coordinates.
    let by_position: std::collections::HashSet<(String, String)> = rows
        .values()
        .map(|f| (f[2].to_string(), f[1].to_string()))
        .collect();
    for p in points {
        let key = (p[0].to_string(), p[1].to_string());
        assert!(by_position.contains(&key), "{key:?} is not a row");
    }
    let kml_text = std::fs::read_to_string(&kml).unwrap();
    assert!(kml_text.starts_with("<?xml") && kml_text.trim_end().ends_with("</kml>"));
    assert_eq!(kml_text.matches("<Placemark>").count(), 1 + 1 + 210);
    let first = &points[0];
    assert!(kml_text.contains(&format!("{},{},{}", first[0], first[1], first[2])));
    std::fs::remove_dir_all(&dir).ok();
}

/// The shipped drive's fixes as an NMEA log (GGA RTK-fixed with GST sigmas, RMC dates), made
/// here: UTC from 2019-04-06 23:59:42, the start of GPS week 2048 (so `--time-base gps-week`
/// lands on the drive's seconds, across midnight and the 18 leap seconds); the run is the CSV's
/// to a millimetre (the log's latitude and longitude are minutes with 10 decimals).
#[test]
fn the_drive_from_an_nmea_log_is_the_drive_from_its_csv() {
    let sentence = |body: String| {
        let sum = body.bytes().fold(0u8, |a, b| a ^ b);
        format!("${body}*{sum:02X}\n")
    };
    let dms = |deg: f64, width: usize| {
        let d = deg.abs().floor();
        format!("{:0width$}{:013.10}", d as u32, (deg.abs() - d) * 60.0)
    };
    let csv = std::fs::read_to_string(data("drive_gnss.csv")).unwrap();
    let mut log = String::new();
    for line in csv.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        // 23:59:42 UTC on 2019-04-06 is 00:00:00 GPST of week 2048.
        let utc = 86_400.0 - 18.0 + f[0];
        let (day, tod) = if utc >= 86_400.0 {
            ("070419", utc - 86_400.0)
        } else {
            ("060419", utc)
        };
        let hms = format!(
            "{:02}{:02}{:05.2}",
            (tod / 3600.0) as u32,
            (tod / 60.0) as u32 % 60,
            tod % 60.0
        );
        let (lat, lon) = (dms(f[1], 2), dms(f[2], 3));
        log += &sentence(format!("GPRMC,{hms},A,{lat},N,{lon},E,0.0,0.0,{day},,,R"));
        log += &sentence(format!(
            "GPGGA,{hms},{lat},N,{lon},E,4,12,0.8,{},M,0.0,M,1.0,0001",
            f[3]
        ));
        log += &sentence(format!(
            "GPGST,{hms},0.1,0.1,0.1,0.0,{},{},{}",
            f[4], f[5], f[6]
        ));
    }
    let dir = scratch("drive_nmea");
    let nmea = dir.join("drive.nmea");
    std::fs::write(&nmea, log).unwrap();
    let (imu, init, config) = (
        data("drive_tactical.csv"),
        data("drive_init.json"),
        data("drive_filter.json"),
    );
    let gnss_csv = data("drive_gnss.csv");
    let (from_csv, from_nmea) = (dir.join("csv.csv"), dir.join("nmea.csv"));
    assert_eq!(
        integrate(&args(&imu, &gnss_csv, &init, &config, "enu", &from_csv)).status,
        0
    );
    let mut a = args(&imu, &nmea, &init, &config, "enu", &from_nmea);
    a.extend(["--gnss-format", "nmea", "--gnss-quality", "fixed"]);
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(r.stderr.contains("210 GGA fixes"), "{}", r.stderr);
    assert!(
        r.stderr.contains("210 used (210 with GST sigmas"),
        "{}",
        r.stderr
    );
    let (a_rows, b_rows) = (read_rows(&from_csv), read_rows(&from_nmea));
    assert_eq!(a_rows.len(), b_rows.len());
    let mut worst = 0.0_f64;
    for (x, y) in a_rows.iter().zip(&b_rows) {
        let north = (x[1] - y[1]).to_radians() * 6.37e6;
        let east = (x[2] - y[2]).to_radians() * 6.37e6 * x[1].to_radians().cos();
        worst = worst.max(north.hypot(east)).max((x[3] - y[3]).abs());
    }
    assert!(worst < 1e-3, "{worst} m");
    // One bad checksum: refused with its line, nothing written.
    let text = std::fs::read_to_string(&nmea)
        .unwrap()
        .replacen("GPGGA,", "GPGGA,0", 1);
    std::fs::write(&nmea, text).unwrap();
    std::fs::remove_file(&from_nmea).unwrap();
    let r = integrate(&a);
    assert_eq!(r.status, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("drive.nmea:2: checksum error"),
        "{}",
        r.stderr
    );
    assert!(!from_nmea.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// `--report DIR/`: the page with its nine figures and the JSON in the directory; `--report
/// FILE.json` as before; a refused run leaves no directory. (`.ci/check-report` renders the page
/// in headless Chromium.)
#[test]
fn the_html_report_holds_every_figure() {
    let dir = scratch("html_report");
    let (imu, gnss, init, config) = (
        data("drive_tactical.csv"),
        data("drive_gnss.csv"),
        data("drive_init.json"),
        data("drive_filter.json"),
    );
    let out = dir.join("traj.csv");
    let report = dir.join("report");
    let with_slash = format!("{}/", report.display());
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--smooth", "--report", &with_slash]);
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let page = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert_eq!(page.matches("<figure").count(), 9);
    // No fix of the drive was rejected: no red point on its map (the walk's has some).
    let figure1 = page.split("<figure id=\"figure-2\"").next().unwrap();
    assert!(!figure1.contains("fill=\"#D62728\""));
    assert_eq!(page.matches("<svg").count(), 9);
    for caption in [
        "The track",
        "Position sigmas",
        "GNSS position NIS",
        "Gyro bias",
        "Forward filter against the smoothed",
    ] {
        assert!(page.contains(caption), "{caption}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("report.json")).unwrap())
            .unwrap();
    assert_eq!(json["kinds"][0]["kind"], "gnss_position");
    // Forward only: no forward-against-smoothed figure.
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend(["--report", &with_slash]);
    assert_eq!(integrate(&a).status, 0);
    let page = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert_eq!(page.matches("<figure").count(), 8);
    // A refused run (an events file that does not exist) leaves no report directory.
    let fresh = format!("{}/fresh/", dir.display());
    let mut a = args(&imu, &gnss, &init, &config, "enu", &out);
    a.extend([
        "--report",
        &fresh,
        "--events",
        "/nonexistent.csv",
        "--events-out",
        "/tmp/x.csv",
    ]);
    assert_eq!(integrate(&a).status, 1);
    assert!(!dir.join("fresh").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// The progress callback `sins integrate` shows on a terminal: both passes, in order, from the
/// start of the log to its end.
#[test]
fn progress_goes_through_both_passes_in_order() {
    let imu =
        sins_io::IncrementCsvStream::open(data("drive_tactical.csv"), sins_io::CsvGaps::Refuse)
            .unwrap();
    let gnss = sins_io::read_gnss_csv(data("drive_gnss.csv")).unwrap();
    let init = sins_io::StartConditions::read(data("drive_init.json")).unwrap();
    let config = sins_io::ConfigFile::read(data("drive_filter.json")).unwrap();
    let mut seen: Vec<(&'static str, f64)> = Vec::new();
    let mut record = |pass: &'static str, fraction: f64| seen.push((pass, fraction));
    let mut trajectory = Vec::new();
    sins_io::integrate_to(
        &imu,
        &gnss,
        &init,
        &config,
        &sins_io::IntegrateOptions {
            frame: sins_io::Convention::Enu,
            smooth: true,
        },
        sins_io::Outputs {
            trajectory: &mut trajectory,
            states: None,
            sbet: None,
            smrmsg: None,
            events: None,
            progress: Some(&mut record),
        },
    )
    .unwrap();
    let forward: Vec<f64> = seen
        .iter()
        .filter(|p| p.0 == "forward")
        .map(|p| p.1)
        .collect();
    let smoothing: Vec<f64> = seen
        .iter()
        .filter(|p| p.0 == "smoothing")
        .map(|p| p.1)
        .collect();
    assert!(forward.len() >= 2 && smoothing.len() >= 2, "{seen:?}");
    let last_forward = seen.iter().rposition(|p| p.0 == "forward").unwrap();
    let first_smoothing = seen.iter().position(|p| p.0 == "smoothing").unwrap();
    assert!(last_forward < first_smoothing);
    for pass in [&forward, &smoothing] {
        assert!(pass.windows(2).all(|w| w[0] <= w[1]));
        assert!(pass[0] < 0.01 && *pass.last().unwrap() > 0.5 && *pass.last().unwrap() <= 1.0);
    }
}

/// `--imu-format psins` reads the laser-gyro PSINS log directly: the same trajectory, byte for
/// byte, as its `sins convert --psins` CSV (static fixes at the header's position, 1 Hz).
#[test]
fn a_psins_log_integrates_as_its_converted_csv() {
    let dir = scratch("psins_integrate");
    let log = common::repo("sins-model/tests/data/lasergyro/lasergyro.imu");
    let (csv, init) = (dir.join("log.csv"), dir.join("log.init.json"));
    let r = common::run(
        "convert",
        &["--psins", s(&log), "--out", s(&csv), "--init", s(&init)],
    );
    assert_eq!(r.status, 0, "{}", r.stderr);
    let start: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&init).unwrap()).unwrap();
    let rows = read_rows(&csv);
    let (t0, t1) = (rows[0][0], rows.last().unwrap()[0]);
    let mut gnss_text = String::from("time,lat_deg,lon_deg,h_m,sigma_n_m,sigma_e_m,sigma_d_m\n");
    let mut t = t0.ceil();
    while t <= t1 {
        gnss_text += &format!(
            "{t},{},{},{},1,1,2\n",
            start["lat_deg"], start["lon_deg"], start["h_m"]
        );
        t += 1.0;
    }
    let gnss = dir.join("gnss.csv");
    std::fs::write(&gnss, gnss_text).unwrap();
    let config = dir.join("config.json");
    std::fs::write(&config, "{}").unwrap();
    let (a_out, b_out) = (dir.join("a.csv"), dir.join("b.csv"));
    let r = integrate(&args(&csv, &gnss, &init, &config, "enu", &a_out));
    assert_eq!(r.status, 0, "{}", r.stderr);
    let mut b = args(&log, &gnss, &init, &config, "enu", &b_out);
    b.extend(["--imu-format", "psins"]);
    let r = integrate(&b);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(std::fs::read(&a_out).unwrap() == std::fs::read(&b_out).unwrap());
    std::fs::remove_dir_all(&dir).ok();
}

/// The literal pipeline on shipped inputs: RTKLIB's test RINEX of GEONET 0759 through Debian's
/// `rnx2rtkp` (`spp_gpst.pos`, real single-point fixes) and a simulated static IMU at the
/// station (`imu_static_10hz.csv`, made here by the trajectory generator at the first fix's
/// position, GPS seconds of week 1316; checked to 1e-12, `SINS_WRITE_DATA=1` rewrites it) into
/// `sins integrate --gnss-format rtklib` with the SBET, KML and the report. The solution stays
/// within the fixes' own spread.
#[test]
fn rinex_through_rnx2rtkp_into_sins_integrate() {
    let dir = common::repo("sins-io/tests/data/rtklib_0759");
    let pos = sins_io::read_rtklib_pos(
        dir.join("spp_gpst.pos"),
        &sins_io::RtklibOptions {
            quality: sins_io::QualityPolicy::All,
            ..Default::default()
        },
    )
    .unwrap();
    let first = pos.file.epochs[0];
    let profile = MotionProfile {
        lat_rad: first.lat_rad,
        lon_rad: first.lon_rad,
        height_m: first.height_m,
        heading_rad: 0.0,
        segments: vec![sins_nav::Segment::Static { duration_s: 280.0 }],
    };
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), 10.0).unwrap();
    let _ = generator.initial_state();
    // The IMU log from 1 s before the first fix (518399 s of GPS week 1316).
    let t0_ns = first.time_ns - 1_000_000_000;
    let samples: Vec<sins_model::IncrementSample> = generator
        .map(|g| {
            let mut s = g.imu;
            s.time_ns += t0_ns;
            s
        })
        .collect();
    let imu = dir.join("imu_static_10hz.csv");
    if std::env::var_os("SINS_WRITE_DATA").is_some() {
        let file = std::fs::File::create(&imu).unwrap();
        write_increments_csv(std::io::BufWriter::new(file), &samples, false).unwrap();
    }
    let shipped = read_increments_csv(&imu).unwrap().samples;
    assert_eq!(shipped.len(), samples.len());
    for (a, b) in shipped.iter().zip(&samples) {
        assert_eq!(a.time_ns, b.time_ns);
        for k in 0..3 {
            assert!(
                (a.gyro[k] - b.gyro[k]).abs() <= 1e-12 * b.gyro.norm(),
                "regenerate with SINS_WRITE_DATA=1"
            );
            assert!((a.accel[k] - b.accel[k]).abs() <= 1e-12 * b.accel.norm());
        }
    }
    // The README's command, as written there.
    let out = scratch("rinex_pipeline");
    let (traj, sbet, kml, report) = (
        out.join("traj.csv"),
        out.join("o.sbet"),
        out.join("o.kml"),
        format!("{}/report/", out.display()),
    );
    let (gnss, init, config) = (
        dir.join("spp_gpst.pos"),
        dir.join("init.json"),
        dir.join("config.json"),
    );
    let mut a = args(&imu, &gnss, &init, &config, "enu", &traj);
    a.extend([
        "--gnss-format",
        "rtklib",
        "--gnss-quality",
        "all",
        "--other-sigma-scale",
        "1",
        "--time-base",
        "gps-week",
        "--smooth",
    ]);
    a.extend(["--sbet", s(&sbet), "--kml", s(&kml), "--report", &report]);
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("10 RTKLIB epochs (10 single; Gpst time), 10 used"),
        "{}",
        r.stderr
    );
    let rows = read_rows(&traj);
    // Within 20 m horizontally of the mean fix (the fixes scatter by a few metres, sigmas 4-6 m).
    let n = pos.file.epochs.len() as f64;
    let lat = pos.file.epochs.iter().map(|e| e.lat_rad).sum::<f64>() / n;
    let lon = pos.file.epochs.iter().map(|e| e.lon_rad).sum::<f64>() / n;
    for r in &rows {
        let dn = (r[1].to_radians() - lat) * 6.37e6;
        let de = (r[2].to_radians() - lon) * 6.37e6 * lat.cos();
        assert!(dn.hypot(de) < 20.0, "{dn} {de}");
    }
    assert!(std::fs::metadata(&sbet).unwrap().len() == 136 * rows.len() as u64);
    assert!(
        std::fs::read_to_string(&kml)
            .unwrap()
            .contains("<LineString>")
    );
    assert!(out.join("report/index.html").exists());
    std::fs::remove_dir_all(&out).ok();
}

/// The real walk straight from RTKLIB's `.pos` (`--gnss-format rtklib`): what was read is said,
/// the run is the one of the converted CSV (the same epochs to the degree-to-radian rounding, so
/// the same trajectory to a millimetre), the quality policy changes what is used, and a bad
/// option value is a bad argument.
#[test]
fn the_real_walk_from_rtklib_s_solution_file() {
    let w = walk::Walk::load();
    let WalkFiles {
        dir,
        imu,
        config,
        init,
    } = walk_files("walk_rtklib", &w.samples);
    let pos = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../sins-nav/tests/data/walk0827/gnss_1730_sf.pos"
    ));
    let gnss_csv = dir.join("gnss.csv");
    std::fs::write(&gnss_csv, walk_gnss_csv(&w)).unwrap();
    let (out_csv, out_pos) = (dir.join("csv.csv"), dir.join("pos.csv"));
    let mut a = args(&imu, &gnss_csv, &init, &config, "enu", &out_csv);
    a.push("--accept-gaps");
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    // The CSV helper keeps RTKLIB's sigmas as they are: a float scale of 1 reads the same.
    let mut a = args(&imu, &pos, &init, &config, "enu", &out_pos);
    a.extend([
        "--accept-gaps",
        "--gnss-format",
        "rtklib",
        "--float-sigma-scale",
        "1",
    ]);
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("536 RTKLIB epochs (349 fix, 187 float; Gpst time), 536 used"),
        "{}",
        r.stderr
    );
    let (a_rows, b_rows) = (read_rows(&out_csv), read_rows(&out_pos));
    assert_eq!(a_rows.len(), b_rows.len());
    let (a_end, b_end) = (a_rows.last().unwrap(), b_rows.last().unwrap());
    let north_m = (a_end[1] - b_end[1]).to_radians() * 6.37e6;
    let east_m = (a_end[2] - b_end[2]).to_radians() * 6.37e6 * a_end[1].to_radians().cos();
    assert!(north_m.hypot(east_m) < 1e-3, "{north_m} {east_m}");
    // Fixed solutions only: the float half is not used, and the stderr says so.
    let mut a = args(&imu, &pos, &init, &config, "enu", &out_pos);
    a.extend([
        "--accept-gaps",
        "--gnss-format",
        "rtklib",
        "--gnss-quality",
        "fixed",
    ]);
    let r = integrate(&a);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("349 used, 187 left out by the quality policy"),
        "{}",
        r.stderr
    );
    // A scale below 1 is a bad argument (exit 2, the flag named); the CSV read as RTKLIB is
    // refused with the line (exit 1).
    let mut a = args(&imu, &pos, &init, &config, "enu", &out_pos);
    a.extend(["--gnss-format", "rtklib", "--float-sigma-scale", "0.5"]);
    let r = integrate(&a);
    assert_eq!(r.status, 2, "{}", r.stderr);
    assert!(r.stderr.contains("--float-sigma-scale"), "{}", r.stderr);
    std::fs::remove_file(&out_pos).ok();
    let mut a = args(&imu, &gnss_csv, &init, &config, "enu", &out_pos);
    a.extend(["--accept-gaps", "--gnss-format", "rtklib"]);
    let r = integrate(&a);
    assert_eq!(r.status, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("gnss.csv:1: no RTKLIB header"),
        "{}",
        r.stderr
    );
    assert!(!out_pos.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// The horizontal RMS error of a trajectory file against the shipped drive's truth over
/// `[from_s, to_s)`, and the share of its rows beyond 3 sigma there.
fn drive_errors(path: &Path, from_s: f64, to_s: f64) -> (f64, f64) {
    let profile = MotionProfile::vehicle_route(120.0, 120.0);
    let mut generator = TrajectoryGenerator::new(&profile, Earth::wgs84(), 50.0).unwrap();
    let _ = generator.initial_state();
    let truth: Vec<_> = generator.map(|g| g.truth).collect();
    let (mut sum, mut n, mut beyond) = (0.0, 0usize, 0usize);
    for row in read_rows(path) {
        if !(from_s..to_s).contains(&row[0]) {
            continue;
        }
        let k = (row[0] * 50.0).round() as usize - 1;
        let t = &truth[k];
        let q = Earth::wgs84().quantities(t.lat_rad(), 0.0, &Default::default());
        let dn = (row[1].to_radians() - t.lat_rad()) * q.r_m;
        let de = (row[2].to_radians() - t.lon_rad()) * q.r_n * t.lat_rad().cos();
        sum += dn * dn + de * de;
        n += 1;
        beyond += (dn.abs() > 3.0 * row[11] || de.abs() > 3.0 * row[10]) as usize;
    }
    ((sum / n as f64).sqrt(), beyond as f64 / n as f64)
}

/// Each fault of the issue through the command line on the shipped drive (120 s parked, 120 s
/// driving with a 30 s outage): it recovers to the clean run's accuracy, or is refused with the
/// line and the flag, and says on stderr what it did.
#[test]
fn faults_through_integrate() {
    let dir = scratch("faults");
    let (imu, gnss, init, config) = (
        data("drive_tactical.csv"),
        data("drive_gnss.csv"),
        data("drive_init.json"),
        data("drive_filter.json"),
    );
    let out = dir.join("traj.csv");
    let go = |imu: &Path, gnss: &Path, init: &Path, config: &Path, extra: &[&str]| {
        let mut a = args(imu, gnss, init, config, "enu", &out);
        a.extend_from_slice(extra);
        integrate(&a)
    };
    let r = go(&imu, &gnss, &init, &config, &[]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let (clean, _) = drive_errors(&out, 200.0, 240.0);
    let gnss_text = std::fs::read_to_string(&gnss).unwrap();
    let edited = |name: &str, edit: &dyn Fn(usize, &str) -> String| -> PathBuf {
        let text: String = gnss_text
            .lines()
            .enumerate()
            .map(|(k, l)| {
                if k == 0 {
                    format!("{l}\n")
                } else {
                    edit(k, l) + "\n"
                }
            })
            .collect();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let shift = |l: &str, dlat_deg: f64| {
        let mut f: Vec<String> = l.split(',').map(String::from).collect();
        f[1] = (f[1].parse::<f64>().unwrap() + dlat_deg).to_string();
        f.join(",")
    };
    let report = |what: &str, r: &common::Run, from_s: f64| {
        assert_eq!(r.status, 0, "{what}: {}", r.stderr);
        let (e, beyond) = drive_errors(&out, from_s, 240.0);
        eprintln!(
            "{what}: RMS from {from_s} s {e:.3} m (clean {clean:.3} m), rows beyond 3 sigma {:.1}%",
            100.0 * beyond
        );
        (e, r.stderr.clone())
    };
    // The first fix 1.5 m off with its nominal sigma.
    let first = edited("first.csv", &|k, l| {
        if k == 1 {
            shift(l, 1.5 / 111_000.0)
        } else {
            l.into()
        }
    });
    let (e, said) = report(
        "first fix 1.5 m off",
        &go(&imu, &first, &init, &config, &[]),
        200.0,
    );
    // Recovered by a reset or by the adaptive noise scale, and said.
    assert!(
        e < 3.0 * clean && (said.contains("reset to GNSS") || said.contains("variances scaled")),
        "{said}"
    );
    // A 10 s block of fixes 30 m off and 5% outliers.
    let block = edited("block.csv", &|k, l| {
        if (130..140).contains(&k) {
            shift(l, 30.0 / 111_000.0)
        } else if k % 20 == 7 {
            shift(l, 20.0 / 111_000.0)
        } else {
            l.into()
        }
    });
    let (e, said) = report(
        "a wrong-fix block and outliers",
        &go(&imu, &block, &init, &config, &[]),
        200.0,
    );
    assert!(e < 3.0 * clean && said.contains("rejected"), "{said}");
    // INIT.json 1 km off, then 30° off in heading, then empty.
    let init_text = std::fs::read_to_string(&init).unwrap();
    let init_edit = |name: &str, from: &str, to: &str| -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, init_text.replace(from, to)).unwrap();
        p
    };
    let far = init_edit("far.json", "\"lat_deg\": 40.0", "\"lat_deg\": 40.009");
    let (e, said) = report(
        "INIT.json 1 km off",
        &go(&imu, &gnss, &far, &config, &[]),
        200.0,
    );
    assert!(
        e < 3.0 * clean && said.contains("reset to GNSS after"),
        "{said}"
    );
    let turned = init_edit(
        "turned.json",
        "\"heading_deg\": 0.0",
        "\"heading_deg\": 30.0",
    );
    let (e, said) = report(
        "INIT.json heading 30° off",
        &go(&imu, &gnss, &turned, &config, &[]),
        200.0,
    );
    assert!(e < 3.0 * clean && said.contains("heading"), "{said}");
    let empty = dir.join("empty.json");
    std::fs::write(&empty, "{}").unwrap();
    let (e, said) = report(
        "an empty INIT.json",
        &go(&imu, &gnss, &empty, &config, &[]),
        200.0,
    );
    assert!(e < 3.0 * clean, "{said}");
    for words in [
        "position from the GNSS fix",
        "levelled",
        "heading aligned in motion",
    ] {
        assert!(said.contains(words), "{words}: {said}");
    }
    // The receiver's sigmas ten times optimistic: scaled, and said.
    let optimistic = edited("optimistic.csv", &|_, l| {
        l.replace(",0.05,0.05,0.1", ",0.005,0.005,0.01")
    });
    let (e, said) = report(
        "sigmas 10 times optimistic",
        &go(&imu, &optimistic, &init, &config, &[]),
        200.0,
    );
    assert!(
        e < 3.0 * clean && said.contains("variances scaled") && said.contains("too small"),
        "{said}"
    );
    // The IMU noise ten times too small in CONFIG.json: the 30 s outage's drift is said.
    let cfg_text = std::fs::read_to_string(&config).unwrap();
    let small = dir.join("small.json");
    std::fs::write(
        &small,
        cfg_text
            .replace(
                "\"arw_deg_per_sqrt_h\": 0.003",
                "\"arw_deg_per_sqrt_h\": 0.0003",
            )
            .replace(
                "\"vrw_mps_per_sqrt_h\": 0.03",
                "\"vrw_mps_per_sqrt_h\": 0.003",
            )
            .replace(
                "\"gyro_bias_sigma_deg_per_h\": 0.027",
                "\"gyro_bias_sigma_deg_per_h\": 0.0027",
            )
            .replace(
                "\"accel_bias_sigma_ug\": 15",
                "\"accel_bias_sigma_ug\": 1.5",
            )
            .replace(
                "\"gyro_bias_deg_per_h\": [\n      1,\n      1,\n      1\n    ]",
                "\"gyro_bias_deg_per_h\": [0.1, 0.1, 0.1]",
            )
            .replace(
                "\"accel_bias_ug\": [\n      300,\n      300,\n      300\n    ]",
                "\"accel_bias_ug\": [30, 30, 30]",
            ),
    )
    .unwrap();
    let r = go(
        &imu,
        &gnss,
        &init,
        &small,
        &["--report", dir.join("small_report.json").to_str().unwrap()],
    );
    let (_, said) = report("IMU noise ten times too small", &r, 200.0);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("small_report.json")).unwrap())
            .unwrap();
    let drift = json["outages"]["drift_to_sigma"].as_f64().unwrap();
    let tail = json["outages"]["chi_square_tail"].as_f64().unwrap();
    eprintln!("  drift over the outage / sigma: {drift:.1} (chi-square tail {tail:.1e})");
    assert!(
        json["outages"]["noise_too_small"] == true && said.contains("outage"),
        "{said}"
    );
    // The non-holonomic constraint counted apart: the GNSS mean NIS is the GNSS's.
    let nhc = dir.join("nhc.json");
    let mut v: serde_json::Value = serde_json::from_str(&cfg_text).unwrap();
    v["non_holonomic"] = serde_json::json!({"sigma_lateral_mps": 0.1, "sigma_vertical_mps": 0.1, "interval_s": 0.1, "mounting_rpy_deg": [0, 0, 0]});
    std::fs::write(&nhc, v.to_string()).unwrap();
    let (_, said) = report(
        "with the non-holonomic constraint",
        &go(&imu, &gnss, &init, &nhc, &[]),
        200.0,
    );
    assert!(
        said.contains("non_holonomic:") && said.contains("gnss_position:"),
        "{said}"
    );
    // The IMU: a 1.5 s gap as the vehicle starts, a 5 s gap, and the rate halved for the second
    // half (rows merged in pairs: the increments of 40 ms).
    let samples = read_increments_csv(&imu).unwrap().samples;
    let write = |name: &str, rows: &[sins_model::IncrementSample]| -> PathBuf {
        let p = dir.join(name);
        write_increments_csv(std::fs::File::create(&p).unwrap(), rows, false).unwrap();
        p
    };
    let t = |s: &sins_model::IncrementSample| s.time_ns as f64 * 1e-9;
    let bridged = write(
        "bridged.csv",
        &samples
            .iter()
            .copied()
            .filter(|s| !(120.5..122.0).contains(&t(s)))
            .collect::<Vec<_>>(),
    );
    let r = go(&bridged, &gnss, &init, &config, &[]);
    assert_eq!(r.status, 1);
    assert!(r.stderr.contains("`--accept-gaps`"), "{}", r.stderr);
    let (e, _) = report(
        "a 1.5 s IMU gap as the vehicle starts",
        &go(&bridged, &gnss, &init, &config, &["--accept-gaps"]),
        200.0,
    );
    assert!(e < 3.0 * clean);
    let long = write(
        "long.csv",
        &samples
            .iter()
            .copied()
            .filter(|s| !(150.0..155.0).contains(&t(s)))
            .collect::<Vec<_>>(),
    );
    let (e, said) = report(
        "a 5 s IMU gap",
        &go(&long, &gnss, &init, &config, &["--accept-gaps"]),
        200.0,
    );
    assert!(
        e < 3.0 * clean && said.contains("navigation restarted"),
        "{said}"
    );
    let mut halved: Vec<sins_model::IncrementSample> = samples[..6000].to_vec();
    for pair in samples[6000..].chunks_exact(2) {
        let mut m = pair[1];
        m.gyro += pair[0].gyro;
        m.accel += pair[0].accel;
        m.interval_ns = 40_000_000;
        halved.push(m);
    }
    let halved = write("halved.csv", &halved);
    let r = go(&halved, &gnss, &init, &config, &[]);
    assert_eq!(r.status, 1);
    assert!(
        r.stderr.contains("changes from") && r.stderr.contains("`--accept-gaps`"),
        "{}",
        r.stderr
    );
    let (e, said) = report(
        "the IMU rate halved at 120 s",
        &go(&halved, &gnss, &init, &config, &["--accept-gaps"]),
        200.0,
    );
    assert!(e < 3.0 * clean && said.contains("RateChange"), "{said}");
    // Longitudes beyond 360° are refused with the line.
    let wild = edited("wild.csv", &|k, l| {
        if k == 3 {
            l.replacen(",115.", ",475.", 1)
                .replacen(",116.", ",476.", 1)
        } else {
            l.into()
        }
    });
    let r = go(&imu, &wild, &init, &config, &[]);
    assert_eq!(r.status, 1);
    assert!(r.stderr.contains(":4: field `lon_deg`"), "{}", r.stderr);
    std::fs::remove_dir_all(&dir).ok();
}
