//! The paper's Table 1 in simulation: calibrate at six temperatures (four-direction and 24-point
//! hybrid), compensate with each temperature model, align, navigate 3600 s, compare errors.
//!
//! ```sh
//! cargo run --release -p sins-benches --bin table1 -- [--seeds N] [--nl X] [--noise-free]
//!     [--imu-rate-hz R] [--json PATH] [--plots DIR] [--threads N]
//! ```

use std::collections::BTreeMap;
use std::process::ExitCode;
use std::time::Instant;

use sins_benches::experiment::{
    ByScenario, CaseKey, Compensation, ExperimentConfig, ExperimentResult, PlanKind, RunErrors,
    ScenarioKind, run,
};
use sins_tempcomp::ModelSpec;

const USAGE: &str = "usage: table1 [--seeds N] [--nl X] [--noise-free] [--imu-rate-hz R] [--json PATH] [--plots DIR] [--threads N]";

struct Args {
    config: ExperimentConfig,
    json: Option<String>,
    plots: Option<String>,
}

fn parse() -> Result<Args, String> {
    let mut config = ExperimentConfig::default();
    let (mut json, mut plots) = (None, None);
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--seeds" => {
                config.seeds = value("--seeds")?
                    .parse()
                    .map_err(|e| format!("--seeds: {e}"))?
            }
            "--nl" => config.nl = value("--nl")?.parse().map_err(|e| format!("--nl: {e}"))?,
            "--noise-free" => config.noise = false,
            "--imu-rate-hz" => {
                config.imu_rate_hz = value("--imu-rate-hz")?
                    .parse()
                    .map_err(|e| format!("--imu-rate-hz: {e}"))?
            }
            "--threads" => {
                config.threads = value("--threads")?
                    .parse()
                    .map_err(|e| format!("--threads: {e}"))?
            }
            "--json" => json = Some(value("--json")?),
            "--plots" => plots = Some(value("--plots")?),
            "-h" | "--help" => return Err(String::new()),
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    if config.seeds == 0
        || !config.imu_rate_hz.is_finite()
        || config.imu_rate_hz <= 0.0
        || !config.nl.is_finite()
    {
        return Err("--seeds must be >= 1, --imu-rate-hz > 0, --nl finite".into());
    }
    Ok(Args {
        config,
        json,
        plots,
    })
}

fn row(label: &str, e: &RunErrors) -> String {
    format!(
        "| {label:<28} | {:>9.3} | {:>9.3} | {:>9.3} | {:>9.3} |",
        e.lat_nmi, e.lon_nmi, e.pos_nmi, e.max_pos_nmi
    )
}

fn print_table(result: &ExperimentResult, means: &ByScenario<RunErrors>) {
    let c = &result.config;
    println!(
        "Table 1 in simulation: {} seed(s), NL = {}, {}, IMU {} Hz, {} s alignment + {} s navigation (height held)\n",
        c.seeds,
        c.nl,
        if c.noise {
            format!(
                "ARW {} deg/sqrt(h), VRW {} ug/sqrt(Hz)",
                c.arw_deg_per_sqrt_h, c.vrw_ug_per_sqrt_hz
            )
        } else {
            "noise-free".into()
        },
        c.imu_rate_hz,
        c.static_s,
        c.navigate_s
    );
    for scenario in ScenarioKind::ALL {
        println!(
            "### {scenario} run (seed mean; errors at the end of navigation, max over the run)\n"
        );
        println!(
            "| calibration + temperature model | lat [nmi] | lon [nmi] | pos [nmi] | max [nmi] |"
        );
        println!("|---|---:|---:|---:|---:|");
        for plan in [PlanKind::Hybrid24, PlanKind::FourDirection] {
            for compensation in Compensation::ALL {
                if compensation == Compensation::Truth && plan == PlanKind::Hybrid24 {
                    continue;
                }
                let key = CaseKey::new(plan, compensation);
                if let Some(e) = means[&scenario].get(&key) {
                    let label = if compensation == Compensation::Truth {
                        "truth (true curves)".to_string()
                    } else {
                        key.to_string()
                    };
                    println!("{}", row(&label, e));
                }
            }
        }
        if scenario == ScenarioKind::Vehicle {
            println!(
                "| *paper: 24-point + linear*   |     1.841 |     0.183 |     1.850 |         – |"
            );
            println!(
                "| *paper: proposed*            |     0.408 |     0.431 |     0.594 |         – |"
            );
        }
        for plan in [PlanKind::Hybrid24, PlanKind::FourDirection] {
            let (l, p) = (
                means[&scenario][&CaseKey::model(plan, ModelSpec::Linear)],
                means[&scenario][&CaseKey::model(plan, ModelSpec::PiecewiseLinear)],
            );
            println!(
                "\n{plan}: linear / piecewise-linear position error = {:.2}",
                l.pos_nmi / p.pos_nmi
            );
        }
        println!();
    }
    println!("Calibration time per temperature point (data + spin-up + handling; soak apart):");
    for (name, hours) in result.plan_hours {
        let paper = if name == PlanKind::Hybrid24 {
            "paper: about 3 h"
        } else {
            "paper: about 1.5 h"
        };
        println!("  {:<15} {hours:.2} h   ({paper})", name.name());
    }
}

fn json(result: &ExperimentResult, means: &ByScenario<RunErrors>) -> serde_json::Value {
    let per_seed: Vec<serde_json::Value> = result
        .seeds
        .iter()
        .map(|s| serde_json::json!({"seed": s.seed, "scenarios": s.errors}))
        .collect();
    serde_json::json!({
        "config": result.config,
        "scenarios": means,
        "per_seed": per_seed,
        "calibration_hours": result.plan_hours.iter().map(|(n, h)| (n.to_string(), *h)).collect::<BTreeMap<_, _>>(),
    })
}

fn main() -> ExitCode {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            if !e.is_empty() {
                eprintln!("table1: {e}");
            }
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    let started = Instant::now();
    eprintln!(
        "table1: generating the runs, then {} seed(s) on {} thread(s) ...",
        args.config.seeds, args.config.threads
    );
    let result = run(&args.config, |seed| {
        eprintln!(
            "table1: seed {} done ({:.1} s)",
            seed.seed,
            started.elapsed().as_secs_f64()
        );
    });
    let result = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("table1: {e}");
            return ExitCode::FAILURE;
        }
    };
    let means = result.means();
    print_table(&result, &means);
    if let Some(path) = &args.json
        && let Err(e) = std::fs::write(
            path,
            serde_json::to_string_pretty(&json(&result, &means)).unwrap_or_default(),
        )
    {
        eprintln!("table1: {path}: {e}");
        return ExitCode::FAILURE;
    }
    if let Some(dir) = &args.plots {
        if let Err(e) = sins_benches::plots::write_all(&result, std::path::Path::new(dir)) {
            eprintln!("table1: plots: {e}");
            return ExitCode::FAILURE;
        }
        eprintln!("table1: plots written to {dir}");
    }
    eprintln!("table1: done in {:.1} s", started.elapsed().as_secs_f64());
    ExitCode::SUCCESS
}
