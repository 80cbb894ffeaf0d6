//! A reduced Table 1 (one seed, short calibration runs and routes) through the whole pipeline:
//! sins-calib simulation and solve, sins-tempcomp models, sins-nav alignment and navigation.

use sins_benches::experiment::{
    CaseKey, Compensation, ExperimentConfig, PlanKind, ScenarioKind, run,
};
use sins_tempcomp::ModelSpec;

fn reduced(noise: bool) -> ExperimentConfig {
    ExperimentConfig {
        seeds: 1,
        noise,
        imu_rate_hz: 50.0,
        static_s: 60.0,
        navigate_s: 900.0,
        four_direction_revolutions: 2.0,
        hybrid_static_s: 20.0,
        hybrid_rate_revolutions: 2.0,
        record_every_s: 60.0,
        threads: 2,
        ..ExperimentConfig::default()
    }
}

#[test]
fn reduced_table1_noise_free() {
    let result = run(&reduced(false), |_| {}).unwrap();
    let means = result.means();
    let truth = CaseKey::new(PlanKind::FourDirection, Compensation::Truth);
    for scenario in ScenarioKind::ALL {
        let m = &means[&scenario];
        // 2 calibrations × (5 models + truth).
        assert_eq!(
            m.len(),
            12,
            "{scenario}: {:?}",
            m.keys().collect::<Vec<_>>()
        );
        for (key, e) in m {
            assert!(
                e.pos_nmi.is_finite() && e.max_pos_nmi >= e.pos_nmi - 1e-12,
                "{scenario} {key}: {e:?}"
            );
        }
        // Noise-free: the true curves leave only the algorithm (metres), and the
        // piecewise-linear table beats the straight line by a wide margin.
        assert!(m[&truth].pos_nmi < 0.005, "{:?}", m[&truth]);
        for cal in PlanKind::ALL {
            let (linear, pwl) = (
                m[&CaseKey::model(cal, ModelSpec::Linear)].pos_nmi,
                m[&CaseKey::model(cal, ModelSpec::PiecewiseLinear)].pos_nmi,
            );
            assert!(
                linear > 3.0 * pwl,
                "{scenario} {cal}: linear {linear} vs pwl {pwl}"
            );
        }
        // Noise-free, both calibration methods recover the same nodes (T2), so the same errors.
        let (a, b) = (
            m[&CaseKey::model(PlanKind::FourDirection, ModelSpec::PiecewiseLinear)].pos_nmi,
            m[&CaseKey::model(PlanKind::Hybrid24, ModelSpec::PiecewiseLinear)].pos_nmi,
        );
        assert!((a - b).abs() < 1e-3 * a.max(1e-6), "{a} vs {b}");
    }
    assert_eq!(result.plan_hours[0].0, PlanKind::FourDirection);
    // The JSON keys are the documented strings.
    assert_eq!(truth.to_string(), "four_direction+truth");
}

#[test]
fn reduced_table1_with_noise_is_deterministic() {
    let a = run(&reduced(true), |_| {}).unwrap().means();
    let b = run(&reduced(true), |_| {}).unwrap().means();
    assert_eq!(a, b, "a seed reproduces the same figures");
    // With noise the true curves leave a noise floor above zero.
    let truth = CaseKey::new(PlanKind::FourDirection, Compensation::Truth);
    assert!(a[&ScenarioKind::Vehicle][&truth].pos_nmi > 0.0);
}

#[test]
fn table1_checks_its_outputs_before_the_run() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_table1"))
        .args(["--json", "/nonexistent/x.json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cannot write /nonexistent/x.json"),
        "{stderr}"
    );
    assert!(!stderr.contains("seed"), "refused before the run: {stderr}");
    for bad in [
        &["--seeds", "0"][..],
        &["--bogus"],
        &["--nl", "x"],
        &["--nl=-1"],
        &["--imu-rate-hz", "0"],
        &["--imu-rate-hz", "inf"],
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_table1"))
            .args(bad)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        let flag = bad[0].split('=').next().unwrap();
        assert!(stderr.contains(flag), "{bad:?}: {stderr}");
    }
}
