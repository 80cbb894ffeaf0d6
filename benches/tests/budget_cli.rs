//! The `budget` command line: the JSON contract (table1's scenario and case keys, `"predicted"`
//! with its six keys, `"budget"` mapping sources to shares that add up in squares to the
//! predicted mean square), the plots, argument errors (exit 2) and bad values (exit 1, no
//! output).

use std::process::Command;

fn budget(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_budget"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn json_contract_plots_and_errors() {
    let dir = std::env::temp_dir().join(format!("sins-budget-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("budget.json");
    let plots = dir.join("plots");
    let (status, stdout, stderr) = budget(&[
        "--plan",
        "four_direction",
        "--model",
        "pwl",
        "--json",
        json.to_str().unwrap(),
        "--plots",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(status, 0, "{stderr}");
    assert!(stdout.contains("four_direction+pwl") && stdout.contains("temperature-model residual"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for scenario in ["vehicle", "static"] {
        let case = &v["scenarios"][scenario]["four_direction+pwl"];
        let p = &case["predicted"];
        for key in [
            "north_mean_m",
            "east_mean_m",
            "north_sigma_m",
            "east_sigma_m",
            "north_rms_m",
            "east_rms_m",
        ] {
            assert!(p[key].is_f64(), "{scenario}: {key}");
        }
        let shares = case["budget"].as_object().unwrap();
        assert!(
            shares.contains_key("gyro bias x") && shares.contains_key("initial alignment (noise)")
        );
        let sum: f64 = shares
            .values()
            .map(|s| s.as_f64().unwrap().powi(2) * s.as_f64().unwrap().signum())
            .sum();
        let ms =
            p["north_rms_m"].as_f64().unwrap().powi(2) + p["east_rms_m"].as_f64().unwrap().powi(2);
        assert!(
            (sum - ms).abs() <= 1e-6 * ms,
            "{scenario}: {sum} against {ms}"
        );
        // Only the case asked for, plus the true curves.
        assert_eq!(v["scenarios"][scenario].as_object().unwrap().len(), 2);
    }
    for scenario in ["vehicle", "static"] {
        assert!(
            plots
                .join(format!("predicted_error_{scenario}.svg"))
                .exists()
        );
    }
    // Bad arguments and values.
    assert_eq!(budget(&["--plan", "four-direction"]).0, 2);
    assert_eq!(budget(&["--check-seeds", "0"]).0, 2);
    let out = dir.join("never.json");
    // A bad number exits 2 with the flag named, before any work.
    for (flag, value) in [("--error-scale", "0"), ("--step-s", "nan"), ("--nl", "-1")] {
        let arg = format!("{flag}={value}");
        let (status, _, stderr) = budget(&[&arg, "--json", out.to_str().unwrap()]);
        assert_eq!(status, 2, "{flag} {value}: {stderr}");
        assert!(stderr.contains(flag), "{stderr}");
        assert!(!out.exists());
    }
    let (status, _, stderr) = budget(&["--json", "/nonexistent/dir/b.json"]);
    assert_eq!(status, 1);
    assert!(stderr.contains("cannot write"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}
