//! `sins calibrate` and `sins ferraris`: arguments, the shipped session calibrated into the
//! shipped node table bit for bit, bad files named, nothing written on failure.

mod common;

fn run(name: &str, args: &[&str]) -> (i32, String, String) {
    let r = common::run(name, args);
    (r.status, r.stdout, r.stderr)
}

/// The bundled MEMS session's files.
fn ferraris_files() -> [String; 4] {
    let dir = common::repo("sins-calib/tests/data/ferraris");
    [
        "--csv".into(),
        dir.join("example_ferraris_session.csv")
            .display()
            .to_string(),
        "--sections".into(),
        dir.join("example_ferraris_session_list.json")
            .display()
            .to_string(),
    ]
}

#[test]
fn calibrate_command_line() {
    let (status, stdout, _) = run("calibrate", &["--help"]);
    assert_eq!(status, 0);
    assert!(stdout.contains("SESSION"), "{stdout}");
    assert_eq!(run("calibrate", &[]).0, 2, "a session is required");
    assert_eq!(run("calibrate", &["s.json", "--bogus"]).0, 2);
    let (status, _, stderr) = run("calibrate", &["/nonexistent/session.json"]);
    assert_eq!(status, 1);
    assert!(
        stderr.contains("cannot read /nonexistent/session.json"),
        "{stderr}"
    );
    // The shipped session calibrates into the shipped node table, bit for bit.
    let session = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../sins-calib/examples/data/session.json"
    );
    let dir = std::env::temp_dir().join(format!("sins-calib-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("nodes.json");
    let (status, _, stderr) = run("calibrate", &[session, "--out", out.to_str().unwrap()]);
    assert_eq!(status, 0, "{stderr}");
    let shipped = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../sins-tempcomp/examples/data/nodes.json"
    ))
    .unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), shipped);
    // A session with an unknown key: the file, line and key named; nothing written.
    std::fs::remove_file(&out).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(
        &bad,
        "{\"site\": {\"latitude_deg\": 40,\n \"heigth_m\": 0}, \"points\": []}",
    )
    .unwrap();
    let (status, _, stderr) = run(
        "calibrate",
        &[bad.to_str().unwrap(), "--out", out.to_str().unwrap()],
    );
    assert_eq!(status, 1);
    assert!(
        stderr.contains("bad.json:2:") && stderr.contains("heigth_m"),
        "{stderr}"
    );
    assert!(!out.exists());
    // --out naming the session itself, or a run's increments, is refused and changes nothing.
    let copy = dir.join("session.json");
    std::fs::copy(session, &copy).unwrap();
    let before = std::fs::read(&copy).unwrap();
    let (status, _, stderr) = run(
        "calibrate",
        &[copy.to_str().unwrap(), "--out", copy.to_str().unwrap()],
    );
    assert_eq!(status, 1);
    assert!(
        stderr.contains("--out names the same file as the input the session"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&copy).unwrap(), before);
    let (status, _, stderr) = run("calibrate", &[session, "--out", "/dev/null"]);
    assert_eq!(status, 1);
    assert!(stderr.contains("not a regular file"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn ferraris_command_line() {
    assert_eq!(run("ferraris", &["--help"]).0, 0);
    let (status, _, stderr) = run("ferraris", &["--rate-hz", "abc"]);
    assert_eq!(status, 2);
    assert!(stderr.contains("invalid value 'abc'"), "{stderr}");
    for (flag, value) in [
        ("--rate-hz", "nan"),
        ("--rate-hz", "-5"),
        ("--gravity", "0"),
    ] {
        let (status, _, stderr) = run("ferraris", &[&format!("{flag}={value}")]);
        assert_eq!(status, 2, "{flag} {value}");
        assert!(
            stderr.contains(flag) && stderr.contains("finite number > 0"),
            "{stderr}"
        );
    }
    assert_eq!(
        run("ferraris", &["--csv", "x.csv"]).0,
        2,
        "--csv needs --sections"
    );
    let files = ferraris_files();
    let files: Vec<&str> = files.iter().map(String::as_str).collect();
    let (status, stdout, _) = run("ferraris", &files);
    assert_eq!(status, 0);
    assert!(stdout.contains("after calibration"));
}
