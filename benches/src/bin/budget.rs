//! The error budget of the paper's Table 1 before anyone drives (docs/budget.md): the 3600 s
//! navigation error each calibration plan and temperature model leaves, predicted by linear
//! covariance analysis, with each source's share; optionally beside the Monte Carlo of
//! `table1`.
//!
//! ```sh
//! cargo run --release -p sins-benches --bin budget -- [--plan four_direction|hybrid24] \
//!     [--model pwl|linear|poly|rbf|pchip] [--json PATH] [--plots DIR] [--check-seeds N]
//! ```
//!
//! Options: `--plan` and `--model` restrict the cases (default: every plan and model, and the
//! true curves); `--json PATH` writes the predictions with the scenario and case keys of
//! `table1 --json` (`"scenarios": {"vehicle": {"four_direction+pwl": {"predicted": {...},
//! "budget": {...}}}}`); `--plots DIR` the predicted error curves as SVG; `--check-seeds N` runs
//! the Table 1 Monte Carlo with N seeds beside the prediction and prints both (and puts
//! `"monte_carlo"` beside `"predicted"` in the JSON); `--nl`, `--noise-free`, `--error-scale X`
//! (ARW, VRW and the truth curves' nonlinearity scaled by X), `--first-seed`, `--step-s`, `--threads`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, ValueEnum};
use sins_benches::budget::{Budget, Prediction, SOURCES, predict_all};
use sins_benches::experiment::{
    CaseKey, Compensation, ExperimentConfig, PlanKind, ScenarioKind, run,
};
use sins_io::{check_output_path, remove_partial_files_on_signal, write_atomically, write_stdout};
use sins_io::{non_negative_f64, positive_f64};
use sins_model::units::NAUTICAL_MILE;
use sins_tempcomp::ModelSpec;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum PlanArg {
    /// The paper's four-direction rotation plan.
    #[value(name = "four_direction")]
    FourDirection,
    /// The 24-point dynamic-static hybrid.
    Hybrid24,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ModelArg {
    /// Piecewise-linear interpolation.
    Pwl,
    /// Linear fit.
    Linear,
    /// Cubic least squares.
    Poly,
    /// Gaussian RBF.
    Rbf,
    /// Monotone cubic Hermite.
    Pchip,
}

/// Predicts the Table 1 navigation errors and their budget by linear covariance analysis.
#[derive(Parser)]
#[command(version)]
struct Args {
    /// Only this calibration plan.
    #[arg(long, value_enum)]
    plan: Option<PlanArg>,
    /// Only this temperature model.
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Write the predictions as JSON (table1's scenario and case keys).
    #[arg(long, value_name = "PATH")]
    json: Option<PathBuf>,
    /// Write the predicted error curves as SVG into this directory.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// Run the Table 1 Monte Carlo with this many seeds beside the prediction.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    check_seeds: Option<u64>,
    /// The first Monte Carlo seed (a different first seed gives independent draws).
    #[arg(long, default_value_t = 1)]
    first_seed: u64,
    /// Nonlinearity factor of the truth curves.
    #[arg(long, default_value_t = 2.0, value_parser = non_negative_f64)]
    nl: f64,
    /// No sensor noise (calibration and runs).
    #[arg(long)]
    noise_free: bool,
    /// Scale ARW, VRW and the nonlinearity by this factor (the linearity check).
    #[arg(long, default_value_t = 1.0, value_parser = positive_f64)]
    error_scale: f64,
    /// Step of the propagation \[s\].
    #[arg(long, default_value_t = 1.0, value_parser = positive_f64)]
    step_s: f64,
    /// Worker threads of the Monte Carlo.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=64))]
    threads: u64,
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run_budget(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("budget: {e}");
            ExitCode::FAILURE
        }
    }
}

fn config(args: &Args) -> Result<ExperimentConfig, String> {
    let base = ExperimentConfig::default();
    if !(args.error_scale.is_finite() && args.error_scale > 0.0) {
        return Err(format!(
            "--error-scale must be > 0, got {}",
            args.error_scale
        ));
    }
    if !(args.step_s.is_finite() && args.step_s > 0.0 && args.step_s <= 10.0) {
        return Err(format!("--step-s must be in (0, 10], got {}", args.step_s));
    }
    let config = ExperimentConfig {
        nl: args.nl * args.error_scale,
        noise: !args.noise_free,
        arw_deg_per_sqrt_h: base.arw_deg_per_sqrt_h * args.error_scale,
        vrw_ug_per_sqrt_hz: base.vrw_ug_per_sqrt_hz * args.error_scale,
        seeds: args.check_seeds.unwrap_or(1),
        first_seed: args.first_seed,
        threads: args.threads as usize,
        ..base
    };
    config.validate()?;
    Ok(config)
}

/// Monte Carlo statistics of the signed final errors \[m\].
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
struct MonteCarlo {
    seeds: usize,
    north_mean_m: f64,
    east_mean_m: f64,
    north_sigma_m: f64,
    east_sigma_m: f64,
    north_rms_m: f64,
    east_rms_m: f64,
}

fn statistics(values: &[(f64, f64)]) -> MonteCarlo {
    let n = values.len() as f64;
    let mean = |f: fn(&(f64, f64)) -> f64| values.iter().map(f).sum::<f64>() / n;
    let (mn, me) = (mean(|v| v.0), mean(|v| v.1));
    let var = |f: fn(&(f64, f64)) -> f64, m: f64| {
        values.iter().map(|v| (f(v) - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)
    };
    let (vn, ve) = (var(|v| v.0, mn), var(|v| v.1, me));
    MonteCarlo {
        seeds: values.len(),
        north_mean_m: mn,
        east_mean_m: me,
        north_sigma_m: vn.sqrt(),
        east_sigma_m: ve.sqrt(),
        north_rms_m: mean(|v| v.0 * v.0).sqrt(),
        east_rms_m: mean(|v| v.1 * v.1).sqrt(),
    }
}

/// A Markdown table's header: `first`, then one right-aligned column per case.
fn table_header(out: &mut String, first: &str, keys: &[&CaseKey]) -> std::fmt::Result {
    write!(out, "| {first} |")?;
    for k in keys {
        write!(out, " {k} |")?;
    }
    writeln!(out)?;
    write!(out, "|---|")?;
    for _ in keys {
        write!(out, "---:|")?;
    }
    writeln!(out)
}

fn report(
    budget: &Budget,
    monte_carlo: &BTreeMap<ScenarioKind, BTreeMap<CaseKey, MonteCarlo>>,
    config: &ExperimentConfig,
    seconds: f64,
) -> Result<String, std::fmt::Error> {
    let mut out = String::new();
    writeln!(
        out,
        "Error budget of Table 1 by linear covariance analysis: NL = {}, {}, {} s alignment + {} s navigation (height held); predicted in {seconds:.2} s\n",
        config.nl,
        if config.noise {
            format!(
                "ARW {} deg/sqrt(h), VRW {} ug/sqrt(Hz)",
                config.arw_deg_per_sqrt_h, config.vrw_ug_per_sqrt_hz
            )
        } else {
            "noise-free".into()
        },
        config.static_s,
        config.navigate_s
    )?;
    for (scenario, cases) in budget {
        writeln!(
            out,
            "### {scenario} run: predicted errors at the end [nmi]\n"
        )?;
        write!(
            out,
            "| case | north mean | north σ | east mean | east σ | horizontal RMS |"
        )?;
        let with_mc = monte_carlo.get(scenario).is_some_and(|m| !m.is_empty());
        if with_mc {
            write!(
                out,
                " MC north mean | MC north σ | MC east mean | MC east σ |"
            )?;
        }
        writeln!(out)?;
        writeln!(
            out,
            "|---|---:|---:|---:|---:|---:|{}",
            if with_mc { "---:|---:|---:|---:|" } else { "" }
        )?;
        let nmi = |m: f64| m / NAUTICAL_MILE;
        for (key, p) in cases {
            let e = &p.predicted;
            write!(
                out,
                "| {key} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
                nmi(e.north_mean_m),
                nmi(e.north_sigma_m),
                nmi(e.east_mean_m),
                nmi(e.east_sigma_m),
                nmi(p.horizontal_rms_m)
            )?;
            if let Some(m) = monte_carlo.get(scenario).and_then(|m| m.get(key)) {
                write!(
                    out,
                    " {:.3} | {:.3} | {:.3} | {:.3} |",
                    nmi(m.north_mean_m),
                    nmi(m.north_sigma_m),
                    nmi(m.east_mean_m),
                    nmi(m.east_sigma_m)
                )?;
            }
            writeln!(out)?;
        }
        writeln!(out)?;
        writeln!(
            out,
            "Budget: each source's share of the predicted 3600 s error [m] (north / east / horizontal; shares add in squares)\n"
        )?;
        let keys: Vec<&CaseKey> = cases.keys().collect();
        table_header(&mut out, "source", &keys)?;
        for source in SOURCES {
            write!(out, "| {source} |")?;
            for k in &keys {
                let p = &cases[*k];
                write!(
                    out,
                    " {:.0} / {:.0} / {:.0} |",
                    p.budget_north[source], p.budget_east[source], p.budget[source]
                )?;
            }
            writeln!(out)?;
        }
        write!(out, "| **total (RMS)** |")?;
        for k in &keys {
            let p = &cases[*k];
            write!(
                out,
                " {:.0} / {:.0} / {:.0} |",
                p.predicted.north_rms_m, p.predicted.east_rms_m, p.horizontal_rms_m
            )?;
        }
        writeln!(out, "\n")?;
        writeln!(
            out,
            "The temperature-model residual by the parameter whose residual causes it [m] (north / east; in brackets the part due to the attitude error the alignment made of the residual at its time):\n"
        )?;
        table_header(&mut out, "parameter", &keys)?;
        for source in &SOURCES[..10] {
            write!(out, "| {source} |")?;
            for k in &keys {
                match cases[*k].residual_by_source.get(source) {
                    Some([n, e, na, ea]) => write!(out, " {n:.0} / {e:.0} ({na:.0} / {ea:.0}) |")?,
                    None => write!(out, " – |")?,
                }
            }
            writeln!(out)?;
        }
        writeln!(out)?;
    }
    Ok(out)
}

fn json(
    budget: &Budget,
    monte_carlo: &BTreeMap<ScenarioKind, BTreeMap<CaseKey, MonteCarlo>>,
    config: &ExperimentConfig,
) -> serde_json::Value {
    let mut scenarios = serde_json::Map::new();
    for (scenario, cases) in budget {
        let mut out = serde_json::Map::new();
        for (key, p) in cases {
            let mut v = serde_json::to_value(p).unwrap_or_default();
            if let Some(m) = monte_carlo.get(scenario).and_then(|m| m.get(key)) {
                v["monte_carlo"] = serde_json::to_value(m).unwrap_or_default();
            }
            out.insert(key.to_string(), v);
        }
        scenarios.insert(scenario.name().to_string(), serde_json::Value::Object(out));
    }
    serde_json::json!({"config": config, "scenarios": scenarios})
}

fn plot(dir: &std::path::Path, budget: &Budget) -> Result<(), Box<dyn std::error::Error>> {
    for (scenario, cases) in budget {
        let series: Vec<(String, Vec<(f64, f64)>)> = cases
            .iter()
            .map(|(key, p): (&CaseKey, &Prediction)| {
                let points = p
                    .curve
                    .iter()
                    .map(|c| {
                        let h = (c[1] * c[1] + c[2] * c[2] + c[3] * c[3] + c[4] * c[4]).sqrt();
                        (c[0], h / NAUTICAL_MILE)
                    })
                    .collect();
                (key.to_string(), points)
            })
            .collect();
        let path = dir.join(format!("predicted_error_{scenario}.svg"));
        sins_benches::plots::line_chart(
            &path,
            &format!("predicted horizontal RMS error, {scenario} run"),
            "time after alignment [s]",
            "horizontal RMS [nmi]",
            &series,
        )
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn run_budget(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    remove_partial_files_on_signal();
    let config = config(args)?;
    if let Some(path) = &args.json {
        check_output_path(path)?;
    }
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        check_output_path(dir.join("probe.svg"))?;
    }
    let plans: Vec<PlanKind> = match args.plan {
        None => PlanKind::ALL.to_vec(),
        Some(PlanArg::FourDirection) => vec![PlanKind::FourDirection],
        Some(PlanArg::Hybrid24) => vec![PlanKind::Hybrid24],
    };
    let models: Vec<ModelSpec> = match args.model {
        None => ModelSpec::ALL.to_vec(),
        Some(m) => vec![match m {
            ModelArg::Pwl => ModelSpec::PiecewiseLinear,
            ModelArg::Linear => ModelSpec::Linear,
            ModelArg::Poly => ModelSpec::Polynomial { degree: 3 },
            ModelArg::Rbf => ModelSpec::Rbf,
            ModelArg::Pchip => ModelSpec::Pchip,
        }],
    };
    let started = Instant::now();
    let budget = predict_all(&config, &plans, &models, args.step_s).map_err(|e| e.to_string())?;
    let seconds = started.elapsed().as_secs_f64();
    let mut monte_carlo: BTreeMap<ScenarioKind, BTreeMap<CaseKey, MonteCarlo>> = BTreeMap::new();
    if let Some(seeds) = args.check_seeds {
        eprintln!(
            "budget: predicted in {seconds:.2} s; running the Monte Carlo with {seeds} seed(s) ..."
        );
        let mc_started = Instant::now();
        let result = run(&config, |seed| {
            eprintln!(
                "budget: seed {} done ({:.0} s)",
                seed.seed,
                mc_started.elapsed().as_secs_f64()
            );
        })
        .map_err(|e| e.to_string())?;
        for (scenario, cases) in &budget {
            for key in cases.keys() {
                let values: Vec<(f64, f64)> = result
                    .seeds
                    .iter()
                    .filter_map(|s| s.errors.get(scenario).and_then(|c| c.get(key)))
                    .map(|e| (e.north_m, e.east_m))
                    .collect();
                if !values.is_empty() {
                    monte_carlo
                        .entry(*scenario)
                        .or_default()
                        .insert(*key, statistics(&values));
                }
            }
        }
    }
    let text = report(&budget, &monte_carlo, &config, seconds)?;
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&json(&budget, &monte_carlo, &config))? + "\n";
        write_atomically(path, |w| std::io::Write::write_all(w, json.as_bytes()))?;
    }
    if let Some(dir) = &args.plots {
        plot(dir, &budget)?;
        eprintln!("budget: plots written to {}", dir.display());
    }
    write_stdout(text.as_bytes())?;
    let _ = Compensation::Truth;
    Ok(())
}
