//! The paper's Table 1 in simulation: calibrate at six temperatures (four-direction and 24-point
//! hybrid), compensate with each temperature model, align, navigate 3600 s, compare errors.
//!
//! ```sh
//! cargo run --release -p sins-benches --bin table1 -- [--seeds N] [--nl X] [--noise-free]
//!     [--imu-rate-hz R] [--json PATH] [--plots DIR] [--threads N]
//! ```

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use sins_benches::experiment::{
    ByScenario, CaseKey, Compensation, ExperimentConfig, ExperimentResult, PlanKind, RunErrors,
    ScenarioKind, run,
};
use sins_io::{check_output_path, remove_partial_files_on_signal, write_atomically, write_stdout};
use sins_io::{non_negative_f64, positive_f64};
use sins_tempcomp::ModelSpec;

/// The paper's Table 1 in simulation: calibrate at six chamber temperatures (four-direction and
/// 24-point hybrid), compensate with five temperature models and the true curves, align,
/// navigate 3600 s, and compare the position errors (seed means).
#[derive(Parser)]
#[command(version)]
struct Args {
    /// Monte Carlo seeds.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    seeds: u64,
    /// Scale of the nonlinear temperature terms (2 = docs/experiment.md §6.1).
    #[arg(long, default_value_t = 2.0, value_parser = non_negative_f64)]
    nl: f64,
    /// No sensor noise (calibration and runs).
    #[arg(long)]
    noise_free: bool,
    /// IMU rate of the navigation runs (Hz).
    #[arg(long, default_value_t = 100.0, value_parser = positive_f64)]
    imu_rate_hz: f64,
    /// Write every figure, per seed, as JSON here (checked before the run, written atomically).
    #[arg(long, value_name = "PATH")]
    json: Option<PathBuf>,
    /// Write the SVG figures into this directory.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// Worker threads.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=64))]
    threads: u64,
}

impl Args {
    fn config(&self) -> Result<ExperimentConfig, String> {
        let config = ExperimentConfig {
            seeds: self.seeds,
            nl: self.nl,
            noise: !self.noise_free,
            imu_rate_hz: self.imu_rate_hz,
            threads: self.threads as usize,
            ..ExperimentConfig::default()
        };
        config.validate()?;
        Ok(config)
    }
}

fn row(label: &str, e: &RunErrors) -> String {
    format!(
        "| {label:<28} | {:>9.3} | {:>9.3} | {:>9.3} | {:>9.3} |",
        e.lat_nmi, e.lon_nmi, e.pos_nmi, e.max_pos_nmi
    )
}

fn table(
    result: &ExperimentResult,
    means: &ByScenario<RunErrors>,
) -> Result<String, std::fmt::Error> {
    let mut out = String::new();
    let c = &result.config;
    writeln!(
        out,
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
    )?;
    for scenario in ScenarioKind::ALL {
        writeln!(
            out,
            "### {scenario} run (seed mean; errors at the end of navigation, max over the run)\n"
        )?;
        writeln!(
            out,
            "| calibration + temperature model | lat [nmi] | lon [nmi] | pos [nmi] | max [nmi] |"
        )?;
        writeln!(out, "|---|---:|---:|---:|---:|")?;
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
                    writeln!(out, "{}", row(&label, e))?;
                }
            }
        }
        if scenario == ScenarioKind::Vehicle {
            writeln!(
                out,
                "| *paper: 24-point + linear*   |     1.841 |     0.183 |     1.850 |         – |"
            )?;
            writeln!(
                out,
                "| *paper: proposed*            |     0.408 |     0.431 |     0.594 |         – |"
            )?;
        }
        for plan in [PlanKind::Hybrid24, PlanKind::FourDirection] {
            let (l, p) = (
                means[&scenario][&CaseKey::model(plan, ModelSpec::Linear)],
                means[&scenario][&CaseKey::model(plan, ModelSpec::PiecewiseLinear)],
            );
            writeln!(
                out,
                "\n{plan}: linear / piecewise-linear position error = {:.2}",
                l.pos_nmi / p.pos_nmi
            )?;
        }
        writeln!(out)?;
    }
    writeln!(
        out,
        "Calibration time per temperature point (data + spin-up + handling; soak apart):"
    )?;
    for (name, hours) in result.plan_hours {
        let paper = if name == PlanKind::Hybrid24 {
            "paper: about 3 h"
        } else {
            "paper: about 1.5 h"
        };
        writeln!(out, "  {:<15} {hours:.2} h   ({paper})", name.name())?;
    }
    Ok(out)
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
        "calibration_hours": result.plan_hours.iter().map(|(n, h)| (n.name().to_string(), *h)).collect::<BTreeMap<_, _>>(),
    })
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run_table1(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("table1: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run_table1(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    remove_partial_files_on_signal();
    let config = args.config()?;
    // Outputs are checked before the run, not found unwritable after it.
    if let Some(path) = &args.json {
        check_output_path(path)?;
    }
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        check_output_path(dir.join("probe.svg"))?;
    }
    let started = Instant::now();
    eprintln!(
        "table1: generating the runs, then {} seed(s) on {} thread(s) ...",
        config.seeds, config.threads
    );
    let result = run(&config, |seed| {
        eprintln!(
            "table1: seed {} done ({:.1} s)",
            seed.seed,
            started.elapsed().as_secs_f64()
        );
    })
    .map_err(|e| e.to_string())?;
    let means = result.means();
    let text = table(&result, &means)?;
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&json(&result, &means))? + "\n";
        write_atomically(path, |w| std::io::Write::write_all(w, json.as_bytes()))?;
    }
    if let Some(dir) = &args.plots {
        sins_benches::plots::write_all(&result, dir).map_err(|e| format!("plots: {e}"))?;
        eprintln!("table1: plots written to {}", dir.display());
    }
    write_stdout(text.as_bytes())?;
    eprintln!("table1: done in {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}
