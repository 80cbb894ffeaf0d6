//! The real MEMS session (imucal example data, MIT): six static faces and three turns by hand.

use std::path::PathBuf;

use sins_calib::FerrarisSession;
use sins_model::ImuModel;
use sins_model::units::{MICRO_G, STANDARD_GRAVITY};

fn session() -> FerrarisSession {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/ferraris"));
    sins_io::read_ferraris_session(
        &dir.join("example_ferraris_session.csv"),
        &dir.join("example_ferraris_session_list.json"),
        102.4,
    )
    .unwrap()
}

#[test]
fn calibration_makes_the_session_self_consistent() {
    let s = session();
    assert_eq!(s.gyro_rad_s.len(), 10_376);
    let g = STANDARD_GRAVITY;
    let before = s.consistency(&ImuModel::ideal());
    let cal = s.calibrate(g).unwrap();
    let after = s.consistency(&cal.model);
    let worst = |c: &sins_calib::Consistency| {
        c.face_force_norm_mps2
            .iter()
            .map(|f| (f - g).abs())
            .fold(0.0, f64::max)
    };
    // Raw faces are off by up to 6.9e4 µg; the 12-parameter fit leaves under 2e3 µg (hand
    // placement and MEMS nonlinearity: four unknowns per row from six faces).
    assert!(
        worst(&before) > 5e4 * MICRO_G,
        "{:?}",
        before.face_force_norm_mps2
    );
    assert!(
        worst(&after) < 2e3 * MICRO_G,
        "{:?}",
        after.face_force_norm_mps2
    );
    // The turns integrate to 360° about their axis after calibration (by construction) and the
    // raw ones do not.
    for axis in 0..3 {
        assert!((after.turn_angles_deg[axis][axis].abs() - 360.0).abs() < 1e-6);
        for other in (0..3).filter(|&o| o != axis) {
            assert!(after.turn_angles_deg[axis][other].abs() < 1e-6);
        }
    }
    assert!((before.turn_angles_deg[0][0].abs() - 360.0).abs() > 5.0);
    // The independent check: gyro-predicted gravity directions across the hand movements.
    for ((name, b), (_, a)) in before
        .transition_errors_deg
        .iter()
        .zip(&after.transition_errors_deg)
    {
        assert!(*b > 3.0, "{name}: raw error {b}°");
        assert!(*a < 1.5, "{name}: calibrated error {a}°");
    }
    let mean = |c: &sins_calib::Consistency| {
        c.transition_errors_deg.iter().map(|(_, e)| e).sum::<f64>() / 5.0
    };
    assert!(mean(&before) > 4.0 * mean(&after));
}

#[test]
fn malformed_sessions_are_refused() {
    let json = r#"{"x_p":{"start":0,"end":2},"x_a":{"start":0,"end":2},"y_p":{"start":0,"end":2},"y_a":{"start":0,"end":2},"z_p":{"start":0,"end":2},"z_a":{"start":0,"end":2},"x_rot":{"start":0,"end":2},"y_rot":{"start":0,"end":2},"z_rot":{"start":0,"end":5}}"#;
    let csv = "n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n0,0,0,0,0,0,9.8\n1,0,0,0,0,0,9.8\n";
    let err = sins_io::parse_ferraris_session(csv, json, "mem", 100.0).unwrap_err();
    assert!(
        matches!(err, sins_io::Error::Calibration(sins_calib::Error::InvalidRun { ref label, .. }) if label == "z_rot"),
        "{err:?}"
    );
    let bad = "n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n0,0,0,zero,0,0,9.8\n";
    assert!(matches!(
        sins_io::parse_ferraris_session(bad, json, "mem", 100.0),
        Err(sins_io::Error::Parse { line: 2, .. })
    ));
    let skipped =
        "n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n0,0,0,0,0,0,9.8\n2,0,0,0,0,0,9.8\n";
    assert!(
        sins_io::parse_ferraris_session(skipped, json, "mem", 100.0).is_err(),
        "a missing sample index is an error"
    );
}
